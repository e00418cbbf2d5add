"""Offscreen RGB frames of a model from one of its cameras, with the ground grid and goal
markers drawn into the scene, and the frames of a replayed qpos trace."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Iterator, Sequence

import numpy as np

from .gl import gl_context_class

if TYPE_CHECKING:
    import mujoco


def _camera_of(model: "mujoco.MjModel", camera: str | int) -> "mujoco.MjvCamera":
    """A fixed MjvCamera for a model camera given by name or id (ValueError listing the names)."""
    import mujoco

    names = [model.camera(i).name for i in range(model.ncam)]
    cam_id = camera if isinstance(camera, int) else (names.index(camera) if camera in names else -1)
    if not 0 <= cam_id < model.ncam:
        raise ValueError(f"unknown camera {camera!r}; the model has {names}")
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
    cam.fixedcamid = cam_id
    return cam


def _add_geom(scene: "mujoco.MjvScene", kind: int, size: Sequence[float], pos: Sequence[float], rgba: Sequence[float]) -> None:
    """Append one decoration geom to the scene (dropped when the scene is full)."""
    import mujoco

    if scene.ngeom >= scene.maxgeom:
        return
    mujoco.mjv_initGeom(
        scene.geoms[scene.ngeom], kind, np.asarray(size, dtype=np.float64), np.asarray(pos, dtype=np.float64),
        np.eye(3).ravel(), np.asarray(rgba, dtype=np.float32),
    )
    scene.ngeom += 1


def _add_ground_grid(scene: "mujoco.MjvScene", centre_xy: np.ndarray, spacing: float = 0.5, extent: float = 4.0) -> None:
    """Thin lines on z = 0 around the robot: the flat floor is one colour, so without them a
    tracking camera would show no forward motion."""
    import mujoco

    box = mujoco.mjtGeom.mjGEOM_BOX
    rgba = (0.35, 0.38, 0.42, 1.0)
    cx, cy = (np.round(centre_xy / spacing) * spacing).tolist()
    offsets = np.arange(-extent, extent + 1e-9, spacing)
    for d in offsets:
        _add_geom(scene, box, (0.004, extent, 0.0005), (cx + d, cy, 0.0005), rgba)
        _add_geom(scene, box, (extent, 0.004, 0.0005), (cx, cy + d, 0.0005), rgba)


def _add_goals(scene: "mujoco.MjvScene", goals: np.ndarray) -> None:
    """A translucent green sphere at each waypoint position, goals (W, 3)."""
    import mujoco

    for goal in goals:
        _add_geom(scene, mujoco.mjtGeom.mjGEOM_SPHERE, (0.04, 0.04, 0.04), goal, (0.1, 0.8, 0.2, 0.5))


class FrameRenderer:
    """Offscreen RGB frames of a model from one of its cameras (a context manager).

    Grows the model's offscreen buffer (``model.vis.global_.offwidth/offheight``) to the frame
    size, so pass a model this renderer may modify. Shadows are off by default: on a software
    GL (llvmpipe) they cost ~20x the rest of a frame.
    """

    def __init__(
        self, model: "mujoco.MjModel", width: int = 640, height: int = 480, camera: str | int = "tracking",
        *, shadows: bool = False, goals: np.ndarray | None = None, grid: bool = True,
    ) -> None:
        import mujoco

        from ..robots.physics import TRUNK

        if int(width) != width or int(height) != height or width < 1 or height < 1:
            raise ValueError(f"frame size must be positive integers, got width={width!r} height={height!r}")
        self.model, self.width, self.height = model, int(width), int(height)
        self.camera = _camera_of(model, camera)
        self.goals = np.zeros((0, 3)) if goals is None else np.asarray(goals, dtype=np.float64).reshape(-1, 3)
        self.grid = grid
        self._trunk = model.body(TRUNK).id  # the grid follows it
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        _, context_cls = gl_context_class()
        self._gl = context_cls(self.width, self.height)
        self._gl.make_current()
        self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._scene = mujoco.MjvScene(model, maxgeom=10_000)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(shadows)
        self._option = mujoco.MjvOption()
        self._viewport = mujoco.MjrRect(0, 0, self.width, self.height)

    def render(self, data: "mujoco.MjData") -> np.ndarray:
        """The camera's view of `data` (already forwarded) as (height, width, 3) uint8, top row first."""
        import mujoco

        self._gl.make_current()
        mujoco.mjv_updateScene(self.model, data, self._option, None, self.camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        if self.grid:
            _add_ground_grid(self._scene, data.xpos[self._trunk, :2])
        _add_goals(self._scene, self.goals)
        mujoco.mjr_render(self._viewport, self._scene, self._context)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, self._viewport, self._context)
        return np.flipud(rgb)  # OpenGL reads bottom row first

    def close(self) -> None:
        if self._gl is not None:
            self._context.free()
            self._gl.free()
            self._gl = None

    def __enter__(self) -> "FrameRenderer":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def replay_frames(renderer: FrameRenderer, qpos: np.ndarray, stride: int = 1) -> Iterator[np.ndarray]:
    """Frames of every stride-th row of qpos (T, nq), each set with mj_forward; non-finite rows
    (a diverged step) are skipped."""
    import mujoco

    if int(stride) != stride or stride < 1:
        raise ValueError(f"stride must be an integer >= 1, got {stride!r}")
    data = mujoco.MjData(renderer.model)
    for q in qpos[:: int(stride)]:
        if not np.all(np.isfinite(q)):
            continue
        data.qpos[:] = q
        mujoco.mj_forward(renderer.model, data)
        yield renderer.render(data)
