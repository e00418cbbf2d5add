# @package _global_
# The optimizer study on a GPU: one lockstep job per task x sampler set x optimizer set (the
# one-round optimizers together, DIAL alone: its 2 rounds a control step would make a mixed job roll
# out every row twice), the four-knot samplers at 10 seeds each, the others at 3; the 12 jobs run side
# by side on CUDA streams.
#   mppi-run -m experiment=optimizers_batched
defaults:
  - /batch: optimizer_k4
  - /optimizers: one_round
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: optimizers_batched
hydra:
  launcher:
    n_streams: 12
  sweeper:
    params:
      task: walk_straight,stairs,big_box
      batch: optimizer_k4,optimizer_others
      optimizers: one_round,dial
