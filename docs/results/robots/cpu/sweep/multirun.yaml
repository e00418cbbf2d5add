hydra:
  run:
    dir: runs/single/${now:%Y-%m-%d}/${now:%H-%M-%S}_${task.name}_${hydra:runtime.choices.sampler}_seed${seed}
  sweep:
    dir: docs/results/robots/cpu/sweep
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
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.sweep.dir=docs/results/robots/cpu/sweep
    - hydra.mode=MULTIRUN
    task:
    - robot=go2
    - task=big_box,stairs
    - method=cubic_k4
    - seed=0,1,2
    - save_trace=false
    - progress=false
  job:
    name: app
    chdir: false
    override_dirname: method=cubic_k4,robot=go2,seed=0,1,2,task=big_box,stairs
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
        - experiment
        - hydra.sweep.dir
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/wt46
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/wt46/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: ???
    choices:
      experiment: null
      method: cubic_k4
      planner: task
      backend: cpu
      sampler: cubic
      robot: go2
      task: walk_straight
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
task:
  name: walk_straight
  terrain:
    kind: flat
    name: null
    riser_height: null
    tread_depth: null
    num_risers: null
    first_riser_x: null
    landing_end_x: null
    width: null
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
    wait_steps: 0
    threshold: 0.2
  - position:
    - 1.0
    - 0.0
    - 0.27
    cmd_vel:
    - 0.2
    - 0.0
    gait: walk_fast
    wait_steps: 0
    threshold: 0.2
  - position:
    - 1.0
    - 0.0
    - 0.27
    cmd_vel:
    - 0.0
    - 0.0
    gait: in_place
    wait_steps: 0
    threshold: 0.2
  waypoint_stand_height: 0.27
  cost:
    position_l1:
    - 300.0
    - 300.0
    - 500.0
    orientation: 400000.0
    joint_position: 800.0
    base_linear_velocity:
    - 1.0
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
  fall_tilt_deg: 60.0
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
    cone: elliptic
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
  name: go2
  model: go2
  path: null
  map: null
  trunk: null
  legs: {}
  servo_gains: null
  stand_height: 0.27
  start_keyframe: sit
  initial_nominal:
  - 0.35
  - 1.36
  - -2.65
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
backend:
  name: cpu
  nthread: null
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
planner_preset: task
seed: 0
max_steps: 4000
num_episodes: 1
progress: false
save_trace: false
output_dir: null
sweep_name: default
resume: true
checkpoint_every_s: 120.0
batch_samplers: []
