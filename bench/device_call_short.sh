#!/usr/bin/env bash
# The shortest useful device call: the issue-3 numbers (iteration at N = 1024 and 16384 against the
# raw rollout, kernels per step by name) and batched vs sequential episodes, stairs models only
# (one set of kernels to compile).
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 MPLBACKEND=Agg
OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader > "$OUT/gpu.txt"
(cd bench && timeout "${BENCH_TIMEOUT:-150}" python bench_backends.py --backends warp --samples 1024,16384 --horizon 40 \
   --variants default --repeats 3 --eager-max 1024) > "$OUT/bench_warp.json" 2> "$OUT/bench_warp.err"
timeout "${BATCHED_TIMEOUT:-70}" python bench/bench_batched_episodes.py --backend warp --task stairs --seeds 5 --max-steps 30 \
   > "$OUT/bench_batched.json" 2> "$OUT/bench_batched.err"
tail -n 2 "$OUT"/*.err; grep -v "^ " "$OUT/bench_warp.json" | head -c 3000; tail -c 700 "$OUT/bench_batched.json"
