# @package _global_
# Robustness to a slipperier floor on a GPU: every plant geom's sliding friction is scaled; the
# planning model keeps the nominal friction. The feet's 0.8 wins in a foot contact (priority 1),
# so the plant's friction coefficient is 0.8 x scale. On the CPU (docs/results/robustness_axes_cpu)
# every structured method still walked at scale 0.1, only slower. One job per scale packs the
# 5 methods x 5 seeds (seeds 5-9, so its nominal job adds episodes instead of repeating
# robustness_batched's).
#   mppi-run -m experiment=robustness_friction_batched
defaults:
  - /batch: paper_methods
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: robustness_friction_batched
num_episodes: 5
seed: 5
max_steps: 3000
hydra:
  sweeper:
    params:
      task: walk_straight
      disturbance.friction_scale: 1.0,0.1,0.05
