# MuJoCo Warp on the GPU: B*N worlds, graph-captured H-step rollout
name: warp
nthread: null
device: cuda
dtype: float32
