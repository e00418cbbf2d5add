"""The locomotion cost on hand-made states with known answers."""

import math

import numpy as np
import pytest
import torch

from mppi_torch.config import CostWeightsConfig
from mppi_torch.tasks.cost import LocomotionCost, quat_rotate_inverse
from mppi_torch.tasks.tracker import heading_quaternion, tilt_cosine


def zero_weights(**overrides):
    w = CostWeightsConfig(
        position_l1=[0.0] * 3, orientation=0.0, joint_position=0.0, base_linear_velocity=[0.0] * 3,
        base_angular_velocity=[0.0] * 3, joint_velocity=0.0, torque=0.0,
    )
    for k, v in overrides.items():
        setattr(w, k, v)
    return w


def upright_state(B=1, N=1, T=1):
    qpos = torch.zeros(B, N, T, 19, dtype=torch.float64)
    qpos[..., 3] = 1.0
    return qpos, torch.zeros(B, N, T, 18, dtype=torch.float64), torch.zeros(B, N, T, 12, dtype=torch.float64)


def test_position_term_is_weighted_l1():
    cost = LocomotionCost(zero_weights(position_l1=[1.0, 2.0, 3.0]), 1, 1)
    cost.goal_pos[:] = torch.tensor([1.0, 1.0, 1.0])
    qpos, qvel, ctrl = upright_state()
    qpos[..., :3] = torch.tensor([0.0, 3.0, 1.5])
    assert cost(qpos, qvel, ctrl, slice(None)).item() == pytest.approx(1 * 1 + 2 * 2 + 3 * 0.5)


def test_orientation_term():
    cost = LocomotionCost(zero_weights(orientation=10.0), 1, 1)
    qpos, qvel, ctrl = upright_state()
    angle = 0.4
    qpos[..., 3:7] = torch.tensor([math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)], dtype=torch.float64)
    expected = 10.0 * (1 - math.cos(angle / 2)) ** 2
    assert cost(qpos, qvel, ctrl, slice(None)).item() == pytest.approx(expected)
    # the sign of the quaternion does not matter
    qpos[..., 3:7] *= -1
    assert cost(qpos, qvel, ctrl, slice(None)).item() == pytest.approx(expected)


def test_joint_terms_follow_the_reference_per_step():
    cost = LocomotionCost(zero_weights(joint_position=2.0, joint_velocity=0.5), 1, 3)
    cost.joint_ref[0, :, :12] = torch.arange(3.0, dtype=torch.float64)[:, None]  # q_ref = step index
    cost.joint_ref[0, :, 12:] = 1.0
    qpos, qvel, ctrl = upright_state(T=3)
    per_step = cost(qpos, qvel, ctrl, slice(None))[0, 0]
    expected = [2.0 * 12 * t**2 + 0.5 * 12 for t in range(3)]
    torch.testing.assert_close(per_step, torch.tensor(expected, dtype=torch.float64))
    # a single step of the horizon, as the GPU loop evaluates it
    one = cost(qpos[:, :, 2:3], qvel[:, :, 2:3], ctrl[:, :, 2:3], slice(2, 3))
    assert one.item() == pytest.approx(expected[2])


def test_base_velocity_is_measured_in_the_body_frame():
    cost = LocomotionCost(zero_weights(base_linear_velocity=[1.0, 10.0, 0.0]), 1, 1)
    cost.base_vel_ref[0, 0] = 0.2
    qpos, qvel, ctrl = upright_state()
    yaw = math.pi / 2  # facing +y
    qpos[..., 3:7] = torch.tensor([math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)], dtype=torch.float64)
    qvel[..., :3] = torch.tensor([0.0, 0.2, 0.0])  # moving forward in the body frame
    assert cost(qpos, qvel, ctrl, slice(None)).item() == pytest.approx(0.0, abs=1e-12)
    qvel[..., :3] = torch.tensor([0.2, 0.0, 0.0])  # moving to the robot's right
    assert cost(qpos, qvel, ctrl, slice(None)).item() == pytest.approx(1.0 * 0.2**2 + 10.0 * 0.2**2)


def test_torque_term_is_pd_effort():
    cost = LocomotionCost(zero_weights(torque=0.01), 1, 1)
    qpos, qvel, ctrl = upright_state()
    ctrl[:] = 0.1
    qvel[..., 6:] = 1.0
    tau = 50.0 * 0.1 - 3.0 * 1.0
    assert cost(qpos, qvel, ctrl, slice(None)).item() == pytest.approx(0.01 * 12 * tau**2)


def test_quat_rotate_inverse_matches_rotation_matrix():
    rng = np.random.default_rng(0)
    q = rng.standard_normal((5, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    v = rng.standard_normal((5, 3))
    import mujoco

    for i in range(5):
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, q[i])
        expected = mat.reshape(3, 3).T @ v[i]
        got = quat_rotate_inverse(torch.tensor(q[i]), torch.tensor(v[i])).numpy()
        np.testing.assert_allclose(got, expected, atol=1e-12)


def test_heading_quaternion_points_body_x_at_the_goal():
    import mujoco

    direction = np.array([[1.0, 1.0, 0.0], [1.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])
    quats = heading_quaternion(direction, with_pitch=True)
    for q, d in zip(quats, direction):
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, q)
        np.testing.assert_allclose(mat.reshape(3, 3)[:, 0], d / np.linalg.norm(d), atol=1e-12)
    flat = heading_quaternion(direction[1:2], with_pitch=False)
    np.testing.assert_allclose(flat, [[1.0, 0.0, 0.0, 0.0]], atol=1e-12)
    assert tilt_cosine(np.array([[1.0, 0, 0, 0]]))[0] == 1.0
    assert tilt_cosine(np.array([[0.0, 1.0, 0, 0]]))[0] == -1.0
