"""Go1 model: structure, options and passive standing on flat ground."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mppi_torch.config import build_robot
from mppi_torch.gait import make_gait_table
from mppi_torch.robots import (
    CTRL_MAX,
    CTRL_MIN,
    FOOT_RADIUS,
    HIP_OFFSETS,
    JOINT_NAMES,
    LEG_NAMES,
    NQ,
    NU,
    NV,
    build_go1,
)
from mppi_torch.config import paper_terrain
from mppi_torch.scenes import build_scene
from mppi_torch.tasks.tracker import tilt_cosine

EXPECTED_MASS = 5.204 + 4 * (0.68 + 1.009 + 0.195862)


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return build_go1().compile()


def test_dimensions(model: mujoco.MjModel) -> None:
    assert (model.nq, model.nv, model.nu) == (NQ, NV, NU) == (19, 18, 12)
    assert model.nkey == 2


def test_joint_and_actuator_order(model: mujoco.MjModel) -> None:
    assert model.joint(0).name == "root"
    assert [model.joint(i + 1).name for i in range(12)] == list(JOINT_NAMES)
    assert JOINT_NAMES[:3] == ("FR_hip_joint", "FR_thigh_joint", "FR_calf_joint")
    assert [model.actuator(i).name for i in range(12)] == [n.removesuffix("_joint") for n in JOINT_NAMES]
    for i in range(12):
        # Actuator i drives joint i + 1 (joint 0 is the free joint).
        assert model.actuator_trnid[i, 0] == i + 1


def test_ranges_and_servo(model: mujoco.MjModel) -> None:
    np.testing.assert_allclose(model.jnt_range[1:, 0], CTRL_MIN)
    np.testing.assert_allclose(model.jnt_range[1:, 1], CTRL_MAX)
    np.testing.assert_allclose(model.actuator_ctrlrange[:, 0], CTRL_MIN)
    np.testing.assert_allclose(model.actuator_ctrlrange[:, 1], CTRL_MAX)
    np.testing.assert_allclose(model.actuator_forcerange[:, 1], [23.7, 23.7, 35.55] * 4)
    np.testing.assert_allclose(model.actuator_forcerange[:, 0], [-23.7, -23.7, -35.55] * 4)
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], 55.0)
    np.testing.assert_allclose(model.actuator_biasprm[:, :3], np.tile([0.0, -55.0, -3.0], (12, 1)))
    assert all(model.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE)
    np.testing.assert_allclose(model.dof_armature[6:], 0.01)
    np.testing.assert_allclose(model.dof_frictionloss[6:], 0.2)
    np.testing.assert_allclose(model.dof_damping[6:], [1.0, 2.0, 2.0] * 4)


def test_ranges_in_degree_spec() -> None:
    """A user spec left at MJCF's default angle unit still gets radian limits."""
    spec = mujoco.MjSpec()
    assert spec.compiler.degree
    m = build_go1(spec).compile()
    np.testing.assert_allclose(m.jnt_range[1:, 0], CTRL_MIN)


def test_mass_and_geometry(model: mujoco.MjModel) -> None:
    assert model.body_subtreemass[model.body("trunk").id] == pytest.approx(EXPECTED_MASS, rel=1e-9)
    for leg, offset in zip(LEG_NAMES, HIP_OFFSETS):
        np.testing.assert_allclose(model.body(f"{leg}_hip").pos, offset)
        foot = model.geom(f"{leg}_foot")
        assert foot.size[0] == FOOT_RADIUS
        assert foot.condim[0] == 3 and foot.priority[0] == 1
        np.testing.assert_allclose(foot.friction, [0.8, 0.02, 0.01])
    assert model.site("imu").bodyid[0] == model.body("trunk").id


def test_collision_masks() -> None:
    m = build_go1().compile()
    robot = np.arange(m.ngeom)
    assert set(m.geom_contype[robot]) == {2} and set(m.geom_conaffinity[robot]) == {1}
    m = build_go1(self_collision=True).compile()
    assert set(m.geom_contype) == {3} and set(m.geom_conaffinity) == {3}
    non_feet = [i for i in range(m.ngeom) if not m.geom(i).name.endswith("_foot")]
    assert set(m.geom_condim[non_feet]) == {1}


def test_options() -> None:
    m = build_go1(cone="elliptic", impratio=7.0, timestep=0.005, contact_override=True,
                  override_solref=(0.03, 0.9), foot_condim=6).compile()
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert m.opt.impratio == 7.0 and m.opt.timestep == 0.005
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    assert m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_OVERRIDE
    np.testing.assert_allclose(m.opt.o_solref, [0.03, 0.9])
    assert m.geom("FR_foot").condim[0] == 6
    assert not build_go1().compile().opt.enableflags & mujoco.mjtEnableBit.mjENBL_OVERRIDE


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"cone": "conic"}, "cone='conic'.*elliptic.*pyramidal"),
        ({"foot_condim": 2}, "foot_condim=2"),
        ({"kp": -1.0}, "kp=-1.0"),
        ({"timestep": 0.0}, "timestep=0.0"),
    ],
)
def test_bad_options(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        build_go1(**kwargs)


def test_two_robots_rejected() -> None:
    with pytest.raises(ValueError, match="trunk"):
        build_go1(build_go1())


def test_keyframes(model: mujoco.MjModel) -> None:
    home, sit = model.key("home"), model.key("sit")
    np.testing.assert_allclose(home.qpos[:7], [0, 0, 0.27, 1, 0, 0, 0])
    np.testing.assert_allclose(home.qpos[7:], [0.0, 0.9, -1.8] * 4)
    np.testing.assert_allclose(home.ctrl, home.qpos[7:])
    np.testing.assert_allclose(sit.qpos[2], 0.08)
    np.testing.assert_allclose(sit.qpos[7:], [0.073, 1.34, -2.83] * 4)
    np.testing.assert_allclose(sit.ctrl, sit.qpos[7:])


def _stance_pose() -> np.ndarray:
    """(12,) in_place stance pose for all legs (FR is in stance at phase 0; the
    in-place stance pose is constant and identical for every leg)."""
    go1 = build_robot()
    q_fr = make_gait_table(go1.gait("in_place"), go1.legs)[0, 0:3]
    return np.tile(q_fr, 4)


def _touchdown_height(pose: np.ndarray, m: mujoco.MjModel) -> float:
    """Trunk z at which the lowest foot sphere just touches z = 0."""
    d = mujoco.MjData(m)
    d.qpos[:7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]  # qpos0 puts the trunk at 0.445
    d.qpos[7:] = pose
    mujoco.mj_kinematics(m, d)
    return -min(d.site(f"{leg}_foot").xpos[2] for leg in LEG_NAMES) + FOOT_RADIUS


@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
@pytest.mark.parametrize("override", [False, True])
def test_stands_on_flat_ground(cone: str, override: bool) -> None:
    m = build_scene(paper_terrain("flat"), build_robot(), cone=cone, contact_override=override).compile()
    d = mujoco.MjData(m)
    pose = _stance_pose()
    z0 = _touchdown_height(pose, m)
    assert z0 == pytest.approx(0.27 + FOOT_RADIUS, abs=1e-9)
    d.qpos[:7] = [0.0, 0.0, z0, 1.0, 0.0, 0.0, 0.0]
    d.qpos[7:] = pose
    d.ctrl[:] = pose
    heights = []
    for _ in range(200):
        mujoco.mj_step(m, d)
        heights.append(d.qpos[2])
    heights = np.array(heights)
    assert np.all(np.abs(heights - z0) < 0.04), (heights.min(), heights.max())
    # z-axis of the trunk stays within ~2 deg of vertical.
    assert tilt_cosine(d.qpos[None, 3:7])[0] > np.cos(np.deg2rad(2.0))
    assert np.all(np.isfinite(d.qpos))


@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
def test_sit_to_stand(cone: str) -> None:
    m = build_scene(paper_terrain("flat"), build_robot(), cone=cone).compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("sit").id)
    start, goal = d.qpos[7:].copy(), _stance_pose()
    for i in range(300):
        alpha = min(1.0, i / 100)
        d.ctrl[:] = (1 - alpha) * start + alpha * goal
        mujoco.mj_step(m, d)
    assert d.qpos[2] == pytest.approx(0.27 + FOOT_RADIUS, abs=0.04)
    assert tilt_cosine(d.qpos[None, 3:7])[0] > np.cos(np.deg2rad(3.0))  # trunk within 3 deg of upright


def test_feet_only_collision_model_keeps_dynamics_but_drops_body_contacts():
    from mppi_torch.scenes import build_scene

    full = build_scene(paper_terrain("stairs"), build_robot(), robot_collision="all").compile()
    feet = build_scene(paper_terrain("stairs"), build_robot(), robot_collision="feet").compile()
    colliding = [feet.geom(i).name for i in range(feet.ngeom) if feet.geom_contype[i] == 2]
    assert sorted(colliding) == ["FL_foot", "FR_foot", "RL_foot", "RR_foot"]
    np.testing.assert_allclose(full.body_mass, feet.body_mass)
    np.testing.assert_allclose(full.body_inertia, feet.body_inertia)
    assert full.nq == feet.nq and full.nu == feet.nu
    with pytest.raises(ValueError, match="robot_collision"):
        build_scene(paper_terrain("flat"), build_robot(), robot_collision="hands")


def test_planner_solver_iteration_caps_reach_the_model():
    from mppi_torch.config import ModelConfig
    from mppi_torch.sim.models import build_model

    m = build_model("flat", ModelConfig(solver_iterations=4, ls_iterations=3))
    assert (m.opt.iterations, m.opt.ls_iterations) == (4, 3)
    default = build_model("flat", ModelConfig())
    assert (default.opt.iterations, default.opt.ls_iterations) == (100, 50)
    assert default.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON
    assert build_model("flat", ModelConfig(solver="cg")).opt.solver == mujoco.mjtSolver.mjSOL_CG
