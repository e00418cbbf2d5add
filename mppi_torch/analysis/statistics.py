"""Per-(task, method) statistics of the episodes: success with Wilson intervals, steps and time with bootstrap intervals
(the conventions are `mppi_torch.analysis.tables`')."""

from __future__ import annotations

import math
import re
import warnings
import zlib
from statistics import NormalDist
from typing import TYPE_CHECKING, Any, Iterable, Sequence

import numpy as np

from ..labels import method_name, qualifier, with_qualifiers
from .loading import METHOD_ORDER, TASK_ORDER, _as_bool

if TYPE_CHECKING:  # pandas is imported lazily so importing the package stays cheap
    import pandas as pd

_Z95 = NormalDist().inv_cdf(0.975)


def wilson_interval(successes: int, n: int, z: float = _Z95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion, as fractions in [0, 1]; (nan, nan) if n == 0.

    scipy.stats.binomtest(k, n).proportion_ci(method="wilson") at the confidence level of ``z``
    (two-sided; the default z is the 95 % one).
    """
    if n <= 0:
        return (math.nan, math.nan)
    from scipy.stats import binomtest

    level = 0.95 if z == _Z95 else 2.0 * NormalDist().cdf(z) - 1.0
    ci = binomtest(int(successes), int(n)).proportion_ci(confidence_level=level, method="wilson")
    # The exact bounds at 0/n and n/n are 0 and 1; pin them so float noise never shows as 2.8e-17.
    low = 0.0 if successes == 0 else max(0.0, float(ci.low))
    high = 1.0 if successes == n else min(1.0, float(ci.high))
    return (low, high)


def bootstrap_mean_ci(
    values: np.ndarray, rng: np.random.Generator, n_boot: int = 2000, level: float = 0.95
) -> tuple[float, float]:
    """Percentile bootstrap CI of the mean (scipy.stats.bootstrap, ``n_boot`` resamples drawn from
    ``rng``); NaNs dropped; (nan, nan) for fewer than two values."""
    x = np.asarray(values, dtype=float)
    x = x[~np.isnan(x)]
    if x.size < 2 or n_boot < 1:
        return (math.nan, math.nan)
    from scipy.stats import bootstrap

    ci = bootstrap((x,), np.mean, n_resamples=n_boot, confidence_level=level, method="percentile",
                   vectorized=True, random_state=rng).confidence_interval
    return (float(ci.low), float(ci.high))


def _mean_std(values: np.ndarray, ddof: int) -> tuple[float, float]:
    """Mean and std of the non-NaN values; std is undefined (NaN) when there are <= ddof values."""
    x = np.asarray(values, dtype=float)
    x = x[~np.isnan(x)]
    if x.size == 0:
        return (math.nan, math.nan)
    std = float(np.std(x, ddof=ddof)) if x.size > ddof else math.nan
    return (float(np.mean(x)), std)


def pooled_iteration_std(means: np.ndarray, stds: np.ndarray, weights: np.ndarray | None = None) -> float:
    """Std over all iterations of several episodes, from each episode's mean, std and iteration count."""
    m = np.asarray(means, dtype=float)
    s = np.asarray(stds, dtype=float)
    keep = ~(np.isnan(m) | np.isnan(s))
    if weights is None:
        w = np.ones_like(m)
    else:
        w = np.asarray(weights, dtype=float)
        keep &= ~np.isnan(w)
    m, s, w = m[keep], s[keep], w[keep]
    if m.size == 0 or w.sum() <= 0:
        return math.nan
    mean_w = np.average(m, weights=w)
    var = np.average(s * s + m * m, weights=w) - mean_w * mean_w
    return float(math.sqrt(max(var, 0.0)))  # clamp round-off below zero


def _group_rng(seed: int, task: str, method: str) -> np.random.Generator:
    # crc32 is stable across processes (unlike hash()), so CIs are reproducible.
    entropy = [int(seed), zlib.crc32(task.encode()), zlib.crc32(method.encode())]
    return np.random.default_rng(np.random.SeedSequence(entropy))


def ordered(names: Iterable[str], preferred: Sequence[str]) -> list[str]:
    """Unique names in ``preferred``'s order, then the others sorted.

    A name with a qualifier or a variant, e.g. ``"CubicSpline-k4 (matched)"``, sorts right after its
    base name (`labels.method_name`), so a sweep of the matched-noise mode lists methods in the
    paper's order too. Numbers in names sort by value ("noise_correlation=6.5" before "=13").
    """
    rank = {name: i for i, name in enumerate(preferred)}
    unique = list(dict.fromkeys(names))
    return sorted(unique, key=lambda n: (rank.get(method_name(n), len(rank)), _natural_key(n)))


def _natural_key(name: str) -> tuple:
    """Text and numbers of a name, numbers as floats: ("k", 4.0, "") style, for sorting by value."""
    parts = re.split(r"(\d+(?:\.\d+)?)", name)
    return tuple((0, float(p), "") if i % 2 else (1, 0.0, p) for i, p in enumerate(parts))


def _col(g: "pd.DataFrame", name: str) -> np.ndarray:
    return g[name].astype("Float64").to_numpy(dtype=float, na_value=np.nan) if name in g else np.full(len(g), np.nan)


SUMMARY_COLUMNS: tuple[str, ...] = (
    "task", "method", "n", "successes", "errors", "success_pct", "success_ci_low", "success_ci_high",
    "steps_success_mean", "steps_success_std",
    "steps_capped_mean", "steps_capped_std", "steps_capped_ci_low", "steps_capped_ci_high",
    "steps_recorded_mean", "steps_recorded_std",
    "ms_mean", "ms_std", "ms_ci_low", "ms_ci_high",
    "action_rate_mean", "torque_rms_mean",
)


# MPPI settings that the method label does not carry: rows of one (task, method) that differ in one
# of them are different controllers, never repeats to be pooled into one cell.
CONTROLLER_SETTINGS: tuple[str, ...] = (
    "nominal_mode", "weighting", "lambda", "H", "assumed_delay_steps", "delay_sampling", "sample_around",
)


def label_setting_variants(df: "pd.DataFrame") -> "pd.DataFrame":
    """A copy whose ``method`` names the controller settings that vary among a task's rows.

    E.g. a sweep of ``mppi.nominal_mode=trajectory,knots`` gives ``"Bezier-cp4 (nominal_mode=knots)"``
    and ``"Bezier-cp4 (nominal_mode=trajectory)"``. Every row of the task is named, also a method run in
    one setting only, so ``"Bezier-cp4 (matched, sample_around=nominal)"`` in a table beside
    ``"CubicSpline-k4 (sample_around=knots)"`` says what it was run with instead of leaving it to be
    guessed from the other rows; a setting that all of a task's rows share leaves the labels alone
    (the report's header gives it). A row that does not record a setting (a run that crashed before
    its config was read) is not a setting of its own and gets no qualifier for it. Idempotent.
    """
    import pandas as pd

    out = df.copy()
    if out.empty or "method" not in out:
        return out
    present = [c for c in CONTROLLER_SETTINGS if c in out.columns]
    for _, group in out.groupby("task", sort=False):
        varying = [c for c in present if group[c].nunique() > 1]
        if not varying:
            continue
        out.loc[group.index, "method"] = [
            with_qualifiers(method, [qualifier(c, v) for c, v in zip(varying, values) if not pd.isna(v)])
            for method, values in zip(group["method"], group[varying].itertuples(index=False))
        ]
    return out


def summarize(
    df: "pd.DataFrame", *, cap: int | None = None, n_boot: int = 2000, seed: int = 0, ddof: int = 1
) -> "pd.DataFrame":
    """One row per (task, method), tasks and methods in the paper's order; see the module docstring.

    Rows that differ in a controller setting (CONTROLLER_SETTINGS) get a row each, see
    `label_setting_variants`.
    """
    import pandas as pd

    if df.empty:
        return pd.DataFrame(columns=list(SUMMARY_COLUMNS))
    df = label_setting_variants(df)
    # A crashed run may not record max_steps; it still counts at the sweep's cap.
    known = _col(df, "max_steps")
    default_cap = float(np.nanmax(known)) if not np.isnan(known).all() else math.nan
    rows = []
    for task in ordered(df["task"], TASK_ORDER):
        dt = df[df["task"] == task]
        for method in ordered(dt["method"], METHOD_ORDER):
            g = dt[dt["method"] == method]
            caps = np.unique(_col(g, "max_steps"))  # sorted; NaN (a crash row) last
            caps = caps[~np.isnan(caps)].astype(int).tolist()
            if cap is None and len(caps) > 1:
                # a failure counts at its own cap, so such a mean mixes episodes of different lengths
                warnings.warn(f"{task} {method}: episodes with different step caps {caps} in one row; their failures "
                              "count at their own cap (give one cap, mppi-report --cap, to compare them)", stacklevel=2)
            rows.append(_summarize_group(g, task, method, cap=cap, default_cap=default_cap, n_boot=n_boot,
                                         seed=seed, ddof=ddof))
    out = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
    out.attrs["ddof"] = ddof  # lets format_tables state the convention it prints
    return out


def _summarize_group(
    g: "pd.DataFrame", task: str, method: str, *, cap: int | None, default_cap: float, n_boot: int, seed: int,
    ddof: int,
) -> dict[str, Any]:
    rng = _group_rng(seed, task, method)
    success = _as_bool(g["success"])
    n, k = len(g), int(success.sum())
    low, high = wilson_interval(k, n)
    steps = _col(g, "steps_to_goal")
    caps = np.full(n, float(cap)) if cap is not None else np.nan_to_num(_col(g, "max_steps"), nan=default_cap)
    # A failure counts at the cap; a success beyond an explicit cap is clipped to it.
    capped = np.where(success, np.fmin(steps, caps), caps)
    s_mean, s_std = _mean_std(steps[success], ddof)
    c_mean, c_std = _mean_std(capped, ddof)
    c_low, c_high = bootstrap_mean_ci(capped, rng, n_boot)
    r_mean, r_std = _mean_std(steps, ddof)
    ms, ms_sd, steps_run = _col(g, "ms_per_iter_mean"), _col(g, "ms_per_iter_std"), _col(g, "steps_run")
    has_ms = ~np.isnan(ms)
    weights = steps_run if not np.isnan(steps_run[has_ms]).any() else None
    ms_low, ms_high = bootstrap_mean_ci(ms, rng, n_boot)
    return {
        "task": task,
        "method": method,
        "n": n,
        "successes": k,
        "errors": int((g["failure_reason"] == "error").sum()) if "failure_reason" in g else 0,
        "success_pct": 100.0 * k / n,
        "success_ci_low": 100.0 * low,
        "success_ci_high": 100.0 * high,
        "steps_success_mean": s_mean,
        "steps_success_std": s_std,
        "steps_capped_mean": c_mean,
        "steps_capped_std": c_std,
        "steps_capped_ci_low": c_low,
        "steps_capped_ci_high": c_high,
        "steps_recorded_mean": r_mean,
        "steps_recorded_std": r_std,
        "ms_mean": float(np.mean(ms[has_ms])) if has_ms.any() else math.nan,
        "ms_std": pooled_iteration_std(ms, ms_sd, weights),
        "ms_ci_low": ms_low,
        "ms_ci_high": ms_high,
        "action_rate_mean": _mean_std(_col(g, "action_rate"), ddof)[0],
        "torque_rms_mean": _mean_std(_col(g, "torque_rms"), ddof)[0],
    }


def sweep_settings(df: "pd.DataFrame") -> dict[str, str]:
    """The controller settings of a sweep, then the package versions its rows record (rows written
    before versions were recorded have none), as display strings; several values are joined with ', '."""
    from ..versions import VERSION_COLUMNS

    out = {}
    for col in ("N", "H", "lambda", "backend", "weighting", "nominal_mode", "max_steps", "batch_size"):
        if col in df:
            values = sorted({str(v) for v in df[col].dropna().tolist()})
            out[col] = ", ".join(values) if values else "-"
    for col, dist in VERSION_COLUMNS.items():
        values = sorted({str(v) for v in df[col].dropna().tolist() if str(v)}) if col in df else []
        if values:
            out[dist] = ", ".join(values)
    return out
