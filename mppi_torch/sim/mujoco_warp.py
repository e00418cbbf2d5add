"""GPU backend on MuJoCo Warp, in rooms by job: the set-up and a model's contact capacity
(`warp_capacity`), the CUDA-graph capture of the rollout loop (`warp_graph`), the rollout backend
(`warp_rollout`: B*N rollouts in one `mjw.Data`, the horizon as one graph) and the plant
(`warp_plant`). Their names are importable from here, as before the split.
"""

from __future__ import annotations

from .warp_capacity import (BADQACC, CAPACITY_OVERFLOWS, EAGER_LAUNCHES, default_capacity, default_device,
                            scene_contact_stats)
from .warp_plant import WarpPlant
from .warp_rollout import WarpRolloutBackend

__all__ = ["BADQACC", "CAPACITY_OVERFLOWS", "EAGER_LAUNCHES", "WarpPlant", "WarpRolloutBackend", "default_capacity",
           "default_device", "scene_contact_stats"]
