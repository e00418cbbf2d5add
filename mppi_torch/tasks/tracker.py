"""Waypoint progression, references for the cost, success and fall, for B episodes at once.

The progression follows the reference study: a waypoint is "reached" on each control step the
trunk is within its threshold; after `wait_steps` further such steps the next waypoint becomes
the goal (and its gait and noise level take over); the task succeeds when the last waypoint's
wait has elapsed. The reference orientation points the trunk at the goal (yaw, and pitch when
`orientation_pitch`), and is upright when close to the goal or while waiting there.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from ..shapes import require_shape
from ..robots.settings import build_robot
from .settings import TaskConfig
from .on_robot import task_for_robot


def heading_quaternion(direction: np.ndarray, with_pitch: bool) -> np.ndarray:
    """wxyz quaternion yawing (and pitching) the body x-axis onto `direction` (B, 3) -> (B, 4)."""
    yaw = np.arctan2(direction[:, 1], direction[:, 0])
    pitch = -np.arctan2(direction[:, 2], np.hypot(direction[:, 0], direction[:, 1])) if with_pitch else 0.0 * yaw
    cy, sy, cp, sp = np.cos(yaw / 2), np.sin(yaw / 2), np.cos(pitch / 2), np.sin(pitch / 2)
    # q_yaw(z) * q_pitch(y)
    return np.stack([cy * cp, -sy * sp, cy * sp, sy * cp], axis=1)


def tilt_cosine(quat: np.ndarray) -> np.ndarray:
    """z-component of the body z-axis in the world, (B, 4) wxyz -> (B,): 1 upright, < 0 upside down."""
    return 1.0 - 2.0 * (quat[:, 1] ** 2 + quat[:, 2] ** 2)


class WaypointTracker:
    """Task state of B episodes; all arrays are numpy on the host (a few numbers per episode)."""

    def __init__(self, task: TaskConfig, batch_size: int, robot=None) -> None:
        """task as the run's config has it; robot: a `mppi_torch.robots.Robot` (None: the default
        robot), whose gaits and standing height the task's references follow (`task_for_robot`)."""
        robot = robot if robot is not None else build_robot()
        self.task = task = task_for_robot(task, robot)
        self.batch_size = batch_size
        self.positions = np.array([list(w.position) for w in task.waypoints], dtype=np.float64)
        self.cmd_vel = np.array([list(w.cmd_vel) for w in task.waypoints], dtype=np.float64)
        self.wait = np.array([int(w.wait_steps) for w in task.waypoints])
        self.threshold = np.array([float(w.threshold) for w in task.waypoints])
        self.gait_names = sorted({w.gait for w in task.waypoints})
        self.gait_of_waypoint = np.array([self.gait_names.index(w.gait) for w in task.waypoints])
        # one table row per control step: the phase counters advance once per step
        self.gaits = [robot.gait_reference(name, task.control_period) for name in self.gait_names]
        self.sigma_of_gait = np.stack([np.resize(np.asarray(task.noise_sigma[g], dtype=np.float64), robot.action_dim)
                                       for g in self.gait_names])
        self.cos_fall = math.cos(math.radians(task.fall_tilt_deg))
        self.reset()

    def reset_rows(self, rows: np.ndarray) -> None:
        """Start the episodes in ``rows`` afresh (the other rows keep their progress)."""
        fresh = WaypointTracker.__new__(WaypointTracker)
        fresh.batch_size, fresh.gait_names = len(rows), self.gait_names
        fresh.reset()
        for name in self._STATE:
            getattr(self, name)[rows] = getattr(fresh, name)

    def reset(self) -> None:
        B = self.batch_size
        self.goal_index = np.zeros(B, dtype=np.int64)
        self.elapsed = np.zeros(B, dtype=np.int64)
        self.timer_done = np.zeros(B, dtype=bool)
        self.waiting = np.zeros(B, dtype=bool)
        self.success = np.zeros(B, dtype=bool)
        self.fallen = np.zeros(B, dtype=bool)
        self.success_step = np.full(B, -1, dtype=np.int64)
        # each gait keeps its own phase counter, advanced only while it is in use
        self.phase = np.zeros((B, len(self.gait_names)), dtype=np.int64)

    # the progression arrays reset() makes: all the state an episode carries between steps
    _STATE = ("goal_index", "elapsed", "timer_done", "waiting", "success", "fallen", "success_step", "phase")

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {name: torch.from_numpy(getattr(self, name).copy()) for name in self._STATE}

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        for name in self._STATE:
            current = getattr(self, name)
            value = state[name].numpy()
            require_shape(f"tracker.{name}", value.shape, current.shape)
            setattr(self, name, value.astype(current.dtype))

    @property
    def current_gait(self) -> np.ndarray:
        return self.gait_of_waypoint[self.goal_index]

    def references(self, qpos: np.ndarray, horizon: int, stride: int = 1) -> dict[str, np.ndarray]:
        """Cost references and noise scale for the coming MPPI iteration.

        qpos: (B, 19) current plant state; stride: control steps per planning step (the gait is
        read every stride-th control step). Returns joint_ref (B, H, 24), goal_pos (B, 3),
        quat_ref (B, 4), base_vel_ref (B, 6), sigma (B, 12).
        """
        B = self.batch_size
        goal = self.positions[self.goal_index]
        direction = goal - qpos[:, :3]
        far = (np.linalg.norm(direction, axis=1) > self.task.orientation_min_distance) & ~self.waiting
        quat_ref = np.tile(np.array([1.0, 0.0, 0.0, 0.0]), (B, 1))
        if far.any():
            quat_ref[far] = heading_quaternion(direction[far], self.task.orientation_pitch)
        base_vel_ref = np.zeros((B, 6))
        base_vel_ref[:, :2] = self.cmd_vel[self.goal_index]
        gait = self.current_gait
        # each gait's rows at once (a pool's hundreds of episodes): the window rows of GaitReference.window
        joint_ref = np.empty((B, horizon, self.gaits[0].table.shape[1]))
        offsets = int(stride) * np.arange(horizon)
        for g, reference in enumerate(self.gaits):
            rows = np.nonzero(gait == g)[0]
            if rows.size:
                joint_ref[rows] = reference.table[(self.phase[rows, g][:, None] + offsets) % reference.period_steps]
        return {
            "joint_ref": joint_ref,
            "goal_pos": goal,
            "quat_ref": quat_ref,
            "base_vel_ref": base_vel_ref,
            "sigma": self.sigma_of_gait[gait],
        }

    def advance_phase(self, active: np.ndarray) -> None:
        """Roll the gait in use by one control step (active episodes only)."""
        rows = np.nonzero(active)[0]
        self.phase[rows, self.current_gait[rows]] += 1

    def after_step(self, qpos: np.ndarray, step: "int | np.ndarray", active: np.ndarray) -> None:
        """Update progression, success and fall from the plant state after control step `step` (one
        for all episodes, or (B,): each episode's own step count)."""
        step = np.broadcast_to(np.asarray(step, dtype=np.int64), (self.batch_size,))
        finite = np.all(np.isfinite(qpos), axis=1)
        self.fallen |= active & (~finite | (tilt_cosine(np.nan_to_num(qpos[:, 3:7])) < self.cos_fall))
        last = len(self.positions) - 1
        for b in np.nonzero(active & ~self.fallen & ~self.success)[0]:
            i = self.goal_index[b]
            if np.linalg.norm(self.positions[i] - qpos[b, :3]) >= self.threshold[i]:
                continue
            # the reference's timer: counts up to the wait, then reports done on the next call
            if self.elapsed[b] < self.wait[i]:
                self.elapsed[b] += 1
            else:
                self.timer_done[b] = True
            if i < last and self.timer_done[b]:
                self.goal_index[b] = i + 1
                self.elapsed[b] = 0
                self.timer_done[b] = False
                self.waiting[b] = False
            elif i == last and self.timer_done[b]:
                self.success[b] = True
                self.success_step[b] = step[b] + 1
            else:
                self.waiting[b] = True
