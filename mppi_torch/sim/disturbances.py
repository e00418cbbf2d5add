"""Disturbances that act on the plant only (the planner never sees them).

- pushes: a horizontal impulse on the trunk every `push_interval_steps`, in a random direction
  drawn from each episode's own generator, spread over `push_duration_steps` control steps;
- friction and payload changes to the plant model;
- actuation delay: the plant executes the action chosen `action_delay_steps` steps earlier.
Model mismatch (cones, contact solref, timestep) is the plant_model config of the task.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Sequence

import mujoco
import numpy as np
import torch

from ..robots.physics import TRUNK
from .base import Plant


@dataclass
class DisturbanceConfig:
    push_impulse: float = 0.0  # N s per push (divided by the robot's mass: the velocity kick)
    push_interval_steps: int = 200
    push_duration_steps: int = 10
    friction_scale: float = 1.0  # multiplies the sliding friction of every plant geom
    payload_mass: float = 0.0  # kg added to the trunk (inertia scaled with it)
    action_delay_steps: int = 0
    contact_solref: Sequence[float] | None = None  # plant geoms' solref (timeconst, dampratio)

    def is_null(self) -> bool:
        return (
            self.push_impulse == 0 and self.friction_scale == 1 and self.payload_mass == 0
            and self.action_delay_steps == 0 and not self.contact_solref
        )


def perturb_plant_model(model: mujoco.MjModel, dist: DisturbanceConfig) -> mujoco.MjModel:
    """Apply the model-level disturbances to a (plant) model in place and return it."""
    model.geom_friction[:, 0] *= dist.friction_scale
    if dist.payload_mass:
        trunk = model.body(TRUNK).id
        scale = (model.body_mass[trunk] + dist.payload_mass) / model.body_mass[trunk]
        model.body_mass[trunk] *= scale
        model.body_inertia[trunk] *= scale
    if dist.contact_solref:
        model.geom_solref[:] = np.asarray(dist.contact_solref, dtype=np.float64)
    return model


class DisturbedPlant:
    """A Plant whose actions are delayed and whose trunk gets pushed; otherwise the wrapped plant."""

    def __init__(self, plant: Plant, dist: DisturbanceConfig, seeds: Sequence[int], dt: float) -> None:
        self.plant = plant
        self.dist = dist
        self.seeds = list(seeds)
        self.dt = dt
        self.reset()

    def reset(self, rows=None) -> None:
        """Start all copies afresh. Starting some of them (an episode pool's refill) is refused while
        pushes or an action delay are on: their schedule and queue are one for the whole batch."""
        if rows is not None:
            if self.dist.push_impulse > 0 or self.dist.action_delay_steps > 0:
                raise ValueError("an episode pool cannot start an episode beside others under pushes or an action "
                                 "delay (disturbance.push_impulse, disturbance.action_delay_steps): their schedule is "
                                 "the batch's; run such episodes in lockstep (pool.slots=0)")
            self.plant.reset(rows)
            return
        self.plant.reset()
        self.step_count = 0
        self.queue: deque[torch.Tensor] = deque()
        # pushes draw from their own streams, so they do not change the controller's samples
        self.rngs = [np.random.default_rng([int(s), 0x505553]) for s in self.seeds]
        self.push_force: torch.Tensor | None = None
        self.pushes: list[tuple[int, int, float, float]] = []  # (step, episode, fx, fy) for the trace

    def _wrench_for_step(self, batch: int) -> torch.Tensor | None:
        d = self.dist
        if d.push_impulse <= 0:
            return None
        phase = self.step_count % d.push_interval_steps
        if self.step_count > 0 and phase == 0:
            force = d.push_impulse / (d.push_duration_steps * self.dt)
            angles = np.array([rng.uniform(0.0, 2.0 * np.pi) for rng in self.rngs])
            self.push_force = torch.zeros(batch, 6, dtype=torch.float64)
            self.push_force[:, 0] = torch.from_numpy(force * np.cos(angles))
            self.push_force[:, 1] = torch.from_numpy(force * np.sin(angles))
            self.pushes += [(self.step_count, b, float(f[0]), float(f[1])) for b, f in enumerate(self.push_force.numpy())]
        if self.push_force is not None and phase >= d.push_duration_steps:
            self.push_force = None
            return torch.zeros(batch, 6, dtype=torch.float64)
        return self.push_force

    def step(self, ctrl: torch.Tensor, active: torch.Tensor) -> None:
        self.queue.append(ctrl.detach().clone())
        # until `delay` actions exist, the oldest one stands in for the missing ones
        applied = self.queue.popleft() if len(self.queue) > self.dist.action_delay_steps else self.queue[0]
        wrench = self._wrench_for_step(ctrl.shape[0])
        if wrench is not None:
            self.plant.set_trunk_wrench(wrench)
        self.plant.step(applied, active)
        self.step_count += 1

    def state_dict(self) -> dict:
        """The wrapped plant's state, the pending delayed actions, the push streams and schedule."""
        return {
            "plant": self.plant.state_dict(),
            "step_count": self.step_count,
            "queue": [u.cpu() for u in self.queue],
            "rngs": [rng.bit_generator.state for rng in self.rngs],
            "push_force": self.push_force,
            "pushes": [list(p) for p in self.pushes],
        }

    def load_state_dict(self, state: dict) -> None:
        if len(state["rngs"]) != len(self.rngs):
            raise ValueError(f"checkpoint has {len(state['rngs'])} push streams for {len(self.rngs)} episodes")
        self.plant.load_state_dict(state["plant"])
        self.step_count = int(state["step_count"])
        self.queue = deque(state["queue"])  # plants take actions from any device
        for rng, s in zip(self.rngs, state["rngs"]):
            rng.bit_generator.state = s
        self.push_force = state["push_force"]
        self.pushes = [tuple(p) for p in state["pushes"]]

    @property
    def model(self) -> mujoco.MjModel:
        return self.plant.model

    def state(self):
        return self.plant.state()

    def actuator_force(self):
        return self.plant.actuator_force()

    def diverged(self):
        return self.plant.diverged()

    def set_trunk_wrench(self, wrench: torch.Tensor) -> None:
        self.plant.set_trunk_wrench(wrench)

    def close(self) -> None:
        self.plant.close()
