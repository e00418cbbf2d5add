"""ZOH-kK: K knots, each held piecewise constant over its share of the horizon."""

from __future__ import annotations

import numpy as np

from .base import Sampler


class ZOHSampler(Sampler):
    """Zero-order hold: the horizon is cut into K segments of (nearly) equal length, and knot j is
    the control over segment j. The knots sit at the segments' first steps, floor(j H / K), which
    is where the nominal is read; column j of the basis is 1 on segment j and 0 elsewhere."""

    name = "zoh"
    label_format = "ZOH-k{K}"

    def knot_steps(self, horizon: int, num_knots: int) -> np.ndarray:
        return (np.arange(num_knots) * horizon) // num_knots

    def build_basis(self, knot_index: np.ndarray, horizon: int) -> np.ndarray:
        segment = np.searchsorted(knot_index, np.arange(horizon), side="right") - 1
        return np.eye(knot_index.shape[0])[segment]
