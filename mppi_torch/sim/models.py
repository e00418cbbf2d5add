"""Compile the planning model and the plant model of a task from config."""

from __future__ import annotations

from typing import Any

import mujoco

from ..config import ModelConfig, TerrainConfig, build_robot, paper_terrain
from ..scenes import TERRAIN_CONAFFINITY, TERRAIN_CONTYPE, build_scene


def build_model(terrain: TerrainConfig | str, model: ModelConfig, robot: Any = None) -> mujoco.MjModel:
    """The robot (a :class:`mppi_torch.robots.Robot`; None: the default robot, ``config.build_robot()``)
    on `terrain` (``task.terrain``, or a paper scene name of ``config.PAPER_SCENES``: "flat",
    "stairs", "big_box") with the physics options of `model` (cone, gains, override, ...; gains
    left None are the robot's).

    The contact override is baked into the geoms rather than set as MuJoCo's enable flag:
    the same trajectories on the CPU, and the one form MuJoCo Warp accepts, so both backends
    plan with one model.
    """
    robot = robot if robot is not None else build_robot()
    spec = build_scene(
        paper_terrain(terrain) if isinstance(terrain, str) else terrain,
        robot,
        kp=model.kp if model.kp is not None else robot.kp,
        kv=model.kv if model.kv is not None else robot.kv,
        cone=model.cone,
        impratio=model.impratio,
        timestep=model.timestep,
        contact_override=model.contact_override,
        override_mode="geoms",
        override_solref=tuple(model.override_solref),
        terrain_friction=model.terrain_friction,
        robot_collision=model.robot_collision,
        **({} if model.foot_condim is None else {"foot_condim": model.foot_condim}),
    )
    compiled = spec.compile()
    if model.solver_iterations is not None:
        compiled.opt.iterations = model.solver_iterations
    if model.ls_iterations is not None:
        compiled.opt.ls_iterations = model.ls_iterations
    if model.tolerance is not None:
        compiled.opt.tolerance = model.tolerance
    if model.terrain_condim is not None:
        compiled.geom_condim[_terrain_geoms(compiled)] = model.terrain_condim
    if model.solver is not None:
        compiled.opt.solver = getattr(mujoco.mjtSolver, f"mjSOL_{model.solver.upper()}")  # names: config.SOLVERS
    return compiled


def _terrain_geoms(model: mujoco.MjModel):
    """(ngeom,) bool: the terrain's geoms (static, with the terrain's contact masks)."""
    return (model.geom_bodyid == 0) & (model.geom_contype == TERRAIN_CONTYPE) & (model.geom_conaffinity == TERRAIN_CONAFFINITY)
