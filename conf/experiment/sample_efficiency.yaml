# @package _global_
# Sample efficiency: success and steps to goal against the number of samples N, per method, with
# the measured ms per iteration (the report marks the 100 Hz budget of 10 ms).
#   mppi-run -m experiment=sample_efficiency                 (CPU: keep N small, or backend=warp)
sweep_name: sample_efficiency
hydra:
  sweeper:
    params:
      task: stairs
      method: normal,cubic_k4,cubic_k8,bezier_cp4,linear_w10
      mppi.num_samples: 16,32,64,128,256,1024,4096
      seed: 0,1,2
