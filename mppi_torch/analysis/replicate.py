"""Two runs of the same sweep, episode by episode: how often the same seed gives the same outcome.

MuJoCo Warp on CUDA is not run-to-run deterministic (float atomics change the summation order),
so a closed-loop episode with a fixed seed is a draw, and two GPU runs of one grid with the same
seeds (same sampler noise: CUDA generators) are correlated repeats, not independent episodes.
`replicate_agreement` measures that: per cell, the successes of each run, how many seeds end the
same way, and how many successes repeat to the step. Pool such repeats with care; a CPU run draws
other noise (CPU generators) and is a separate sample.

    python -m mppi_torch.analysis.replicate SWEEP_A SWEEP_B [--name-a H100 --name-b H200]

With ``--ignore COLUMN`` it pairs the seeds of two sweeps that differ in that setting (e.g.
``--ignore nominal_mode``: the same episodes with the paper's and the knot-space warm start).
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Sequence

from .tables import EPISODE_IDENTITY, METHOD_ORDER, TASK_ORDER, _as_bool, load_runs, ordered

if TYPE_CHECKING:
    import pandas as pd

# an episode's settings: its identity without the seed (matched separately) and the backend (a
# repeat may run on another one)
SETTING_COLUMNS: tuple[str, ...] = tuple(c for c in EPISODE_IDENTITY if c not in ("seed", "backend"))
AGREEMENT_COLUMNS: tuple[str, ...] = ("cell", "n", "successes_a", "successes_b", "same_outcome", "same_if_independent",
                                      "same_steps")


def _episode_keys(first: "pd.DataFrame", second: "pd.DataFrame", ignore: Sequence[str] = ()) -> list[str]:
    """The settings both runs record for every episode, less `ignore` (older results files lack the
    disturbance columns: there they were the defaults, so such a column cannot tell episodes apart)."""
    return [c for c in SETTING_COLUMNS if c not in ignore
            and all(c in df.columns and df[c].notna().all() for df in (first, second))] + ["seed"]


def _with_keys(df: "pd.DataFrame", keys: Sequence[str]) -> "pd.DataFrame":
    import pandas as pd

    out = df.copy()
    for key in keys:  # 0 and 0.0 (an int column in one file, float in another) are one setting
        if pd.api.types.is_numeric_dtype(out[key]) and not pd.api.types.is_bool_dtype(out[key]):
            values = out[key].astype(float)
            whole = bool((values == values.round()).all())
            out[key] = values.map(lambda v: str(int(v)) if whole else repr(v))
        else:
            out[key] = out[key].astype(str)
    return out


def _natural(text: str) -> tuple:
    """Sort key: numbers by value (8 before 24), other text after them, alphabetically."""
    try:
        return (0, float(text), "")
    except ValueError:
        return (1, 0.0, text)


def replicate_agreement(first: "pd.DataFrame", second: "pd.DataFrame", ignore: Sequence[str] = ()) -> "pd.DataFrame":
    """Per cell (settings without the seed) of the episodes both runs hold: AGREEMENT_COLUMNS.

    ``cell`` is ``"task, method[, column=value ...]"`` (only the columns that vary); ``same_outcome``
    counts seeds whose success flag agrees; ``same_if_independent`` is how many would agree if the
    two runs were independent draws at the cell's pooled success rate p, n (p^2 + (1 - p)^2): an
    agreement well above it means the seed carries over; ``same_steps`` counts the seeds that
    succeeded in both runs at the same step. The last row, cell ``"all"``, sums the cells.
    ignore: settings (of SETTING_COLUMNS) in which the two runs may differ, so that their seeds pair up.
    Raises ValueError when the two runs share no episode (different grids, or different seeds), or
    for an unknown column in `ignore`.
    """
    import pandas as pd

    unknown = [c for c in ignore if c not in SETTING_COLUMNS]
    if unknown:
        raise ValueError(f"cannot ignore {unknown}: not an episode setting; valid: {list(SETTING_COLUMNS)}")
    keys = _episode_keys(first, second, ignore)
    a, b = _with_keys(first, keys), _with_keys(second, keys)
    for name, df in (("first", a), ("second", b)):
        duplicated = df.duplicated(keys)
        if duplicated.any():
            raise ValueError(f"the {name} run holds {int(duplicated.sum())} repeated episodes (same settings and "
                             f"seed), e.g. {df[duplicated].iloc[0][keys].to_dict()}; give one run per side")
    both = a.merge(b, on=keys, suffixes=("_a", "_b"))
    if both.empty:
        raise ValueError(f"the two runs share no episode (matched on {keys}); seeds: "
                         f"{sorted(a['seed'].unique())} against {sorted(b['seed'].unique())}")
    success_a, success_b = _as_bool(both["success_a"]), _as_bool(both["success_b"])
    both["_same_outcome"] = success_a == success_b
    both["_same_steps"] = success_a & success_b & (both["steps_to_goal_a"] == both["steps_to_goal_b"])
    both["_success_a"], both["_success_b"] = success_a, success_b
    rows = []
    for task in ordered(both["task"], TASK_ORDER):
        for method in ordered(both[both["task"] == task]["method"], METHOD_ORDER):
            group = both[(both["task"] == task) & (both["method"] == method)]
            # a setting that differs only between tasks (each task's plant cone) names no cell
            varying = [k for k in keys if k not in ("task", "method", "seed") and group[k].nunique() > 1]
            cells = list(group.groupby(varying)) if varying else [((), group)]
            cells = [((v if isinstance(v, tuple) else (v,)), c) for v, c in cells]
            for values, cell in sorted(cells, key=lambda vc: tuple(map(_natural, vc[0]))):
                label = ", ".join([task, method, *(f"{k}={v}" for k, v in zip(varying, values))])
                rows.append(_counts(label, cell))
    total = {"cell": "all", **{c: sum(r[c] for r in rows) for c in AGREEMENT_COLUMNS[1:]}}
    return pd.DataFrame([*rows, total], columns=list(AGREEMENT_COLUMNS))


def _counts(label: str, cell: "pd.DataFrame") -> dict:
    n, successes_a, successes_b = len(cell), int(cell["_success_a"].sum()), int(cell["_success_b"].sum())
    p = (successes_a + successes_b) / (2 * n)
    return {"cell": label, "n": n, "successes_a": successes_a, "successes_b": successes_b,
            "same_outcome": int(cell["_same_outcome"].sum()), "same_if_independent": n * (p * p + (1 - p) * (1 - p)),
            "same_steps": int(cell["_same_steps"].sum())}


def format_agreement(agreement: "pd.DataFrame", name_a: str = "A", name_b: str = "B") -> str:
    """Markdown table of `replicate_agreement`."""
    lines = [f"| Cell | episodes | successes {name_a} | successes {name_b} | same outcome | same outcome if "
             "independent | same steps to goal |", "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in agreement.itertuples():
        cell = f"**{r.cell}**" if r.cell == "all" else r.cell
        lines.append(f"| {cell} | {r.n} | {r.successes_a} | {r.successes_b} | {r.same_outcome} | "
                     f"{r.same_if_independent:.1f} | {r.same_steps} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mppi_torch.analysis.replicate", description=__doc__.split("\n")[0])
    parser.add_argument("sweep_a")
    parser.add_argument("sweep_b")
    parser.add_argument("--name-a", default="A")
    parser.add_argument("--name-b", default="B")
    parser.add_argument("--ignore", action="append", default=[], metavar="COLUMN",
                        help="a setting in which the two sweeps differ (repeatable), e.g. nominal_mode")
    args = parser.parse_args(argv)
    try:
        agreement = replicate_agreement(load_runs(args.sweep_a), load_runs(args.sweep_b), args.ignore)
    except (FileNotFoundError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(format_agreement(agreement, args.name_a, args.name_b))
    return 0


if __name__ == "__main__":
    sys.exit(main())
