# mppi-run: one (task, sampler, backend) run; groups compose, e.g.
#   mppi-run task=stairs sampler=bezier sampler.num_knots=6 seed=3
#   mppi-run -m experiment=paper            (the paper's grid as a Hydra multirun)
defaults:
  - run_schema
  - task: walk_straight
  - sampler: cubic
  - backend: cpu
  - _self_
  - method: null               # e.g. method=cubic_k8: the paper's named methods
  - experiment: null           # e.g. experiment=paper: a whole study

seed: 0
max_steps: 4000
num_episodes: 1
sweep_name: default
resume: true

mppi:
  num_samples: 30
  horizon: 40
  temperature: 0.1
  weighting: minmax      # reference code: min-max normalised costs; 'softmax' = paper eq. 3 on raw costs
  nominal_mode: trajectory
  assumed_delay_steps: 0 # the plant delay (control steps) the planner plans around; 0 = none, the paper
  # (it plans only H - d steps past the actions already sent: lengthen the horizon by d to keep H's reach)
  delay_sampling: horizon # with a delay assumed: knots over all H steps, or 'after_sent' (from the last action sent on)
  sample_around: knots   # the noise perturbs the curve through the knots read off the nominal (paper), or 'nominal' itself

hydra:
  job:
    chdir: false
    config:
      override_dirname:
        # keys that do not change what a run computes stay out of its directory name
        exclude_keys: [progress, sweep_name, resume, save_trace, checkpoint_every_s, backend.nthread, experiment, hydra.sweep.dir]
  run:
    dir: runs/single/${now:%Y-%m-%d}/${now:%H-%M-%S}_${task.name}_${sampler.name}_seed${seed}
  sweep:
    # deterministic, so rerunning a killed sweep finds (and skips) its finished runs
    dir: runs/sweeps/${sweep_name}
    subdir: ${hydra.job.override_dirname}
