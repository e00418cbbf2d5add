# MuJoCo Warp on the GPU: B*N worlds, graph-captured H-step rollout
name: warp
nthread: null
torch_threads: null  # torch intra-op threads; null: the backend's policy (mppi_torch.sim.threads)
device: cuda
dtype: float32
