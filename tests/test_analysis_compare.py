"""Pooled method comparison: Fisher's exact test against hand-computed values, pooling, report and CLI."""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import pandas as pd
import pytest
from conftest import assert_one_line_cli_error, console_command

from mppi_torch.analysis import wilson_interval, write_report
from mppi_torch.analysis.compare import (compare_success, fisher_exact_p, format_comparison, format_p, parse_pool,
                                         pool_cells, pooled_cells_label)

REPORT_CLI = console_command("mppi-report", "mppi_torch.analysis.report")


def test_fisher_exact_hand_computed():
    # Fisher's tea tasting, 3/4 against 1/4: P(k) = C(4,k)^2 / 70, the tables no likelier than k = 3
    # are k = 0, 1, 3, 4: (1 + 16 + 16 + 1) / 70.
    assert fisher_exact_p(3, 4, 1, 4) == pytest.approx(34 / 70)
    # 5/5 against 0/5: only the two extreme tables, each 1 / C(10, 5).
    assert fisher_exact_p(5, 5, 0, 5) == pytest.approx(2 / 252)
    assert fisher_exact_p(11, 15, 11, 15) == 1.0
    # unequal groups, 2/2 against 0/4: P(k) = C(2,k) C(4,2-k) / C(6,2) = 6/15, 8/15, 1/15 for k = 0, 1, 2;
    # the tables no likelier than k = 2 are k = 2 alone.
    assert fisher_exact_p(2, 2, 0, 4) == pytest.approx(1 / 15)


def test_fisher_exact_matches_scipy():
    stats = pytest.importorskip("scipy.stats")
    for a, n_a, b, n_b in [(7, 10, 1, 10), (13, 19, 4, 19), (0, 5, 0, 5), (15, 15, 2, 15), (4, 8, 6, 9)]:
        expected = stats.fisher_exact([[a, n_a - a], [b, n_b - b]])[1]
        assert fisher_exact_p(a, n_a, b, n_b) == pytest.approx(expected, rel=1e-9), (a, n_a, b, n_b)


@pytest.mark.parametrize("args", [(3, 2, 1, 4), (-1, 4, 1, 4), (1, 0, 1, 4)])
def test_fisher_exact_rejects_impossible_counts(args):
    with pytest.raises(ValueError, match="successes="):
        fisher_exact_p(*args)


def test_a_tiny_p_is_printed_as_a_bound_not_as_zero():
    p = fisher_exact_p(14, 15, 0, 5)  # 3.9e-4: the faithful stairs planner against one that never climbs
    assert (format_p(p), format_p(0.0226), format_p(math.nan)) == ("< 0.001", "0.023", "-")


def episodes() -> pd.DataFrame:
    """Two methods, pushes 0 and 16: at 16, k4 succeeds 3 of 4 and Linear 1 of 4; at 0 both 2 of 2."""
    rows = []
    for method, wins_at_16 in (("LinearInterp-w10", 1), ("CubicSpline-k4", 3)):
        for seed in range(4):
            rows.append({"task": "walk_straight", "method": method, "seed": seed, "push_impulse": 16.0,
                         "success": seed < wins_at_16})
        for seed in range(2):
            rows.append({"task": "walk_straight", "method": method, "seed": seed, "push_impulse": 0.0, "success": True})
    return pd.DataFrame(rows)


def test_compare_success_pools_the_chosen_cells_best_first():
    table = compare_success(episodes(), {"push_impulse": ["16"]})
    assert list(table["method"]) == ["CubicSpline-k4", "LinearInterp-w10"]
    best, other = table.iloc[0], table.iloc[1]
    assert (best.successes, best.n, other.successes, other.n) == (3, 4, 1, 4)
    assert best.best == other.best == "CubicSpline-k4"
    assert math.isnan(best.p_vs_best) and other.p_vs_best == pytest.approx(34 / 70)
    low, high = wilson_interval(1, 4)
    assert (other.success_ci_low, other.success_ci_high) == pytest.approx((100 * low, 100 * high))
    # all cells: 5/6 against 3/6
    everything = compare_success(episodes())
    assert list(everything["successes"]) == [5, 3] and list(everything["n"]) == [6, 6]


def test_ties_go_to_the_paper_order():
    table = compare_success(episodes(), {"push_impulse": [0]})
    assert list(table["method"]) == ["CubicSpline-k4", "LinearInterp-w10"]
    assert table.iloc[1].p_vs_best == 1.0


def test_a_selection_that_matches_nothing_names_what_was_found():
    with pytest.raises(ValueError, match=r"push_impulse=\[24.0\] matches no episode; values found: \[0.0, 16.0\]"):
        pool_cells(episodes(), {"push_impulse": ["24"]})
    with pytest.raises(ValueError, match="no column 'friction' in the results"):
        pool_cells(episodes(), {"friction": ["0.1"]})
    with pytest.raises(ValueError, match="not numbers"):
        pool_cells(episodes(), {"push_impulse": ["strong"]})
    with pytest.raises(ValueError, match="expected COLUMN=V1,V2"):
        parse_pool("push_impulse")
    assert parse_pool("push_impulse = 16, 24") == {"push_impulse": ["16", "24"]}


def test_markdown_names_the_cells_and_the_test():
    where = {"push_impulse": [16]}
    md = format_comparison(compare_success(episodes(), where), "walk_straight", where)
    assert "Pooled over push_impulse in {16}" in md and "Fisher exact test against CubicSpline-k4" in md
    assert "| CubicSpline-k4 | 3/4 | 75% [30, 95] | - |" in md
    assert "| LinearInterp-w10 | 1/4 | 25% [5, 70] | 0.486 |" in md


def test_a_task_only_selection_is_named_by_its_task_alone():
    where = {"task": ["walk_straight"]}
    md = format_comparison(compare_success(episodes(), where), "walk_straight", where)
    assert md.startswith("Pooled over all episodes of the task; p: two-sided Fisher exact test")
    assert pooled_cells_label({"task": ["walk_straight"], "push_impulse": [16, 24]}) == "push_impulse=16,24"


def write_sweep(root: Path) -> Path:
    base = {"sampler": "cubic", "N": 30, "H": 40, "max_steps": 3000, "steps_run": 500, "ms_per_iter_mean": 60.0,
            "ms_per_iter_std": 2.0, "failure_reason": "none"}
    for impulse in (0.0, 16.0):
        rows = [{**base, **r, "steps_to_goal": 500 if r["success"] else 3000,
                 "failure_reason": "none" if r["success"] else "fell"}
                for r in episodes().to_dict("records") if r["push_impulse"] == impulse]
        run = root / f"disturbance.push_impulse={impulse:g}"
        run.mkdir(parents=True)
        (run / "results.json").write_text(json.dumps(rows))
    return root


def test_report_writes_the_pooled_comparison(tmp_path: Path):
    sweep = write_sweep(tmp_path / "sweep")
    paths = write_report(sweep, n_boot=20, pools=[{"push_impulse": ["16"]}])
    assert "| LinearInterp-w10 | 1/4 | 25% [5, 70] | 0.486 |" in paths["pooled"].read_text()
    csv = pd.read_csv(paths["pooled_csv"])
    assert list(csv["cells"].unique()) == ["push_impulse=16"] and list(csv["successes"]) == [3, 1]
    assert csv["p_vs_best"].isna().sum() == 1  # the best's own row: an empty cell, not "nan"


def test_cli_pool_typo_is_one_line_error(tmp_path: Path):
    sweep = write_sweep(tmp_path / "sweep")
    proc = subprocess.run([*REPORT_CLI, str(sweep), "--pool", "push_impulse=24"],
                          capture_output=True, text=True)
    assert_one_line_cli_error(proc, "mppi-report: error:", "values found: [0.0, 16.0]")
    assert not (sweep / "report").exists()  # a bad selection fails before any file is written
