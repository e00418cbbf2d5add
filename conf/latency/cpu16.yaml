# @package _global_
# The closed loop pays the CPU backend's planning time on 16 cores (rollout threads), from the committed bench
realtime:
  latency: bench
  bench: docs/results/realtime/bench/cpu16.json
  bench_backend: cpu
  machine: cpu16
