"""Per-episode metrics on hand-made traces with known answers."""

import mujoco
import numpy as np
import pytest

from mppi_torch.config import ModelConfig
from mppi_torch.metrics import (
    FOOT_NAMES,
    action_rate,
    episode_metrics,
    foot_slip,
    jerk_rms,
    smoothness_metrics,
    torque_peak,
)
from mppi_torch.robots.go1 import FOOT_RADIUS
from mppi_torch.sim.models import build_model

DT = 0.01
STANCE_LEG = (0.0, 0.9, -1.8)  # the "home" keyframe's leg pose
PENETRATION = 5e-4  # m: feet pressed slightly into the floor, as under load


@pytest.fixture(scope="module")
def flat_model():
    return build_model("flat", ModelConfig(cone="elliptic"))


def stance_height(model) -> float:
    """Trunk z at which the lowest foot sphere is PENETRATION below z = 0 in the stance pose."""
    data = mujoco.MjData(model)
    data.qpos[:] = [0, 0, 0, 1, 0, 0, 0, *STANCE_LEG * 4]
    mujoco.mj_kinematics(model, data)
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name) for name in FOOT_NAMES]
    return -float(data.site_xpos[sites, 2].min()) + FOOT_RADIUS - PENETRATION


def translating_qpos(z: float, speed: float, steps: int) -> np.ndarray:
    """(T, 19) stance pose with the trunk at height z moving along +x at `speed` (m/s)."""
    qpos = np.tile([0.0, 0.0, z, 1.0, 0.0, 0.0, 0.0, *STANCE_LEG * 4], (steps, 1))
    qpos[:, 0] = speed * DT * np.arange(steps)
    return qpos


# --- action_rate (existing behaviour) ---------------------------------------------------------

def test_action_rate_unchanged():
    ctrl = np.array([[0.0, 1.0], [1.0, 1.0], [3.0, 0.0]])
    assert action_rate(ctrl) == pytest.approx((1 + 0 + 2 + 1) / 4)
    assert action_rate(ctrl[:1]) == 0.0


# --- jerk -------------------------------------------------------------------------------------

def test_jerk_of_cubic_ramp_is_six_a():
    t = DT * np.arange(50)
    a = np.array([2.0, -0.5, 0.0])
    ctrl = 0.3 + t[:, None] ** 3 * a  # third difference 6 a dt^3
    expected = np.sqrt(np.mean((6 * a) ** 2))
    assert jerk_rms(ctrl, DT) == pytest.approx(expected, rel=1e-6)


def test_jerk_of_quadratic_is_zero_and_short_trace_is_zero():
    t = DT * np.arange(20)
    assert jerk_rms(np.stack([t**2, 1 - t], axis=1), DT) == pytest.approx(0.0, abs=1e-6)
    assert jerk_rms(np.ones((3, 12)), DT) == 0.0


def test_jerk_rejects_bad_dt():
    with pytest.raises(ValueError, match="dt"):
        jerk_rms(np.zeros((5, 2)), 0.0)


# --- torque peak ------------------------------------------------------------------------------

def test_torque_peak_is_max_abs():
    force = np.array([[1.0, -35.5], [20.0, 3.0]])
    assert torque_peak(force) == 35.5
    assert torque_peak(np.zeros((0, 12))) == 0.0


# --- foot slip --------------------------------------------------------------------------------

def test_feet_dragged_along_the_floor_slip_the_trunk_distance(flat_model):
    speed, steps = 0.1, 51
    qpos = translating_qpos(stance_height(flat_model), speed, steps)
    slip = foot_slip(flat_model, qpos)
    distance = speed * DT * (steps - 1)  # 0.05 m
    assert slip.total == pytest.approx(4 * distance, rel=1e-6)
    for name in FOOT_NAMES:
        assert slip.per_foot[name] == pytest.approx(distance, rel=1e-6)
        assert slip.contact_steps[name] == steps - 1


def test_airborne_trace_has_no_slip(flat_model):
    qpos = translating_qpos(stance_height(flat_model) + 0.1, 0.1, 30)
    slip = foot_slip(flat_model, qpos)
    assert slip.total == 0.0
    assert set(slip.contact_steps.values()) == {0}


def test_standing_still_has_no_slip(flat_model):
    assert foot_slip(flat_model, translating_qpos(stance_height(flat_model), 0.0, 20)).total == 0.0


@pytest.mark.parametrize("hover_height", [0.005, 0.05])
def test_contact_height_widens_what_counts_as_contact(flat_model, hover_height):
    hover = translating_qpos(stance_height(flat_model) + PENETRATION + hover_height, 0.1, 11)
    assert foot_slip(flat_model, hover).total == 0.0
    assert foot_slip(flat_model, hover, contact_height=2 * hover_height).total == pytest.approx(4 * 0.01, rel=1e-6)
    assert foot_slip(flat_model, hover, contact_height=0.5 * hover_height).total == 0.0
    assert flat_model.geom_margin.max() < 0.01  # the caller's model is left alone
    assert flat_model.opt.disableflags == 0


def test_diverged_rows_count_as_no_contact(flat_model):
    qpos = translating_qpos(stance_height(flat_model), 0.1, 21)
    qpos[10] = np.nan
    slip = foot_slip(flat_model, qpos)
    assert np.isfinite(slip.total)
    assert slip.total == pytest.approx(4 * 0.1 * DT * 18, rel=1e-6)  # steps 10 and 11 drop out


def test_foot_slip_rejects_wrong_qpos_width(flat_model):
    with pytest.raises(ValueError, match="nq"):
        foot_slip(flat_model, np.zeros((5, 7)))


def test_foot_slip_on_stairs_uses_the_terrain_contacts():
    model = build_model("stairs", ModelConfig(cone="elliptic"))
    qpos = translating_qpos(stance_height(model), 0.1, 11)  # the flat start area before the stairs
    assert foot_slip(model, qpos).total == pytest.approx(4 * 0.01, rel=1e-6)


# --- smoothness_metrics ----------------------------------------------------------------------

def test_smoothness_metrics_are_finite_floats(flat_model):
    steps = 30
    t = DT * np.arange(steps)
    trace = {
        "qpos": translating_qpos(stance_height(flat_model), 0.1, steps),
        "ctrl": np.tile(t[:, None] ** 3, (1, 12)),
        "actuator_force": np.full((steps, 12), -7.0),
    }
    out = smoothness_metrics(trace, flat_model, DT)
    assert set(out) == {"jerk_rms", "torque_peak", "foot_slip"}
    assert all(isinstance(v, float) and np.isfinite(v) for v in out.values())
    assert out["jerk_rms"] == pytest.approx(6.0, rel=1e-6)
    assert out["torque_peak"] == 7.0
    assert out["foot_slip"] == pytest.approx(4 * 0.1 * DT * (steps - 1), rel=1e-6)


def test_smoothness_metrics_of_an_empty_trace_are_zero(flat_model):
    trace = {"qpos": np.zeros((0, 19)), "ctrl": np.zeros((0, 12)), "actuator_force": np.zeros((0, 12))}
    assert smoothness_metrics(trace, flat_model, DT) == {"jerk_rms": 0.0, "torque_peak": 0.0, "foot_slip": 0.0}


def test_episode_metrics_unchanged():
    ctrl = np.array([[0.0], [1.0]])
    m = episode_metrics(True, "none", 2, np.array([1.0, 3.0]), ctrl, np.array([[3.0], [-4.0]]), np.zeros((2, 19)))
    assert m.action_rate == 1.0 and m.torque_rms == pytest.approx(np.sqrt(12.5)) and m.ms_per_iter_mean == 2.0
