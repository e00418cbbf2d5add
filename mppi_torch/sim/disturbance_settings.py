"""The plant's disturbances schema (``disturbance.*``, typed `DisturbanceSettings`) and its checks;
`mppi_torch.sim.disturbances` applies them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Optional

from ..errors import check as _check


def contact_solref_label(solref) -> str:
    """The plant's contact solref as a result-table value: "0.04/1" (timeconst/dampratio), or
    "model" when the plant keeps the model's own. No comma, so `mppi-report --pool` can name it."""
    return "/".join(f"{float(v):g}" for v in solref) if solref else "model"


@dataclass
class DisturbanceSettings:
    """Disturbances on the plant only (see mppi_torch.sim.disturbances)."""

    push_impulse: float = 0.0  # N s per push
    push_interval_steps: int = 200
    push_duration_steps: int = 10
    friction_scale: float = 1.0
    payload_mass: float = 0.0  # kg on the trunk
    action_delay_steps: int = 0
    contact_solref: Optional[List[float]] = None


def check_disturbance(d: Any) -> None:
    """disturbance.*: impulses, intervals, scales and masses in range."""
    _check(d.push_impulse >= 0, f"disturbance.push_impulse={d.push_impulse} must be >= 0 (N s)")
    _check(d.push_interval_steps >= 1, f"disturbance.push_interval_steps={d.push_interval_steps} must be >= 1")
    _check(
        1 <= d.push_duration_steps <= d.push_interval_steps,
        f"disturbance.push_duration_steps={d.push_duration_steps} must be in [1, push_interval_steps={d.push_interval_steps}]",
    )
    _check(d.friction_scale > 0, f"disturbance.friction_scale={d.friction_scale} must be > 0")
    _check(d.payload_mass >= 0, f"disturbance.payload_mass={d.payload_mass} must be >= 0 (kg)")
    _check(d.action_delay_steps >= 0, f"disturbance.action_delay_steps={d.action_delay_steps} must be >= 0")
    _check(d.contact_solref is None or len(d.contact_solref) == 2, "disturbance.contact_solref must be [timeconst, dampratio]")
