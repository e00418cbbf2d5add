"""Real time as the robot sees it: the plant keeps stepping while a plan is computed.

With ``realtime.latency`` off (the default) the simulated world waits for the planner: every
control step plans from the current state and applies the plan's first action at once, whatever
the iteration cost. Otherwise a plan started at control step s from the state x_s lands L control
steps later (its latency), and until then the plant executes the previous plan, step by step in
its own time (the action for step t is the executed plan's step t - its start, its last step held
beyond the horizon). The next plan starts when one lands (one control step later at the least),
from the nominal warm-started by the steps that passed. The latency L can be

- ``fixed``: ``realtime.steps`` control steps (deterministic);
- ``bench``: the iteration time of a `bench/bench_backends.py` JSON for the run's task, planner
  preset and N (the bench's backend, or ``realtime.bench_backend``), rounded up to control periods:
  deterministic, and lets one machine simulate another's latency (a 2-core CPU an H100's);
- ``measured``: each plan's own wall time, rounded up to control periods (hardware-faithful, not
  repeatable; the first plan of a process, which loads kernels and captures graphs, lands at once).

``realtime.plan_from`` says what the plan knows of the latency: ``predicted`` pins the actions the
plant executes meanwhile in every sample (the delay-aware planner's mechanism,
`SamplingController.sent_steps`), so the rollouts start where the plant will be when the plan lands;
``start`` plans as if its first action applied at once, and the plant executes the plan's step L on.
A latency of 0 steps is the world that waits. Shapes: B controllers, H horizon, m action dimensions.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import torch

LATENCY_MODELS = ("off", "fixed", "bench", "measured")
PLAN_FROM = ("predicted", "start")


def latency_steps(latency_ms: float, control_period: float) -> int:
    """A latency in whole control periods, rounded up (a plan that takes 10.1 ms at a 10 ms period
    lands after 2 steps); 0 for no latency."""
    if not latency_ms > 0:
        return 0
    return int(math.ceil(latency_ms / (1e3 * control_period) - 1e-9))


def bench_path(path: str | os.PathLike) -> Path:
    """A bench JSON's path: as given if it exists, else relative to the project (where the latency
    presets in conf/latency/ name the committed benches), so a run from any directory finds them."""
    given = Path(path)
    project = Path(__file__).resolve().parent.parent / given
    return given if given.exists() or given.is_absolute() or not project.exists() else project


def bench_latency_ms(path: str | os.PathLike, backend: str, task: str, planner: str, num_samples: int) -> float:
    """The iteration time (ms) a bench_backends JSON gives for (backend, task, planner preset, N),
    interpolated linearly in (log N, log ms) between the two nearest N the bench timed. ValueError
    naming what the bench has where it has no such point or N lies outside its range."""
    from .bench_json import bench_points

    path = bench_path(path)
    points = [p for p in bench_points(path) if p.get("backend") == backend and p.get("task") == task
              and p.get("planner", "task") == planner and p.get("variant", "default") == "default"]
    if not points:
        have = sorted({(p.get("backend"), p.get("task"), p.get("planner", "task")) for p in bench_points(path)},
                      key=str)
        raise ValueError(f"{str(path)!r} times no {backend} iteration of task {task!r} with planner {planner!r}; "
                         f"it has (backend, task, planner) {have}")
    times = sorted((int(p["N"]), float(p["iteration_ms"])) for p in points)
    sizes = [n for n, _ in times]
    if num_samples in sizes:
        return dict(times)[num_samples]
    if not sizes[0] < num_samples < sizes[-1]:
        raise ValueError(f"N={num_samples} lies outside the N {sizes} that {str(path)!r} timed for {backend}, {task}, "
                         f"{planner}: bench it there (bench/bench_backends.py --samples ...)")
    (n0, ms0), (n1, ms1) = next((a, b) for a, b in zip(times, times[1:]) if a[0] < num_samples < b[0])
    share = (math.log(num_samples) - math.log(n0)) / (math.log(n1) - math.log(n0))
    return math.exp(math.log(ms0) + share * (math.log(ms1) - math.log(ms0)))


def bench_source(path: str | os.PathLike) -> str:
    """The machine a bench JSON timed, in words (its GPU, or its CPU cores)."""
    from .bench_json import bench_document, bench_machine

    return bench_machine(bench_document(bench_path(path)))


@dataclass
class Latency:
    """A run's latency model, resolved: the model's name, the fixed steps (None: measured per plan),
    the ms behind them (the bench's; for fixed steps those steps' time, 0 for none) and the source's
    name for labels and rows."""

    model: str
    steps: Optional[int]
    ms: float
    source: str

    @property
    def off(self) -> bool:
        return self.model == "off"


def resolve_latency(settings, backend: str, task: str, planner: str, num_samples: int, control_period: float,
                    rounds: int = 1) -> Latency:
    """The `Latency` of a run's ``realtime`` settings (RealtimeSettings) for its backend, task name,
    planner preset, N and control period (s). ValueError for a bench without the point.

    rounds: sequential sample-and-update rounds per control step (DIAL's iterations): the bench times
    one round of N rollouts, so a plan of r rounds of N / r costs r times the bench's N / r point."""
    model = settings.latency
    if model == "off":
        return Latency("off", 0, 0.0, "none")
    if model == "fixed":
        return Latency("fixed", int(settings.steps), 1e3 * control_period * int(settings.steps), f"{int(settings.steps)} steps")
    if model == "measured":
        return Latency("measured", None, 0.0, "measured")
    ms = rounds * bench_latency_ms(settings.bench, settings.bench_backend or backend, task, planner, num_samples // rounds)
    return Latency("bench", latency_steps(ms, control_period), ms, settings.machine or bench_source(settings.bench))


class RealtimeLoop:
    """The executed plan and the plan in flight of B lockstep episodes under a latency.

    `action` is called once per control step: it installs a plan that lands now, starts the next
    plan when one is due, and returns the (B, m) action the plant applies at this step.
    """

    def __init__(self, latency: Latency, plan_from: str, control_period: float, initial: torch.Tensor) -> None:
        """initial: (B, H, m), what the plant executes until the first plan lands (the initial nominal)."""
        if latency.off:
            raise ValueError("a RealtimeLoop needs a latency model other than 'off'")
        if plan_from not in PLAN_FROM:
            raise ValueError(f"plan_from={plan_from!r}; valid: {list(PLAN_FROM)}")
        self.latency, self.predicted, self.control_period = latency, plan_from == "predicted", float(control_period)
        self.executed, self.executed_start = initial.clone(), 0
        self.landing: tuple[int, int, torch.Tensor] | None = None  # (landing step, start step, trajectory)
        self.next_plan = 0
        self.estimate = latency.steps or 0  # the latency the next plan assumes (measured: the last one)
        self.latencies: list[int] = []  # each plan's, in control steps

    def action(self, step: int, plan: Callable[[int], tuple[torch.Tensor, float]], advance: Callable[[int], None],
               warmup: bool = False) -> tuple[torch.Tensor, float | None]:
        """The (B, m) action of control step ``step``, and the ms of a plan started at it (None if none).

        plan(sent_steps) computes a plan from the current state, the first sent_steps actions pinned
        (the ones the plant executes while it is computed), and returns its (B, H, m) trajectory and
        its ms; advance(steps) warm-starts the nominal by the steps until the next plan starts.
        warmup: this step's plan loads kernels or captures graphs (a measured latency counts as 0).
        """
        if self.landing is not None and self.landing[0] == step:
            _, self.executed_start, self.executed = self.landing
            self.landing = None
        elapsed = None
        if step == self.next_plan:
            sent = min(self.estimate, self.executed.shape[1] - 1) if self.predicted else 0
            trajectory, elapsed = plan(sent)
            if self.latency.steps is not None:
                steps = self.latency.steps
            else:
                steps = 0 if warmup else latency_steps(elapsed, self.control_period)
            advance(max(steps, 1))
            self.latencies.append(steps)
            if steps == 0:
                self.executed, self.executed_start = trajectory, step
            else:
                self.landing = (step + steps, step, trajectory)
            self.next_plan, self.estimate = step + max(steps, 1), steps
        index = min(step - self.executed_start, self.executed.shape[1] - 1)
        return self.executed[:, index], elapsed

    def state_dict(self) -> dict:
        """The loop's state for a checkpoint (CPU tensors, numbers, lists)."""
        landing = None if self.landing is None else {
            "step": self.landing[0], "start": self.landing[1], "trajectory": self.landing[2].detach().cpu()}
        return {"executed": self.executed.detach().cpu(), "executed_start": self.executed_start, "landing": landing,
                "next_plan": self.next_plan, "estimate": self.estimate, "latencies": list(self.latencies)}

    def load_state_dict(self, state: dict) -> None:
        """Continue from `state_dict()`'s output."""
        like = dict(device=self.executed.device, dtype=self.executed.dtype)
        self.executed, self.executed_start = state["executed"].to(**like), int(state["executed_start"])
        landing = state["landing"]
        self.landing = None if landing is None else (int(landing["step"]), int(landing["start"]),
                                                     landing["trajectory"].to(**like))
        self.next_plan, self.estimate = int(state["next_plan"]), int(state["estimate"])
        self.latencies = [int(v) for v in state["latencies"]]
