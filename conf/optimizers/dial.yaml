# @package _global_
# DIAL-MPC's annealed MPPI alone in a job: its 2 rounds of N / 2 samples per control step would make
# a job mixing it with one-round optimizers roll out every row twice
batch_optimizers:
  - {_target_: mppi_torch.optimizers.DIAL, params: {iterations: 2, initial_iterations: 10, temperature: 0.05,
                                                    traj_diffuse_factor: 0.5, horizon_diffuse_factor: 0.9,
                                                    hold_first_knot: true}}
