# @package _global_
# The paper's samplers inside other optimizers, on the CPU: 5 optimizers x 6 samplers x 3 tasks, at the
# paper's budget (N = 30 rollouts per control step, H = 40); seeds 0-2 here, the four-knot cells to 10
# seeds with seed=3,4,5,6,7,8,9 method=cubic_k4,zoh_k4 on the same command line.
#   mppi-run -m experiment=optimizers
sweep_name: optimizers
hydra:
  sweeper:
    params:
      task: walk_straight,stairs,big_box
      optimizer: mppi,predictive,cem,dial,adaptive_cov
      method: cubic_k4,zoh_k4,normal,cubic_k8,bezier_cp4,linear_w10
      seed: 0,1,2
