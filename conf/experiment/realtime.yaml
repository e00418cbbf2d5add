# @package _global_
# The real-time study on the CPU backend (the latencies are the benches', so any machine runs it and
# every episode repeats): one job per task x machine x N x method x seed.
#   mppi-run -m experiment=realtime
sweep_name: realtime
max_steps: 3000
defaults:
  - override /latency: h100
hydra:
  sweeper:
    params:
      task: stairs,walk_straight
      latency: h100,cpu16,cpu2
      mppi.num_samples: 30,256,1024
      method: cubic_k4,cubic_k8,bezier_cp4
      seed: 0,1,2
