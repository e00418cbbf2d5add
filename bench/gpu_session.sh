#!/usr/bin/env bash
# GPU work of a session on the device machine, in stages; each writes its logs/JSON under $OUT.
#   bash bench/gpu_session.sh tests|bench|paper
# Expects the wheels installed into /tmp/site (../shared/device/stage-wheels).
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 MPLBACKEND=Agg
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
case "${1:-}" in
  tests)
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > "$OUT/gpu.txt"
    python -c "import torch, warp, mujoco, mujoco_warp; print(torch.__version__, warp.__version__, mujoco.__version__)" >> "$OUT/gpu.txt" 2>&1
    python -m pytest -q -m gpu tests/ -p no:cacheprovider -ra 2>&1 | tee "$OUT/pytest_gpu.log"
    ;;
  bench)
    (cd bench && python bench_backends.py --backends warp --samples 30,256,1024,4096,16384 --horizon 40 \
        --variants default --repeats 10) 2>&1 | tee "$OUT/bench_warp.log"
    (cd bench && python bench_backends.py --backends warp --samples 1024 --horizon 40 \
        --variants per_step_cost,feet,pyramidal,iter4 --repeats 10 --eager-max 0) 2>&1 | tee "$OUT/bench_warp_variants.log"
    (cd bench && python bench_backends.py --backends cpu --samples 30,256,1024,4096,16384 --horizon 40 \
        --repeats 3) 2>&1 | tee "$OUT/bench_cpu.log"
    python bench/bench_batched_episodes.py --backend warp --task walk_straight --seeds 5 --max-steps 300 \
        2>&1 | tee "$OUT/bench_batched.log"
    ;;
  paper)
    start=$(date +%s)
    python -m mppi_torch.app -m experiment=paper_batched save_trace=false progress=false 2>&1 | tee "$OUT/paper.log"
    echo "wall_s $(( $(date +%s) - start ))" | tee -a "$OUT/paper.log"
    tar czf "$OUT/paper_batched.tgz" runs/sweeps/paper_batched
    ;;
  *) echo "usage: $0 tests|bench|paper" >&2; exit 2 ;;
esac
