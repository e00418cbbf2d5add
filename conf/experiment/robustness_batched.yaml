# @package _global_
# Robustness to pushes on a GPU: one job per push impulse packs the 5 methods x 5 seeds; the jobs
# run side by side on CUDA streams. Pushes: every 2 s, 0.1 s long, random horizontal direction,
# plant only. Impulses reach 32 N s because on the CPU (docs/results/robustness_push_cpu) every
# structured method absorbed 8 N s and only 16-24 N s told them apart.
# The cap is 3000 steps (the CPU walk runs that succeed take <= 2300).
#   mppi-run -m experiment=robustness_batched
defaults:
  - /batch: paper_methods
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: robustness_batched
num_episodes: 5
max_steps: 3000
disturbance:
  push_interval_steps: 200
  push_duration_steps: 10
hydra:
  sweeper:
    params:
      task: walk_straight
      disturbance.push_impulse: 0,8,16,24,32
