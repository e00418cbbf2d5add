"""Per-episode metrics from a recorded trace."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import mujoco  # imported lazily by foot_slip: the per-episode metrics need no MuJoCo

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
    jerk_rms: float = 0.0
    torque_peak: float = 0.0
    foot_slip: float = 0.0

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


# --- smoothness metrics (merged into a row by the runner via smoothness_metrics) -------------

FOOT_NAMES = ("FR_foot", "FL_foot", "RR_foot", "RL_foot")  # geom and site names of the feet


def jerk_rms(ctrl: np.ndarray, dt: float) -> float:
    """RMS over steps and joints of the third difference of ctrl (T, m) divided by dt^3.

    The third difference of u_t = a (t dt)^3 is 6 a dt^3, so a cubic ramp gives exactly 6|a|.
    0 for T < 4 (no third difference) and for non-finite input.
    """
    if dt <= 0:
        raise ValueError(f"dt must be > 0, got {dt!r}")
    ctrl = np.asarray(ctrl, dtype=np.float64)
    if ctrl.shape[0] < 4:
        return 0.0
    return finite_or(rms(np.diff(ctrl, n=3, axis=0) / dt**3))


def torque_peak(actuator_force: np.ndarray) -> float:
    """max |force| over steps and actuators of actuator_force (T, m); 0 when empty or non-finite."""
    force = np.asarray(actuator_force, dtype=np.float64)
    return finite_or(np.max(np.abs(force))) if force.size else 0.0


@dataclass
class FootSlip:
    """Horizontal sliding of the feet while in contact.

    total: metres, summed over feet and steps. per_foot: metres by foot name.
    contact_steps: by foot name, the number of steps t in contact at both t-1 and t.
    """

    total: float
    per_foot: dict[str, float]
    contact_steps: dict[str, int]


def _foot_ids(model: "mujoco.MjModel") -> tuple[np.ndarray, np.ndarray]:
    """(4,) geom ids and (4,) site ids of the feet, FOOT_NAMES order."""
    import mujoco

    geoms = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) for name in FOOT_NAMES]
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name) for name in FOOT_NAMES]
    if min(geoms) < 0 or min(sites) < 0:
        raise ValueError(f"model lacks foot geoms/sites named {FOOT_NAMES}")
    return np.asarray(geoms), np.asarray(sites)


def _feet_in_contact(model: "mujoco.MjModel", data: "mujoco.MjData", foot_geoms: np.ndarray, contact_height: float | None) -> np.ndarray:
    """(4,) bool: a contact pairs the foot with a world (terrain) geom, dist <= contact_height."""
    n = data.ncon
    if n == 0:
        return np.zeros(len(foot_geoms), dtype=bool)
    geom = np.stack([data.contact.geom1[:n], data.contact.geom2[:n]], axis=1)  # (n, 2)
    # terrain geoms are all static world geoms (body 0), so a foot touching its own leg is ignored
    on_world = model.geom_bodyid[geom] == 0
    ok = np.ones(n, dtype=bool) if contact_height is None else data.contact.dist[:n] <= contact_height
    hits = (geom[:, :, None] == foot_geoms[None, None, :]) & on_world[:, ::-1, None] & ok[:, None, None]
    return hits.any(axis=(0, 1))


def _contact_model(model: "mujoco.MjModel", foot_geoms: np.ndarray, contact_height: float | None) -> "mujoco.MjModel":
    """The model itself, or a copy whose foot margins reach contact_height so such pairs are reported."""
    if contact_height is None or contact_height <= float(np.min(model.geom_margin[foot_geoms])):
        return model
    import copy

    import mujoco

    wide = copy.copy(model)
    wide.geom_margin[foot_geoms] = np.maximum(wide.geom_margin[foot_geoms], contact_height)
    # the midphase's bounding volumes were compiled with the old margins and would drop the
    # widened pairs; the broadphase reads geom_margin at run time
    wide.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)
    return wide


def foot_slip(model: "mujoco.MjModel", qpos: np.ndarray, contact_height: float | None = None) -> FootSlip:
    """Horizontal distance the feet slide while touching the terrain, replaying qpos (T, nq).

    Each configuration is put through CPU MuJoCo (mj_kinematics + mj_collision; no dynamics, so
    a trace of either backend works). Foot f is in contact at step t when MuJoCo reports a
    contact between its geom and a terrain geom; the slip adds |Δ(x, y)| of its site between t-1
    and t when it is in contact at both. Non-finite rows (a diverged step) count as no contact.

    contact_height: None counts every contact MuJoCo reports, i.e. those within the geom margin
    (1 mm for the feet) that can carry force; a float counts contacts of signed distance
    <= contact_height (m), widening the foot margins on a copy of the model when it is larger.
    """
    import mujoco

    foot_geoms, foot_sites = _foot_ids(model)
    qpos = np.asarray(qpos, dtype=np.float64)
    if qpos.ndim != 2 or (qpos.shape[0] and qpos.shape[1] != model.nq):
        raise ValueError(f"qpos must be (T, nq={model.nq}), got shape {qpos.shape}")
    replay = _contact_model(model, foot_geoms, contact_height)
    data = mujoco.MjData(replay)
    T = qpos.shape[0]
    contact = np.zeros((T, len(FOOT_NAMES)), dtype=bool)
    xy = np.zeros((T, len(FOOT_NAMES), 2))
    for t in range(T):
        if not np.all(np.isfinite(qpos[t])):
            continue
        data.qpos[:] = qpos[t]
        mujoco.mj_kinematics(replay, data)
        mujoco.mj_collision(replay, data)
        contact[t] = _feet_in_contact(replay, data, foot_geoms, contact_height)
        xy[t] = data.site_xpos[foot_sites, :2]
    both = contact[1:] & contact[:-1]  # (T-1, 4)
    step = np.linalg.norm(np.diff(xy, axis=0), axis=2) * both  # (T-1, 4)
    per_foot = {name: finite_or(step[:, i].sum()) for i, name in enumerate(FOOT_NAMES)}
    steps = {name: int(both[:, i].sum()) for i, name in enumerate(FOOT_NAMES)}
    return FootSlip(total=float(sum(per_foot.values())), per_foot=per_foot, contact_steps=steps)


def smoothness_metrics(trace: dict[str, np.ndarray], model: "mujoco.MjModel", dt: float) -> dict[str, float]:
    """{"jerk_rms", "torque_peak", "foot_slip"} of one episode's trace, all finite floats.

    trace: the runner's per-episode dict (ctrl (T, m), actuator_force (T, m), qpos (T, nq));
    model: the plant model (its terrain decides the contacts); dt: control period (s).
    """
    return {
        "jerk_rms": jerk_rms(trace["ctrl"], dt),
        "torque_peak": torque_peak(trace["actuator_force"]),
        "foot_slip": foot_slip(model, trace["qpos"]).total,
    }
