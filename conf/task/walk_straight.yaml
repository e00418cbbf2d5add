# Flat-ground walking, 1 m straight ahead (reference study's walk_straight)
name: walk_straight
terrain:
  kind: flat
# the waypoints' heights are the trunk's of a robot whose feet stand 0.27 m below its hips; a robot
# standing taller or lower has them moved by the difference (task.waypoint_stand_height)
waypoint_stand_height: 0.27
waypoints:
  - {position: [0.0, 0.0, 0.27], cmd_vel: [0.0, 0.0], gait: in_place, wait_steps: 0, threshold: 0.2}
  - {position: [1.0, 0.0, 0.27], cmd_vel: [0.2, 0.0], gait: walk_fast, wait_steps: 0, threshold: 0.2}
  - {position: [1.0, 0.0, 0.27], cmd_vel: [0.0, 0.0], gait: in_place, wait_steps: 0, threshold: 0.2}
cost:
  position_l1: [300.0, 300.0, 500.0]
  orientation: 400000.0
  joint_position: 800.0
  base_linear_velocity: [1.0, 0.0001, 0.0001]
  base_angular_velocity: [0.0001, 0.0001, 0.0001]
  joint_velocity: 0.1
  torque: 0.001
fall_tilt_deg: 60.0
# the reference plans with pyramidal cones and contact override, simulates with elliptic cones
planner_model: {cone: pyramidal, impratio: 100.0, contact_override: true}
plant_model: {cone: elliptic, impratio: 100.0, contact_override: false}
