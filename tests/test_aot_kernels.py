"""bench/aot_kernels.py: which CUDA variants a CPU run records, and the sm_90 archive it packs."""

from __future__ import annotations

import importlib.util
import sys
import tarfile
from pathlib import Path

import pytest

wp = pytest.importorskip("warp")

BENCH = Path(__file__).parents[1] / "bench"
if str(BENCH) not in sys.path:  # the bench scripts import their shared helpers (warp_launch_hook) as siblings
    sys.path.insert(0, str(BENCH))
_spec = importlib.util.spec_from_file_location("aot_kernels", BENCH / "aot_kernels.py")
aot = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(aot)


@wp.kernel(module="unique")
def _double(a: wp.array(dtype=float)):
    i = wp.tid()
    a[i] = a[i] * 2.0


def test_records_cuda_block_dims_and_packs_sm90_cubins(tmp_path, monkeypatch):
    wp.init()  # first, so that the cache dir monkeypatch restores is Warp's real one, not the pre-init None
    monkeypatch.setattr(wp.config, "kernel_cache_dir", str(tmp_path / "cache"))
    a = wp.array([1.0, 2.0], dtype=float, device="cpu")
    seen, restore = aot.record_cuda_variants()
    try:
        wp.launch(_double, dim=2, inputs=[a], device="cpu")
        wp.launch(_double, dim=2, inputs=[a], device="cpu", block_dim=64)
    finally:
        restore()
    assert wp.launch.__name__ == "launch"  # the wrapper is gone again
    assert a.numpy().tolist() == [4.0, 8.0]  # the recorded launches really ran
    module = _double.module
    # a CPU launch runs with block_dim 1; a CUDA one would use the requested value or 256
    assert seen == {(module, 256), (module, 64)}

    names, failed = aot.compile_variants(seen, arch=90)
    assert failed == {} and len(set(names)) == 2  # one cache entry per block_dim: their hashes differ
    out = tmp_path / "kernels.tgz"
    cache = Path(wp.config.kernel_cache_dir)
    assert aot.pack(cache, names, 90, out) == out.stat().st_size
    with tarfile.open(out) as tar:
        members = tar.getnames()
    for name in names:
        assert f"warp/cache/{name}/{name}.sm90.cubin" in members
        assert f"warp/cache/{name}/{name}.meta" in members
