"""What every physics backend provides: batched rollouts that return costs, and a plant.

Shapes: B controllers (episodes), N samples, H horizon, m = nu action dimensions.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Protocol

import numpy as np
import torch

if TYPE_CHECKING:
    import mujoco

# stage_cost(qpos (B,N,T,nq), qvel (B,N,T,nv), ctrl (B,N,T,m), steps: slice) -> (B,N,T)
StageCost = Callable[[torch.Tensor, torch.Tensor, torch.Tensor, slice], torch.Tensor]


class RolloutBackend(Protocol):
    """Rolls out B*N control sequences on the planning model and sums the running cost."""

    def rollout_costs(
        self, qpos0: torch.Tensor, qvel0: torch.Tensor, controls: torch.Tensor, stage_cost: StageCost
    ) -> torch.Tensor:
        """qpos0 (B, nq), qvel0 (B, nv): each controller's start state; controls (B, N, H, m).

        Returns the summed running cost (B, N) of the states after each of the H steps. A
        rollout that diverges gets a non-finite cost (weight 0 in the update), never an error.
        """
        ...

    def close(self) -> None:
        """Release threads / device memory."""
        ...


class Plant(Protocol):
    """The simulated robot the controller acts on (B independent copies)."""

    model: "mujoco.MjModel"  # the plant's host model (what its traces are replayed on)

    def reset(self, rows: "np.ndarray | None" = None) -> None:
        """Start the copies in ``rows`` (all: None) from the keyframe, as a fresh plant would."""
        ...

    def step(self, ctrl: torch.Tensor, active: torch.Tensor) -> None:
        """Apply ctrl (B, m) for one control step to the active (B,) bool copies."""
        ...

    def state(self) -> tuple[torch.Tensor, torch.Tensor]:
        """qpos (B, nq), qvel (B, nv)."""
        ...

    def actuator_force(self) -> torch.Tensor:
        """(B, m) actuator forces of the last step."""
        ...

    def diverged(self) -> torch.Tensor:
        """(B,) bool: the simulator flagged an instability (MuJoCo resets such data silently)."""
        ...

    def set_trunk_wrench(self, wrench: torch.Tensor) -> None:
        """World-frame force and torque (B, 6) on the trunk, held until set again (pushes)."""
        ...

    def state_dict(self) -> dict:
        """Everything the next step depends on, as CPU tensors (for checkpoints)."""
        ...

    def load_state_dict(self, state: dict) -> None:
        """Continue from `state_dict()`'s output (same model and batch size)."""
        ...
