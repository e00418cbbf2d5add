# mppi-run: one (task, sampler, backend) run; groups compose, e.g.
#   mppi-run task=stairs sampler=bezier sampler.num_knots=6 seed=3
defaults:
  - run_schema
  - task: walk_straight
  - sampler: cubic
  - backend: cpu
  - _self_

seed: 0
max_steps: 4000
num_episodes: 1

mppi:
  num_samples: 30
  horizon: 40
  temperature: 0.1
  weighting: minmax      # reference code: min-max normalised costs; 'softmax' = paper eq. 3 on raw costs
  nominal_mode: trajectory

hydra:
  job:
    chdir: false
  run:
    dir: runs/single/${now:%Y-%m-%d}/${now:%H-%M-%S}_${task.name}_${sampler.name}_seed${seed}
  sweep:
    dir: runs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
