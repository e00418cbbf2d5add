"""The CPU backend's MPPI iteration against its floor: a bare `mujoco.rollout` of the same controls in
a clean process, plus the iteration's own sampling, cost and update; prints JSON.

    python bench/bench_cpu_floor.py [--task walk_straight] [--samples 30,256] [--nthread 2] \
        [--torch-threads policy,cores] [--steps 30] [--warmup 3] [--rounds 2] [--label TEXT]

Per (N, torch threads): closed-loop episodes (the default CubicSpline-k4, seed 0) on the CPU
backend, the rollout threads at --nthread (default: the cores this process may run on), torch's
intra-op threads at the backend's policy ("policy", `mppi_torch.sim.threads`), at as many as those
cores ("cores"), or at a number. After every control step, outside the episode's timer, a clean
process (`bare_rollout.py`: mujoco and numpy only, the planning model loaded from its MJB file)
rolls the step's initial state and controls out with its own `mujoco.rollout.Rollout` of the same
thread count; so iteration and bare rollout alternate, and a loaded machine's drift hits both. The
torch-thread settings take turns over --rounds episodes of --warmup + --steps control steps each;
the thread count changes no bit, so each setting rolls out the same controls.

Per step (the first --warmup of every episode left out):
- iteration_ms: the episode loop's own timed MPPI iteration (`run_episodes`' iter_ms: references,
  sampling, rollouts, cost, update);
- sample_ms, update_ms: `SamplingController.sample` / `.refine` + `.advance` in it; cost_ms: the stage cost over the
  recorded states; rollout_phase_ms: the backend's `rollout_costs` without the stage cost;
- bare_rollout_ms: the clean process's rollout of the same arrays;
- floor_ms = bare + sample + cost + update; ratio = iteration / floor (the goal: <= 1.1);
  rollout_over_bare = rollout phase / bare rollout.
Each point gives medians, the per-step ratios' median with a bootstrap 95 % interval, and
same_states: whether the clean process recorded the backend's qpos and qvel bit for bit. A setting
other than the policy also gets iteration_over_policy, its iteration over the policy's at the same
steps (they roll out the same controls, checked by digest: same_controls_as_policy).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np
import torch
from scipy.stats import bootstrap

from mppi_torch.compose import compose_config
from mppi_torch.episode import build_backend, run_episodes
from mppi_torch.labels import sampler_label
from mppi_torch.controller import SamplingController
from mppi_torch.sim.mujoco_cpu import full_state_template
from mppi_torch.sim.threads import torch_threads_for
from mppi_torch.versions import installed_versions

from timing import cpu_model

BARE_ROLLOUT = Path(__file__).resolve().parent / "bare_rollout.py"


def digest(tensor: torch.Tensor) -> str:
    return hashlib.sha1(np.ascontiguousarray(tensor.numpy()).tobytes()).hexdigest()


class TimedBackend:
    """The CPU backend with its rollout phase and stage cost timed and each call's arrays kept
    (references only: they stay valid until the next call, which is when the bench reads them)."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.last: dict = {}

    def rollout_costs(self, qpos0, qvel0, controls, stage_cost):
        record = {"qpos0": qpos0, "qvel0": qvel0, "controls": controls}

        def timed_cost(qpos, qvel, ctrl, steps):
            start = time.perf_counter()
            cost = stage_cost(qpos, qvel, ctrl, steps)
            record["cost_s"] = time.perf_counter() - start
            record["qpos"], record["qvel"] = qpos, qvel
            return cost

        start = time.perf_counter()
        costs = self.inner.rollout_costs(qpos0, qvel0, controls, timed_cost)
        record["rollout_costs_s"] = time.perf_counter() - start
        self.last = record
        return costs

    def close(self) -> None:
        self.inner.close()


@contextlib.contextmanager
def timed_controller(sink: dict[str, list[float]]):
    """The controller's sampling and update timed into sink["sample"], sink["update"] while inside:
    `SamplingController.sample`, and `.refine` plus `.advance` (the optimizer's update, then the
    action and the warm start), added up per control step."""
    originals = {name: getattr(SamplingController, name) for name in ("sample", "refine", "advance")}

    def timed(name, method):
        key = "sample" if name == "sample" else "update"

        def call(self, *args, **kwargs):
            start = time.perf_counter()
            out = method(self, *args, **kwargs)
            elapsed = time.perf_counter() - start
            if name == "advance":  # refine then advance: one update of the step
                sink[key][-1] += elapsed
            else:
                sink[key].append(elapsed)
            return out
        return call

    for name, method in originals.items():
        setattr(SamplingController, name, timed(name, method))
    try:
        yield
    finally:
        for name, method in originals.items():
            setattr(SamplingController, name, method)


class BareRollouts:
    """The clean process of bare_rollout.py, fed one step's arrays at a time through temp files."""

    def __init__(self, model: mujoco.MjModel, nthread: int, workdir: str) -> None:
        self.dir = Path(workdir)
        model_path = self.dir / "planner.mjb"
        mujoco.mj_saveModel(model, str(model_path), None)
        self.proc = subprocess.Popen([sys.executable, str(BARE_ROLLOUT), str(model_path), str(nthread)],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def rollout(self, init: np.ndarray, controls: np.ndarray) -> dict:
        init_path, control_path = self.dir / "init.npy", self.dir / "controls.npy"
        np.save(init_path, init)
        np.save(control_path, controls)
        self.proc.stdin.write(f"{init_path} {control_path}\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"{BARE_ROLLOUT.name} ended without an answer (exit {self.proc.wait()})")
        return json.loads(line)

    def close(self) -> None:
        self.proc.stdin.write("\n")
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def run_round(cfg, backend: TimedBackend, plant, bare: BareRollouts, template: np.ndarray) -> dict[str, list]:
    """One episode of cfg.max_steps control steps; per-step timings and the bare rollouts beside them."""
    nq = backend.inner.model.nq
    per_step: dict[str, list] = {k: [] for k in ("sample", "update", "cost", "rollout_costs", "bare", "same", "threads",
                                                 "controls_sha1")}

    def after_step(step: int, active: np.ndarray) -> None:
        last = backend.last
        B, N, H, m = last["controls"].shape
        init = np.tile(template, (B * N, 1))
        init.reshape(B, N, -1)[:, :, 1:1 + nq] = last["qpos0"].numpy()[:, None]
        init.reshape(B, N, -1)[:, :, 1 + nq:] = last["qvel0"].numpy()[:, None]
        answer = bare.rollout(init, last["controls"].numpy().reshape(B * N, H, m))
        per_step["bare"].append(answer["ms"] / 1e3)
        per_step["same"].append(answer["qpos_sha1"] == digest(last["qpos"]) and answer["qvel_sha1"] == digest(last["qvel"]))
        per_step["cost"].append(last["cost_s"])
        per_step["rollout_costs"].append(last["rollout_costs_s"])
        per_step["threads"].append(torch.get_num_threads())
        per_step["controls_sha1"].append(digest(last["controls"]))

    with timed_controller(per_step):
        (result,) = run_episodes(cfg, [cfg.seed], backend=backend, plant=plant, progress=after_step)
    per_step["iteration"] = list(result.trace["iter_ms"] / 1e3)
    return per_step


def median_ci(values: np.ndarray) -> list[float]:
    if len(values) < 3:
        return [float("nan"), float("nan")]
    ci = bootstrap((values,), np.median, n_resamples=2000, confidence_level=0.95, method="percentile",
                   random_state=np.random.default_rng(0)).confidence_interval
    return [float(ci.low), float(ci.high)]


def against_policy(steps: dict[str, np.ndarray], policy: dict[str, np.ndarray]) -> dict:
    """The iteration of one torch-thread setting over the policy's, step by step (the same steps:
    the thread count changes no bit, so both rolled out the same controls)."""
    same = len(steps["controls_sha1"]) == len(policy["controls_sha1"]) and bool(
        np.all(steps["controls_sha1"] == policy["controls_sha1"]))
    if not same:
        return {"same_controls_as_policy": False}
    ratio = steps["iteration"] / policy["iteration"]
    return {"same_controls_as_policy": True, "iteration_over_policy": float(np.median(ratio)),
            "iteration_over_policy_ci95": median_ci(ratio)}


def summarize(steps: dict[str, np.ndarray]) -> dict:
    ms = {k: 1e3 * steps[k].astype(float) for k in ("iteration", "sample", "update", "cost", "rollout_costs", "bare")}
    rollout_phase = ms["rollout_costs"] - ms["cost"]
    floor = ms["bare"] + ms["sample"] + ms["cost"] + ms["update"]
    ratio, over_bare = ms["iteration"] / floor, rollout_phase / ms["bare"]  # per step
    median = lambda x: float(np.median(x))  # noqa: E731
    return {
        "steps": int(len(floor)), "iteration_ms": median(ms["iteration"]), "rollout_phase_ms": median(rollout_phase),
        "bare_rollout_ms": median(ms["bare"]), "sample_ms": median(ms["sample"]), "cost_ms": median(ms["cost"]),
        "update_ms": median(ms["update"]),
        "rest_ms": median(ms["iteration"] - ms["sample"] - ms["rollout_costs"] - ms["update"]),
        "floor_ms": median(floor), "ratio": median(ratio), "ratio_ci95": median_ci(ratio),
        "ratio_of_medians": median(ms["iteration"]) / median(floor),
        "rollout_over_bare": median(over_bare), "rollout_over_bare_ci95": median_ci(over_bare),
        "same_states": bool(np.all(steps["same"])), "torch_threads_in_loop": sorted({int(t) for t in steps["threads"]}),
    }


def torch_threads_override(name: str, cores: int) -> str:
    """A --torch-threads entry as the `backend.torch_threads` override's value: policy -> null (the
    backend's policy), cores -> the usable cores, a count as it is."""
    if name == "policy":
        return "null"
    return str(cores if name == "cores" else int(name))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="walk_straight")
    parser.add_argument("--samples", default="30,256")
    parser.add_argument("--horizon", type=int, default=40)
    cores = len(os.sched_getaffinity(0))
    parser.add_argument("--nthread", type=int, default=cores, help="rollout threads (default: the usable cores)")
    parser.add_argument("--torch-threads", default="policy,cores", help="comma-separated: policy, cores or a count")
    parser.add_argument("--steps", type=int, default=30, help="timed control steps per episode")
    parser.add_argument("--warmup", type=int, default=3, help="control steps left out at the start of each episode")
    parser.add_argument("--rounds", type=int, default=2, help="episodes per setting, the settings taking turns")
    parser.add_argument("--label", default="", help="what the machine is (shared, loaded, ...), copied into the JSON")
    args = parser.parse_args()

    settings = args.torch_threads.split(",")
    points = []
    with tempfile.TemporaryDirectory() as workdir:
        for N in (int(n) for n in args.samples.split(",")):
            cfgs = {s: compose_config([f"task={args.task}", f"mppi.num_samples={N}", f"mppi.horizon={args.horizon}",
                                       f"max_steps={args.warmup + args.steps}", f"backend.nthread={args.nthread}",
                                       f"backend.torch_threads={torch_threads_override(s, cores)}"])
                    for s in settings}
            first = cfgs[settings[0]]
            inner, plant = build_backend(first, 1, [first.seed])
            backend = TimedBackend(inner)
            template = full_state_template(inner.model)
            bare = BareRollouts(inner.model, args.nthread, workdir)
            collected = {s: [] for s in settings}
            try:
                for _ in range(args.rounds):
                    for s in settings:
                        collected[s].append(run_round(cfgs[s], backend, plant, bare, template))
            finally:
                bare.close()
                backend.close()
            steps = {s: {k: np.concatenate([np.asarray(r[k][args.warmup:]) for r in collected[s]]) for k in collected[s][0]}
                     for s in settings}
            for s in settings:
                cfg = cfgs[s]
                point = {"task": args.task, "N": N, "H": args.horizon, "nthread": args.nthread, "torch_threads": s,
                         "torch_threads_config": cfg.backend.torch_threads,
                         "torch_threads_used": torch_threads_for("cpu", cfg.backend.torch_threads), **summarize(steps[s])}
                if "policy" in steps and s != "policy":
                    point.update(against_policy(steps[s], steps["policy"]))
                points.append(point)
                print(json.dumps(point), file=sys.stderr, flush=True)  # progress; stdout holds the result alone
    print(json.dumps({
        "bench": "cpu_floor", "label": args.label,
        "machine": {"cpu": cpu_model(), "cpus": os.cpu_count(), "usable_cpus": cores, "platform": platform.platform()},
        "sampler": sampler_label(first.sampler), "seed": first.seed, "steps": args.steps, "warmup": args.warmup, "rounds": args.rounds,
        **installed_versions(), "numpy_version": np.__version__, "points": points,
    }, indent=1))


if __name__ == "__main__":
    main()
