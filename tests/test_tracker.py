"""Waypoint progression, waits, success and fall detection on hand-made trunk positions."""

import numpy as np

from mppi_torch.config import TaskConfig, WaypointConfig
from mppi_torch.tasks.tracker import WaypointTracker


def make_task(waits=(0, 0), tilt=60.0):
    return TaskConfig(
        name="toy",
        waypoints=[
            WaypointConfig(position=[0.0, 0.0, 0.27], gait="in_place", wait_steps=waits[0]),
            WaypointConfig(position=[1.0, 0.0, 0.27], cmd_vel=[0.2, 0.0], gait="walk_fast", wait_steps=waits[1]),
        ],
        fall_tilt_deg=tilt,
    )


def qpos_at(x, z=0.27, quat=(1.0, 0.0, 0.0, 0.0)):
    q = np.zeros((1, 19))
    q[0, :3] = (x, 0.0, z)
    q[0, 3:7] = quat
    return q


ACTIVE = np.array([True])


def test_waits_then_advances_then_succeeds():
    tracker = WaypointTracker(make_task(waits=(2, 1)), 1)
    for step in range(2):  # counting the wait
        tracker.after_step(qpos_at(0.0), step, ACTIVE)
        assert tracker.goal_index[0] == 0 and tracker.waiting[0]
    tracker.after_step(qpos_at(0.0), 2, ACTIVE)  # wait elapsed: next goal
    assert tracker.goal_index[0] == 1 and not tracker.waiting[0]
    tracker.after_step(qpos_at(0.5), 3, ACTIVE)  # far from goal 1: nothing happens
    assert tracker.goal_index[0] == 1 and not tracker.success[0]
    tracker.after_step(qpos_at(0.9), 4, ACTIVE)
    assert not tracker.success[0]
    tracker.after_step(qpos_at(0.9), 5, ACTIVE)
    assert tracker.success[0] and tracker.success_step[0] == 6


def test_references_follow_the_current_waypoint_and_gait():
    tracker = WaypointTracker(make_task(), 1)
    refs = tracker.references(qpos_at(0.0, z=0.08), horizon=40)
    assert refs["joint_ref"].shape == (1, 40, 24)
    np.testing.assert_allclose(refs["goal_pos"], [[0.0, 0.0, 0.27]])
    np.testing.assert_allclose(refs["base_vel_ref"][0, :2], [0.0, 0.0])
    tracker.after_step(qpos_at(0.0), 0, ACTIVE)
    refs = tracker.references(qpos_at(0.0), horizon=40)
    np.testing.assert_allclose(refs["goal_pos"], [[1.0, 0.0, 0.27]])
    np.testing.assert_allclose(refs["base_vel_ref"][0, :2], [0.2, 0.0])
    np.testing.assert_allclose(refs["sigma"][0, :3], [0.06, 0.1, 0.1])
    np.testing.assert_allclose(refs["quat_ref"], [[1.0, 0.0, 0.0, 0.0]], atol=1e-12)  # goal straight ahead, same height


def test_gait_phase_advances_only_for_the_gait_in_use():
    tracker = WaypointTracker(make_task(), 1)
    first = tracker.references(qpos_at(0.0), 5)["joint_ref"]
    tracker.advance_phase(ACTIVE)
    second = tracker.references(qpos_at(0.0), 5)["joint_ref"]
    np.testing.assert_allclose(second[0, :-1], first[0, 1:])
    assert tracker.phase.sum() == 1


def test_fall_is_detected_from_tilt():
    tracker = WaypointTracker(make_task(tilt=60.0), 1)
    angle = np.radians(50)
    tracker.after_step(qpos_at(0.5, quat=(np.cos(angle / 2), np.sin(angle / 2), 0, 0)), 0, ACTIVE)
    assert not tracker.fallen[0]
    angle = np.radians(70)
    tracker.after_step(qpos_at(0.5, quat=(np.cos(angle / 2), np.sin(angle / 2), 0, 0)), 1, ACTIVE)
    assert tracker.fallen[0]


def test_nonfinite_state_counts_as_fallen_not_crash():
    tracker = WaypointTracker(make_task(), 1)
    q = qpos_at(0.0)
    q[0, 2] = np.nan
    tracker.after_step(q, 0, ACTIVE)
    assert tracker.fallen[0] and not tracker.success[0]


def test_gait_references_are_sampled_at_the_control_period():
    """One table row per control step: a 20 ms control period steps through the gait twice as fast per row."""
    from dataclasses import replace

    fine = WaypointTracker(make_task(), 1)
    coarse = WaypointTracker(replace(make_task(), control_period=0.02), 1)
    walk = fine.gait_names.index("walk_fast")
    assert fine.gaits[walk].period_steps == 50 and coarse.gaits[walk].period_steps == 25
    np.testing.assert_allclose(coarse.gaits[walk].table[:, :12], fine.gaits[walk].table[::2, :12], atol=1e-12)


def test_a_coarser_planner_reads_every_stride_th_gait_row():
    """A 20 ms planner at a 10 ms control period: its H steps read the gait 2 control steps apart."""
    tracker = WaypointTracker(make_task(), 1)
    gait = tracker.gaits[int(tracker.current_gait[0])]
    refs = tracker.references(qpos_at(0.0), 10, stride=2)["joint_ref"][0]
    phase = int(tracker.phase[0, tracker.current_gait[0]])
    np.testing.assert_array_equal(refs, gait.window(phase, 20)[::2])