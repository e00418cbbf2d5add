"""The episode pool's settings (`pool.*`), a schema of their own beside `mppi_torch.pool`."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class PoolSettings:
    """slots: episodes in flight at once (0: the lockstep runner, one slot per episode of the job);
    a slot whose episode ends takes the next queued one. max_wall_s: a wall-time budget for the job
    (0: none); once spent, the pool saves its checkpoint and stops, and the same command continues
    it. Neither changes an episode's row."""

    slots: int = 0
    max_wall_s: float = 0.0

    def check(self) -> None:
        """ValueError naming the bad value and the valid range."""
        if isinstance(self.slots, bool) or not isinstance(self.slots, int) or self.slots < 0:
            raise ValueError(f"pool.slots={self.slots!r} must be an integer >= 0 (0: one slot per episode, lockstep)")
        if not (isinstance(self.max_wall_s, (int, float)) and math.isfinite(self.max_wall_s) and self.max_wall_s >= 0):
            raise ValueError(f"pool.max_wall_s={self.max_wall_s!r} must be a finite number of seconds >= 0 (0: no budget)")
