# Stair climbing: 10 risers of 0.15 m, 0.2 m treads, landing at 1.5 m, goal at x = 3.3 m
name: stairs
terrain:
  kind: stairs
  riser_height: 0.15   # m, each of num_risers steps
  tread_depth: 0.2     # m
  num_risers: 10       # the last step is the landing
  first_riser_x: 1.1   # m, x of the first riser face
  landing_end_x: 3.5   # m, where the landing (from x = 2.9) ends
  width: 1.5           # m, centred on y = 0
# the waypoints' heights are the trunk's of a robot whose feet stand 0.27 m below its hips; a robot
# standing taller or lower has them moved by the difference (task.waypoint_stand_height)
waypoint_stand_height: 0.27
waypoints:
  - {position: [0.0, 0.0, 0.27], cmd_vel: [0.0, 0.0], gait: in_place, wait_steps: 50, threshold: 0.2}
  - {position: [0.8, 0.0, 0.27], cmd_vel: [0.2, 0.0], gait: walk, wait_steps: 0, threshold: 0.2}
  - {position: [1.95, 0.0, 1.04], cmd_vel: [0.2, 0.0], gait: walk, wait_steps: 0, threshold: 0.2}
  - {position: [2.9, 0.0, 1.78], cmd_vel: [0.2, 0.0], gait: walk, wait_steps: 0, threshold: 0.2}
  - {position: [3.2, 0.0, 1.78], cmd_vel: [0.2, 0.0], gait: walk, wait_steps: 0, threshold: 0.2}
  - {position: [3.3, 0.0, 1.73], cmd_vel: [0.0, 0.0], gait: in_place, wait_steps: 0, threshold: 0.2}
cost:
  position_l1: [6000.0, 2000.0, 6000.0]
  orientation: 500000.0
  joint_position: 700.0
  base_linear_velocity: [0.1, 0.0001, 0.0001]
  base_angular_velocity: [0.0001, 0.0001, 0.0001]
  joint_velocity: 0.1
  torque: 0.001
fall_tilt_deg: 75.0
# the reference uses elliptic cones with impratio 100 and stiffer servos (kp 60) on both models
planner_model: {cone: elliptic, impratio: 100.0, kp: 60.0, contact_override: true}
plant_model: {cone: elliptic, impratio: 100.0, kp: 60.0, contact_override: false}
