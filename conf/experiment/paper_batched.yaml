# @package _global_
# The paper's grid packed for a GPU: one process per task runs all 5 methods x 5 seeds
# (25 episodes) in lockstep on the Warp backend; still one result row per episode.
#   mppi-run -m experiment=paper_batched
defaults:
  - override /backend: warp
sweep_name: paper_batched
num_episodes: 5
batch_samplers:
  - {name: normal, num_knots: null}
  - {name: cubic, num_knots: 4}
  - {name: cubic, num_knots: 8}
  - {name: bezier, num_knots: 4}
  - {name: linear, num_knots: 10}
hydra:
  sweeper:
    params:
      task: walk_straight,stairs,big_box
