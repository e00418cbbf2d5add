"""Terrain geometry and scene assembly."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mppi_torch.config import PAPER_SCENES, build_robot, paper_terrain
from mppi_torch.scenes import (
    add_big_box,
    add_flat_ground,
    add_stairs,
    build_scene,
    stairs_height_at,
)


def _extents(m: mujoco.MjModel, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) world-aligned corners of an unrotated box geom, each (3,)."""
    g = m.geom(name)
    np.testing.assert_allclose(g.quat, [1, 0, 0, 0])
    return g.pos - g.size, g.pos + g.size


def test_stairs_extents() -> None:
    spec = mujoco.MjSpec()
    add_flat_ground(spec)
    geo = add_stairs(spec)
    m = spec.compile()
    for i in range(9):
        lo, hi = _extents(m, f"stair_{i}")
        np.testing.assert_allclose(lo, [1.1 + 0.2 * i, -0.75, 0.0], atol=1e-12)
        np.testing.assert_allclose(hi, [1.1 + 0.2 * (i + 1), 0.75, 0.15 * (i + 1)], atol=1e-12)
    lo, hi = _extents(m, "stair_9")
    np.testing.assert_allclose(lo, [2.9, -0.75, 0.0], atol=1e-12)
    np.testing.assert_allclose(hi, [3.5, 0.75, 1.5], atol=1e-12)
    with pytest.raises(KeyError):
        m.geom("stair_10")
    np.testing.assert_allclose(geo.tops, 0.15 * np.arange(1, 11))
    np.testing.assert_allclose(geo.x_ends[-1], 3.5)


def test_stairs_height_function() -> None:
    x = np.array([0.0, 1.09, 1.1, 1.2, 1.31, 2.89, 2.9, 3.49, 3.5, 4.0])
    expected = [0.0, 0.0, 0.15, 0.15, 0.3, 1.35, 1.5, 1.5, 0.0, 0.0]
    np.testing.assert_allclose(stairs_height_at(x), expected, atol=1e-12)
    geo = add_stairs(mujoco.MjSpec())
    np.testing.assert_allclose(geo.height_at(x), expected, atol=1e-12)


def test_stairs_bad_geometry() -> None:
    with pytest.raises(ValueError, match="landing_end_x=2.5"):
        add_stairs(mujoco.MjSpec(), landing_end_x=2.5)
    with pytest.raises(ValueError, match="num_risers=0"):
        add_stairs(mujoco.MjSpec(), num_risers=0)


def test_big_box_extents() -> None:
    spec = mujoco.MjSpec()
    add_big_box(spec)
    m = spec.compile()
    lo, hi = _extents(m, "big_box")
    np.testing.assert_allclose(lo, [0.6, -0.4, 0.0], atol=1e-12)
    np.testing.assert_allclose(hi, [1.4, 0.4, 0.35], atol=1e-12)


def test_terrain_masks_and_friction() -> None:
    m = build_scene(paper_terrain("stairs"), build_robot(), terrain_friction=0.7).compile()
    names = ["floor"] + [f"stair_{i}" for i in range(10)]
    for n in names:
        g = m.geom(n)
        assert (g.contype[0], g.conaffinity[0]) == (1, 2)
        assert g.friction[0] == pytest.approx(0.7)
        assert g.bodyid[0] == 0


@pytest.mark.parametrize("scene", sorted(PAPER_SCENES))
def test_build_scene_compiles(scene: str) -> None:
    m = build_scene(paper_terrain(scene), build_robot(), cone="elliptic").compile()
    assert (m.nq, m.nv, m.nu) == (19, 18, 12)
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    cam = m.camera("tracking")
    assert cam.mode[0] == mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM
    assert cam.bodyid[0] == m.body("trunk").id
    assert m.nlight >= 1
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("sit").id)
    for _ in range(10):
        mujoco.mj_step(m, d)
    assert np.all(np.isfinite(d.qpos))


def test_robot_touches_terrain_not_itself() -> None:
    m = build_scene(paper_terrain("big_box"), build_robot()).compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("sit").id)
    mujoco.mj_forward(m, d)
    assert d.ncon > 0
    floor = m.geom("floor").id
    assert all(floor in (c.geom[0], c.geom[1]) for c in d.contact)


def test_unknown_scene() -> None:
    with pytest.raises(ValueError, match=r"unknown scene 'hills'.*'big_box', 'flat', 'stairs'"):
        build_scene(paper_terrain("hills"), build_robot())


def _sit_to_stand_qpos(m: mujoco.MjModel, steps: int = 150) -> np.ndarray:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("sit").id)
    start, goal = d.qpos[7:].copy(), np.tile([0.0, 0.884, -1.769], 4)
    for i in range(steps):
        alpha = min(1.0, i / 100)
        d.ctrl[:] = (1 - alpha) * start + alpha * goal
        mujoco.mj_step(m, d)
    return d.qpos.copy()


@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
def test_override_modes_agree(cone: str) -> None:
    """Baked per-geom override values reproduce the mjENBL_OVERRIDE flag exactly."""
    flag = build_scene(paper_terrain("stairs"), build_robot(), cone=cone, contact_override=True, override_mode="flag").compile()
    geoms = build_scene(paper_terrain("stairs"), build_robot(), cone=cone, contact_override=True, override_mode="geoms").compile()
    assert not geoms.opt.enableflags & mujoco.mjtEnableBit.mjENBL_OVERRIDE
    np.testing.assert_allclose(geoms.geom_margin, 0.0)
    np.testing.assert_allclose(geoms.geom_friction[:, 0], 1.0)
    np.testing.assert_allclose(_sit_to_stand_qpos(flag), _sit_to_stand_qpos(geoms), atol=1e-10)


def test_bad_override_mode() -> None:
    with pytest.raises(ValueError, match=r"override_mode='both'.*'flag', 'geoms'"):
        build_scene(paper_terrain("flat"), build_robot(), override_mode="both")


@pytest.mark.parametrize("scene", sorted(PAPER_SCENES))
def test_mujoco_warp_accepts_model(scene: str) -> None:
    """put_model (CPU device, no kernels run) accepts every scene, override baked into geoms."""
    wp = pytest.importorskip("warp")
    mjw = pytest.importorskip("mujoco_warp")
    wp.config.quiet = True
    m = build_scene(paper_terrain(scene), build_robot(), cone="elliptic", contact_override=True, override_mode="geoms").compile()
    with wp.ScopedDevice("cpu"):
        mjw.put_model(m)
