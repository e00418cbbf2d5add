hydra:
  run:
    dir: runs/single/${now:%Y-%m-%d}/${now:%H-%M-%S}_${task.name}_${hydra:runtime.choices.sampler}_seed${seed}
  sweep:
    dir: /work/main/docs/results/realtime/fixed/sweep
    subdir: ${hydra.job.override_dirname}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '%(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.sweep.dir=/work/main/docs/results/realtime/fixed/sweep
    - hydra.mode=MULTIRUN
    task:
    - task=stairs
    - method=cubic_k4
    - seed=0
    - realtime.latency=fixed
    - realtime.steps=1,2,3,4,5,6
    - max_steps=3000
    - sweep_name=realtime_fixed
    - backend.nthread=1
    - progress=false
    - save_trace=false
  job:
    name: app
    chdir: false
    override_dirname: max_steps=3000,method=cubic_k4,realtime.latency=fixed,realtime.steps=1,2,3,4,5,6,seed=0,task=stairs
    id: ???
    num: ???
    config_name: config
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys:
        - progress
        - save_trace
        - output_dir
        - resume
        - checkpoint_every_s
        - sweep_name
        - backend.nthread
        - backend.torch_threads
        - experiment
        - hydra.sweep.dir
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/main
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/main/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: ???
    choices:
      experiment: null
      method: cubic_k4
      latency: null
      planner: task
      backend: cpu
      optimizer: mppi
      sampler: cubic
      robot: go1
      task: stairs
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: stdout
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
task:
  name: stairs
  terrain:
    kind: stairs
    name: null
    riser_height: 0.15
    tread_depth: 0.2
    num_risers: 10
    first_riser_x: 1.1
    landing_end_x: 3.5
    width: 1.5
    center: null
    size: null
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
    - 0.8
    - 0.0
    - 0.27
    cmd_vel:
    - 0.2
    - 0.0
    gait: walk
    wait_steps: 0
    threshold: 0.2
  - position:
    - 1.95
    - 0.0
    - 1.04
    cmd_vel:
    - 0.2
    - 0.0
    gait: walk
    wait_steps: 0
    threshold: 0.2
  - position:
    - 2.9
    - 0.0
    - 1.78
    cmd_vel:
    - 0.2
    - 0.0
    gait: walk
    wait_steps: 0
    threshold: 0.2
  - position:
    - 3.2
    - 0.0
    - 1.78
    cmd_vel:
    - 0.2
    - 0.0
    gait: walk
    wait_steps: 0
    threshold: 0.2
  - position:
    - 3.3
    - 0.0
    - 1.73
    cmd_vel:
    - 0.0
    - 0.0
    gait: in_place
    wait_steps: 0
    threshold: 0.2
  waypoint_stand_height: 0.27
  cost:
    position_l1:
    - 6000.0
    - 2000.0
    - 6000.0
    orientation: 500000.0
    joint_position: 700.0
    base_linear_velocity:
    - 0.1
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
    cone: elliptic
    impratio: 100.0
    kp: 60.0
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
    cone: elliptic
    impratio: 100.0
    kp: 60.0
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
  _target_: mppi_torch.optimizers.MPPI
  params: {}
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
  latency: fixed
  steps: 0
  bench: null
  bench_backend: null
  machine: null
  plan_from: predicted
planner_preset: task
seed: 0
max_steps: 3000
num_episodes: 1
progress: false
save_trace: false
output_dir: null
sweep_name: realtime_fixed
resume: true
checkpoint_every_s: 120.0
batch_samplers: []
batch_optimizers: []
