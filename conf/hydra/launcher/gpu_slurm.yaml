# @package hydra.launcher
# A worked example for a SLURM GPU partition (pip install -e '.[cluster]'):
#   mppi-run -m experiment=paper_batched hydra/launcher=gpu_slurm hydra.launcher.partition=<yours>
# Each job gets one GPU and packs the 25 episodes of one task; results land in the usual sweep dir,
# and rerunning the same command after a pre-emption skips the finished jobs.
defaults:
  - submitit_slurm
partition: gpu
gpus_per_node: 1
tasks_per_node: 1
cpus_per_task: 8
mem_gb: 32
timeout_min: 120
array_parallelism: 16
setup:
  - "export PYTHONUNBUFFERED=1"
# SLURM's warning, SIGUSR2, this many seconds before the time limit: the job saves its episodes in
# flight at the end of that control step and submitit requeues it, to continue from there
# (mppi_torch.interrupts; submitit takes a SIGUSR2 before the time limit for a pre-emption)
signal_delay_s: 120
