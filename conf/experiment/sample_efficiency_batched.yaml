# @package _global_
# Sample efficiency on a GPU: one job per N packs the 5 methods x 2 seeds; the jobs run side by
# side on CUDA streams. The cap is 2500 steps (the CPU stairs runs that succeed take <= 2000), so
# the widest job ends in minutes on one GPU; their ms per iteration include the other jobs' contention,
# so give the report the bench's clean times:  mppi-report DIR --timing bench_warp.json
#   mppi-run -m experiment=sample_efficiency_batched
defaults:
  - /batch: paper_methods
  - override /task: stairs
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: sample_efficiency_batched
num_episodes: 2
max_steps: 2500
hydra:
  sweeper:
    params:
      mppi.num_samples: 16,32,64,128,256
