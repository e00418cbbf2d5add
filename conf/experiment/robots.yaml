# @package _global_
# Does the sampler ranking transfer to another robot? The paper's five methods x the three tasks
# on the Go1 and the Go2, 10 seeds each, packed for a GPU: one job per (robot, task) runs the
# 5 methods x 10 seeds (50 episodes) in lockstep on the Warp backend, and the six jobs run side by
# side on CUDA streams of one process; still one result row per episode.
#   mppi-run -m experiment=robots                 (robot=go2 alone: its three jobs)
#   mppi-report runs/sweeps/robots --pool robot=go1 --pool robot=go2   (each robot's methods against its best)
defaults:
  - /batch: paper_methods
  - override /backend: warp
  - override /hydra/launcher: streams
sweep_name: robots
num_episodes: 10
hydra:
  sweeper:
    params:
      robot: go1,go2
      task: walk_straight,stairs,big_box
