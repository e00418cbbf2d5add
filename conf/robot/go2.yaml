# Unitree Go2: the model is built in code (mppi_torch/robots/go2.py, from MuJoCo Menagerie's
# unitree_go2 numbers and Unitree's stand gains); this file gives what the controller needs besides.
name: go2
model: go2
stand_height: 0.27        # m: its legs are the Go1's (0.213 m thigh and calf), so is its stance
start_keyframe: sit       # Unitree's crouch, (0, 1.36, -2.65)
initial_nominal: [0.35, 1.36, -2.65]  # Unitree's spread crouch; the hip mirrored on the right legs
gaits:                    # the Go1's reference gaits
  in_place: {period_s: 0.5, duty_factor: 0.68, swing_height: 0.10, step_velocity: 0.0}
  walk_fast: {period_s: 0.5, duty_factor: 0.68, swing_height: 0.10, step_velocity: 0.1}
  walk: {period_s: 0.74, duty_factor: 0.70, swing_height: 0.10, step_velocity: 0.1}
  trot: {period_s: 0.74, duty_factor: 0.70, swing_height: 0.15, step_velocity: 0.5}
noise_sigma:              # knot noise per gait (rad): hip, thigh, calf of every leg
  in_place: [0.06, 0.1, 0.1]
  walk: [0.06, 0.1, 0.1]
  walk_fast: [0.06, 0.1, 0.1]
  trot: [0.06, 0.2, 0.2]
