"""The planner-fidelity comparison: every preset beside the same method's faithful planner."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest
from scipy.stats import fisher_exact

from mppi_torch.analysis import load_runs, summarize
from mppi_torch.analysis.planners import (base_method, compare_planners, format_planner_table, pareto_summary,
                                          planner_timing)
from mppi_torch.analysis.report import write_report
from mppi_torch.analysis.tables import label_setting_variants

STUDY = Path(__file__).resolve().parent.parent / "docs/results/planner_fidelity/cpu"


def _stairs_k4_runs() -> list[Path]:
    return sorted(STUDY.glob("sweep/method=cubic_k4,planner=*,seed=*,task=stairs"))


@pytest.mark.parametrize(
    "label,base",
    [
        ("CubicSpline-k4 (planner=dt20, H=20)", "CubicSpline-k4"),
        ("CubicSpline-k4 (H=40)", "CubicSpline-k4"),
        ("Normal (matched, planner=impratio10)", "Normal (matched)"),
        ("Bezier-cp4 (planner=fast) [task.cost.torque=0.01]", "Bezier-cp4 [task.cost.torque=0.01]"),
    ],
)
def test_a_preset_adds_only_its_own_qualifiers_to_a_method(label, base):
    assert base_method(label) == base


def test_each_preset_is_tested_against_the_same_methods_faithful_episodes():
    df = label_setting_variants(load_runs(_stairs_k4_runs()))
    table = compare_planners(df, summarize(df, n_boot=20))
    faithful = table[table["planner"] == "task"].iloc[0]
    assert table.iloc[0]["planner"] == "task" and math.isnan(faithful["p_vs_faithful"])
    for row in table[table["planner"] != "task"].itertuples():
        episodes = df[df["planner"] == row.planner]
        assert (row.successes, row.n) == (int(episodes["success"].sum()), len(episodes))
        _, p = fisher_exact([[row.successes, row.n - row.successes],
                             [faithful["successes"], faithful["n"] - faithful["successes"]]])
        assert row.p_vs_faithful == pytest.approx(p)
        assert row.method == "CubicSpline-k4" and "planner=" in row.label


def test_the_bench_times_each_preset_of_each_task_at_the_sweeps_size():
    bench = STUDY / "bench_cpu_planners.json"
    times = planner_timing(bench, "cpu", 30)
    doc = json.loads(bench.read_text())
    point = next(p for p in doc["points"] if p["task"] == "stairs" and p["planner"] == "impratio10")
    assert times[("stairs", "impratio10")] == point["iteration_ms"]
    with pytest.raises(ValueError, match=r"no warp points at N=30"):
        planner_timing(bench, "warp", 30)


def test_one_cell_with_two_settings_is_refused_naming_them():
    runs = load_runs(_stairs_k4_runs())
    runs.loc[runs.index[runs["planner"] == "pyramidal"][0], "H"] = 30  # one episode planned over another horizon
    df = label_setting_variants(runs)
    with pytest.raises(ValueError, match=r"planner=pyramidal: one cell holds several settings .*H=30"):
        compare_planners(df, summarize(df, n_boot=20))


def test_the_report_of_a_planner_sweep_has_the_table_and_a_front_at_bench_times(tmp_path):
    runs = _stairs_k4_runs()
    paths = write_report(runs, tmp_path, n_boot=20, timing=STUDY / "bench_cpu_planners.json")
    text = paths["planners"].read_text()
    assert "ms per iteration: cpu bench at N = 30" in text
    table = pd.read_csv(paths["planners_csv"])
    stairs = table[table["task"] == "stairs"]
    assert set(stairs["planner"]) == {p for p in load_runs(runs)["planner"]}
    timed = {p["planner"] for p in json.loads((STUDY / "bench_cpu_planners.json").read_text())["points"]}
    assert stairs.loc[stairs["planner"].isin(timed), "bench_ms"].notna().all()
    assert stairs.loc[~stairs["planner"].isin(timed), "bench_ms"].isna().all()  # no other preset's time
    assert "| CubicSpline-k4 | impratio10 |" in format_planner_table(table, "stairs")
    (png,) = [p for p in paths["pareto"] if p.suffix == ".png"]
    assert png.name == "stairs_pareto.png" and png.stat().st_size > 10_000


def test_the_front_leaves_out_a_preset_the_bench_did_not_time():
    df = label_setting_variants(load_runs(_stairs_k4_runs()))
    summary = summarize(df, n_boot=20)
    times = planner_timing(STUDY / "bench_cpu_planners.json", "cpu", 30)
    table = compare_planners(df, summary, times)
    front = pareto_summary(summary, table)
    untimed = set(table.loc[table["bench_ms"].isna(), "label"])
    assert untimed and not untimed & set(front["method"])  # iter8, iter5: not at their episodes' ms
    for row in front.itertuples():
        assert row.ms_mean == times[("stairs", df.loc[df["method"] == row.method, "planner"].iloc[0])]
