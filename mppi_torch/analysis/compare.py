"""Which method wins, and by how much: success pooled over chosen cells, each method against the best.

A robustness sweep has 5 episodes per (magnitude, method) cell, too few to rank methods cell by
cell. Pooling the cells where a disturbance bites (pushes of 16-32 N s, say) gives 15 episodes per
method; `compare_success` reports each method's successes with its Wilson 95 % interval and the
two-sided Fisher exact p-value of its 2x2 table against the best method's.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

from .tables import METHOD_ORDER, TASK_ORDER, _as_bool, ordered, wilson_interval

if TYPE_CHECKING:
    import pandas as pd

COMPARISON_COLUMNS: tuple[str, ...] = (
    "task", "method", "successes", "n", "success_pct", "success_ci_low", "success_ci_high", "best", "p_vs_best",
)


def fisher_exact_p(successes_a: int, n_a: int, successes_b: int, n_b: int) -> float:
    """Two-sided Fisher exact p-value of the 2x2 table [[s_a, n_a - s_a], [s_b, n_b - s_b]]
    (scipy.stats.fisher_exact: the sum of the probabilities of the tables with the same margins
    that are no more likely than the observed one)."""
    for name, s, n in (("a", successes_a, n_a), ("b", successes_b, n_b)):
        if n < 1 or not 0 <= s <= n:
            raise ValueError(f"group {name}: successes={s} of n={n}; need n >= 1 and 0 <= successes <= n")
    from scipy.stats import fisher_exact

    _, p = fisher_exact([[successes_a, n_a - successes_a], [successes_b, n_b - successes_b]], alternative="two-sided")
    return min(1.0, float(p))


def format_p(p: float) -> str:
    """A p-value for a table: 3 decimals, "< 0.001" below that (0.000 would read as impossible),
    "-" for NaN (the reference row itself)."""
    if math.isnan(p):
        return "-"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def pool_cells(df: "pd.DataFrame", where: Mapping[str, Sequence] | None = None) -> "pd.DataFrame":
    """The episodes whose column values lie in ``where`` ({column: values}); all of them if None.

    Raises ValueError naming the column and the values found when a column is missing or a value
    matches no episode, so a typo never pools nothing silently.
    """
    if not where:
        return df
    import pandas as pd

    keep = None
    for column, values in where.items():
        if column not in df.columns:
            raise ValueError(f"no column {column!r} in the results; columns: {sorted(df.columns)}")
        series = df[column]
        found = sorted(series.dropna().unique().tolist())
        if pd.api.types.is_numeric_dtype(series):
            try:
                wanted = [float(v) for v in values]
            except (TypeError, ValueError):
                raise ValueError(f"{column}={list(values)}: not numbers; values found: {found}") from None
            series = series.astype(float)
        else:
            wanted = [str(v) for v in values]
            series = series.astype(str)
        missing = [v for v in wanted if not (series == v).any()]
        if missing:
            raise ValueError(f"{column}={missing} matches no episode; values found: {found}")
        mask = series.isin(wanted)
        keep = mask if keep is None else keep & mask
    return df[keep]


def compare_success(df: "pd.DataFrame", where: Mapping[str, Sequence] | None = None) -> "pd.DataFrame":
    """Per task: each method's pooled success, best first, and Fisher's p against the best.

    Returns one row per (task, method) with COMPARISON_COLUMNS (percentages in 0-100). The best
    method has the highest success rate; ties go to more episodes, then the paper's method order.
    ``p_vs_best`` is NaN on the best method's own row.
    """
    import pandas as pd

    cells = pool_cells(df, where)
    rows = []
    for task in ordered(cells["task"], TASK_ORDER):
        dt = cells[cells["task"] == task]
        counts = []
        for rank, method in enumerate(ordered(dt["method"], METHOD_ORDER)):
            success = _as_bool(dt[dt["method"] == method]["success"])
            counts.append((method, int(success.sum()), len(success), rank))
        counts.sort(key=lambda c: (-c[1] / c[2], -c[2], c[3]))
        best, best_k, best_n, _ = counts[0]
        for method, k, n, _ in counts:
            low, high = wilson_interval(k, n)
            rows.append({
                "task": task, "method": method, "successes": k, "n": n, "success_pct": 100.0 * k / n,
                "success_ci_low": 100.0 * low, "success_ci_high": 100.0 * high, "best": best,
                "p_vs_best": math.nan if method == best else fisher_exact_p(best_k, best_n, k, n),
            })
    return pd.DataFrame(rows, columns=list(COMPARISON_COLUMNS))


def format_comparison(comparison: "pd.DataFrame", task: str, where: Mapping[str, Sequence] | None = None) -> str:
    """Markdown table of `compare_success` for one task, with the pooled cells in its heading line."""
    rows = comparison[comparison["task"] == task]
    cells = "; ".join(f"{c} in {{{', '.join(str(v) for v in vs)}}}" for c, vs in _beyond_task(where).items())
    cells = cells or "all episodes of the task"
    lines = [f"Pooled over {cells}; p: two-sided Fisher exact test against {rows['best'].iloc[0]}.", "",
             "| Method | successes | success [95% Wilson CI] | p vs best |", "| --- | ---: | ---: | ---: |"]
    for r in rows.itertuples():
        lines.append(f"| {r.method} | {r.successes}/{r.n} | {r.success_pct:.0f}% [{r.success_ci_low:.0f}, "
                     f"{r.success_ci_high:.0f}] | {format_p(r.p_vs_best)} |")
    return "\n".join(lines)


def _beyond_task(where: Mapping[str, Sequence] | None) -> dict[str, Sequence]:
    """The selection without ``task``: a comparison is always made within one task, so selecting
    tasks only says which sections exist."""
    return {c: vs for c, vs in (where or {}).items() if c != "task"}


def pooled_cells_label(where: Mapping[str, Sequence] | None) -> str:
    """The selection as text, e.g. ``"push_impulse=16,24,32"``; "" when it selects nothing but tasks."""
    return "; ".join(f"{c}={','.join(str(v) for v in vs)}" for c, vs in _beyond_task(where).items())


def parse_pool(spec: str) -> dict[str, list[str]]:
    """``"push_impulse=16,24,32"`` -> {"push_impulse": ["16", "24", "32"]} (values cast in pool_cells)."""
    column, sep, values = spec.partition("=")
    if not sep or not column.strip() or not values.strip():
        raise ValueError(f"--pool {spec!r}: expected COLUMN=V1,V2,... (e.g. push_impulse=16,24,32)")
    return {column.strip(): [v.strip() for v in values.split(",") if v.strip()]}


def cells_against_baseline(df: "pd.DataFrame", summary: "pd.DataFrame", column: str, baseline: str,
                           base_of: Callable[[str], str]) -> list[dict]:
    """Every (task, base method, ``column`` value) cell beside the same base method's ``baseline`` cell.

    A planner preset beside the faithful planner, an optimizer beside MPPI: the rows' ``column``
    names the variant, and ``base_of(label)`` strips what the variant adds to a method label. Each
    dict holds task, method (the base), the column's value, label, successes, n, success_pct,
    success_ci_low/high (Wilson 95 %, percent), ``p_vs_baseline`` (two-sided Fisher exact against the
    baseline cell; NaN on the baseline row and where the method has no baseline episodes),
    steps_success_mean/std, steps_capped_mean, action_rate_mean, ms_mean (from ``summary``, by label)
    and jerk_rms_mean (the cell's episodes; NaN where the rows lack it). A cell whose episodes carry
    several labels (another setting varies in it too) is refused.
    """
    import numpy as np

    by_label = summary.set_index(["task", "method"])
    cells = df.assign(base=[base_of(m) for m in df["method"]])
    rows = []
    for task in ordered(cells["task"], TASK_ORDER):
        dt = cells[cells["task"] == task]
        for method in ordered(dt["base"], METHOD_ORDER):
            dm = dt[dt["base"] == method]
            reference = _as_bool(dm[dm[column] == baseline]["success"])
            for value in [baseline] + sorted(set(dm[column]) - {baseline}):
                dv = dm[dm[column] == value]
                if dv.empty:
                    continue
                labels = sorted(set(dv["method"]))
                if len(labels) > 1:
                    raise ValueError(f"{task}, {method}, {column}={value}: one cell holds several settings "
                                     f"{labels}; report them apart")
                success = _as_bool(dv["success"])
                k, n = int(success.sum()), len(success)
                low, high = wilson_interval(k, n)
                s = by_label.loc[(task, labels[0])]
                p = (fisher_exact_p(k, n, int(reference.sum()), len(reference))
                     if value != baseline and len(reference) else math.nan)
                jerk = dv["jerk_rms"].astype(float).to_numpy() if "jerk_rms" in dv else np.array([])
                rows.append({
                    "task": task, "method": method, column: value, "label": labels[0], "successes": k, "n": n,
                    "success_pct": 100.0 * k / n, "success_ci_low": 100.0 * low, "success_ci_high": 100.0 * high,
                    "p_vs_baseline": p, "steps_success_mean": s["steps_success_mean"],
                    "steps_success_std": s["steps_success_std"], "steps_capped_mean": s["steps_capped_mean"],
                    "action_rate_mean": s["action_rate_mean"], "ms_mean": s["ms_mean"],
                    "jerk_rms_mean": float(np.nanmean(jerk)) if np.isfinite(jerk).any() else math.nan,
                })
    return rows
