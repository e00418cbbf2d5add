# MuJoCo on the CPU: mujoco.rollout with one persistent thread per core
name: cpu
nthread: null
torch_threads: null  # torch intra-op threads; null: the backend's policy (mppi_torch.sim.threads)
device: cpu
dtype: float64
