# @package _global_
# The optimizer study on a GPU: one job per task x optimizer x sampler set packs its samplers' seeds
# in lockstep (the four-knot samplers 10 seeds each, the others 3), and the 30 jobs run side by side
# on CUDA streams. DIAL's jobs split the 30 rollouts of a control step over its 2 iterations.
#   mppi-run -m experiment=optimizers_batched
defaults:
  - /batch: optimizer_k4
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: optimizers_batched
hydra:
  launcher:
    n_streams: 30
  sweeper:
    params:
      task: walk_straight,stairs,big_box
      optimizer: mppi,predictive,cem,dial,adaptive_cov
      batch: optimizer_k4,optimizer_others
