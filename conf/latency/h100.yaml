# @package _global_
# The closed loop pays an NVIDIA H100's planning time: MuJoCo Warp's iteration at the run's task,
# planner preset and N, from the committed bench (mujoco 4.0.1, mujoco-warp 4.0.0, warp 1.19.0)
realtime:
  latency: bench
  bench: docs/results/planner_fidelity/h100/bench_planners.json
  bench_backend: warp
  machine: h100
