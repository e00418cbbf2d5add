"""A sweep over optimizers reaches the report: each optimizer beside MPPI with the same sampler,
the samplers' ranks per optimizer, each task's best pair, and the ranking figure."""

import json
import subprocess
import sys

import pandas as pd
import pytest

from mppi_torch.analysis.optimizers import best_pairs, compare_optimizers, format_best_pairs, sampler_of, sampler_ranks
from mppi_torch.analysis.report import write_report
from mppi_torch.analysis.tables import load_runs, summarize


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("optimizers") / "sweep"
    run = subprocess.run(
        [sys.executable, "-m", "mppi_torch.app", "-m", "optimizer=mppi,cem,dial", "method=cubic_k4,zoh_k4",
         "seed=0,1", "max_steps=6", "mppi.num_samples=10", "mppi.horizon=10", "backend.nthread=1", "progress=false",
         "save_trace=false", f"hydra.sweep.dir={out}"],
        capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr
    return out


def test_rows_of_an_optimizer_sweep_name_their_update_rule(sweep):
    rows = [json.loads(p.read_text())[0] for p in sorted(sweep.glob("*/results.json"))]
    assert sorted({(r["optimizer"], r["method"], r["iterations"]) for r in rows}) == [
        # CEM's default floor is 1: labelled as the rows at floor 1 were before it became the default
        ("cem", "CEM / CubicSpline-k4 (std_floor=1)", 1), ("cem", "CEM / ZOH-k4 (std_floor=1)", 1), ("dial", "DIAL / CubicSpline-k4", 2),
        ("dial", "DIAL / ZOH-k4", 2), ("mppi", "CubicSpline-k4", 1), ("mppi", "ZOH-k4", 1)]


def test_the_report_compares_each_optimizer_with_mppi_on_the_same_sampler(sweep, tmp_path):
    paths = write_report(sweep, tmp_path / "report", n_boot=50)
    table = pd.read_csv(paths["optimizers_csv"])
    assert set(zip(table["method"], table["optimizer"])) == {
        (s, o) for s in ("CubicSpline-k4", "ZOH-k4") for o in ("mppi", "cem (std_floor=1)", "dial")}
    assert table[table["optimizer"] == "mppi"]["p_vs_mppi"].isna().all()
    assert table[table["optimizer"] != "mppi"]["p_vs_mppi"].between(0, 1).all()
    assert (table["n"] == 2).all() and set(table["rank"]) <= {1, 2}
    text = paths["optimizers"].read_text()
    assert "## Best pair per task" in text and "MPPI + CubicSpline-k4" in text and "| ZOH-k4 | dial |" in text
    assert [p.name for p in paths["optimizer_ranking"]] == ["walk_straight_optimizers.png", "walk_straight_optimizers.svg"]


def test_ranks_and_the_best_pair_follow_success_then_steps():
    table = pd.DataFrame({
        "task": ["stairs"] * 4, "optimizer": ["mppi", "mppi", "cem", "cem"],
        "method": ["CubicSpline-k4", "Normal", "CubicSpline-k4", "Normal"],
        "label": ["CubicSpline-k4", "Normal", "CEM / CubicSpline-k4", "CEM / Normal"],
        "successes": [8, 0, 10, 10], "n": [10] * 4, "success_pct": [80.0, 0.0, 100.0, 100.0],
        "success_ci_low": [49.0, 0.0, 72.0, 72.0], "success_ci_high": [94.0, 28.0, 100.0, 100.0],
        "steps_capped_mean": [900.0, 4000.0, 700.0, 650.0]})
    assert sampler_ranks(table).tolist() == [1, 2, 2, 1]
    (best,) = best_pairs(table).to_dict("records")
    assert best["label"] == "CEM / Normal" and best["reference_successes"] == 8
    assert not best["beats_reference"]  # 10/10 against 8/10 is no significant difference (p = 0.47)
    assert best["verdict"] == "not_better" and "not better than MPPI + CubicSpline-k4 (8/10, 900 steps" in (
        format_best_pairs(best_pairs(table)))
    reference_first = table.assign(successes=[10, 0, 10, 10], success_pct=[100.0, 0.0, 100.0, 100.0],
                                   steps_capped_mean=[600.0, 4000.0, 700.0, 650.0])
    assert best_pairs(reference_first).iloc[0]["verdict"] == "reference"
    faster = reference_first.assign(steps_capped_mean=[700.0, 4000.0, 600.0, 650.0])
    assert best_pairs(faster).iloc[0]["verdict"] == "fewer_steps" and not best_pairs(faster).iloc[0]["beats_reference"]
    assert sampler_of("CEM / CubicSpline-k4 (planner=impratio10)") == "CubicSpline-k4 (planner=impratio10)"


def test_a_sweep_without_optimizers_has_no_optimizer_table(tmp_path):
    from pathlib import Path

    committed = Path(__file__).resolve().parent.parent / "docs" / "results" / "paper_grid_cpu" / "sweep"
    df = load_runs(committed)
    assert set(df["optimizer"]) == {"mppi"}  # rows from before the column ran MPPI
    with pytest.raises(ValueError, match="no 'optimizer' column"):
        compare_optimizers(df.drop(columns=["optimizer"]), summarize(df, n_boot=20))


def test_an_optimizers_own_setting_is_compared_with_mppi_on_the_bare_sampler(tmp_path):
    import shutil
    from pathlib import Path

    committed = Path(__file__).resolve().parent.parent / "docs" / "results" / "optimizers" / "cpu" / "sweep"
    for run in ("method=cubic_k4,optimizer=mppi,seed=0,task=walk_straight",
                "method=cubic_k4,optimizer.params.std_floor=1.0,optimizer=cem,seed=0,task=walk_straight"):
        shutil.copytree(committed / run, tmp_path / run)
    df = load_runs(tmp_path)
    assert sorted(df["method"]) == ["CEM / CubicSpline-k4 (std_floor=1)", "CubicSpline-k4"]
    table = compare_optimizers(df, summarize(df, n_boot=20))
    assert table[["method", "optimizer"]].values.tolist() == [["CubicSpline-k4", "mppi"],
                                                              ["CubicSpline-k4", "cem (std_floor=1)"]]
    assert table["p_vs_mppi"].iloc[1] == 1.0  # 1/1 against 1/1: held against MPPI, not left without a baseline
