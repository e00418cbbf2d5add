# mppi-run: one (task, sampler, backend) run; groups compose, e.g.
#   mppi-run task=stairs sampler=bezier sampler.num_knots=6 seed=3
#   mppi-run -m experiment=paper            (the paper's grid as a Hydra multirun)
defaults:
  - run_schema
  - run_dirnames             # hydra.job.config.override_dirname.exclude_keys (mppi_torch.rows)
  - task: walk_straight
  - robot: go1              # conf/robot/: go1, go2, mjcf (robot.path=FILE.xml robot.map=MAP.yaml)
  - sampler: cubic
  - optimizer: mppi            # the update rule (conf/optimizer/): mppi, predictive, cem, dial, adaptive_cov
  - backend: cpu
  - planner: task             # planning-model preset (conf/planner/): task = the task's own physics
  - latency: null             # e.g. latency=h100: the closed loop pays that machine's planning time (conf/latency/)
  - _self_
  - method: null               # e.g. method=cubic_k8: the paper's named methods
  - experiment: null           # e.g. experiment=paper: a whole study
  - override hydra/job_logging: stdout   # runs print their output; no (empty) app.log in every run folder

# every other setting (seed, max_steps, mppi.*, disturbance.*) has its default in its typed schema,
# composed into RunConfig by mppi_torch/config.py; set it on the command line, e.g. mppi.num_samples=64

hydra:
  job:
    chdir: false
  run:
    dir: runs/single/${now:%Y-%m-%d}/${now:%H-%M-%S}_${task.name}_${hydra:runtime.choices.sampler}_${hydra:runtime.choices.optimizer}_seed${seed}
  sweep:
    # deterministic, so rerunning a killed sweep finds (and skips) its finished runs
    dir: runs/sweeps/${sweep_name}
    subdir: ${hydra.job.override_dirname}
