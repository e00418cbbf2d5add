"""Compile the planning model and the plant model of a task from config."""

from __future__ import annotations

import mujoco

from ..config import ModelConfig
from ..scenes import build_scene


def build_model(scene: str, model: ModelConfig) -> mujoco.MjModel:
    """The Go1 in `scene` with the physics options of `model` (cone, gains, override, ...)."""
    spec = build_scene(
        scene,
        kp=model.kp,
        kv=model.kv,
        cone=model.cone,
        impratio=model.impratio,
        timestep=model.timestep,
        contact_override=model.contact_override,
        override_solref=tuple(model.override_solref),
        terrain_friction=model.terrain_friction,
    )
    return spec.compile()
