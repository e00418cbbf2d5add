"""Shared inputs of the rollout benches: the standing start, random controls around it, the cost."""

from __future__ import annotations

import mujoco
import numpy as np
import torch

from mppi_torch.config import build_robot
from mppi_torch.sim.mujoco_cpu import full_state_template
from mppi_torch.tasks.cost import LocomotionCost
from mppi_torch.tasks.tracker import WaypointTracker


def rollout_inputs(cfg, model: mujoco.MjModel, B: int, N: int, H: int, like: dict):
    """B controllers at the 'home' keyframe: qpos0 (B, nq), qvel0 (B, nv), controls (B, N, H, m) as
    numpy (home ctrl + 0.1 standard normal, seed 0), and the task cost with its first references."""
    start = full_state_template(model, "home")
    qpos0 = torch.tensor(start[1 : 1 + model.nq], **like).expand(B, -1).contiguous()
    qvel0 = torch.tensor(start[1 + model.nq : 1 + model.nq + model.nv], **like).expand(B, -1).contiguous()
    controls = model.key("home").ctrl + 0.1 * np.random.default_rng(0).standard_normal((B, N, H, model.nu))
    refs = WaypointTracker(cfg.task, B, build_robot(cfg.robot)).references(qpos0.cpu().double().numpy(), H)
    cost = LocomotionCost(cfg.task.cost, B, H, **like)
    cost.set_reference(*(torch.as_tensor(refs[k], **like) for k in ("joint_ref", "goal_pos", "quat_ref", "base_vel_ref")))
    return qpos0, qvel0, controls, cost
