"""Optimizers compared: every sampler under every update rule, against MPPI with the same sampler.

A result row's ``optimizer`` column names its update rule (``conf/optimizer/``); ``mppi`` is the
paper's. :func:`compare_optimizers` puts every (task, sampler, optimizer) cell beside the same
sampler's MPPI cell (success with its Wilson 95 % interval, two-sided Fisher exact p, steps to goal,
action rate, jerk, ms per iteration); :func:`sampler_ranks` ranks the samplers within each
optimizer, so a reader sees whether the paper's ranking survives another update rule, and
:func:`best_pairs` names each task's best sampler x optimizer pair and whether it beats MPPI +
CubicSpline-k4.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..labels import optimizer_parameters, qualifiers_of, without_qualifier
from .compare import cells_against_baseline, fisher_exact_p, format_p
from .tables import TASK_ORDER, ordered

if TYPE_CHECKING:
    import pandas as pd

BASELINE = "mppi"  # the paper's update rule
REFERENCE_SAMPLER = "CubicSpline-k4"  # the paper's winner, the pair every other is held against

OPTIMIZER_COLUMNS: tuple[str, ...] = (
    "task", "method", "optimizer", "label", "successes", "n", "success_pct", "success_ci_low", "success_ci_high",
    "p_vs_mppi", "steps_success_mean", "steps_success_std", "steps_capped_mean", "action_rate_mean",
    "jerk_rms_mean", "ms_mean", "rank",
)


def sampler_of(label: str) -> str:
    """The sampler's method name in a label, without the optimizer's prefix: 'CEM / CubicSpline-k4'
    -> 'CubicSpline-k4' (an MPPI label has none)."""
    return label.split(" / ", 1)[1] if " / " in label else label


def compare_optimizers(df: "pd.DataFrame", summary: "pd.DataFrame") -> "pd.DataFrame":
    """One row per (task, sampler, optimizer) with OPTIMIZER_COLUMNS (percentages in 0-100).

    df: the episodes (`load_runs`); summary: `summarize(df)`. ``p_vs_mppi`` is NaN on MPPI's rows and
    where the sampler has no MPPI episodes. ``rank``: the sampler's place within its task and
    optimizer (1 = best: most successes, then fewer capped steps to goal).
    """
    import pandas as pd

    if "optimizer" not in df.columns:
        raise ValueError("the results have no 'optimizer' column: they compare no optimizers")
    keys = _optimizer_param_names(set(df["optimizer"]))
    # an optimizer's own settings (CEM's std_floor=1) belong to the optimizer: its cell sits beside
    # MPPI with the bare sampler, as "cem (std_floor=1)"
    settings = [optimizer + "".join(f" ({q})" for q in _qualifiers_among(label, keys))
                for optimizer, label in zip(df["optimizer"], df["method"])]
    rows = cells_against_baseline(df.assign(optimizer=settings), summary, "optimizer", BASELINE,
                                  lambda label: _without_qualifiers(sampler_of(label), keys))
    for row in rows:
        row["p_vs_mppi"] = row.pop("p_vs_baseline")
    table = pd.DataFrame(rows, columns=[c for c in OPTIMIZER_COLUMNS if c != "rank"])
    table["rank"] = sampler_ranks(table)
    return table[list(OPTIMIZER_COLUMNS)]


def _optimizer_param_names(names: set[str]) -> set[str]:
    """The constructor parameters of the optimizers with these config names (a plug-in optimizer not
    registered in this process adds none)."""
    keys: set[str] = set()
    for name in names:
        try:
            keys |= set(optimizer_parameters(name))
        except ValueError:
            continue
    return keys


def _qualifiers_among(label: str, keys: set[str]) -> list[str]:
    """The qualifiers of ``label`` that set one of ``keys`` ('std_floor=1'), in label order."""
    return [q for q in qualifiers_of(label) if q.split("=", 1)[0] in keys]


def _without_qualifiers(label: str, keys: set[str]) -> str:
    """``label`` without its qualifiers that set one of ``keys``."""
    for q in _qualifiers_among(label, keys):
        label = without_qualifier(label, q.split("=", 1)[0])
    return label


def sampler_ranks(table: "pd.DataFrame") -> "pd.Series":
    """Each row's rank among the samplers of its task and optimizer: 1 + the number of samplers with a
    higher success rate, or the same rate in fewer steps to goal (failures at the cap)."""
    import pandas as pd

    ranks = pd.Series(0, index=table.index, dtype=int)
    for _, group in table.groupby(["task", "optimizer"]):
        keys = list(zip(-group["success_pct"], group["steps_capped_mean"]))
        for index, key in zip(group.index, keys):
            ranks[index] = 1 + sum(other < key for other in keys)
    return ranks


def best_pairs(table: "pd.DataFrame") -> "pd.DataFrame":
    """Per task the best sampler x optimizer pair (most successes, then fewest capped steps) and how it
    stands against MPPI + CubicSpline-k4: columns task, label, successes, n, success_pct, CI,
    steps_capped_mean, reference_successes, reference_n, reference_steps_capped_mean, p_vs_reference,
    ``beats_reference`` (more successes at Fisher p < 0.05: the only win this table tests) and
    ``verdict``: ``reference`` (the best pair is MPPI + CubicSpline-k4), ``beats``, ``fewer_steps`` (the
    same success rate in fewer capped steps, a difference no test here backs) or ``not_better``."""
    import pandas as pd

    rows = []
    for task in ordered(table["task"], TASK_ORDER):
        dt = table[table["task"] == task]
        best = dt.sort_values(["success_pct", "steps_capped_mean"], ascending=[False, True]).iloc[0]
        ref = dt[(dt["optimizer"] == BASELINE) & (dt["method"] == REFERENCE_SAMPLER)]
        row = {"task": task, "label": best["label"], "successes": int(best["successes"]), "n": int(best["n"]),
               "success_pct": best["success_pct"], "success_ci_low": best["success_ci_low"],
               "success_ci_high": best["success_ci_high"], "steps_capped_mean": best["steps_capped_mean"],
               "reference_successes": math.nan, "reference_n": math.nan, "reference_steps_capped_mean": math.nan,
               "p_vs_reference": math.nan, "beats_reference": False, "verdict": "no_reference"}
        if not ref.empty:
            r = ref.iloc[0]
            p = fisher_exact_p(row["successes"], row["n"], int(r["successes"]), int(r["n"]))
            beats = bool(row["success_pct"] > r["success_pct"] and p < 0.05)
            if best.name == r.name:
                verdict = "reference"
            elif beats:
                verdict = "beats"
            elif row["success_pct"] == r["success_pct"] and row["steps_capped_mean"] < r["steps_capped_mean"]:
                verdict = "fewer_steps"
            else:
                verdict = "not_better"
            row.update(reference_successes=int(r["successes"]), reference_n=int(r["n"]),
                       reference_steps_capped_mean=float(r["steps_capped_mean"]), p_vs_reference=p,
                       beats_reference=beats, verdict=verdict)
        rows.append(row)
    return pd.DataFrame(rows)


def format_optimizer_table(table: "pd.DataFrame", task: str) -> str:
    """Markdown table of `compare_optimizers` for one task: a sampler's optimizers under its MPPI row."""
    lines = ["| Sampler | Optimizer | successes | success [95% Wilson CI] | p vs MPPI | rank | steps to goal (successes) "
             "| action rate | jerk RMS | ms / iteration |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in table[table["task"] == task].itertuples():
        steps = "-" if math.isnan(r.steps_success_mean) else (
            f"{r.steps_success_mean:.0f}" + ("" if math.isnan(r.steps_success_std) else f" ± {r.steps_success_std:.0f}"))
        jerk = "-" if math.isnan(r.jerk_rms_mean) else f"{r.jerk_rms_mean:.1f}"
        lines.append(f"| {r.method} | {r.optimizer} | {r.successes}/{r.n} | {r.success_pct:.0f}% "
                     f"[{r.success_ci_low:.0f}, {r.success_ci_high:.0f}] | {format_p(r.p_vs_mppi)} | {r.rank} | {steps} "
                     f"| {r.action_rate_mean:.4f} | {jerk} | {r.ms_mean:.1f} |")
    return "\n".join(lines)


def format_best_pairs(best: "pd.DataFrame") -> str:
    """The answer, a line per task: the best pair with its interval, and whether it beats MPPI + k4."""
    lines = []
    for r in best.itertuples():
        pair = r.label if " / " in r.label else f"MPPI / {r.label}"
        head = (f"- **{r.task}**: best pair {pair}, {r.successes}/{r.n} = {r.success_pct:.0f}% "
                f"[{r.success_ci_low:.0f}, {r.success_ci_high:.0f}], {r.steps_capped_mean:.0f} steps (capped mean)")
        reference = f"MPPI + {REFERENCE_SAMPLER}"
        against = (f"{r.reference_successes}/{r.reference_n}, {r.reference_steps_capped_mean:.0f} steps, "
                   f"Fisher p = {format_p(r.p_vs_reference)}")
        tail = {"no_reference": f"; no {reference} cell to hold it against",
                "reference": f": {reference} itself",
                "beats": f"; beats {reference} ({against})",
                "fewer_steps": f"; the success rate of {reference} in fewer steps ({against}; the steps untested)",
                "not_better": f"; not better than {reference} ({against})"}[r.verdict]
        lines.append(head + tail)
    return "\n".join(lines)
