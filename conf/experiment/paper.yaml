# @package _global_
# The paper's grid: 5 methods x 3 tasks x 5 seeds, same MPPI settings for all (N=30, H=40,
# lambda=0.1, dt=0.01).  Run with:  mppi-run -m experiment=paper
sweep_name: paper
hydra:
  sweeper:
    params:
      task: walk_straight,stairs,big_box
      method: normal,cubic_k4,cubic_k8,bezier_cp4,linear_w10
      seed: 0,1,2,3,4
