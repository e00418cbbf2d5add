"""Sweep results -> tidy episodes -> per-(task, method) statistics -> Markdown/CSV tables.

Conventions (shared by every output of :mod:`mppi_torch.analysis`):

* **Undefined values** (the std of one value, a bootstrap CI of one value, the mean steps over
  successes when there are none, a metric missing from a crashed run's row) are ``NaN`` in the
  in-memory DataFrames only. They are never written as ``NaN``: CSV cells are left empty and
  Markdown cells show ``-`` (a mean whose std is undefined is printed without the ``± ...`` part).
* **Standard deviations** use ``ddof=1`` (sample std) when n > 1 and are undefined for n = 1.
  ``summarize(..., ddof=0)`` gives the population std instead; the paper's Tables II/III appear
  to use it: with 5 trials and failures at 4000 steps, the smallest sample std that stairs
  LinearInterp-w10 (60 %, mean 2817.2) can have is 1079.7 > the reported 1032.3; likewise big-box
  Bezier-cp4 1461.3 > 1323.5, CubicSpline-k8 1491.2 > 1379.3, LinearInterp-w10 1607.2 > 1461.0,
  while the population std fits all of them. The paper's walking table (Table I) is not
  cap-consistent at all (Normal 60 % with mean 1358.0 needs 2 failures summing < 6790 - 3 steps),
  so there failures evidently count at the step they ended: ``steps="recorded"`` in
  :func:`format_table` reproduces that convention.
* **Success CI**: Wilson score interval, 95 %, in percent (``scipy.stats.binomtest(...).proportion_ci``).
* **Steps CIs / time CIs**: percentile bootstrap (``scipy.stats.bootstrap``, ``n_boot`` resamples) of the mean over episodes,
  95 %. Each (task, method) group draws from its own ``np.random.Generator`` seeded from
  ``(seed, task, method)``, so a group's CI does not depend on which other groups are present.
* **Steps**: ``steps_success_*`` is over successful episodes only; ``steps_capped_*`` counts every
  failure at the cap (``cap`` or the row's ``max_steps``) and clips successes to it — the paper's
  "Steps to Goal" for timeouts (e.g. Normal 0 % -> 4000 ± 0); a row without ``max_steps`` (a crash)
  uses the largest ``max_steps`` of the frame; ``steps_recorded_*`` is over the
  recorded ``steps_to_goal`` of all episodes (a fall counts at the step it fell).
* **Time**: ``ms_mean`` is the plain mean over episodes of ``ms_per_iter_mean``; ``ms_std`` is the
  pooled per-iteration std over all iterations of the group (each episode weighted by its
  ``steps_run``), because the paper reports the spread of single iterations, not of episode
  means: ``sqrt(sum w_i (s_i^2 + m_i^2) / sum w_i - M_w^2)`` with ``M_w`` the steps-weighted mean
  (equal to ``ms_mean`` when all episodes ran equally long; using the weighted mean keeps the
  formula an exact pooled variance). Each episode's ``s_i`` is taken as a population std over its
  iterations. If any episode lacks ``steps_run`` the group falls back to equal weights.
* Crashed runs (``failure_reason == "error"``) count as failed episodes; ``errors`` counts them.
"""

from __future__ import annotations

import json
import math
import os
import re
import warnings
import zlib
from pathlib import Path
from statistics import NormalDist
from typing import TYPE_CHECKING, Any, Iterable, Sequence

import numpy as np

from ..labels import method_name, qualifier, with_qualifiers
from ..rows import column_defaults, column_names

if TYPE_CHECKING:  # pandas is imported lazily so importing the package stays cheap
    import pandas as pd

# The paper's row order; methods not listed follow, sorted by name.
METHOD_ORDER: tuple[str, ...] = ("Normal", "CubicSpline-k4", "CubicSpline-k8", "Bezier-cp4", "LinearInterp-w10", "ZOH-k4")
# The paper's task order (Sections V-A..C); other tasks follow, sorted.
TASK_ORDER: tuple[str, ...] = ("walk_straight", "stairs", "big_box")
TASK_TITLES: dict[str, str] = {
    "walk_straight": "Flat-ground walking",
    "stairs": "Stair climbing",
    "big_box": "Big box traversal",
}

# The columns of a result row (mppi_torch.rows.COLUMNS) that load_runs types and fills in
INT_COLUMNS: tuple[str, ...] = column_names("int", always=True)
FLOAT_COLUMNS: tuple[str, ...] = column_names("float", always=True)
STR_COLUMNS: tuple[str, ...] = column_names("str", always=True)
# Settings that results written before the setting existed leave out: those runs ran at the default
# their column names, so pooling old and new sweeps puts them on the same axis.
DEFAULTS_OF_LATER_SETTINGS: dict[str, Any] = column_defaults()
# Column order of load_runs' DataFrame: the order mppi-run writes keys in, then extras, then run_dir.
EPISODE_COLUMNS: tuple[str, ...] = column_names(always=True)

_Z95 = NormalDist().inv_cdf(0.975)


# ---------------------------------------------------------------- loading


def find_results(sweep_dir: str | os.PathLike) -> list[Path]:
    """All results.json under sweep_dir (any depth), sorted, skipping anything under a dot-name.

    Dot-names are temp files of atomic writes and tool folders such as ``.hydra``.
    """
    root = Path(sweep_dir)
    if not root.is_dir():
        raise FileNotFoundError(f"sweep directory not found: {root}")
    found = []
    for path in root.rglob("results.json"):
        if any(part.startswith(".") for part in path.relative_to(root).parts):
            continue
        if path.is_file():
            found.append(path)
    return sorted(found)


def _read_rows(path: Path) -> list[dict[str, Any]]:
    """Rows of one results.json; a bad file is skipped with a warning so a live sweep stays readable."""
    try:
        payload = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        warnings.warn(f"skipping unreadable {path}: {err}", stacklevel=3)
        return []
    if isinstance(payload, dict):  # tolerate a single row written without the list
        payload = [payload]
    if not isinstance(payload, list):
        warnings.warn(f"skipping {path}: expected a JSON list of rows", stacklevel=3)
        return []
    rows = [row for row in payload if isinstance(row, dict)]
    if len(rows) != len(payload):
        warnings.warn(f"{path}: ignored {len(payload) - len(rows)} entries that are not row objects", stacklevel=3)
    if any("contact_solref" not in row for row in rows):
        solref = _contact_solref_from_config(path.parent / "config.yaml")
        if solref is not None:
            rows = [{"contact_solref": solref, **row} for row in rows]
    return rows


def _contact_solref_from_config(path: Path) -> str | None:
    """Results written before rows named the plant's solref: read it from the run's config.yaml."""
    if not path.is_file():
        return None
    import yaml

    from ..config import contact_solref_label

    try:
        loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # the C parser, where PyYAML has it
        disturbance = (yaml.load(path.read_text(), Loader=loader) or {}).get("disturbance") or {}
    except (OSError, yaml.YAMLError):
        return None
    return contact_solref_label(disturbance.get("contact_solref"))


def _as_bool(values: Iterable[Any]) -> np.ndarray:
    """True only for real booleans/integers that are true; missing (None, NaN) counts as failure."""
    return np.array([bool(v) if isinstance(v, (bool, np.bool_, int, np.integer)) else False for v in values], dtype=bool)


def _normalise_failure_reason(reason: Any, success: bool, error: str) -> str:
    # Older runs wrote "" on success; the current writer says "none".
    if isinstance(reason, str) and reason:
        return reason
    if success:
        return "none"
    return "error" if error else "unknown"


def load_runs(sweep_dir: str | os.PathLike | Sequence[str | os.PathLike]) -> "pd.DataFrame":
    """One tidy row per episode from every results.json under ``sweep_dir``.

    Columns: the keys mppi-run writes (see ``EPISODE_COLUMNS``; ``error`` is ``""`` unless the run
    crashed, ``variant`` ``""`` unless the run set something no other column records, which its
    ``method`` then names too), any extra keys found, and ``run_dir`` (the run directory relative to ``sweep_dir``,
    POSIX style). ``success`` is bool; integer columns are ``int64``, or pandas' nullable ``Int64``
    when some row lacks the value; missing floats are NaN.

    Several sweep dirs pool their rows (e.g. the same grid on two backends); ``run_dir`` then starts
    with the dir as given. Within one sweep dir an episode repeated with the same settings and seed
    counts once; one that two of the given dirs both hold (the same grid run on two GPUs) counts
    once per dir, with a warning: `mppi_torch.analysis.replicate` says whether such repeats behave
    as independent draws.

    Raises FileNotFoundError if a sweep dir does not exist, ValueError if they hold no rows or a dir
    is given twice.
    """
    import pandas as pd

    roots = [Path(sweep_dir)] if isinstance(sweep_dir, (str, os.PathLike)) else [Path(d) for d in sweep_dir]
    if not roots:
        raise ValueError("no sweep dir given")
    resolved = [r.resolve() for r in roots]
    given_twice = sorted({str(r) for r, path in zip(roots, resolved) if resolved.count(path) > 1})
    if given_twice:
        raise ValueError(f"sweep dir given more than once: {', '.join(given_twice)}; each dir's episodes count once per dir")
    pooled = len(roots) > 1
    records: list[dict[str, Any]] = []
    for index, root in enumerate(roots):
        for path in find_results(root):
            run_dir = path.parent.relative_to(root).as_posix()
            for row in _read_rows(path):
                rec = dict(row)
                rec["run_dir"] = f"{root.as_posix()}/{run_dir}" if pooled else run_dir
                rec[_SWEEP_INDEX] = index
                records.append(rec)
    if not records:
        raise ValueError(f"no results.json with episode rows under {', '.join(str(r) for r in roots)}")

    df = pd.DataFrame.from_records(records)
    for col in EPISODE_COLUMNS:
        if col not in df.columns:
            df[col] = None
    extras = [c for c in df.columns if c not in EPISODE_COLUMNS and c not in ("run_dir", _SWEEP_INDEX)]
    df = df[list(EPISODE_COLUMNS) + extras + ["run_dir", _SWEEP_INDEX]].copy()

    df["success"] = _as_bool(df["success"])
    for col in ("error", "variant"):  # written only where there is one
        df[col] = df[col].map(lambda v: "" if v is None or (isinstance(v, float) and math.isnan(v)) else str(v))
    df["failure_reason"] = [
        _normalise_failure_reason(r, s, e) for r, s, e in zip(df["failure_reason"], df["success"], df["error"])
    ]
    for col in ("task", "method"):
        df[col] = df[col].map(lambda v: "unknown" if v is None or (isinstance(v, float) and math.isnan(v)) else str(v))
    for col in STR_COLUMNS:
        if col not in ("task", "method", "failure_reason", "error"):
            df[col] = df[col].map(lambda v: None if v is None or (isinstance(v, float) and math.isnan(v)) else str(v))
    for col in FLOAT_COLUMNS:
        df[col] = pd.to_numeric(df[col], errors="coerce").astype(float)
    for col, default in DEFAULTS_OF_LATER_SETTINGS.items():
        if col in df.columns:  # missing, or written empty before the column had its default
            df[col] = df[col].fillna(default)
            if isinstance(default, str):
                df[col] = df[col].replace("", default)
    for col in INT_COLUMNS:
        values = pd.to_numeric(df[col], errors="coerce")
        df[col] = values.astype("int64") if values.notna().all() else values.round().astype("Int64")
    return _drop_repeated_episodes(df).drop(columns=_SWEEP_INDEX).reset_index(drop=True)


# What makes two rows the same episode. A sweep such as `sampler=normal,cubic sampler.num_knots=4,8`
# runs Normal (which has no knots) once per knot count: counting both would double its weight.
EPISODE_IDENTITY: tuple[str, ...] = column_names(identity=True)


_SWEEP_INDEX = "_sweep_index"  # which of load_runs' dirs a row came from (not a column of the result)


def _drop_repeated_episodes(df: "pd.DataFrame") -> "pd.DataFrame":
    keys = [k for k in EPISODE_IDENTITY if k in df.columns]
    repeated = df.duplicated(subset=[*keys, _SWEEP_INDEX], keep="first")
    if repeated.any():
        warnings.warn(
            f"{int(repeated.sum())} repeated episode(s) (same {', '.join(keys)}) counted once: "
            + ", ".join(sorted(set(df.loc[repeated, "run_dir"]))),
            stacklevel=3,
        )
    kept = df[~repeated]
    across_dirs = kept.duplicated(subset=keys, keep=False)
    if across_dirs.any():
        warnings.warn(
            f"{int(across_dirs.sum())} rows are the same episodes (settings and seed) from different sweep dirs, "
            "counted once per dir as repeated draws; check with python -m mppi_torch.analysis.replicate that "
            "their outcomes are no more alike than independent episodes'",
            stacklevel=3,
        )
    return kept


# ---------------------------------------------------------------- statistics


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


# ---------------------------------------------------------------- formatting

MISSING = "-"


def _fmt(value: Any, digits: int) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return MISSING
    return f"{float(value):.{digits}f}"


def _fmt_pct(value: float) -> str:
    if math.isnan(value):
        return MISSING
    return f"{value:.0f}" if abs(value - round(value)) < 1e-9 else f"{value:.1f}"


def _pm(mean: float, std: float, digits: int) -> str:
    if math.isnan(mean):
        return MISSING
    return _fmt(mean, digits) if math.isnan(std) else f"{_fmt(mean, digits)} ± {_fmt(std, digits)}"


def _ci(low: float, high: float, fmt) -> str:
    return "" if math.isnan(low) or math.isnan(high) else f" [{fmt(low)}, {fmt(high)}]"


def format_table(summary: "pd.DataFrame", task: str, *, ci: bool = False, steps: str = "capped") -> str:
    """Markdown table for one task, laid out like the paper's Tables I-III.

    ``ci=True`` appends 95 % intervals in brackets, e.g. ``100 [57, 100]``. ``steps`` picks the
    steps statistic: ``"capped"`` (paper), ``"success"`` or ``"recorded"``. Undefined cells are ``-``.
    """
    if steps not in ("capped", "success", "recorded"):
        raise ValueError(f"steps must be 'capped', 'success' or 'recorded', got {steps!r}")
    rows = summary[summary["task"] == task]
    if rows.empty:
        raise ValueError(f"task {task!r} not in summary (tasks: {sorted(summary['task'].unique())})")
    lines = [
        "| Method | Success (%) | Steps to Goal | Time (ms) |",
        "| --- | ---: | ---: | ---: |",
    ]
    for r in rows.itertuples(index=False):
        success = _fmt_pct(r.success_pct)
        step_cell = _pm(getattr(r, f"steps_{steps}_mean"), getattr(r, f"steps_{steps}_std"), 1)
        time_cell = _pm(r.ms_mean, r.ms_std, 2)
        if ci:
            success += _ci(r.success_ci_low, r.success_ci_high, lambda v: f"{v:.0f}")
            if steps == "capped":
                step_cell += _ci(r.steps_capped_ci_low, r.steps_capped_ci_high, lambda v: _fmt(v, 1))
            time_cell += _ci(r.ms_ci_low, r.ms_ci_high, lambda v: _fmt(v, 2))
        lines.append(f"| {r.method} | {success} | {step_cell} | {time_cell} |")
    return "\n".join(lines) + "\n"


def timing_notes(settings: dict[str, str]) -> list[str]:
    """What a table's Time means when it is not one controller alone (settings: :func:`sweep_settings`)."""
    notes = []
    if "," in settings.get("backend", ""):
        notes.append("Pooled backends: each cell's episodes come from all of them, and its Time mixes their costs; "
                     "read Time in each backend's own report.")
    batch_sizes = [int(v) for v in settings.get("batch_size", "").split(", ") if v.isdigit()]
    if any(b > 1 for b in batch_sizes):
        notes.append("Batched run: its Time is one lockstep MPPI iteration of all the episodes of a job together "
                     "(batch_size of them), with other jobs sharing the device; one controller's latency is "
                     "measured by `bench/bench_backends.py`.")
    return notes


def version_notes(settings: dict[str, str]) -> list[str]:
    """A warning for each package whose version differs between the rows (settings: :func:`sweep_settings`)."""
    from ..versions import VERSION_COLUMNS

    return [f"Mixed {dist} versions ({settings[dist]}): the cells pool episodes of different releases."
            for dist in VERSION_COLUMNS.values() if "," in settings.get(dist, "")]


def format_tables(
    summary: "pd.DataFrame", *, settings: dict[str, str] | None = None, source: str | None = None, ci: bool = True
) -> str:
    """All tasks' tables as one Markdown document, each under a heading, with the sweep's settings."""
    parts = ["# MPPI sampling-strategy results", ""]
    if source is not None:
        parts.append(f"Sweep: `{source}`  ")
    if settings:
        parts.append(", ".join(f"{k} = {v}" for k, v in settings.items()))
    parts += [
        "",
        "Steps to Goal: mean ± std over all episodes, failures counted at the step cap; "
        "Time: mean ± pooled per-iteration std (ms per MPPI iteration; runs whose trace records `timing_warmup` "
        "leave out each process's first, graph-capturing iteration); "
        f"brackets: 95 % CIs (Wilson for success, bootstrap of the mean otherwise); "
        f"std with ddof={summary.attrs.get('ddof', 1)}; "
        "`-`: undefined.",
        "",
    ]
    for note in timing_notes(settings or {}) + version_notes(settings or {}):
        parts += [note, ""]
    for task in ordered(summary["task"], TASK_ORDER):
        n = summary.loc[summary["task"] == task, "n"]
        lo, hi = int(n.min()), int(n.max())
        count = f"{lo}" if lo == hi else f"{lo}-{hi}"
        plural = "" if hi == 1 else "s"
        parts += [f"## {TASK_TITLES.get(task, task)} (`{task}`, {count} episode{plural} per method)", ""]
        parts += [format_table(summary, task, ci=ci), ""]
    return "\n".join(parts)


def to_csv_text(df: "pd.DataFrame") -> str:
    """CSV text with undefined values as empty cells (never 'NaN')."""
    return df.to_csv(index=False, na_rep="", float_format="%.10g")


def write_csv(df: "pd.DataFrame", path: str | os.PathLike) -> Path:
    """Write ``df`` as CSV atomically (temp file, then rename); undefined values become empty cells."""
    from ..io import write_text

    return write_text(path, to_csv_text(df))
