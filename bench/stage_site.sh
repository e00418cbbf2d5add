#!/usr/bin/env bash
# Stage the device machine's missing packages as one xz-compressed site directory in 3 chunks.
#
#   bash bench/stage_site.sh            # here, in the project root; about 3 minutes on 2 cores
#
# ../shared/device/stage-wheels ships the wheels themselves: 165 MB in 56 MiB chunks, which leaves a
# call under the device tool's 64 MiB only while this repo stays under ~8 MB, and no room for the kernel
# cache beside the last chunk. Unpacked and xz-compressed
# (warp's examples and tests left out) the same packages are 111 MB, so 3 chunks of 37 MB fit. The
# kernel cache (.warpcache/, 10 MB) no longer fits beside a chunk since the tracked tree passed 17 MB
# (session 8: 20 MB), so it travels in a call of its own. Calls on the device machine, back to back:
#   0: carry [".warpcache"]  mkdir -p ~/.cache && tar xzf .warpcache/warp_cache.tgz -C ~/.cache
#   1: carry [".whl1"]  mkdir -p /tmp/stage && cp .whl1/* /tmp/stage/
#   2: carry [".whl2"]  cp .whl2/* /tmp/stage/
#   3: carry [".whl3"]  cp .whl3/* /tmp/stage/ && mkdir -p /tmp/site &&
#      cat /tmp/stage/sx0* | xz -dc -T0 | tar xf - -C /tmp/site &&
#      export PYTHONPATH=/tmp/site:$PWD WARP_CACHE_RESTORED=1 && ...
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
(cd "$work" && split -n 3 -d site.tar.xz sx)
for i in 1 2 3; do
  rm -rf ".whl$i" && mkdir ".whl$i" && mv "$work/sx0$((i - 1))" ".whl$i/"
  grep -qx "/.whl$i/" .git/info/exclude 2>/dev/null || echo "/.whl$i/" >> .git/info/exclude
done
echo "staged $(du -h "$work/site.tar.xz" | cut -f1) in .whl1 .whl2 .whl3; sha256 $(sha256sum "$work/site.tar.xz" | cut -c1-16)"
