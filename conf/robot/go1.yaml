# Unitree Go1-class quadruped: the model is built in code (mppi_torch/robots/go1.py: masses, links,
# joint ranges, servos); this file gives what the controller needs besides, the reference study's.
name: go1
model: go1
stand_height: 0.27        # m, foot centre below the abduction joints while standing
start_keyframe: sit
initial_nominal: [0.3, 1.34, -2.83]   # one leg's hip, thigh, calf (rad); the hip mirrored on the right legs
gaits:                    # diagonal-pair gaits (mppi_torch.gait): cycle, stance fraction, foot apex, stride speed
  in_place: {period_s: 0.5, duty_factor: 0.68, swing_height: 0.10, step_velocity: 0.0}
  walk_fast: {period_s: 0.5, duty_factor: 0.68, swing_height: 0.10, step_velocity: 0.1}
  walk: {period_s: 0.74, duty_factor: 0.70, swing_height: 0.10, step_velocity: 0.1}
  trot: {period_s: 0.74, duty_factor: 0.70, swing_height: 0.15, step_velocity: 0.5}
noise_sigma:              # knot noise per gait (rad): hip, thigh, calf of every leg
  in_place: [0.06, 0.1, 0.1]
  walk: [0.06, 0.1, 0.1]
  walk_fast: [0.06, 0.1, 0.1]
  trot: [0.06, 0.2, 0.2]
