# @package _global_
# Robustness: random trunk pushes on the plant only (impulse in N s, every 2 s), per method.
#   mppi-run -m experiment=robustness
# Other axes, e.g.: disturbance.friction_scale=1.0,0.6,0.4  disturbance.payload_mass=0,2,4
#   disturbance.action_delay_steps=0,1,2,4  task.plant_model.cone=pyramidal,elliptic
sweep_name: robustness
disturbance:
  push_interval_steps: 200
  push_duration_steps: 10
hydra:
  sweeper:
    params:
      task: walk_straight
      method: normal,cubic_k4,cubic_k8,bezier_cp4,linear_w10
      disturbance.push_impulse: 0,2,4,6,8
      seed: 0,1,2
