"""The locomotion running cost, in torch, vectorised over (B, N, T).

One cost for every task (weights differ per task, as config). Terms, per step, following the
reference study's cost:
- orientation: w * (1 - |<q, q_ref>|)^2
- joint positions / velocities against the gait reference: w * |q - q_ref|^2, w * |qd - qd_ref|^2
- base linear velocity in the body frame against (vx, vy, 0), angular velocity against 0
- L1 base-position error: sum_i w_i |p_i - goal_i|
- PD torque effort: w * |kp (u - q) - kd qd|^2

The reference tensors are buffers updated in place each iteration (`set_reference`) so that a
captured CUDA graph reading them stays valid.
"""

from __future__ import annotations

import torch

from .settings import CostWeightsConfig

NQ_BASE, NV_BASE, NJ = 7, 6, 12


def quat_rotate_inverse(quat: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """Rotate world vectors into the body frame: quat (..., 4) wxyz, vec (..., 3) -> (..., 3)."""
    w = quat[..., :1]
    xyz = quat[..., 1:]
    t = 2.0 * torch.cross(xyz, vec, dim=-1)
    return vec - w * t + torch.cross(xyz, t, dim=-1)


class LocomotionCost:
    """Running cost of B controllers' rollouts against per-controller references.

    Reference buffers (shapes; B controllers, H horizon):
      joint_ref (B, H, 24): joint q (12) and qdot (12) of the gait over the horizon
      goal_pos (B, 3), quat_ref (B, 4) wxyz, base_vel_ref (B, 6) body-frame lin + ang velocity
    """

    def __init__(
        self,
        weights: CostWeightsConfig,
        batch_size: int,
        horizon: int,
        device: torch.device | str = "cpu",
        dtype: torch.dtype = torch.float64,
    ) -> None:
        like = dict(device=device, dtype=dtype)
        self.w_pos = torch.tensor(list(weights.position_l1), **like)
        self.w_orient = float(weights.orientation)
        self.w_joint = float(weights.joint_position)
        self.w_vel = torch.tensor(list(weights.base_linear_velocity) + list(weights.base_angular_velocity), **like)
        self.w_joint_vel = float(weights.joint_velocity)
        self.w_torque = float(weights.torque)
        self.kp = float(weights.torque_kp)
        self.kd = float(weights.torque_kd)
        self.joint_ref = torch.zeros(batch_size, horizon, 2 * NJ, **like)
        self.goal_pos = torch.zeros(batch_size, 3, **like)
        self.quat_ref = torch.zeros(batch_size, 4, **like)
        self.quat_ref[:, 0] = 1.0
        self.base_vel_ref = torch.zeros(batch_size, 6, **like)

    def set_reference(
        self, joint_ref: torch.Tensor, goal_pos: torch.Tensor, quat_ref: torch.Tensor, base_vel_ref: torch.Tensor
    ) -> None:
        """Copy new references into the buffers (in place, shapes as in the class docstring)."""
        self.joint_ref.copy_(joint_ref)
        self.goal_pos.copy_(goal_pos)
        self.quat_ref.copy_(quat_ref)
        self.base_vel_ref.copy_(base_vel_ref)

    def __call__(self, qpos: torch.Tensor, qvel: torch.Tensor, ctrl: torch.Tensor, steps: slice) -> torch.Tensor:
        """Per-step cost (B, N, T) of states after each step.

        qpos (B, N, T, 19), qvel (B, N, T, 18), ctrl (B, N, T, 12); ``steps`` selects the T
        horizon steps of the joint reference (``slice(None)`` for the whole horizon on the CPU
        backend, ``slice(t, t + 1)`` inside the GPU's step loop).
        """
        ref = self.joint_ref[:, None, steps]  # (B, 1, T, 24)
        pos = qpos[..., :3]
        quat = qpos[..., 3:7]
        q = qpos[..., NQ_BASE:]
        qd = qvel[..., NV_BASE:]

        q_dist = 1.0 - torch.abs((quat * self.quat_ref[:, None, None]).sum(-1))
        cost = self.w_orient * q_dist.square()
        cost = cost + (torch.abs(pos - self.goal_pos[:, None, None]) * self.w_pos).sum(-1)
        cost = cost + self.w_joint * (q - ref[..., :NJ]).square().sum(-1)
        cost = cost + self.w_joint_vel * (qd - ref[..., NJ:]).square().sum(-1)
        base_vel = torch.cat([quat_rotate_inverse(quat, qvel[..., :3]), qvel[..., 3:6]], dim=-1)
        cost = cost + ((base_vel - self.base_vel_ref[:, None, None]).square() * self.w_vel).sum(-1)
        torque = self.kp * (ctrl - q) - self.kd * qd
        return cost + self.w_torque * torque.square().sum(-1)
