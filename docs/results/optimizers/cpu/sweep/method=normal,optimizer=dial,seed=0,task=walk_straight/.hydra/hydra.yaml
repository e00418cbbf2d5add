hydra:
  run:
    dir: runs/single/${now:%Y-%m-%d}/${now:%H-%M-%S}_${task.name}_${hydra:runtime.choices.sampler}_seed${seed}
  sweep:
    dir: /work/main/docs/results/optimizers/cpu/sweep
    subdir: ${hydra.job.override_dirname}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      task: walk_straight,stairs,big_box
      optimizer: mppi,predictive,cem,dial,adaptive_cov
      method: cubic_k4,zoh_k4,normal,cubic_k8,bezier_cp4,linear_w10
      seed: 0,1,2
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
    - hydra.sweep.dir=/work/main/docs/results/optimizers/cpu/sweep
    - hydra.mode=MULTIRUN
    task:
    - task=walk_straight
    - optimizer=dial
    - method=normal
    - seed=0
    - experiment=optimizers
    - backend.nthread=1
    - progress=False
    - save_trace=False
  job:
    name: app
    chdir: false
    override_dirname: method=normal,optimizer=dial,seed=0,task=walk_straight
    id: '2'
    num: 2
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
    output_dir: /work/main/docs/results/optimizers/cpu/sweep/method=normal,optimizer=dial,seed=0,task=walk_straight
    choices:
      experiment: optimizers
      method: normal
      latency: null
      planner: task
      backend: cpu
      optimizer: dial
      sampler: normal
      robot: go1
      task: walk_straight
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
