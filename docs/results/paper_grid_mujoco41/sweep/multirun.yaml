hydra:
  run:
    dir: runs/single/${now:%Y-%m-%d}/${now:%H-%M-%S}_${task.name}_${sampler.name}_seed${seed}
  sweep:
    dir: /tmp/grid41/sweep
    subdir: ${hydra.job.override_dirname}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      task: walk_straight,stairs,big_box
      method: normal,cubic_k4,cubic_k8,bezier_cp4,linear_w10
      seed: 0,1,2,3,4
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
    - hydra.sweep.dir=/tmp/grid41/sweep
    - hydra.mode=MULTIRUN
    task:
    - experiment=paper
    - save_trace=false
    - progress=false
  job:
    name: app
    chdir: false
    override_dirname: ''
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
        - sweep_name
        - resume
        - save_trace
        - checkpoint_every_s
        - backend.nthread
        - experiment
        - hydra.sweep.dir
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /tmp/grid41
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
      experiment: paper
      method: null
      backend: cpu
      sampler: cubic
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
  scene: flat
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
  initial_nominal:
  - -0.3
  - 1.34
  - -2.83
  - 0.3
  - 1.34
  - -2.83
  - -0.3
  - 1.34
  - -2.83
  - 0.3
  - 1.34
  - -2.83
  start_keyframe: sit
  orientation_pitch: true
  orientation_min_distance: 0.1
  fall_tilt_deg: 60.0
  planner_model:
    cone: pyramidal
    impratio: 100.0
    kp: 55.0
    kv: 3.0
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
  plant_model:
    cone: elliptic
    impratio: 100.0
    kp: 55.0
    kv: 3.0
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
sampler:
  name: cubic
  num_knots: 4
  boundary: not-a-knot
  noise_mode: paper
backend:
  name: cpu
  nthread: null
  device: cpu
  dtype: float64
mppi:
  num_samples: 30
  horizon: 40
  temperature: 0.1
  weighting: minmax
  nominal_mode: trajectory
disturbance:
  push_impulse: 0.0
  push_interval_steps: 200
  push_duration_steps: 10
  friction_scale: 1.0
  payload_mass: 0.0
  action_delay_steps: 0
  contact_solref: null
seed: 0
max_steps: 4000
num_episodes: 1
progress: false
save_trace: false
output_dir: null
sweep_name: paper
resume: true
checkpoint_every_s: 120.0
batch_samplers: []
