# Large obstacle: a 0.8 x 0.8 x 0.35 m box centred at x = 1 m; climb on and stand on it
name: big_box
terrain:
  kind: box
  name: big_box        # the model is <robot>_big_box
  center: [1.0, 0.0]   # m, (x, y); the box rests on z = 0
  size: [0.8, 0.8, 0.35]  # m, full extents (x, y, z)
# the waypoints' heights are the trunk's of a robot whose feet stand 0.27 m below its hips; a robot
# standing taller or lower has them moved by the difference (task.waypoint_stand_height)
waypoint_stand_height: 0.27
waypoints:
  - {position: [0.0, 0.0, 0.27], cmd_vel: [0.0, 0.0], gait: in_place, wait_steps: 50, threshold: 0.2}
  - {position: [0.4, 0.0, 0.27], cmd_vel: [0.5, 0.0], gait: walk, wait_steps: 0, threshold: 0.2}
  - {position: [0.7, 0.0, 0.7], cmd_vel: [0.5, 0.0], gait: trot, wait_steps: 0, threshold: 0.2}
  - {position: [1.0, 0.0, 0.65], cmd_vel: [0.5, 0.0], gait: trot, wait_steps: 0, threshold: 0.2}
  - {position: [1.0, 0.0, 0.65], cmd_vel: [0.0, 0.0], gait: in_place, wait_steps: 200, threshold: 0.2}
cost:
  position_l1: [7000.0, 7000.0, 15000.0]
  orientation: 350000.0
  joint_position: 700.0
  base_linear_velocity: [0.0001, 0.0001, 0.0001]
  base_angular_velocity: [0.0001, 0.0001, 0.0001]
  joint_velocity: 0.1
  torque: 0.001
fall_tilt_deg: 75.0
planner_model: {cone: pyramidal, impratio: 100.0, contact_override: true}
plant_model: {cone: pyramidal, impratio: 100.0, contact_override: false}
