# @package _global_
# Planner fidelity: cheaper planning models (conf/planner/) against the task's own, closed loop on the
# plant's physics, per method and task. The faithful planner is planner=task.
#   mppi-run -m experiment=planner_fidelity
#   mppi-run -m experiment=planner_fidelity task=stairs method=cubic_k4 planner=task,fast seed=0,1,2   # one cell
sweep_name: planner_fidelity
save_trace: false
hydra:
  sweeper:
    params:
      planner: task,pyramidal,impratio10,iter8,iter5,iter3,body_frictionless,dt20,fast,fast_dt20
      task: walk_straight,stairs,big_box
      method: cubic_k4,cubic_k8,bezier_cp4,linear_w10,normal
      seed: range(0,10)
