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


def fixed_source(steps: int) -> str:
    """A fixed latency's source as rows and labels name it: '1 step', '3 steps'."""
    return f"{steps} step" if steps == 1 else f"{steps} steps"


# rows written before the singular: what they named a fixed latency of one step
OLD_FIXED_SOURCES = {"1 steps": fixed_source(1)}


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
    if model == "off" or (model == "fixed" and int(settings.steps) == 0):  # 0 steps: the world waits, one loop
        return Latency("off", 0, 0.0, "none")
    if model == "fixed":
        steps = int(settings.steps)
        return Latency("fixed", steps, 1e3 * control_period * steps, fixed_source(steps))
    if model == "measured":
        return Latency("measured", None, 0.0, "measured")
    ms = rounds * bench_latency_ms(settings.bench, settings.bench_backend or backend, task, planner, num_samples // rounds)
    return Latency("bench", latency_steps(ms, control_period), ms, settings.machine or bench_source(settings.bench))


class RealtimeLoop:
    """The executed plan and the plan in flight of B episodes, under a latency (0: the world waits).

    Every closed loop runs through it: a latency of 0 control steps (``off``) installs each plan at
    once and the plant applies its step ``sent_offset`` (the actions a delay-aware planner assumes
    already sent, `mppi.assumed_delay_steps`), which is the world that waits for its planner.

    Plans start at the same control steps for every row (one batched plan); each row keeps the step
    its executed plan started at, so an episode pool can start a new episode in a row at any step a
    plan starts (`plans_at`, `start_rows`) and the row then lives the steps it would live alone.
    A control step is `begin` (install the plan that lands now), then `action`.
    """

    def __init__(self, latency: Latency, plan_from: str, control_period: float, initial: torch.Tensor,
                 sent_offset: int = 0) -> None:
        """initial: (B, H, m), what the plant executes until the first plan lands (the initial nominal).
        sent_offset: the plan's first steps treated as sent before it starts (a latency of 0 only)."""
        if plan_from not in PLAN_FROM:
            raise ValueError(f"plan_from={plan_from!r}; valid: {list(PLAN_FROM)}")
        if sent_offset and (latency.steps is None or latency.steps > 0):
            raise ValueError(f"sent_offset={sent_offset} (an assumed delay) needs a latency of 0 steps, got {latency}")
        self.latency, self.predicted, self.control_period = latency, plan_from == "predicted", float(control_period)
        self.sent_offset = int(sent_offset)
        self.executed = initial.clone()
        # (B,) the control step each row's executed plan started at
        self.executed_start = torch.zeros(initial.shape[0], dtype=torch.long, device=initial.device)
        self.landing: tuple[int, int, torch.Tensor] | None = None  # (landing step, start step, trajectory)
        self.next_plan = 0
        self.estimate = latency.steps or 0  # the latency the next plan assumes (measured: the last one)
        self.latencies: list[int] = []  # each plan's, in control steps

    def plans_at(self, step: int) -> bool:
        """Whether a plan starts at control step ``step`` (after `begin`)."""
        return step == self.next_plan

    def begin(self, step: int) -> None:
        """Install the plan that lands at control step ``step``, if one does."""
        if self.landing is not None and self.landing[0] == step:
            _, start, self.executed = self.landing
            self.executed_start.fill_(start)
            self.landing = None

    def start_rows(self, rows: torch.Tensor, initial: torch.Tensor, step: int) -> None:
        """New episodes in ``rows`` (R,) from control step ``step`` (one at which a plan starts):
        they execute ``initial`` (R, H, m) until their first plan lands."""
        if not self.plans_at(step):
            raise ValueError(f"episodes start only at a step a plan starts (the next is {self.next_plan}), not {step}")
        self.executed[rows] = initial.to(self.executed)
        self.executed_start[rows] = step

    def action(self, step: int, plan: Callable[[int], tuple[torch.Tensor, float]], advance: Callable[[int], None],
               warmup: bool = False) -> tuple[torch.Tensor, float | None]:
        """The (B, m) action of control step ``step``, and the ms of a plan started at it (None if none).

        plan(sent_steps) computes a plan from the current state, the first sent_steps actions pinned
        (the ones the plant executes while it is computed, and an assumed delay's), and returns its
        (B, H, m) trajectory and its ms; advance(steps) warm-starts the nominal by the steps until the
        next plan starts. warmup: this step's plan loads kernels or captures graphs (a measured
        latency counts as 0).
        """
        self.begin(step)
        elapsed = None
        horizon = self.executed.shape[1]
        if step == self.next_plan:
            pinned = min(self.estimate, horizon - 1 - self.sent_offset) if self.predicted else 0
            trajectory, elapsed = plan(self.sent_offset + pinned)
            if self.latency.steps is not None:
                steps = self.latency.steps
            else:
                steps = 0 if warmup else latency_steps(elapsed, self.control_period)
            advance(max(steps, 1))
            self.latencies.append(steps)
            if steps == 0:
                self.executed = trajectory
                self.executed_start.fill_(step)
            else:
                self.landing = (step + steps, step, trajectory)
            self.next_plan, self.estimate = step + max(steps, 1), steps
        index = torch.clamp(step - self.executed_start + self.sent_offset, max=horizon - 1)
        return self.executed[torch.arange(len(index), device=index.device), index], elapsed

    def state_dict(self) -> dict:
        """The loop's state for a checkpoint (CPU tensors, numbers, lists)."""
        landing = None if self.landing is None else {
            "step": self.landing[0], "start": self.landing[1], "trajectory": self.landing[2].detach().cpu()}
        return {"executed": self.executed.detach().cpu(), "executed_start": self.executed_start.cpu(), "landing": landing,
                "next_plan": self.next_plan, "estimate": self.estimate, "latencies": list(self.latencies)}

    def load_state_dict(self, state: dict) -> None:
        """Continue from `state_dict()`'s output."""
        like = dict(device=self.executed.device, dtype=self.executed.dtype)
        self.executed = state["executed"].to(**like)
        # a checkpoint written before rows kept their own start holds one number for all
        start = torch.as_tensor(state["executed_start"], dtype=torch.long)
        self.executed_start = start.expand(self.executed.shape[0]).clone().to(self.executed.device)
        landing = state["landing"]
        self.landing = None if landing is None else (int(landing["step"]), int(landing["start"]),
                                                     landing["trajectory"].to(**like))
        self.next_plan, self.estimate = int(state["next_plan"]), int(state["estimate"])
        self.latencies = [int(v) for v in state["latencies"]]
