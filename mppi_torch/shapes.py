"""Shape checks of checkpointed state loaded back into a running batch (controllers, plants, tracker)."""

from __future__ import annotations

from typing import Sequence


def require_shape(what: str, saved: Sequence[int], expected: Sequence[int]) -> None:
    """Refuse a checkpointed array whose shape does not fit this batch, naming both shapes."""
    if tuple(saved) != tuple(expected):
        raise ValueError(f"checkpointed {what} has shape {tuple(saved)}, this batch needs {tuple(expected)}")
