#!/usr/bin/env bash
# GPU work of a session on the device machine, in stages; each writes its logs/JSON under $OUT.
#   bash bench/gpu_session.sh tests|bench|paper|sample_efficiency|robustness|together|quick|cpu_bench|first|in_turn|paper_tests|paper_then_tests|final|mjw_compare|open_work
# Expects the packages unpacked into /tmp/site (bench/stage_site.sh prints the calls). Each stage fits one
# device call (< 10 min); a sweep stage killed by the limit resumes when run again. A cold machine
# first compiles MuJoCo Warp's kernels for 2+ minutes (docs/results/h100_session2).
#   together: the paper grid and the sample-efficiency sweep side by side in one process
#             (EXPERIMENTS="paper_batched sample_efficiency_batched robustness_batched" for all three)
#   quick:    the shortest useful call: iteration vs raw at N = 30..16384; stream overlap; batched vs sequential;
#             then cpu_bench (the CPU backend at the same N on this machine's cores)
#   paper_tests: the paper grid, and the GPU tests in a second process beside it (session 5: the
#             two together starve each other; prefer `tests`, then `together` again and again)
#   paper_then_tests: the paper grid (or EXPERIMENTS), then the GPU tests alone in what DEADLINE leaves once it has ended
#   in_turn:  EXPERIMENTS one after another (each one's jobs on streams) while DEADLINE allows
#   (EXTRA: overrides added to every job of together/in_turn, e.g. EXTRA="seed=10 disturbance.friction_scale=0.05,0.1")
#   final:    the robustness sweep, and the GPU tests in a second process beside it
#   mjw_compare: bench_backends at N = 1024 and 16384 (SAMPLES) on the staged mujoco-warp, then on /tmp/site_alt's
#   open_work: the runs still open, chosen by the card: on an H100 delay, friction, correlated noise, then the tests;
#             on another card correlated noise on the paper grid (DEADLINE, else 560 s from its start; call again to go on)
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 MPLBACKEND=Agg
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
# A fresh machine after a lost one may be handed the last one's compiled kernels (carry .warpcache/):
# restoring them skips minutes of compiling. save_cache packs them for the way back (<= 16 MiB).
# Once per call: the stages that run others must not unpack it again under a running process.
if [ -z "${WARP_CACHE_RESTORED:-}" ] && [ -f .warpcache/warp_cache.tgz ]; then
  mkdir -p ~/.cache && tar xzf .warpcache/warp_cache.tgz -C ~/.cache
fi
export WARP_CACHE_RESTORED=1
# a sweep killed at its limit keeps its episodes in flight on this machine's disk (runs/ is not
# sent back): the same stage run again on the warm machine continues them (mppi_torch.checkpoint)
CHECKPOINT_S=${CHECKPOINT_S:-60}
save_cache() { tar czf "$OUT/warp_cache.tgz" -C ~/.cache warp 2>/dev/null
  [ "$(stat -c %s "$OUT/warp_cache.tgz" 2>/dev/null || echo 0)" -le 16000000 ] || rm -f "$OUT/warp_cache.tgz"; }

# limit WANT: WANT seconds, or fewer if DEADLINE (epoch seconds: the end of the device call) is nearer
limit() { local want=$1; if [ -n "${DEADLINE:-}" ]; then local left=$(( DEADLINE - $(date +%s) )); [ "$left" -lt "$want" ] && want=$left; fi
  [ "$want" -gt 1 ] && echo "$want" || echo 1; }

beside_tests() {  # beside_tests CMD...: the GPU tests in a second process while CMD runs (no timing asserted)
  TESTS_TIMEOUT=${TESTS_TIMEOUT:-500} bash "$0" tests > "$OUT/tests_stage.log" 2>&1 &
  "$@"
  wait
}

sweep() {  # sweep NAME EXPERIMENT [overrides...]: run it, time it, pack its directory for the way back
  local name=$1 experiment=$2; shift 2
  local start=$(date +%s)
  timeout "${SWEEP_TIMEOUT:-560}" python -m mppi_torch.app -m experiment="$experiment" save_trace=false progress=false \
    checkpoint_every_s="$CHECKPOINT_S" "$@" 2>&1 | tee "$OUT/$name.log"
  echo "wall_s $(( $(date +%s) - start ))" | tee -a "$OUT/$name.log"
  tar czf "$OUT/$name.tgz" --exclude=checkpoint.pt "runs/sweeps/$name"
}

case "${1:-}" in
  tests)
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > "$OUT/gpu.txt"
    python -c "import torch, warp, mujoco, mujoco_warp; print(torch.__version__, warp.__version__, mujoco.__version__)" >> "$OUT/gpu.txt" 2>&1
    timeout "${TESTS_TIMEOUT:-400}" python -m pytest -v -m gpu tests/ -p no:cacheprovider -ra --durations=10 2>&1 | tee "$OUT/pytest_gpu.log"
    ;;
  bench)
    (cd bench && timeout 240 python bench_backends.py --backends warp --samples 16,30,64,256,1024,4096,16384 --horizon 40 \
        --variants default --repeats 5) > "$OUT/bench_warp.json" 2> "$OUT/bench_warp.err"
    (cd bench && timeout 120 python bench_backends.py --backends warp --samples 1024 --horizon 40 \
        --variants per_step_cost,feet,pyramidal,iter8,ls4,iter4,skip_qacc_smooth --repeats 5 --eager-max 0 --kernel-names-at 0) \
        > "$OUT/bench_warp_variants.json" 2> "$OUT/bench_warp_variants.err"
    SAMPLES=30,256,1024,4096 CPU_BENCH_TIMEOUT=60 bash "$0" cpu_bench
    timeout 150 python bench/bench_batched_episodes.py --backend warp --task walk_straight --seeds 5 --max-steps 60 \
        > "$OUT/bench_batched.json" 2> "$OUT/bench_batched.err"
    tail -n 3 "$OUT"/*.err
    ;;
  paper) sweep paper_batched paper_batched ;;
  sample_efficiency) sweep sample_efficiency_batched sample_efficiency_batched ;;
  robustness) sweep robustness_batched robustness_batched ;;
  together)
    start=$(date +%s)
    timeout "${SWEEP_TIMEOUT:-560}" python bench/run_experiments_together.py ${EXPERIMENTS:-paper_batched sample_efficiency_batched} \
      -- ${EXTRA:-} save_trace=false progress=false checkpoint_every_s="$CHECKPOINT_S" > "$OUT/together.log" 2>&1
    echo "wall_s $(( $(date +%s) - start ))" | tee -a "$OUT/together.log"
    ls -la runs/sweeps/*/*/checkpoint.pt >> "$OUT/together.log" 2>/dev/null  # what the next call continues
    tar czf "$OUT/sweeps.tgz" --exclude=checkpoint.pt runs/sweeps
    ;;
  quick)
    (cd bench && timeout "$(limit "${BENCH_TIMEOUT:-330}")" python bench_backends.py --backends warp --samples "${SAMPLES:-30,256,1024,4096,16384}" --horizon 40 \
       --variants default --repeats 3) > "$OUT/bench_warp.json" 2> "$OUT/bench_warp.err"
    # whether the paper grid's three task jobs overlap on streams (session 5: they did not finish in 520 s)
    timeout "$(limit 120)" python bench/bench_streams.py > "$OUT/bench_streams.json" 2> "$OUT/bench_streams.err"
    # sampling + update alone (no physics) per paper method: the paper's Linear runs at half the spline ms
    (cd bench && timeout "$(limit 60)" python bench_samplers.py --device cuda) > "$OUT/bench_samplers.json" 2> "$OUT/bench_samplers.err"
    timeout "$(limit "${BATCHED_TIMEOUT:-180}")" python bench/bench_batched_episodes.py --backend warp --task stairs --seeds 5 --max-steps 30 \
       > "$OUT/bench_batched.json" 2> "$OUT/bench_batched.err"
    bash "$0" cpu_bench
    save_cache
    ;;
  cpu_bench)  # the CPU backend on this machine's cores, same N and H: the other column of issue 3's bench
    (cd bench && timeout "$(limit "${CPU_BENCH_TIMEOUT:-150}")" python bench_backends.py --backends cpu --samples "${SAMPLES:-30,256,1024,4096,16384}" \
       --horizon 40 --repeats 3) > "$OUT/bench_cpu.json" 2> "$OUT/bench_cpu.err"
    ;;
  first)  # quick, then the GPU tests in what is left of one 600 s call; packs the kernel cache after both
    bash "$0" quick
    left=$(( ${CALL_BUDGET:-570} - SECONDS ))
    [ "$left" -gt 30 ] && TESTS_TIMEOUT=$left bash "$0" tests
    save_cache
    ;;
  paper_then_tests)  # the paper grid (or EXPERIMENTS), continuing its checkpoints; the GPU tests alone once it has ended
    SWEEP_TIMEOUT=$(limit "${SWEEP_TIMEOUT:-540}") EXPERIMENTS=${EXPERIMENTS:-paper_batched} bash "$0" together
    if ls runs/sweeps/*/*/checkpoint.pt >/dev/null 2>&1; then echo "sweeps not ended: tests skipped"
    else left=$(limit 560); [ "$left" -gt 60 ] && TESTS_TIMEOUT=$left bash "$0" tests; fi
    ;;
  in_turn)  # each of EXPERIMENTS on its own, one after another, until DEADLINE; a killed one resumes next call
    for experiment in ${EXPERIMENTS:?EXPERIMENTS lists the experiments to run in turn}; do
      left=$(limit 600); [ "$left" -gt 60 ] || { echo "no time left for $experiment"; break; }
      SWEEP_TIMEOUT=$left EXPERIMENTS=$experiment bash "$0" together
      cp "$OUT/together.log" "$OUT/together_$experiment.log"
    done
    ;;
  paper_tests) EXPERIMENTS=paper_batched beside_tests bash "$0" together ;;  # the paper grid, 3 jobs on streams
  final) beside_tests sweep robustness_batched robustness_batched ;;
  mjw_compare)  # the staged mujoco-warp against the one in /tmp/site_alt (ALT_MUJOCO_WARP in stage_site.sh), in turn
    for site in base alt; do
      path=/tmp/site:$PWD; [ "$site" = alt ] && path=/tmp/site_alt:$path
      [ "$site" = base ] || [ -d /tmp/site_alt ] || { echo "no /tmp/site_alt: stage with ALT_MUJOCO_WARP" >&2; break; }
      (cd bench && PYTHONPATH=$path timeout "$(limit "${COMPARE_TIMEOUT:-200}")" python bench_backends.py --backends warp \
         --samples "${SAMPLES:-1024,16384}" --horizon 40 --variants default --repeats 5 --eager-max 0 --kernel-names-at 1024) \
         > "$OUT/bench_mjw_$site.json" 2> "$OUT/bench_mjw_$site.err"
      tail -n 2 "$OUT/bench_mjw_$site.err"
    done
    ;;
  open_work)  # what docs/results/h100_session10 still lists, by the card this call got (DEADLINE, else 560 s from
    # its start); call it again on the warm machine to go on: finished episodes are skipped, killed ones resume
    export DEADLINE=${DEADLINE:-$(( $(date +%s) + 560 ))}
    card=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -n 1)
    echo "card: ${card:-none}" | tee "$OUT/open_work.log"
    case "$card" in
      *H100*)  # delay and friction have run on an H200 and the CPU only; then correlated noise, then the tests
        EXPERIMENTS="robustness_delay_batched robustness_friction_batched correlation_batched" bash "$0" in_turn
        left=$(limit 560); [ "$left" -gt 200 ] && TESTS_TIMEOUT=$left bash "$0" tests ;;
      *)  # an H200 has run the robustness sweeps and the tests (session 21): correlated noise on the paper grid
        EXPERIMENTS=correlation_batched bash "$0" in_turn ;;
    esac
    ;;
  *) echo "usage: $0 tests|bench|paper|sample_efficiency|robustness|together|quick|cpu_bench|first|in_turn|paper_tests|paper_then_tests|final|mjw_compare|open_work" >&2; exit 2 ;;
esac
