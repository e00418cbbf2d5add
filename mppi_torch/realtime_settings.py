"""A run's real-time settings (``realtime.*``, typed `RealtimeSettings`: whether the closed loop
pays for planning time, `mppi_torch.realtime`) and their checks."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from .errors import ConfigError, check as _check
from .sim.settings import BACKENDS


@dataclass
class RealtimeSettings:
    """Whether the closed loop pays for planning time (mppi_torch.realtime): off, the world waits for
    the planner; else the plant keeps executing the last plan while the next is computed."""

    latency: str = "off"  # off | fixed | bench | measured
    steps: int = 0  # fixed: the latency in control steps
    bench: Optional[str] = None  # bench: a bench/bench_backends.py JSON timing this run's task, planner and N
    bench_backend: Optional[str] = None  # bench: whose points to read (None: the run's backend)
    machine: Optional[str] = None  # bench: the name rows and labels give the latency (None: the bench's machine)
    plan_from: str = "predicted"  # predicted: the actions executed meanwhile are pinned; start: they are not


def check_realtime(cfg: Any) -> None:
    """realtime.*: a latency model and its source, and a planner the latency can act on."""
    from .realtime import LATENCY_MODELS, PLAN_FROM, resolve_latency

    r, m = cfg.realtime, cfg.mppi
    _check(r.latency in LATENCY_MODELS, f"realtime.latency={r.latency!r}; valid: {list(LATENCY_MODELS)}")
    _check(r.plan_from in PLAN_FROM, f"realtime.plan_from={r.plan_from!r}; valid: {list(PLAN_FROM)}")
    _check(r.steps >= 0, f"realtime.steps={r.steps} must be >= 0 (control steps a plan takes)")
    if r.latency == "off" or (r.latency == "fixed" and r.steps == 0):  # 0 steps: the world waits
        return
    _check(r.latency != "bench" or r.bench is not None,
           "realtime.latency=bench needs realtime.bench=PATH, a bench/bench_backends.py JSON")
    _check(r.bench_backend is None or r.bench_backend in BACKENDS,
           f"realtime.bench_backend={r.bench_backend!r}; valid: {list(BACKENDS)} (or null: the run's backend)")
    _check(m.assumed_delay_steps == 0, f"realtime.latency={r.latency} pins the actions sent while a plan is computed "
                                       f"itself; mppi.assumed_delay_steps={m.assumed_delay_steps} must be 0")
    _check(cfg.task.plan_steps_per_control == 1,
           f"realtime.latency={r.latency} needs the planner to step at the control period "
           f"(task.planner_model.timestep={cfg.task.planner_model.timestep}, task.control_period={cfg.task.control_period})")
    _check(r.plan_from == "start" or m.nominal_mode == "trajectory",
           f"realtime.plan_from=predicted keeps the actions executed meanwhile, which needs mppi.nominal_mode='trajectory' "
           f"(got {m.nominal_mode!r}); or realtime.plan_from=start")
    _check(not cfg.batch_optimizers, "realtime.latency={} charges one latency per job; batch_optimizers "
                                     "would share it across update rules of different cost: run each optimizer "
                                     "as its own job".format(r.latency))
    if r.latency == "bench":
        from .optimizers import build_optimizer

        try:
            rounds = build_optimizer(cfg.optimizer, m).iterations(first=False)
            resolve_latency(r, cfg.backend.name, cfg.task.name, cfg.planner_preset, m.num_samples, cfg.task.control_period,
                            rounds)
        except (OSError, ValueError) as err:
            raise ConfigError(f"realtime.bench: {err}") from None

