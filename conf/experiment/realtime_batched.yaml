# @package _global_
# The closed loop pays for planning time, on a GPU: success and steps against N for CubicSpline-k4,
# CubicSpline-k8 and Bezier-cp4 on the stairs and flat ground, with the latencies of three machines
# (an H100, 16 CPU cores, 2 CPU cores) read from their benches. One lockstep job per task x machine x N,
# side by side on CUDA streams; the cap is 3000 control steps.
#   mppi-run -m experiment=realtime_batched
#   mppi-run -m experiment=realtime_batched batch=realtime_k4 mppi.num_samples=4096
#   mppi-run -m experiment=realtime_batched batch=realtime_k4 planner=impratio10 mppi.num_samples=30,1024
defaults:
  - /batch: realtime_methods
  - override /latency: h100
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: realtime_batched
max_steps: 3000
hydra:
  launcher:
    n_streams: 18
  sweeper:
    params:
      task: stairs,walk_straight
      latency: h100,cpu16,cpu2
      mppi.num_samples: 30,256,1024
