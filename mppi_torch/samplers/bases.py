"""Basis matrices of the sampling strategies: each maps K knot values to H controls, ``u = B @ p``.

Knot steps are ``round(linspace(0, H-1, K))`` for every strategy (paper, section III); the spline
and hat bases are built on those integer times, as the reference implementation does. For H = 40,
K = 4 the knots are exactly 0, 13, 26, 39. All functions return float64 numpy arrays.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

SPLINE_BOUNDARY_CONDITIONS = ("not-a-knot", "natural", "clamped")


def knot_indices(horizon: int, num_knots: int) -> np.ndarray:
    """Integer knot steps uniform over [0, H-1], both ends included. Returns (K,) int64."""
    return np.rint(np.linspace(0.0, horizon - 1, num_knots)).astype(np.int64)


def cubic_spline_basis(knot_times: np.ndarray, eval_times: np.ndarray, boundary: str = "not-a-knot") -> np.ndarray:
    """(T, K) matrix mapping K knot values to the cubic spline evaluated at T times (float64).

    Column j is the spline through e_j. The slopes at the knots are linear in the knot values,
    ``s = S @ y``; the spline between knots is then the cubic Hermite interpolant of (y, s).
    Boundary conditions follow scipy.interpolate.CubicSpline, including its special cases:
    two knots with not-a-knot give a line, three knots with not-a-knot give the interpolating parabola.
    """
    if boundary not in SPLINE_BOUNDARY_CONDITIONS:
        raise ValueError(f"unknown spline boundary condition {boundary!r}; choose one of {SPLINE_BOUNDARY_CONDITIONS}")
    x = np.asarray(knot_times, dtype=np.float64)
    t = np.asarray(eval_times, dtype=np.float64)
    num_knots = x.shape[0]
    if num_knots < 2 or np.any(np.diff(x) <= 0):
        raise ValueError(f"cubic spline needs >= 2 strictly increasing knot times, got {x.tolist()}")
    h = np.diff(x)
    eye = np.eye(num_knots)
    # secant slopes d_i = (y_{i+1} - y_i) / h_i as a (K-1, K) linear map of y
    d = (eye[1:] - eye[:-1]) / h[:, None]

    if num_knots == 2 and boundary == "not-a-knot":
        slopes = np.vstack([d[0], d[0]])
    elif num_knots == 3 and boundary == "not-a-knot":
        # the not-a-knot cubic through three points degenerates to the parabola through them
        c2 = (d[1] - d[0]) / (x[2] - x[0])
        slopes = np.vstack([d[0] - c2 * h[0], d[0] + c2 * h[0], d[1] + c2 * h[1]])
    else:
        lhs = np.zeros((num_knots, num_knots))
        rhs = np.zeros((num_knots, num_knots))
        for i in range(1, num_knots - 1):
            lhs[i, i - 1] = h[i]
            lhs[i, i] = 2.0 * (h[i - 1] + h[i])
            lhs[i, i + 1] = h[i - 1]
            rhs[i] = 3.0 * (h[i] * d[i - 1] + h[i - 1] * d[i])
        if boundary == "not-a-knot":
            lhs[0, 0], lhs[0, 1] = h[1], h[0] + h[1]
            rhs[0] = ((h[0] + 2.0 * (h[0] + h[1])) * h[1] * d[0] + h[0] ** 2 * d[1]) / (h[0] + h[1])
            lhs[-1, -2], lhs[-1, -1] = h[-1] + h[-2], h[-2]
            rhs[-1] = (h[-1] ** 2 * d[-2] + (2.0 * (h[-2] + h[-1]) + h[-1]) * h[-2] * d[-1]) / (h[-2] + h[-1])
        elif boundary == "natural":
            lhs[0, 0], lhs[0, 1] = 2.0, 1.0
            rhs[0] = 3.0 * d[0]
            lhs[-1, -2], lhs[-1, -1] = 1.0, 2.0
            rhs[-1] = 3.0 * d[-1]
        else:  # clamped: zero slope at both ends
            lhs[0, 0] = 1.0
            lhs[-1, -1] = 1.0
        slopes = np.linalg.solve(lhs, rhs)

    segment = np.clip(np.searchsorted(x, t, side="right") - 1, 0, num_knots - 2)
    width = h[segment]
    s = (t - x[segment]) / width
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    rows = np.arange(t.shape[0])
    basis = np.zeros((t.shape[0], num_knots))
    basis[rows, segment] += h00
    basis[rows, segment + 1] += h01
    basis += (h10 * width)[:, None] * slopes[segment] + (h11 * width)[:, None] * slopes[segment + 1]
    return basis


def bezier_basis(num_control_points: int, horizon: int) -> np.ndarray:
    """(H, K) Bernstein basis B_i^{K-1}(t / (H-1)) for t = 0..H-1 (float64)."""
    degree = num_control_points - 1
    tau = np.arange(horizon, dtype=np.float64) / max(horizon - 1, 1)
    columns = [math.comb(degree, i) * tau**i * (1.0 - tau) ** (degree - i) for i in range(num_control_points)]
    return np.stack(columns, axis=1)


def linear_interp_basis(knot_times: np.ndarray, eval_times: np.ndarray) -> np.ndarray:
    """(T, K) hat-function basis of piecewise-linear interpolation (float64), as numpy.interp."""
    x = np.asarray(knot_times, dtype=np.float64)
    eye = np.eye(x.shape[0])
    return np.stack([np.interp(eval_times, x, eye[j]) for j in range(x.shape[0])], axis=1)


def is_integer(value) -> bool:
    """An int (numpy's too), not a bool or a float: int(x) == x would pass 40.0, which fails later inside numpy or torch."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_horizon(horizon: int) -> None:
    """ValueError unless the horizon H is an integer >= 2."""
    if not is_integer(horizon) or horizon < 2:
        raise ValueError(f"horizon H must be an integer >= 2, got {horizon!r}")


def check_knots(horizon: int, num_knots: int, what: str = "num_knots") -> None:
    """ValueError unless 2 <= K <= H and the K rounded uniform knot steps are distinct."""
    check_horizon(horizon)
    if not is_integer(num_knots) or not 2 <= num_knots <= horizon:
        raise ValueError(f"{what} K must be an integer with 2 <= K <= H={horizon}, got {num_knots}")
    if len(set(knot_indices(horizon, num_knots).tolist())) != num_knots:
        raise ValueError(f"{what} K={num_knots} gives repeated rounded knot steps for H={horizon}")
