"""The report's statistics come from scipy.stats and equal the hand-written ones they replaced.

The expected numbers were printed (repr) by the hand-written wilson_interval / fisher_exact_p
before the change; bootstrap_mean_ci is checked against the old percentile-bootstrap algorithm.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mppi_torch.analysis import bootstrap_mean_ci, fisher_exact_p, wilson_interval

# (successes, n) -> the hand-written Wilson 95 % interval
OLD_WILSON = {
    (0, 5): (0.0, 0.43448246478317465),
    (1, 4): (0.0455872608097006, 0.699358157417598),
    (3, 5): (0.23072428127601297, 0.8823792257673521),
    (5, 5): (0.5655175352168254, 1.0),
    (7, 12): (0.3195113125495498, 0.8067396863412434),
    (11, 15): (0.48049565944019434, 0.8910254667430761),
    (24, 30): (0.6269430358685175, 0.9049489282271013),
    (1, 1): (0.20654931437723745, 1.0),
    (0, 1): (0.0, 0.7934506856227626),
    (50, 100): (0.4038315303659957, 0.5961684696340044),
    (99, 100): (0.9455138038212947, 0.9982325679358592),
}

# (s_a, n_a, s_b, n_b) -> the hand-written two-sided Fisher exact p
OLD_FISHER = {
    (3, 4, 1, 4): 0.4857142857142857,
    (5, 5, 0, 5): 0.007936507936507936,
    (11, 15, 11, 15): 1.0,
    (2, 2, 0, 4): 0.06666666666666667,
    (8, 8, 3, 8): 0.02564102564102564,
    (10, 12, 4, 12): 0.03607484183604792,
    (12, 30, 25, 30): 0.001193162314049484,
    (0, 10, 0, 10): 1.0,
    (7, 20, 13, 20): 0.112833775483096,
}


@pytest.mark.parametrize(("k", "n"), sorted(OLD_WILSON))
def test_wilson_interval_equals_the_hand_written_one(k: int, n: int) -> None:
    low, high = wilson_interval(k, n)
    old_low, old_high = OLD_WILSON[(k, n)]
    assert low == pytest.approx(old_low, rel=1e-12, abs=1e-15) and high == pytest.approx(old_high, rel=1e-12)
    assert f"{100 * low:.0f} {100 * high:.0f}" == f"{100 * old_low:.0f} {100 * old_high:.0f}"  # as the tables print it
    if k == 0:
        assert low == 0.0
    if k == n:
        assert high == 1.0


def test_wilson_interval_other_z_and_empty() -> None:
    # z = 1 is a 68.27 % interval: the closed form at p = 1/2, n = 4
    low, high = wilson_interval(2, 4, z=1.0)
    half = math.sqrt(0.25 / 4 + 1 / 64) / (1 + 1 / 4)
    assert (low, high) == pytest.approx((0.5 - half, 0.5 + half), rel=1e-9)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


@pytest.mark.parametrize("table", sorted(OLD_FISHER))
def test_fisher_exact_p_equals_the_hand_written_one(table: tuple[int, int, int, int]) -> None:
    p = fisher_exact_p(*table)
    assert p == pytest.approx(OLD_FISHER[table], rel=1e-12)
    assert f"{p:.3f}" == f"{OLD_FISHER[table]:.3f}"
    assert 0.0 <= p <= 1.0


def _old_bootstrap_mean_ci(x: np.ndarray, rng: np.random.Generator, n_boot: int, level: float = 0.95):
    """The hand-written percentile bootstrap that bootstrap_mean_ci replaced."""
    idx = rng.integers(0, x.size, size=(n_boot, x.size))
    return tuple(np.quantile(x[idx].mean(axis=1), [(1 - level) / 2, (1 + level) / 2]))


@pytest.mark.parametrize("values", [
    [483.0, 512.0, 420.0, 530.0, 471.0],
    [4000.0, 1210.0, 955.0, 4000.0, 2300.0, 1800.0, 4000.0, 640.0, 3100.0, 1500.0],
])
def test_bootstrap_mean_ci_agrees_with_the_old_one_within_monte_carlo_error(values) -> None:
    x = np.asarray(values)
    sem = x.std(ddof=0) / math.sqrt(x.size)  # the bootstrap means' spread
    for seed in range(3):
        new = bootstrap_mean_ci(x, np.random.default_rng(seed), 2000)
        old = _old_bootstrap_mean_ci(x, np.random.default_rng(100 + seed), 2000)  # other draws
        # a 2.5 % quantile of 2000 resampled means has a Monte-Carlo sd of about 0.06 sem
        assert new == pytest.approx(old, abs=0.3 * sem)
        assert x.mean() - 2.5 * sem < new[0] < x.mean() < new[1] < x.mean() + 2.5 * sem


def test_bootstrap_mean_ci_edge_cases() -> None:
    rng = np.random.default_rng(0)
    assert all(math.isnan(v) for v in bootstrap_mean_ci(np.array([3.0]), rng))
    assert all(math.isnan(v) for v in bootstrap_mean_ci(np.array([3.0, np.nan]), rng))
    assert bootstrap_mean_ci(np.array([4000.0] * 5), rng) == (4000.0, 4000.0)  # every failure at the cap
    low, high = bootstrap_mean_ci(np.array([1.0, 2.0, np.nan, 3.0]), rng)  # NaNs dropped
    assert low >= 1.0 and low < 2.0 < high <= 3.0
