# @package _global_
# The paper's grid packed for a GPU: one job per task runs all 5 methods x 5 seeds (25 episodes)
# in lockstep on the Warp backend, and the three jobs run side by side on CUDA streams of one
# process; still one result row per episode.
#   mppi-run -m experiment=paper_batched
defaults:
  - /batch: paper_methods
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: paper_batched
num_episodes: 5
hydra:
  sweeper:
    params:
      task: walk_straight,stairs,big_box
