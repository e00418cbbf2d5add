# @package _global_
# The closed loop pays the CPU backend's planning time on 2 cores (rollout threads), from the committed bench
realtime:
  latency: bench
  bench: docs/results/realtime/bench/cpu2.json
  bench_backend: cpu
  machine: cpu2
