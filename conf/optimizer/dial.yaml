# DIAL-MPC's annealed MPPI with DIAL-MPC's published defaults (its Go2 examples): Ndiffuse 2,
# Ndiffuse_init 10, temp_sample 0.05, traj_diffuse_factor 0.5, horizon_diffuse_factor 0.9, the first
# knot held. mppi.num_samples is the budget per control step: N / iterations samples per iteration
_target_: mppi_torch.optimizers.DIAL
params:
  iterations: 2
  initial_iterations: 10
  temperature: 0.05
  traj_diffuse_factor: 0.5
  horizon_diffuse_factor: 0.9
  hold_first_knot: true
