"""Which operations make a CPU episode differ between two x86-64 machines; prints JSON.

    python bench/cpu_repeatability.py [--task stairs] [--method cubic_k4] [--seed 0]
        [--variants native,torch_avx2,...] [--reference FINGERPRINTS.json] [--out DIR]

Runs one episode per variant, each in a fresh process whose environment pins one kernel choice:

- native: as installed (torch's CPU capability and numpy's SIMD paths chosen for this CPU);
- torch_avx2 / torch_default: ``ATEN_CPU_CAPABILITY=avx2|default`` (torch's vectorised kernels);
- numpy_x86v3 / numpy_baseline: numpy's dispatched SIMD loops above AVX2, or all of them, disabled
  (``NPY_DISABLE_CPU_FEATURES``; numpy's AVX-512 loops of sin, cos, arctan2, ... are its own);
- mkl_avx2: ``MKL_CBWR=AVX2`` (the MKL code path torch's matmuls take);
- pinned: torch_avx2 + numpy_x86v3 + mkl_avx2 together.

Every control step records a short hash of each quantity in the order one MPPI iteration makes
them: the task's references (numpy), the knot noise (torch.randn), the sampled controls (the
basis matmul), the rollout states (MuJoCo), the per-step and summed costs (torch reductions), the
weights (softmax), the action and nominal (weighted mean), and the plant's state (MuJoCo). Two
runs' first differing step and quantity name the operation that carries the difference. Each
variant is compared with `native` on this machine and, with ``--reference``, with the
fingerprints another machine wrote (``--out`` writes them, one JSON file per variant).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from timing import cpu_model

QUANTITIES = ("references", "noise", "controls", "rollout_states", "stage_cost", "costs", "weights", "action", "nominal",
              "plant")


def _numpy_features(level: str) -> str:
    """NPY_DISABLE_CPU_FEATURES that leave numpy at `level`: 'x86v3' turns off what lies above AVX2
    (AVX-512), 'baseline' every dispatched feature this CPU has beyond numpy's build baseline."""
    import numpy as np

    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath as umath
    found = [name for name, on in umath.__cpu_features__.items() if on and name not in umath.__cpu_baseline__]
    dispatchable = set(umath.__cpu_dispatch__)
    if level == "x86v3":
        found = [n for n in found if n.startswith("AVX512") or n in ("X86_V4",)]
    del np
    return " ".join(n for n in found if n in dispatchable)


def variant_environments() -> dict[str, dict[str, str]]:
    numpy_v3, numpy_base = _numpy_features("x86v3"), _numpy_features("baseline")
    return {
        "native": {},
        "torch_avx2": {"ATEN_CPU_CAPABILITY": "avx2"},
        "torch_default": {"ATEN_CPU_CAPABILITY": "default"},
        "numpy_x86v3": {"NPY_DISABLE_CPU_FEATURES": numpy_v3},
        "numpy_baseline": {"NPY_DISABLE_CPU_FEATURES": numpy_base},
        "mkl_avx2": {"MKL_CBWR": "AVX2"},
        "pinned": {"ATEN_CPU_CAPABILITY": "avx2", "NPY_DISABLE_CPU_FEATURES": numpy_v3, "MKL_CBWR": "AVX2"},
    }


def _digest(*arrays) -> str:
    import numpy as np
    import torch

    h = hashlib.sha256()
    for a in arrays:
        a = a.detach().cpu().numpy() if isinstance(a, torch.Tensor) else np.asarray(a)
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:12]


def _instrument(steps: list[dict]) -> None:
    """Wrap the pipeline's functions so each control step records its quantities' hashes."""
    import mppi_torch.mppi as mppi_module
    from mppi_torch.samplers.base import Sampler
    from mppi_torch.sim.mujoco_cpu import CpuPlant, CpuRolloutBackend
    from mppi_torch.tasks.cost import LocomotionCost
    from mppi_torch.tasks.tracker import WaypointTracker

    def record(name, *arrays):
        steps[-1][name] = _digest(*arrays)

    def wrap(owner, attr, after):
        original = getattr(owner, attr)

        def wrapped(*args, **kwargs):
            out = original(*args, **kwargs)
            after(out, *args)
            return out

        setattr(owner, attr, wrapped)

    original_references = WaypointTracker.references

    def references(self, *args, **kwargs):
        steps.append({})
        out = original_references(self, *args, **kwargs)
        record("references", out["joint_ref"], out["quat_ref"], out["goal_pos"], out["sigma"])
        return out

    WaypointTracker.references = references
    wrap(Sampler, "draw_noise", lambda out, *a: record("noise", out))
    wrap(Sampler, "sample", lambda out, *a: record("controls", out.controls))
    wrap(CpuRolloutBackend, "rollout_states", lambda out, *a: record("rollout_states", *out))
    wrap(LocomotionCost, "__call__", lambda out, *a: record("stage_cost", out))
    wrap(CpuRolloutBackend, "rollout_costs", lambda out, *a: record("costs", out))
    wrap(mppi_module, "mppi_weights", lambda out, *a: record("weights", out))
    wrap(mppi_module.MPPIController, "update", lambda out, self, *a: (record("action", out), record("nominal", self.nominal)))
    wrap(CpuPlant, "step", lambda out, self, *a: record("plant", *self.state()))


def worker(args) -> dict:
    """One episode in this process, instrumented; its outcome, iteration time and fingerprints."""
    import numpy as np
    import torch

    from mppi_torch.compose import compose_config
    from mppi_torch.episode import run_episodes
    from mppi_torch.versions import installed_versions

    steps: list[dict] = []
    _instrument(steps)
    cfg = compose_config([f"task={args.task}", f"method={args.method}", f"seed={args.seed}", "progress=false",
                          "save_trace=false", f"max_steps={args.max_steps}"])
    start = time.perf_counter()
    (result,) = run_episodes(cfg, [args.seed])
    m = result.metrics
    return {
        "success": m.success, "steps_to_goal": m.steps_to_goal, "steps_run": m.steps_run,
        "ms_per_iter_mean": round(m.ms_per_iter_mean, 3), "wall_s": round(time.perf_counter() - start, 1),
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(), "numpy": np.__version__,
        "versions": installed_versions(), "fingerprints": steps,
    }


def first_difference(a: list[dict], b: list[dict]) -> dict | None:
    """The first control step and quantity (in pipeline order) at which two runs differ; None if none."""
    for step, (x, y) in enumerate(zip(a, b)):
        for name in QUANTITIES:
            if x.get(name) != y.get(name):
                return {"step": step, "quantity": name}
    if len(a) != len(b):
        return {"step": min(len(a), len(b)), "quantity": "episode length"}
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="stairs")
    parser.add_argument("--method", default="cubic_k4")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-steps", type=int, default=4000)
    parser.add_argument("--variants", default="native,torch_avx2,torch_default,numpy_x86v3,numpy_baseline,mkl_avx2,pinned")
    parser.add_argument("--reference", type=Path,
                        help="another machine's --out directory (each variant is compared with its file of the same "
                             "name, else with native.json), or one such file")
    parser.add_argument("--out", type=Path, help="write each variant's fingerprints to OUT/<variant>.json")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        json.dump(worker(args), sys.stdout)
        return

    environments = variant_environments()
    names = args.variants.split(",")
    unknown = [n for n in names if n not in environments]
    if unknown:
        parser.error(f"unknown variant(s) {unknown}; choose from {sorted(environments)}")
    script = Path(__file__).resolve()
    runs = {}
    for name in names:
        env = {**os.environ, **environments[name]}
        proc = subprocess.run([sys.executable, str(script), "--worker", "--task", args.task, "--method", args.method,
                               "--seed", str(args.seed), "--max-steps", str(args.max_steps)],
                              env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            sys.exit(f"variant {name} failed: {proc.stderr[-2000:]}")
        runs[name] = json.loads(proc.stdout)
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            (args.out / f"{name}.json").write_text(json.dumps({"cpu": cpu_model(), "env": environments[name], **runs[name]}))

    def reference_of(name: str) -> list[dict] | None:
        if args.reference is None:
            return None
        path = args.reference
        if path.is_dir():
            path = path / f"{name}.json" if (path / f"{name}.json").is_file() else path / "native.json"
        return json.loads(path.read_text())["fingerprints"] if path.is_file() else None

    summary = {
        "cpu": cpu_model(), "cores": os.cpu_count(), "task": args.task, "method": args.method, "seed": args.seed,
        "versions": {**runs[names[0]]["versions"], "numpy_version": runs[names[0]]["numpy"]}, "variants": {},
    }
    for name, run in runs.items():
        entry = {k: run[k] for k in ("success", "steps_to_goal", "steps_run", "ms_per_iter_mean", "torch_cpu_capability")}
        entry["env"] = environments[name]
        if "native" in runs and name != "native":
            entry["first_difference_from_native"] = first_difference(runs["native"]["fingerprints"], run["fingerprints"])
        reference = reference_of(name)
        if reference is not None:
            entry["first_difference_from_reference"] = first_difference(reference, run["fingerprints"])
        summary["variants"][name] = entry
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
