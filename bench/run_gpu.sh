#!/usr/bin/env bash
# Run the GPU tests and the benchmarks on a CUDA machine; write their logs and JSON into OUT_DIR.
#   bash bench/run_gpu.sh OUT_DIR
# Run it from the repository root with the package installed (pip install -e '.[dev]').
# Each bench prints one JSON object on stdout; its stderr (Warp's compile log) goes beside it as .err.
# The first run on a machine compiles MuJoCo Warp's kernels (minutes) into Warp's cache; later runs reuse it.
set -uo pipefail
out=${1:?usage: bash bench/run_gpu.sh OUT_DIR}
mkdir -p "$out"
out=$(cd "$out" && pwd)
export MPLBACKEND=Agg PYTHONUNBUFFERED=1

{ nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv
  python -c "import torch, warp, mujoco, mujoco_warp; print('torch', torch.__version__, 'warp', warp.__version__, \
'mujoco', mujoco.__version__, 'mujoco_warp', mujoco_warp.__version__)"; } > "$out/gpu.txt" 2>&1

python -m pytest -v -m gpu tests/ -p no:cacheprovider -ra --durations=10 > "$out/pytest_gpu.log" 2>&1
echo "GPU tests: exit $?" >&2

bench() {  # bench NAME SCRIPT ARGS...: one bench script, its JSON to NAME.json
  local name=$1 script=$2; shift 2
  (cd bench && python "$script" "$@") > "$out/$name.json" 2> "$out/$name.err"
  echo "$name: exit $?" >&2
}
bench bench_warp bench_backends.py --backends warp --samples 16,30,64,256,1024,4096,16384 --horizon 40 --repeats 5
bench bench_warp_variants bench_backends.py --backends warp --samples 1024 --horizon 40 --repeats 5 --eager-max 0 \
  --variants per_step_cost,feet,pyramidal,iter8,ls4,iter4,skip_qacc_smooth
bench bench_planners bench_backends.py --backends warp --tasks stairs,walk_straight,big_box --samples 30,256,1024,4096,16384 \
  --planners task,pyramidal,impratio10,iter3,body_frictionless,dt20,fast,fast_dt20 --repeats 5 --eager-max 0
bench bench_cpu bench_backends.py --backends cpu --samples 30,256,1024,4096,16384 --horizon 40 --repeats 3
bench bench_samplers bench_samplers.py --device cuda
bench bench_streams bench_streams.py
bench bench_batched bench_batched_episodes.py --backend warp --task stairs --seeds 5 --max-steps 30
