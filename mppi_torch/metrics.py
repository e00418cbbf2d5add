"""Per-episode metrics from a recorded trace."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

FAILURE_REASONS = ("none", "fell", "diverged", "timeout", "error")


@dataclass
class EpisodeMetrics:
    """One row of the results table.

    steps_to_goal: control steps until success; for a failed episode it is the number of steps
    the episode ran (the cap, for a timeout), so a table can count failures at the cap. Use
    `success` to tell the two apart. No field is ever NaN.
    """

    success: bool
    failure_reason: str
    steps_to_goal: int
    steps_run: int
    ms_per_iter_mean: float
    ms_per_iter_std: float
    action_rate: float
    torque_rms: float
    final_x: float
    final_z: float

    def as_dict(self) -> dict:
        return asdict(self)


def action_rate(ctrl: np.ndarray) -> float:
    """Mean over steps and joints of |u_t - u_{t-1}|, ctrl (T, m); 0 for fewer than 2 steps."""
    return float(np.abs(np.diff(ctrl, axis=0)).mean()) if ctrl.shape[0] > 1 else 0.0


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values)))) if values.size else 0.0


def finite_or(value: float, default: float = 0.0) -> float:
    return float(value) if np.isfinite(value) else default


def episode_metrics(
    success: bool, failure_reason: str, steps_to_goal: int, iter_ms: np.ndarray, ctrl: np.ndarray,
    actuator_force: np.ndarray, qpos: np.ndarray,
) -> EpisodeMetrics:
    """iter_ms (T,), ctrl (T, m), actuator_force (T, m), qpos (T, nq) of the steps run."""
    last = qpos[-1] if qpos.shape[0] else np.zeros(3)
    return EpisodeMetrics(
        success=bool(success),
        failure_reason=failure_reason,
        steps_to_goal=int(steps_to_goal),
        steps_run=int(ctrl.shape[0]),
        ms_per_iter_mean=finite_or(np.mean(iter_ms)) if iter_ms.size else 0.0,
        ms_per_iter_std=finite_or(np.std(iter_ms)) if iter_ms.size else 0.0,
        action_rate=finite_or(action_rate(ctrl)),
        torque_rms=finite_or(rms(actuator_force)),
        final_x=finite_or(last[0]),
        final_z=finite_or(last[2]),
    )
