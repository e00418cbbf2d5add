task:
  name: big_box
  terrain:
    kind: box
    name: big_box
    riser_height: null
    tread_depth: null
    num_risers: null
    first_riser_x: null
    landing_end_x: null
    width: null
    center:
    - 1.0
    - 0.0
    size:
    - 0.8
    - 0.8
    - 0.35
    params: {}
  waypoints:
  - position:
    - 0.0
    - 0.0
    - 0.27
    cmd_vel:
    - 0.0
    - 0.0
    gait: in_place
    wait_steps: 50
    threshold: 0.2
  - position:
    - 0.4
    - 0.0
    - 0.27
    cmd_vel:
    - 0.5
    - 0.0
    gait: walk
    wait_steps: 0
    threshold: 0.2
  - position:
    - 0.7
    - 0.0
    - 0.7
    cmd_vel:
    - 0.5
    - 0.0
    gait: trot
    wait_steps: 0
    threshold: 0.2
  - position:
    - 1.0
    - 0.0
    - 0.65
    cmd_vel:
    - 0.5
    - 0.0
    gait: trot
    wait_steps: 0
    threshold: 0.2
  - position:
    - 1.0
    - 0.0
    - 0.65
    cmd_vel:
    - 0.0
    - 0.0
    gait: in_place
    wait_steps: 200
    threshold: 0.2
  waypoint_stand_height: 0.27
  cost:
    position_l1:
    - 7000.0
    - 7000.0
    - 15000.0
    orientation: 350000.0
    joint_position: 700.0
    base_linear_velocity:
    - 0.0001
    - 0.0001
    - 0.0001
    base_angular_velocity:
    - 0.0001
    - 0.0001
    - 0.0001
    joint_velocity: 0.1
    torque: 0.001
    torque_kp: 50.0
    torque_kd: 3.0
  noise_sigma:
    in_place: null
    walk: null
    walk_fast: null
    trot: null
  initial_nominal: null
  start_keyframe: null
  orientation_pitch: true
  orientation_min_distance: 0.1
  fall_tilt_deg: 75.0
  planner_model:
    cone: pyramidal
    impratio: 100.0
    kp: null
    kv: null
    timestep: 0.01
    contact_override: true
    override_solref:
    - 0.02
    - 1.0
    terrain_friction: 1.0
    robot_collision: all
    solver_iterations: null
    ls_iterations: null
    solver: null
    tolerance: null
    foot_condim: null
    terrain_condim: null
  plant_model:
    cone: pyramidal
    impratio: 100.0
    kp: null
    kv: null
    timestep: 0.01
    contact_override: false
    override_solref:
    - 0.02
    - 1.0
    terrain_friction: 1.0
    robot_collision: all
    solver_iterations: null
    ls_iterations: null
    solver: null
    tolerance: null
    foot_condim: null
    terrain_condim: null
  control_period: 0.01
robot:
  name: go1
  model: go1
  path: null
  map: null
  trunk: null
  legs: {}
  servo_gains: null
  stand_height: 0.27
  start_keyframe: sit
  initial_nominal:
  - 0.3
  - 1.34
  - -2.83
  gaits:
    in_place:
      period_s: 0.5
      duty_factor: 0.68
      swing_height: 0.1
      step_velocity: 0.0
      pair_phase_offset: 0.5
      stand_height: null
    walk_fast:
      period_s: 0.5
      duty_factor: 0.68
      swing_height: 0.1
      step_velocity: 0.1
      pair_phase_offset: 0.5
      stand_height: null
    walk:
      period_s: 0.74
      duty_factor: 0.7
      swing_height: 0.1
      step_velocity: 0.1
      pair_phase_offset: 0.5
      stand_height: null
    trot:
      period_s: 0.74
      duty_factor: 0.7
      swing_height: 0.15
      step_velocity: 0.5
      pair_phase_offset: 0.5
      stand_height: null
  noise_sigma:
    in_place:
    - 0.06
    - 0.1
    - 0.1
    walk:
    - 0.06
    - 0.1
    - 0.1
    walk_fast:
    - 0.06
    - 0.1
    - 0.1
    trot:
    - 0.06
    - 0.2
    - 0.2
sampler:
  _target_: mppi_torch.samplers.CubicSplineSampler
  num_knots: 4
  params:
    boundary: not-a-knot
  noise_mode: paper
  noise_correlation: 0.0
  sigma_scale: 1.0
optimizer:
  _target_: mppi_torch.optimizers.CEM
  params:
    elite_fraction: 0.2
    std_smoothing: 0.5
    std_floor: 0.2
    std_ceiling: 2.0
backend:
  name: cpu
  nthread: 1
  torch_threads: null
  device: cpu
  dtype: float64
  nconmax: null
  njmax: null
mppi:
  num_samples: 30
  temperature: 0.1
  weighting: minmax
  nominal_mode: trajectory
  assumed_delay_steps: 0
  delay_sampling: horizon
  sample_around: knots
  horizon: 40
disturbance:
  push_impulse: 0.0
  push_interval_steps: 200
  push_duration_steps: 10
  friction_scale: 1.0
  payload_mass: 0.0
  action_delay_steps: 0
  contact_solref: null
realtime:
  latency: 'off'
  steps: 0
  bench: null
  bench_backend: null
  machine: null
  plan_from: predicted
planner_preset: task
seed: 0
max_steps: 4000
num_episodes: 1
progress: false
save_trace: false
output_dir: null
sweep_name: optimizers
resume: true
checkpoint_every_s: 120.0
batch_samplers: []
batch_optimizers: []
