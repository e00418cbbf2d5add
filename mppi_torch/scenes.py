"""Terrain and full scenes (terrain + a robot) as ``mujoco.MjSpec``.

All terrain geoms are static world geoms with ``contype=1, conaffinity=2`` so
they collide with the robot (``contype=2, conaffinity=1``, see
:mod:`mppi_torch.robots.physics`) but never with each other.

A task's terrain is config (``task.terrain``, :class:`mppi_torch.config.TerrainConfig`): a kind of
``TERRAIN_KINDS`` and its parameters. Each kind is one builder function registered with
:func:`terrain_kind`; the paper's tasks use "flat", "stairs" and "box" with the numbers in
``conf/task/*.yaml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import mujoco
import numpy as np

from mppi_torch.paths import CONF_DIR
from mppi_torch.robots.physics import TRUNK, finish_scene

TERRAIN_CONTYPE = 1
TERRAIN_CONAFFINITY = 2


def terrain_geom(spec: mujoco.MjSpec, friction: float, **attrs) -> mujoco.MjsGeom:
    """Add a static world geom ``attrs`` with the terrain's contact masks and sliding ``friction``."""
    if not friction >= 0:
        raise ValueError(f"friction={friction!r} must be >= 0")
    geom = spec.worldbody.add_geom(**attrs)
    geom.contype = TERRAIN_CONTYPE
    geom.conaffinity = TERRAIN_CONAFFINITY
    geom.friction = [friction, 0.005, 0.0001]
    return geom


def add_flat_ground(spec: mujoco.MjSpec, friction: float = 1.0) -> mujoco.MjsGeom:
    """Add an infinite plane "floor" at z = 0 (size 0 renders as infinite)."""
    return terrain_geom(
        spec, friction, name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.0, 0.0, 0.05], rgba=[0.5, 0.55, 0.6, 1.0],
    )


# Rounding to 1e-12 m makes 1.1 + 9 * 0.2 exactly 2.9, so edges land on the stated numbers.
_DECIMALS = 12


def _riser_xs(first_riser_x: float, tread_depth: float, num_risers: int) -> np.ndarray:
    """(num_risers,) x of each riser face."""
    return np.round(first_riser_x + tread_depth * np.arange(num_risers), _DECIMALS)


STAIRS_TASK = CONF_DIR / "task" / "stairs.yaml"  # the paper's staircase: its numbers stand there alone


def paper_stairs() -> dict[str, Any]:
    """The stairs task's staircase (``terrain`` of conf/task/stairs.yaml, kind aside): the defaults of
    `add_stairs` and `stairs_height_at`, so the numbers stand in the task file only."""
    from omegaconf import OmegaConf

    terrain = OmegaConf.to_container(OmegaConf.load(STAIRS_TASK).terrain)
    return {name: terrain[name] for name in STAIRS_FIELDS}


def _stairs_args(given: dict[str, Any]) -> dict[str, Any]:
    """``given`` staircase parameters with those left None taken from `paper_stairs`."""
    missing = [name for name, value in given.items() if value is None]
    defaults = paper_stairs() if missing else {}
    return {name: defaults[name] if value is None else value for name, value in given.items()}


@dataclass(frozen=True)
class StairsGeometry:
    """Staircase along +x, centred on y = 0.

    Step i (0-based) spans x in ``[x_starts[i], x_ends[i])`` with top
    ``(i + 1) * riser_height``; the last step is the landing ending at ``landing_end_x``.
    """

    num_risers: int
    riser_height: float
    tread_depth: float
    width: float
    first_riser_x: float
    landing_end_x: float

    @property
    def x_starts(self) -> np.ndarray:
        """(num_risers,) x of each riser face."""
        return _riser_xs(self.first_riser_x, self.tread_depth, self.num_risers)

    @property
    def x_ends(self) -> np.ndarray:
        """(num_risers,) x where each step's top ends."""
        return np.append(self.x_starts[1:], self.landing_end_x)

    @property
    def tops(self) -> np.ndarray:
        """(num_risers,) top height of each step (m)."""
        return np.round(self.riser_height * np.arange(1, self.num_risers + 1), _DECIMALS)

    def height_at(self, x: np.ndarray | float) -> np.ndarray:
        """Terrain top height (m) at x (any shape); 0 off the stairs (ignores y)."""
        return stairs_height_at(
            x, num_risers=self.num_risers, riser_height=self.riser_height,
            tread_depth=self.tread_depth, first_riser_x=self.first_riser_x,
            landing_end_x=self.landing_end_x,
        )


def _validate_stairs(num_risers: int, riser_height: float, tread_depth: float,
                     first_riser_x: float, landing_end_x: float, width: float = 1.0) -> None:
    if not (isinstance(num_risers, (int, np.integer)) and num_risers >= 1):
        raise ValueError(f"num_risers={num_risers!r} must be an integer >= 1")
    for name, val in (("riser_height", riser_height), ("tread_depth", tread_depth), ("width", width)):
        if not val > 0:
            raise ValueError(f"{name}={val!r} must be > 0")
    last_start = first_riser_x + (num_risers - 1) * tread_depth
    if not landing_end_x > last_start:
        raise ValueError(
            f"landing_end_x={landing_end_x!r} must exceed the last riser's x={last_start!r}"
        )


def stairs_height_at(
    x: np.ndarray | float,
    *,
    num_risers: int | None = None,
    riser_height: float | None = None,
    tread_depth: float | None = None,
    width: float | None = None,
    first_riser_x: float | None = None,
    landing_end_x: float | None = None,
) -> np.ndarray:
    """Top height of the staircase from :func:`add_stairs` at x (any shape), 0 off it.

    A point exactly on a riser face counts as on the upper step. ``width`` is
    accepted so callers can pass the same keyword set as :func:`add_stairs`.
    A parameter left None is the stairs task's (`paper_stairs`).
    """
    args = _stairs_args(dict(num_risers=num_risers, riser_height=riser_height, tread_depth=tread_depth, width=width,
                             first_riser_x=first_riser_x, landing_end_x=landing_end_x))
    num_risers, riser_height, tread_depth, width, first_riser_x, landing_end_x = (
        args[k] for k in ("num_risers", "riser_height", "tread_depth", "width", "first_riser_x", "landing_end_x"))
    _validate_stairs(num_risers, riser_height, tread_depth, first_riser_x, landing_end_x, width)
    x = np.asarray(x, dtype=np.float64)
    # Same riser positions as the geoms, so the lookup agrees with the model at edges.
    starts = _riser_xs(first_riser_x, tread_depth, num_risers)
    step = np.searchsorted(starts, x, side="right")  # 1-based index of the step under x
    on = (step >= 1) & (x < landing_end_x)
    return np.where(on, np.round(step * riser_height, _DECIMALS), 0.0)


def add_stairs(
    spec: mujoco.MjSpec,
    *,
    num_risers: int | None = None,
    riser_height: float | None = None,
    tread_depth: float | None = None,
    width: float | None = None,
    first_riser_x: float | None = None,
    landing_end_x: float | None = None,
    friction: float = 1.0,
) -> StairsGeometry:
    """Add solid step boxes "stair_0".."stair_{n-1}" (the last is the landing).

    Each box rests on z = 0, so there are no gaps under treads to snag a foot.
    A parameter left None is the stairs task's (`paper_stairs`, conf/task/stairs.yaml).
    """
    args = _stairs_args(dict(num_risers=num_risers, riser_height=riser_height, tread_depth=tread_depth, width=width,
                             first_riser_x=first_riser_x, landing_end_x=landing_end_x))
    num_risers, riser_height, tread_depth, width, first_riser_x, landing_end_x = (
        args[k] for k in ("num_risers", "riser_height", "tread_depth", "width", "first_riser_x", "landing_end_x"))
    _validate_stairs(num_risers, riser_height, tread_depth, first_riser_x, landing_end_x, width)
    geo = StairsGeometry(num_risers, riser_height, tread_depth, width, first_riser_x, landing_end_x)
    for i, (x0, x1, top) in enumerate(zip(geo.x_starts, geo.x_ends, geo.tops)):
        terrain_geom(
            spec, friction, name=f"stair_{i}", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[(x1 - x0) / 2, width / 2, top / 2],
            pos=[(x0 + x1) / 2, 0.0, top / 2],
            rgba=[0.6, 0.5, 0.4, 1.0],
        )
    return geo


def _validate_box(center: Sequence[float], size: Sequence[float]) -> None:
    if len(center) != 2:
        raise ValueError(f"center={center!r} must be (x, y)")
    if len(size) != 3 or not all(v > 0 for v in size):
        raise ValueError(f"size={size!r} must be 3 positive full extents (x, y, z)")


def add_big_box(
    spec: mujoco.MjSpec,
    *,
    center: Sequence[float] = (1.0, 0.0),
    size: Sequence[float] = (0.8, 0.8, 0.35),
    friction: float = 1.0,
) -> mujoco.MjsGeom:
    """Add a static box "big_box" of full extents ``size`` resting on z = 0 at (x, y) ``center``."""
    _validate_box(center, size)
    half = [v / 2 for v in size]
    return terrain_geom(
        spec, friction, name="big_box", type=mujoco.mjtGeom.mjGEOM_BOX,
        size=half, pos=[center[0], center[1], half[2]], rgba=[0.6, 0.5, 0.4, 1.0],
    )


# --- terrain kinds: one registered builder function each --------------------------------------

TerrainBuilder = Callable[[mujoco.MjSpec, Any, float], None]

# the typed parameter fields of config.TerrainConfig (kind and name aside); a kind reads some of them
TERRAIN_FIELDS = ("riser_height", "tread_depth", "num_risers", "first_riser_x", "landing_end_x", "width",
                  "center", "size", "params")


@dataclass(frozen=True)
class TerrainKind:
    """A registered terrain kind: its builder, the TerrainConfig fields it reads, its value check."""

    name: str
    build: TerrainBuilder
    fields: tuple[str, ...]
    check: Callable[[Any], None] | None = None


# kind -> TerrainKind; the one list of kinds (config validation and the error messages read it)
TERRAIN_KINDS: dict[str, TerrainKind] = {}


def terrain_kind(
    name: str, *, fields: Sequence[str] = ("params",), check: Callable[[Any], None] | None = None
) -> Callable[[TerrainBuilder], TerrainBuilder]:
    """Register ``fn(spec, terrain, friction)`` as the builder of terrain kind ``name``.

    The builder adds the kind's geoms to ``spec`` (through :func:`terrain_geom`, which sets the
    contact masks and ``friction``); ``terrain`` is the task's ``task.terrain``
    (:class:`mppi_torch.config.TerrainConfig`). ``fields`` names the TerrainConfig fields the kind
    reads: each typed one is then required in a task, and a field of another kind is an error
    naming it. A new kind's parameters go in the open ``params`` mapping (the default ``fields``)::

        @terrain_kind("ramp")
        def add_ramp(spec, terrain, friction):
            terrain_geom(spec, friction, name="ramp", type=mujoco.mjtGeom.mjGEOM_BOX, ...)  # terrain.params["slope"]

    and a task YAML then reads ``terrain: {kind: ramp, params: {slope: 0.2}}``. ``check(terrain)``,
    if given, raises ValueError starting with the bad field's name (``"slope=-1 must be > 0"``);
    validate_run_config reports it as ``task.terrain.<message>``. The module that registers the
    kind must be imported before the run's config is validated.
    """
    unknown = sorted(set(fields) - set(TERRAIN_FIELDS))
    if unknown:
        raise ValueError(f"terrain kind {name!r}: unknown fields {unknown}; TerrainConfig has {list(TERRAIN_FIELDS)}")

    def register(fn: TerrainBuilder) -> TerrainBuilder:
        if name in TERRAIN_KINDS:
            raise ValueError(f"terrain kind {name!r} is already registered (by {TERRAIN_KINDS[name].build.__qualname__})")
        TERRAIN_KINDS[name] = TerrainKind(name, fn, tuple(fields), check)
        return fn

    return register


def registered_kind(kind: str) -> TerrainKind:
    """The registered kind ``kind``; ``"their_pkg.terrains.ramp"`` first imports ``their_pkg.terrains``
    (whose ``@terrain_kind("ramp")`` registers it), so a task YAML can name a kind from another
    package. ValueError naming the kinds there are."""
    import importlib

    module, dot, name = str(kind).rpartition(".")
    if dot:  # its module first, whatever is registered already (an import is done once)
        try:
            importlib.import_module(module)
        except ImportError as err:
            raise ValueError(f"kind={kind!r}: its module {module!r} cannot be imported ({err})") from None
    registered = TERRAIN_KINDS.get(name if dot else kind)
    if registered is None:
        raise ValueError(f"kind={kind!r}; valid: {sorted(TERRAIN_KINDS)} (or module.kind for a kind another package registers)")
    return registered


def _is_set(terrain: Any, field_name: str) -> bool:
    value = getattr(terrain, field_name, None)
    return bool(value) if field_name == "params" else value is not None


def check_terrain(terrain: Any) -> None:
    """Raise ValueError, starting with the bad field's name, unless ``terrain`` is a registered kind
    with all of that kind's typed parameters set, none of another kind's, and values in range."""
    kind = getattr(terrain, "kind", None)
    spec = registered_kind(kind)
    for name in TERRAIN_FIELDS:
        if name not in spec.fields and _is_set(terrain, name):
            owners = [k for k, s in TERRAIN_KINDS.items() if name in s.fields]
            raise ValueError(
                f"{name}={getattr(terrain, name)!r} is not a parameter of kind {kind!r} (it is one of {owners}); "
                f"kind {kind!r} takes {list(spec.fields)}"
            )
    missing = [n for n in spec.fields if n != "params" and getattr(terrain, n, None) is None]
    if missing:
        raise ValueError(f"{missing[0]} is missing: kind {kind!r} needs {[n for n in spec.fields if n != 'params']}")
    if spec.check is not None:
        spec.check(terrain)


STAIRS_FIELDS = ("riser_height", "tread_depth", "num_risers", "first_riser_x", "landing_end_x", "width")


def _check_stairs(t: Any) -> None:
    _validate_stairs(t.num_risers, t.riser_height, t.tread_depth, t.first_riser_x, t.landing_end_x, t.width)


def _check_box(t: Any) -> None:
    _validate_box(list(t.center), list(t.size))


@terrain_kind("flat", fields=())
def _no_terrain(spec: mujoco.MjSpec, terrain: Any, friction: float) -> None:
    """Flat scene: the ground plane alone."""


@terrain_kind("stairs", fields=STAIRS_FIELDS, check=_check_stairs)
def _stairs_from_config(spec: mujoco.MjSpec, terrain: Any, friction: float) -> None:
    add_stairs(spec, friction=friction, **{name: getattr(terrain, name) for name in STAIRS_FIELDS})


@terrain_kind("box", fields=("center", "size"), check=_check_box)
def _box_from_config(spec: mujoco.MjSpec, terrain: Any, friction: float) -> None:
    add_big_box(spec, center=list(terrain.center), size=list(terrain.size), friction=friction)


def _add_viewing(spec: mujoco.MjSpec) -> None:
    """Light plus a side-on camera "tracking" that follows the trunk's subtree COM."""
    spec.worldbody.add_light(
        name="sun", pos=[0.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, diffuse=[0.8, 0.8, 0.8],
    )
    # Camera looks along its -z axis; build the frame from x = +x_world and a
    # y axis tilted up so the view points toward +y and slightly down.
    xaxis = np.array([1.0, 0.0, 0.0])
    yaxis = np.array([0.0, 0.3, 1.0]) / np.linalg.norm([0.0, 0.3, 1.0])
    zaxis = np.cross(xaxis, yaxis)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.stack([xaxis, yaxis, zaxis], axis=1).ravel())
    spec.body(TRUNK).add_camera(
        name="tracking", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        pos=[0.0, -2.0, 0.6], quat=quat.tolist(),
    )


def build_scene(terrain: Any, robot: Any, *, terrain_friction: float = 1.0, **physics: Any) -> mujoco.MjSpec:
    """The robot + flat ground + the terrain (+ light and "tracking" camera), named ``<robot>_<terrain name>``.

    Args:
        terrain: a :class:`mppi_torch.config.TerrainConfig` (``task.terrain``; a paper task's by
            name: ``config.paper_terrain("stairs")``).
        robot: a :class:`mppi_torch.robots.Robot` (``config.build_robot()``: the default robot's).
        terrain_friction: sliding friction of all terrain geoms.
        **physics: the scene's physics options (:func:`mppi_torch.robots.physics.finish_scene`:
            cone, impratio, timestep, contact override, collisions; kp, kv default to the robot's).

    Raises:
        ValueError: unknown terrain kind, or a terrain parameter or option out of range.
    """
    check_terrain(terrain)
    spec = robot.new_spec()
    spec.modelname = f"{robot.name}_{terrain.name or terrain.kind}"
    add_flat_ground(spec, friction=terrain_friction)
    registered_kind(terrain.kind).build(spec, terrain, terrain_friction)
    # after the terrain: a contact override baked into the geoms covers the terrain's too
    finish_scene(spec, **{"kp": robot.kp, "kv": robot.kv, **physics})
    _add_viewing(spec)
    return spec
