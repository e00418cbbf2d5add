# @package _global_
# Robustness to actuation delay on a GPU: the plant executes the action chosen d control steps
# (d x 10 ms) earlier; the planner does not know. One job per d packs the 5 methods x 5 seeds.
# On the CPU (docs/results/robustness_axes_cpu) 2 and 4 steps changed nothing; 12 began to separate
# the methods. Seeds 10-14, so its d = 0 job adds nominal episodes instead of repeating robustness_batched's.
#   mppi-run -m experiment=robustness_delay_batched
defaults:
  - /batch: paper_methods
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: robustness_delay_batched
num_episodes: 5
seed: 10
max_steps: 3000
hydra:
  sweeper:
    params:
      task: walk_straight
      disturbance.action_delay_steps: 0,8,12,16
