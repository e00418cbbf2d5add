# @package _global_
# Correlated noise on the paper's grid (same tasks, seeds 0-4, N, H, lambda and cap as paper_batched):
# one job per task packs the four samplers of batch/noise_correlations x 5 seeds in lockstep on the
# Warp backend; the three jobs run side by side on CUDA streams. Compare with paper_batched's
# episodes of the same seeds (python -m mppi_torch.analysis.replicate).
#   mppi-run -m experiment=correlation_batched
defaults:
  - /batch: noise_correlations
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: correlation_batched
num_episodes: 5
hydra:
  sweeper:
    params:
      task: walk_straight,stairs,big_box
