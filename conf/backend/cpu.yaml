# MuJoCo on the CPU: mujoco.rollout with one persistent thread per core
name: cpu
nthread: null
device: cpu
dtype: float64
