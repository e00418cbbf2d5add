"""Sweep results -> tidy episodes: finding and reading a sweep's rows into one typed DataFrame, its repeats counted once."""

from __future__ import annotations

import json
import math
import os
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Sequence

import numpy as np

from ..rows import column_defaults, column_names

if TYPE_CHECKING:  # pandas is imported lazily so importing the package stays cheap
    import pandas as pd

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
    # a fixed latency of one step, named '1 steps' by rows written before the singular, pools with today's
    from ..realtime import OLD_FIXED_SOURCES

    for old, new in OLD_FIXED_SOURCES.items():
        if "latency_source" in df:  # only where some row records a latency
            df["latency_source"] = df["latency_source"].replace(old, new)
        df["method"] = df["method"].map(lambda m, o=old, n=new: m.replace(f"realtime={o}", f"realtime={n}")
                                        if isinstance(m, str) else m)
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
