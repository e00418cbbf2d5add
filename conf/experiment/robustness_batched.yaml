# @package _global_
# Robustness on a GPU: one job per push impulse packs the 5 methods x 3 seeds; the jobs run side
# by side on CUDA streams. Pushes: every 2 s, 0.1 s long, random horizontal direction, plant only.
# The cap is 3000 steps (the CPU walk runs that succeed take <= 2300).
#   mppi-run -m experiment=robustness_batched
defaults:
  - /batch: paper_methods
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: robustness_batched
num_episodes: 3
max_steps: 3000
disturbance:
  push_interval_steps: 200
  push_duration_steps: 10
hydra:
  sweeper:
    params:
      task: walk_straight
      disturbance.push_impulse: 0,2,4,6,8
