#!/usr/bin/env bash
# One device call's worth of GPU work when device time is short (see gpu_session.sh for the stages):
# the paper grid and the sample-efficiency sweep side by side, then the two bench numbers issue 3 asks for.
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 MPLBACKEND=Agg
OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader > "$OUT/gpu.txt"
timeout "${STUDY_TIMEOUT:-420}" python bench/run_experiments_together.py ${EXPERIMENTS:-paper_batched sample_efficiency_batched} \
  -- save_trace=false progress=false > "$OUT/together.log" 2>&1
tar czf "$OUT/sweeps.tgz" runs/sweeps
(cd bench && timeout "${BENCH_TIMEOUT:-60}" python bench_backends.py --backends warp --samples 1024,16384 --horizon 40 \
   --variants default --repeats 3 --eager-max 0) > "$OUT/bench_warp.json" 2> "$OUT/bench_warp.err"
timeout "${BATCHED_TIMEOUT:-70}" python bench/bench_batched_episodes.py --backend warp --task walk_straight --seeds 5 --max-steps 40 \
   > "$OUT/bench_batched.json" 2> "$OUT/bench_batched.err"
grep -c "results written" "$OUT/together.log"; tail -n 2 "$OUT/together.log" "$OUT"/*.err; tail -c 600 "$OUT/bench_batched.json"
