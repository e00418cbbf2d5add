"""The real-time study's report: each method's cells per machine and N, each machine's best N, the
machines against one another, and the success-against-N figure."""

import pandas as pd
import pytest

from mppi_torch.analysis.realtime import best_cells, compare_realtime, format_best_cells, latency_charged
from mppi_torch.analysis.report import write_report


def _episodes(cells):
    """Rows as `load_runs` gives them: (machine, N, latency steps, successes, n) per cell of one method."""
    rows = []
    for machine, n_samples, steps, successes, n in cells:
        for seed in range(n):
            won = seed < successes
            rows.append({"task": "stairs", "method": f"CubicSpline-k4 (realtime={machine})", "realtime": "bench",
                         "latency_source": machine, "latency_steps": steps, "N": n_samples, "seed": seed,
                         "success": won, "steps_to_goal": 700 + seed if won else float("nan"), "max_steps": 3000})
    return pd.DataFrame(rows)


def test_cells_line_up_across_machines_and_each_machine_has_a_best_n():
    df = _episodes([("cpu16", 30, 1, 8, 10), ("cpu16", 1024, 16, 0, 3), ("h100", 30, 5, 0, 10),
                    ("h100", 4096, 12, 0, 3)])
    table = compare_realtime(df)
    assert set(table["method"]) == {"CubicSpline-k4"}  # the machine's qualifier is stripped
    assert table[["machine", "N", "successes", "n"]].values.tolist() == [
        ["cpu16", 30, 8, 10], ["cpu16", 1024, 0, 3], ["h100", 30, 0, 10], ["h100", 4096, 0, 3]]
    cpu16 = table[table["machine"] == "cpu16"].set_index("N")
    assert pd.isna(cpu16.loc[30, "p_vs_best_n"]) and cpu16.loc[1024, "p_vs_best_n"] == pytest.approx(0.035, abs=1e-3)
    assert cpu16.loc[30, "steps_capped_mean"] == pytest.approx((sum(700 + s for s in range(8)) + 2 * 3000) / 10)
    best = best_cells(table).set_index("machine")
    assert best.loc["h100", "N"] == 30  # a tie at 0 % goes to the smaller N
    assert best.loc["h100", "best_machine"] == "cpu16" and best.loc["h100", "p_vs_best_machine"] < 0.001
    line = format_best_cells(best_cells(table))
    assert line.startswith("- **stairs, CubicSpline-k4**: cpu16: N = 30 (L = 1), 8/10 = 80% [49, 94]; h100: N = 30")
    assert "p < 0.001 against cpu16" in line


def test_a_world_that_waits_has_no_real_time_table():
    df = _episodes([("cpu16", 30, 1, 1, 2)]).assign(realtime="off")
    assert latency_charged(df).empty
    with pytest.raises(ValueError, match="no latency-charged rows"):
        compare_realtime(df)


def test_a_latency_charged_sweep_reaches_the_report(tmp_path):
    """Two fixed latencies of a real (short) multirun: realtime.md, realtime.csv and the figure."""
    import subprocess
    import sys

    sweep = tmp_path / "sweep"
    run = subprocess.run(
        [sys.executable, "-m", "mppi_torch.app", "-m", "realtime.latency=fixed", "realtime.steps=1,2", "seed=0,1",
         "max_steps=6", "mppi.num_samples=10", "mppi.horizon=10", "backend.nthread=1", "progress=false",
         "save_trace=false", f"hydra.sweep.dir={sweep}"], capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr
    paths = write_report(sweep, tmp_path / "report", n_boot=50)
    table = pd.read_csv(paths["realtime_csv"])
    assert sorted(table["machine"]) == ["1 step", "2 steps"] and (table["n"] == 2).all()
    assert sorted(table["latency_steps"]) == [1, 2]
    assert "## Each machine's best N" in paths["realtime"].read_text()
    assert [p.name for p in paths["realtime_figure"]] == ["walk_straight_realtime.png", "walk_straight_realtime.svg"]


def test_rows_that_named_one_fixed_step_1_steps_pool_with_todays(tmp_path):
    import json

    from mppi_torch.analysis.tables import load_runs

    old = {"task": "stairs", "method": "CubicSpline-k4 (realtime=1 steps)", "seed": 0, "success": True,
           "realtime": "fixed", "latency_source": "1 steps", "latency_steps": 1}
    new = {**old, "method": "CubicSpline-k4 (realtime=1 step)", "latency_source": "1 step", "seed": 1}
    for name, row in (("old", old), ("new", new)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "results.json").write_text(json.dumps([row]))
    df = load_runs(tmp_path)
    assert set(df["latency_source"]) == {"1 step"} and set(df["method"]) == {"CubicSpline-k4 (realtime=1 step)"}
