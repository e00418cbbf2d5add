#!/usr/bin/env bash
# The CPU backend's iteration against its floor (bench_cpu_floor.py) on a many-core host: on two of
# its cores (taskset -c 0,1) at N = 30 and 256, and on all of them at N = 30, 256 and 1024; torch at
# the backend's thread policy and at one thread per core; 2 episodes of 3 + 20 control steps per
# setting. One JSON per core count into OUT_DIR, the host's CPU and versions in host.txt. About 4
# minutes on a 16-core Xeon.
#   bash bench/run_cpu_floor.sh OUT_DIR
# Run it from the repository root with mppi_torch, mujoco, hydra, torch, numpy and scipy importable.
set -uo pipefail
out=${1:?usage: bash bench/run_cpu_floor.sh OUT_DIR}
command -v taskset > /dev/null || { echo "taskset (util-linux) is needed for the 2-core run" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
cores=$(python -c "import os; print(len(os.sched_getaffinity(0)))")
export PYTHONUNBUFFERED=1

{ lscpu
  python -c "import mujoco, numpy, torch; print('mujoco', mujoco.__version__, 'numpy', numpy.__version__, 'torch', torch.__version__)"
  python -c "import torch; print(torch.__config__.parallel_info())"; } > "$out/host.txt" 2>&1

floor() {  # floor NAME ARGS...: one bench_cpu_floor.py run, its JSON to NAME.json, its progress to NAME.err
  local name=$1; shift
  (cd bench && "$@") > "$out/$name.json" 2> "$out/$name.err"
  echo "$name: exit $?" >&2
}
floor cpu_floor_2cores taskset -c 0,1 python bench_cpu_floor.py --samples 30,256 --nthread 2 --steps 20 \
  --label "2 of the host's $cores cores (taskset -c 0,1)"
floor "cpu_floor_all_${cores}cores" python bench_cpu_floor.py --samples 30,256,1024 --nthread "$cores" --steps 20 \
  --label "all $cores cores of the host"
