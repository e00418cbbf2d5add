"""A task as a run on one robot reads it: what the task leaves to the robot, filled in from it.

The same task YAML serves every robot: terrain stays in metres, and the waypoints' heights, written
for a robot standing ``task.waypoint_stand_height`` tall, follow the robot's own standing height.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import TYPE_CHECKING

from .settings import TaskConfig

if TYPE_CHECKING:
    from ..robots import Robot


def task_for_robot(task: TaskConfig, robot: "Robot") -> TaskConfig:
    """``task`` with the robot's knot noise for the gaits it leaves unset (None), the robot's initial
    nominal and start keyframe unless it sets them, and every waypoint moved up by the robot's
    standing height minus ``task.waypoint_stand_height`` (which then reads the robot's: applying
    this twice changes nothing). ``task`` itself is not changed."""
    waypoints = copy.deepcopy(task.waypoints)
    stand = task.waypoint_stand_height
    if stand is not None:
        lift = robot.stand_height - stand  # 0.0 exactly for the robot the heights are written for
        for waypoint in waypoints:
            waypoint.position = [*waypoint.position[:2], waypoint.position[2] + lift]
    sigma = {gait: list(values) for gait, values in robot.noise_sigma.items()}
    sigma.update({gait: list(values) for gait, values in task.noise_sigma.items() if values is not None})
    return dataclasses.replace(
        task,
        waypoints=waypoints,
        waypoint_stand_height=robot.stand_height if stand is not None else None,
        noise_sigma=sigma,
        initial_nominal=list(task.initial_nominal) if task.initial_nominal is not None else list(robot.initial_nominal),
        start_keyframe=task.start_keyframe if task.start_keyframe is not None else robot.start_keyframe,
    )
