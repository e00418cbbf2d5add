#!/usr/bin/env bash
# Stage the device machine's missing packages as one xz-compressed site directory in chunks.
#
#   bash bench/stage_site.sh            # here, in the project root; about 3 minutes on 2 cores
#
# ../shared/device/stage-wheels ships the wheels themselves: 165 MB in 56 MiB chunks, which leaves a
# call under the device tool's 64 MiB only while this repo stays under ~8 MB. Unpacked and
# xz-compressed (warp's examples and tests left out) the same packages are 111 MB. Every call also
# carries the whole tracked tree, so the number of chunks is worked out here from the tree's size
# (3 with session 14's 21 MiB tree). The kernel cache from bench/aot_kernels.py
# (.warpcache/warp_cache.tgz, 3 MB), when present, rides with the first chunk where it fits, else in
# a call of its own. The script prints the device calls: make the first alone, and the rest back to
# back once it has found a machine (after a refused start each of the others would ask for one again).
# It also prints the same chunks in fewer calls for a tree without docs/results (session 23: 2 calls, not 4).
set -euo pipefail
cd "$(git rev-parse --show-toplevel)"
work=${TMPDIR:-/tmp}/stage-site
rm -rf "$work" && mkdir -p "$work/w" "$work/site"
plat=(--platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 --platform manylinux_2_17_x86_64
      --platform manylinux2014_x86_64 --platform manylinux_2_34_x86_64 --platform manylinux_2_35_x86_64)
# The device image has torch, numpy, scipy, pandas, matplotlib, pyyaml; these are the rest.
python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp "${plat[@]}" \
  -d "$work/w" "warp-lang==${WARP_VERSION:-1.19.0}" "mujoco==${MUJOCO_VERSION:-4.0.1}" \
  "mujoco-core==${MUJOCO_VERSION:-4.0.1}" "mujoco-warp==${MUJOCO_WARP_VERSION:-4.0.0}" \
  etils glfw pyopengl "hydra-core==1.3.8" "omegaconf==2.3.0"
python3 -m pip wheel -q --no-deps -w "$work/w" "antlr4-python3-runtime==4.9.3" >/dev/null
# All of these are pure "root is purelib/platlib" wheels, so unzipping them is what pip --target does.
for wheel in "$work"/w/*.whl; do unzip -q -o "$wheel" -d "$work/site"; done
rm -rf "$work/site/warp/examples" "$work/site/warp/tests"
tar cf - -C "$work/site" . | xz -T2 -6 > "$work/site.tar.xz"
# what travels beside a chunk: the tracked tree; 4 MiB of the 64 are kept free for what grows meanwhile
limit=$(( 64 << 20 ))
tree_bytes=$(git ls-files -z | xargs -0 stat -c %s | awk '{s += $1} END {print s}')
room=$(( limit - (4 << 20) - tree_bytes ))
[ "$room" -gt $(( 8 << 20 )) ] || { echo "the tracked tree ($(( tree_bytes >> 20 )) MiB) leaves no room for a chunk under 64 MiB" >&2; exit 1; }
site_bytes=$(stat -c %s "$work/site.tar.xz")
chunks=$(( (site_bytes + room - 1) / room ))
cache=.warpcache/warp_cache.tgz
cache_bytes=$( [ -f "$cache" ] && stat -c %s "$cache" || echo 0)
rm -rf .whl[0-9]*  # ignored by .gitignore's .whl*/
(cd "$work" && split -n "$chunks" -d -a 2 site.tar.xz sx)
for i in $(seq 1 "$chunks"); do
  mkdir ".whl$i" && mv "$work/sx$(printf %02d $((i - 1)))" ".whl$i/"
done
# ALT_MUJOCO_WARP=4.1.0: a second mujoco-warp (pure Python, 2 MB packed) for /tmp/site_alt, put ahead of
# /tmp/site on PYTHONPATH by `gpu_session.sh mjw_compare`, so one machine times both releases on the same
# MuJoCo and Warp; with its kernels when .warpcache_alt/warp_cache.tgz exists (bench/aot_kernels.py run
# with the alternative first on PYTHONPATH). Both ride with the last chunk, the call with most room.
rm -rf .whl_alt
alt_unpack=""
if [ -n "${ALT_MUJOCO_WARP:-}" ]; then
  mkdir -p "$work/alt/site" .whl_alt
  python3 -m pip download -q --no-deps --only-binary=:all: -d "$work/alt" "mujoco-warp==$ALT_MUJOCO_WARP"
  unzip -q -o "$work"/alt/*.whl -d "$work/alt/site"
  tar cf - -C "$work/alt/site" . | xz -T2 -6 > .whl_alt/site_alt.tar.xz
  alt_unpack=" && mkdir -p /tmp/site_alt && xz -dc .whl_alt/site_alt.tar.xz | tar xf - -C /tmp/site_alt"
  if [ -f .warpcache_alt/warp_cache.tgz ]; then
    cp .warpcache_alt/warp_cache.tgz .whl_alt/warp_cache_alt.tgz
    alt_unpack="$alt_unpack && tar xzf .whl_alt/warp_cache_alt.tgz -C ~/.cache"
  else
    echo "no .warpcache_alt/warp_cache.tgz: the device compiles mujoco-warp $ALT_MUJOCO_WARP's kernels itself (minutes)" >&2
  fi
  # the same 4 MiB margin as the chunks: the device's count of the tree is above the sum of its
  # file sizes (session 21: 62.9 MiB by that sum was refused as over 64)
  last_bytes=$(( tree_bytes + (site_bytes + chunks - 1) / chunks + $(du -cb .whl_alt | tail -1 | cut -f1) ))
  if [ "$last_bytes" -lt $(( limit - (4 << 20) )) ]; then
    alt_call=""
    echo "mujoco-warp $ALT_MUJOCO_WARP in .whl_alt ($(du -sh .whl_alt | cut -f1)), carried with the last chunk"
  else  # a call of its own before the last chunk's
    alt_call="  carry [\".whl_alt\"]  ${alt_unpack# && }"
    alt_unpack=""
    echo "mujoco-warp $ALT_MUJOCO_WARP in .whl_alt ($(du -sh .whl_alt | cut -f1)), in a call of its own: beside the last chunk it would be $(( last_bytes >> 20 )) MiB"
  fi
fi
echo "staged $(du -h "$work/site.tar.xz" | cut -f1) in $chunks chunks (tree $(( tree_bytes >> 20 )) MiB); sha256 $(sha256sum "$work/site.tar.xz" | cut -c1-16)"
echo "device calls: the first alone, the rest back to back once it has found a machine:"
restore_cache="mkdir -p ~/.cache && tar xzf $cache -C ~/.cache"
if [ "$cache_bytes" -eq 0 ]; then
  echo "  carry [\".whl1\"]  mkdir -p /tmp/stage && cp .whl1/* /tmp/stage/"
elif [ $(( tree_bytes + (site_bytes + chunks - 1) / chunks + cache_bytes )) -lt "$limit" ]; then
  echo "  carry [\".whl1\", \".warpcache\"]  $restore_cache && mkdir -p /tmp/stage && cp .whl1/* /tmp/stage/"
else
  echo "  carry [\".warpcache\"]  $restore_cache"
  echo "  carry [\".whl1\"]  mkdir -p /tmp/stage && cp .whl1/* /tmp/stage/"
fi
for i in $(seq 2 $(( chunks - 1 ))); do echo "  carry [\".whl$i\"]  cp .whl$i/* /tmp/stage/"; done
[ -n "${alt_call:-}" ] && echo "$alt_call"
alt_carry=""; [ -n "$alt_unpack" ] && alt_carry=", \".whl_alt\""
unpack_and_run="mkdir -p /tmp/site && cat /tmp/stage/sx* | xz -dc -T0 | tar xf - -C /tmp/site && export PYTHONPATH=/tmp/site:\$PWD WARP_CACHE_RESTORED=1 MPLBACKEND=Agg && bash bench/gpu_session.sh open_work"
echo "  carry [\".whl$chunks\"$alt_carry]  cp .whl$chunks/* /tmp/stage/$alt_unpack && $unpack_and_run"
echo "  (open_work: the runs still open, by the card; any other stage of bench/gpu_session.sh in its place)"
# Fewer calls: docs/results is most of the tracked tree (28 of 29 MiB in session 23) and nothing on the
# device reads it, so with it moved out of the working tree for the calls several chunks share one call.
# Each call less is one chance less for the warm machine to be lost between calls.
lean_bytes=$(( tree_bytes - $(git ls-files -z docs/results | xargs -0 stat -c %s | awk '{s += $1} END {print s + 0}') ))
chunk_bytes=$(stat -c %s .whl1/sx00)
per_call=$(( (limit - (4 << 20) - lean_bytes - cache_bytes) / chunk_bytes ))
if [ "$per_call" -ge 2 ]; then
  lean_calls=$(( (chunks + per_call - 1) / per_call ))
  echo "or in $lean_calls calls, with docs/results out of the tree meanwhile (mv docs/results /tmp/held_results; back with mv /tmp/held_results docs/results after the last call or a refusal):"
  for call in $(seq 1 "$lean_calls"); do
    first=$(( (call - 1) * per_call + 1 )); last=$(( call * per_call )); [ "$last" -gt "$chunks" ] && last=$chunks
    carry=""; files=""
    for i in $(seq "$first" "$last"); do carry="$carry, \".whl$i\""; files="$files .whl$i/*"; done
    cmd="mkdir -p /tmp/stage && cp$files /tmp/stage/"
    if [ "$call" -eq 1 ] && [ "$cache_bytes" -gt 0 ]; then carry="$carry, \".warpcache\""; cmd="$restore_cache && $cmd"; fi
    if [ "$call" -eq "$lean_calls" ]; then
      cmd="$cmd && $unpack_and_run"
    fi
    echo "  carry [${carry#, }]  $cmd"
  done
fi
