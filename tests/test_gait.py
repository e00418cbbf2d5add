"""Leg kinematics and gait reference tables."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from mppi_torch.config import build_robot
from mppi_torch.gait import (
    GaitParams,
    GaitReference,
    LegKinematics,
    foot_trajectory,
    leg_fk,
    leg_ik,
    make_gait_table,
)
from mppi_torch.robots import CTRL_MAX, CTRL_MIN, LEG_NAMES, build_go1

GO1 = build_robot()  # conf/robot/go1.yaml
GAITS = GO1.gaits
LEGS = GO1.legs  # FR, FL, RR, RL: the Go1's joint order
LEG = {leg.name: leg for leg in LEGS}


def _random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 3) joint samples inside the joint ranges."""
    lo, hi = np.array(CTRL_MIN[:3]), np.array(CTRL_MAX[:3])
    return rng.uniform(lo, hi, size=(n, 3))


@pytest.mark.parametrize("leg", ["FL", "FR"])
def test_ik_round_trip(leg: str) -> None:
    rng = np.random.default_rng(0)
    q = _random_q(rng, 2000)
    p = leg_fk(q, LEG[leg])
    np.testing.assert_allclose(leg_fk(leg_ik(p, LEG[leg]), LEG[leg]), p, atol=1e-9)
    # Joint-space recovery holds on the foot-below-thigh-joint branch that leg_ik picks.
    pz = -0.213 * np.cos(q[:, 1]) - 0.213 * np.cos(q[:, 1] + q[:, 2])
    below = pz < -1e-3
    np.testing.assert_allclose(leg_ik(p[below], LEG[leg]), q[below], atol=1e-7)


def test_ik_shapes_and_errors() -> None:
    p = np.zeros((4, 5, 3))
    p[..., 2] = -0.3
    assert leg_ik(p, LEG["FL"]).shape == (4, 5, 3)
    assert leg_fk(np.zeros(3), LEG["FR"]).shape == (3,)
    with pytest.raises(ValueError, match="leg name='LF'"):
        LegKinematics("LF", 0.08, 0.2, 0.2, -0.7)
    with pytest.raises(ValueError, match="thigh_length=0.0"):
        LegKinematics("FL", 0.08, 0.0, 0.2, -0.7)
    with pytest.raises(ValueError, match="last axis must be 3"):
        leg_fk(np.zeros(2), LEG["FL"])


def test_go1_kinematics_read_from_its_model() -> None:
    """The link lengths and limits the robot reads off the model are the builder's, to the last bit."""
    from mppi_torch.robots import go1

    assert [leg.name for leg in LEGS] == list(go1.LEG_NAMES)
    for leg in LEGS:
        assert (leg.hip_lateral, leg.thigh_length, leg.calf_length) == (go1.HIP_LATERAL, go1.THIGH_LENGTH, go1.CALF_LENGTH)
        assert leg.thigh_lower == go1.CTRL_MIN[1]
    assert GO1.ctrl_min == go1.CTRL_MIN and GO1.ctrl_max == go1.CTRL_MAX
    assert (GO1.kp, GO1.kv) == (go1.SERVO_KP, go1.SERVO_KV)


def test_fk_matches_mujoco() -> None:
    m = build_go1().compile()
    d = mujoco.MjData(m)
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = _random_q(rng, 4)
        quat = rng.normal(size=4)
        d.qpos[:7] = [0.3, -0.2, 0.5, *(quat / np.linalg.norm(quat))]
        d.qpos[7:] = q.ravel()
        mujoco.mj_kinematics(m, d)
        R = d.body("trunk").xmat.reshape(3, 3)
        for i, leg in enumerate(LEG_NAMES):
            rel = R.T @ (d.site(f"{leg}_foot").xpos - d.body(f"{leg}_hip").xpos)
            np.testing.assert_allclose(leg_fk(q[i], LEG[leg]), rel, atol=1e-6)


@pytest.mark.parametrize("name", sorted(GAITS))
def test_table_shape_range_and_derivative(name: str) -> None:
    params = GAITS[name]
    table = make_gait_table(params, LEGS)
    P = round(params.period_s / params.dt)
    assert table.shape == (P, 24) and table.dtype == np.float64
    q, qdot = table[:, :12], table[:, 12:]
    assert np.all(q >= np.array(CTRL_MIN) - 1e-12) and np.all(q <= np.array(CTRL_MAX) + 1e-12)
    np.testing.assert_allclose(qdot, (np.roll(q, -1, 0) - np.roll(q, 1, 0)) / (2 * params.dt))
    # Periodic: the step across the wrap (row P-1 -> row 0) is no bigger than interior steps.
    steps = np.abs(np.diff(np.vstack([q, q[:1]]), axis=0)).max(axis=1)
    assert steps[-1] <= steps[:-1].max() + 1e-12
    assert make_gait_table(params, LEGS) is table  # cached
    assert not table.flags.writeable


def test_in_place_stance_and_apex() -> None:
    params = GAITS["in_place"]
    q = make_gait_table(params, LEGS)[:, :12]
    P = params.period_steps
    fr = q[:, 0:3]
    stance = np.arange(P) / P < params.duty_factor
    # In-place stance pose is constant: (0, 0.884, -1.769).
    np.testing.assert_allclose(fr[stance], np.tile([0.0, 0.884, -1.769], (stance.sum(), 1)), atol=2e-3)
    np.testing.assert_allclose(fr[0], [0.0, 0.88, -1.77], atol=0.03)
    # Reference study quotes calf ~ -2.29 at a 10 cm apex; our geometry gives -2.321.
    assert fr[:, 2].min() == pytest.approx(-2.29, abs=0.05)
    assert fr[:, 2].min() == pytest.approx(-2.3206, abs=1e-3)


def test_diagonal_pairs() -> None:
    params = GAITS["walk"]
    q = make_gait_table(params, LEGS)[:, :12].reshape(-1, 4, 3)
    P = params.period_steps
    fr, fl, rr, rl = (q[:, i] for i in range(4))
    np.testing.assert_allclose(fr, rl, atol=1e-12)  # same side-independent sagittal pose, hip 0
    np.testing.assert_allclose(fl, rr, atol=1e-12)
    np.testing.assert_allclose(np.roll(fr, -P // 2, axis=0), fl, atol=1e-12)  # P even
    np.testing.assert_allclose(q[..., 0], 0.0, atol=1e-12)  # no abduction


@pytest.mark.parametrize("name", sorted(GAITS))
def test_foot_trajectory(name: str) -> None:
    params = GAITS[name]
    P = params.period_steps
    phi = np.arange(P) / P
    feet = foot_trajectory(params, phi, LEG["FR"])
    np.testing.assert_allclose(foot_trajectory(params, phi + 1.0, LEG["FR"]), feet, atol=1e-12)
    stance = phi < params.duty_factor
    np.testing.assert_allclose(feet[stance, 2], -params.stand_height)
    np.testing.assert_allclose(feet[:, 1], -0.08)
    assert feet[:, 2].max() == pytest.approx(-params.stand_height + params.swing_height, abs=2e-3)
    # Stance feet move backwards at step_velocity.
    vx = np.diff(feet[stance, 0]) / params.dt
    np.testing.assert_allclose(vx, -params.step_velocity, atol=1e-9)
    # Feet track the IK targets through the table.
    q = make_gait_table(params, LEGS)[:, 0:3]
    np.testing.assert_allclose(leg_fk(q, LEG["FR"]), feet, atol=1e-9)


def test_window_wraps() -> None:
    ref = GO1.gait_reference("in_place", 0.01)
    P = ref.period_steps
    assert P == 50
    w = ref.window(P - 2, 5)
    assert w.shape == (5, 24)
    np.testing.assert_array_equal(w, ref.table[[P - 2, P - 1, 0, 1, 2]])
    np.testing.assert_array_equal(ref.window(3 * P + 1, 1)[0], ref.table[1])
    np.testing.assert_array_equal(ref.q(P + 4), ref.table[4, :12])
    with pytest.raises(ValueError, match=r"shape \(3, 4\)"):
        GaitReference(np.zeros((3, 4)))


def test_robot_gaits() -> None:
    trot = GO1.gait("trot")
    assert (trot.period_s, trot.duty_factor, trot.swing_height, trot.step_velocity) == (0.74, 0.7, 0.15, 0.5)
    assert trot.stand_height == GO1.stand_height == 0.27
    g = GO1.gait("trot", {"swing_height": 0.2})
    assert g.swing_height == 0.2 and g.period_s == 0.74
    assert dataclasses.replace(g, swing_height=0.15) == GAITS["trot"]
    with pytest.raises(ValueError, match=r"unknown gait 'gallop'.*'in_place'.*'trot'.*'walk'.*'walk_fast'"):
        GO1.gait("gallop")
    with pytest.raises(ValueError, match=r"\['speed'\].*step_velocity"):
        GO1.gait("walk", {"speed": 1.0})
    with pytest.raises(ValueError, match="duty_factor=1.5"):
        GO1.gait("walk", {"duty_factor": 1.5})
    with pytest.raises(ValueError, match="duty_factor"):
        GaitParams("x", period_s=0.5, duty_factor=0.0, swing_height=0.1, step_velocity=0.0, stand_height=0.27)
    with pytest.raises(ValueError, match="stand_height=0.5 must be below leg FR's reach 0.426"):
        make_gait_table(GO1.gait("walk", {"stand_height": 0.5}), LEGS)
    with pytest.raises(ValueError, match="must be the four legs"):
        make_gait_table(GO1.gait("walk"), LEGS[:3])
