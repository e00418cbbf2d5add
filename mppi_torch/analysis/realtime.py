"""The real-time study: success against N under each machine's latency, each machine's best N, and
the machines' best cells against one another.

A latency-charged row (``realtime`` other than ``off``, `mppi_torch.realtime`) names its machine in
``latency_source`` (the bench's, e.g. ``cpu16``, or ``4 steps`` for a fixed latency) and its latency
in control steps in ``latency_steps``; its method label carries the machine as a ``realtime=``
qualifier, which :func:`compare_realtime` strips so that one method's cells line up across machines.
A cell is (task, method, machine, N): its success with the Wilson 95 % interval, its latency, its
steps to goal, and the two-sided Fisher exact p against the same method's best cell on that machine.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..labels import without_qualifier
from .compare import fisher_exact_p, format_p
from .tables import METHOD_ORDER, TASK_ORDER, _as_bool, ordered, wilson_interval

if TYPE_CHECKING:
    import pandas as pd

REALTIME_COLUMNS: tuple[str, ...] = (
    "task", "method", "machine", "N", "latency_steps", "successes", "n", "success_pct", "success_ci_low",
    "success_ci_high", "steps_success_mean", "steps_capped_mean", "p_vs_best_n",
)


def latency_charged(df: "pd.DataFrame") -> "pd.DataFrame":
    """The rows of ``df`` whose closed loop paid for planning time (none if it has no ``realtime`` column)."""
    if "realtime" not in df.columns:
        return df.iloc[0:0]
    return df[df["realtime"].fillna("off").astype(str) != "off"]


def _better(a: dict, b: dict) -> bool:
    """Whether cell ``a`` beats ``b``: a higher success rate, or the same in fewer capped steps."""
    return (a["success_pct"], -a["steps_capped_mean"]) > (b["success_pct"], -b["steps_capped_mean"])


def compare_realtime(df: "pd.DataFrame") -> "pd.DataFrame":
    """One row per latency-charged (task, method, machine, N) cell with REALTIME_COLUMNS.

    df: the episodes (`tables.load_runs`). ``latency_steps``: the cell's median latency (steps);
    steps: over successes, and with failures at the row's ``max_steps`` (capped); ``p_vs_best_n``:
    Fisher against the same (task, method, machine)'s best cell (NaN on that cell itself).
    """
    import pandas as pd

    charged = latency_charged(df)
    if charged.empty:
        raise ValueError("the results have no latency-charged rows (realtime=off everywhere): no real-time table")
    cells = charged.assign(base=[without_qualifier(m, "realtime") for m in charged["method"]],
                           machine=charged["latency_source"].astype(str))
    rows = []
    for (task, base, machine, n_samples), dc in cells.groupby(["task", "base", "machine", "N"], sort=False):
        success = _as_bool(dc["success"])
        steps = dc["steps_to_goal"].astype(float).to_numpy()
        capped = np.where(success, steps, dc["max_steps"].astype(float).to_numpy())
        k, n = int(success.sum()), len(success)
        low, high = wilson_interval(k, n)
        rows.append({
            "task": task, "method": base, "machine": machine, "N": int(n_samples),
            "latency_steps": float(np.median(dc["latency_steps"].astype(float))), "successes": k, "n": n,
            "success_pct": 100.0 * k / n, "success_ci_low": 100.0 * low, "success_ci_high": 100.0 * high,
            "steps_success_mean": float(steps[success].mean()) if k else math.nan,
            "steps_capped_mean": float(capped.mean()), "p_vs_best_n": math.nan,
        })
    rows.sort(key=lambda r: r["N"])  # a tie goes to the smaller N
    for group in _groups(rows, ("task", "method", "machine")):
        best = _best(group)
        for row in group:
            if row is not best:
                row["p_vs_best_n"] = fisher_exact_p(row["successes"], row["n"], best["successes"], best["n"])
    table = pd.DataFrame(rows, columns=list(REALTIME_COLUMNS))
    order = {t: i for i, t in enumerate(ordered(table["task"], TASK_ORDER))}
    methods = {m: i for i, m in enumerate(ordered(table["method"], METHOD_ORDER))}
    return (table.assign(_t=table["task"].map(order), _m=table["method"].map(methods))
            .sort_values(["_t", "_m", "machine", "N"]).drop(columns=["_t", "_m"]).reset_index(drop=True))


def _groups(rows: list[dict], keys: tuple[str, ...]) -> list[list[dict]]:
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in keys), []).append(row)
    return list(groups.values())


def _best(cells: list[dict]) -> dict:
    best = cells[0]
    for cell in cells[1:]:
        if _better(cell, best):
            best = cell
    return best


def best_cells(table: "pd.DataFrame") -> "pd.DataFrame":
    """Per (task, method, machine) the best N (most successes, then fewest capped steps; the smaller
    N on a tie), and ``p_vs_best_machine``: Fisher against the best machine's best cell of the same
    (task, method) (NaN on that one), ``best_machine`` naming it."""
    import pandas as pd

    rows = [dict(r) for r in table.sort_values("N").to_dict("records")]
    best = [_best(group) for group in _groups(rows, ("task", "method", "machine"))]
    out = []
    for group in _groups(best, ("task", "method")):
        top = _best(group)
        for cell in group:
            p = math.nan if cell is top else fisher_exact_p(cell["successes"], cell["n"], top["successes"], top["n"])
            out.append({**cell, "best_machine": top["machine"], "p_vs_best_machine": p})
    return pd.DataFrame(out)


def _steps(value: float) -> str:
    return "-" if math.isnan(value) else f"{value:.0f}"


def format_realtime_table(table: "pd.DataFrame", task: str) -> str:
    """Markdown table of one task's cells: a row per method, machine and N."""
    lines = ["| Method | machine | N | latency (steps) | successes | success [95% Wilson CI] | p vs the machine's best N "
             "| steps to goal (successes) | steps (failures at the cap) |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in table[table["task"] == task].itertuples():
        lines.append(f"| {r.method} | {r.machine} | {r.N} | {r.latency_steps:g} | {r.successes}/{r.n} "
                     f"| {r.success_pct:.0f}% [{r.success_ci_low:.0f}, {r.success_ci_high:.0f}] | {format_p(r.p_vs_best_n)} "
                     f"| {_steps(r.steps_success_mean)} | {_steps(r.steps_capped_mean)} |")
    return "\n".join(lines)


def format_best_cells(best: "pd.DataFrame") -> str:
    """The answer, a line per task and method: each machine's best N with its interval, and each
    machine against the best machine (Fisher p)."""
    lines = []
    for task in ordered(best["task"], TASK_ORDER):
        bt = best[best["task"] == task]
        for method in ordered(bt["method"], METHOD_ORDER):
            cells = bt[bt["method"] == method].sort_values(["success_pct", "steps_capped_mean"], ascending=[False, True])
            parts = []
            for r in cells.itertuples():
                p = format_p(r.p_vs_best_machine)
                against = "" if math.isnan(r.p_vs_best_machine) else (
                    f", p {p if p.startswith('<') else '= ' + p} against {r.best_machine}")
                parts.append(f"{r.machine}: N = {r.N} (L = {r.latency_steps:g}), {r.successes}/{r.n} = "
                             f"{r.success_pct:.0f}% [{r.success_ci_low:.0f}, {r.success_ci_high:.0f}]{against}")
            lines.append(f"- **{task}, {method}**: " + "; ".join(parts))
    return "\n".join(lines)
