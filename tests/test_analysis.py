"""mppi_torch.analysis: loading, statistics against hand/independent computations, tables, plots, CLI."""

from __future__ import annotations

import json
import math
import statistics
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import assert_one_line_cli_error, console_command

from mppi_torch.analysis import (
    format_table,
    format_tables,
    load_runs,
    pooled_iteration_std,
    radar_plot,
    steps_bar,
    success_bar,
    summarize,
    tradeoff_plot,
    wilson_interval,
    write_report,
)
from mppi_torch.analysis.tables import label_setting_variants, to_csv_text

REPORT_CLI = console_command("mppi-report", "mppi_torch.analysis.report")

Z = 1.959963984540054


def row(**over) -> dict:
    """An mppi-run results row with the real keys; override what a test cares about."""
    base = {
        "task": "walk_straight", "method": "CubicSpline-k4", "sampler": "cubic", "num_knots": 4, "seed": 0,
        "backend": "cpu", "N": 30, "H": 40, "lambda": 0.1, "weighting": "minmax", "nominal_mode": "trajectory",
        "max_steps": 4000, "batch_size": 1, "success": True, "failure_reason": "none", "steps_to_goal": 487,
        "steps_run": 487, "ms_per_iter_mean": 19.26, "ms_per_iter_std": 2.57, "action_rate": 0.0351,
        "torque_rms": 6.71, "final_x": 1.02, "final_z": 0.29,
    }
    base.update(over)
    return base


def fail(steps: int, reason: str = "timeout", **over) -> dict:
    return row(success=False, failure_reason=reason, steps_to_goal=steps, steps_run=steps, **over)


def write_results(path: Path, rows: list[dict]) -> None:
    path.mkdir(parents=True, exist_ok=True)
    (path / "results.json").write_text(json.dumps(rows))


@pytest.fixture
def sweep(tmp_path: Path) -> Path:
    """A small sweep over two tasks, nested at different depths, with a crashed run and decoys."""
    root = tmp_path / "sweep"
    write_results(root / "a" / "sampler=cubic", [row(seed=0, steps_to_goal=400, steps_run=400),
                                                 row(seed=1, steps_to_goal=600, steps_run=600)])
    write_results(root / "a" / "sampler=normal", [row(method="Normal", sampler="normal", num_knots=40),
                                                  fail(4000, method="Normal", sampler="normal", num_knots=40, seed=1)])
    write_results(root / "b" / "c" / "d" / "stairs", [row(task="stairs", steps_to_goal=900, steps_run=900),
                                                      fail(1200, "fell", task="stairs", seed=1)])
    # A crashed run: error message, no metrics.
    write_results(root / "b" / "crash", [{"task": "stairs", "method": "Bezier-cp4", "sampler": "bezier", "seed": 0,
                                          "success": False, "failure_reason": "error", "error": "boom: ValueError"}])
    # Decoys: tool folders and temp files of atomic writes must be ignored.
    write_results(root / "a" / "sampler=cubic" / ".hydra", [row(method="Decoy")])
    (root / "a" / "sampler=cubic" / ".results.json.x1y2.tmp").write_text("[{")
    return root


# ---------------------------------------------------------------- load_runs


def test_load_runs_tidy_rows_nested_dirs_and_error_row(sweep: Path):
    df = load_runs(sweep)
    assert len(df) == 7
    assert "Decoy" not in set(df["method"])
    assert df["success"].dtype == bool
    assert df["seed"].dtype == np.int64  # present everywhere -> plain int
    assert str(df["steps_to_goal"].dtype) == "Int64"  # the crash row lacks it -> nullable int
    assert df["lambda"].dtype == float
    assert set(df["run_dir"]) == {"a/sampler=cubic", "a/sampler=normal", "b/c/d/stairs", "b/crash"}
    crash = df[df["run_dir"] == "b/crash"].iloc[0]
    assert crash["failure_reason"] == "error" and crash["error"] == "boom: ValueError"
    assert pd.isna(crash["steps_to_goal"]) and math.isnan(crash["ms_per_iter_mean"])
    assert set(df.loc[df["run_dir"] != "b/crash", "error"]) == {""}
    first = df.iloc[0]
    assert list(df.columns[:4]) == ["task", "method", "variant", "sampler"] and df.columns[-1] == "run_dir"
    assert set(df["variant"]) == {""}  # no run set anything beyond the recorded columns
    assert first["N"] == 30 and first["H"] == 40 and first["backend"] == "cpu"


def test_load_runs_normalises_empty_failure_reason(tmp_path: Path):
    write_results(tmp_path / "r", [row(failure_reason=""), fail(50, reason="", seed=1)])
    df = load_runs(tmp_path)
    assert list(df["failure_reason"]) == ["none", "unknown"]


def test_load_runs_reads_results_older_than_noise_correlation_as_independent_noise(tmp_path: Path):
    write_results(tmp_path / "old", [row(method="Normal", sampler="normal", num_knots=None)])
    write_results(tmp_path / "new", [row(method="Normal (noise_correlation=13)", sampler="normal", num_knots=None,
                                         noise_correlation=13.0)])
    df = load_runs([tmp_path / "old", tmp_path / "new"]).sort_values("noise_correlation")
    assert list(df["noise_correlation"]) == [0.0, 13.0] and df["noise_correlation"].dtype == float


def test_results_older_than_the_disturbances_are_read_as_undisturbed(tmp_path: Path):
    # rows written before the disturbance columns existed must join a sweep that has them, as undisturbed
    # episodes, not be dropped from its report
    write_results(tmp_path / "old", [row(seed=0)])
    write_results(tmp_path / "new", [row(seed=1, push_impulse=0.0, friction_scale=0.05, payload_mass=0.0, action_delay_steps=4)])
    old = load_runs([tmp_path / "old", tmp_path / "new"]).sort_values("seed").iloc[0]
    assert (old.push_impulse, old.friction_scale, old.payload_mass, old.action_delay_steps) == (0.0, 1.0, 0.0, 0)


def test_a_delay_aware_planner_gets_rows_of_its_own_beside_results_older_than_the_setting(tmp_path: Path):
    write_results(tmp_path / "old", [row(seed=0, action_delay_steps=4)])
    write_results(tmp_path / "new", [row(seed=0, action_delay_steps=4, assumed_delay_steps=4, steps_to_goal=900)])
    df = load_runs([tmp_path / "old", tmp_path / "new"])
    assert sorted(df["assumed_delay_steps"]) == [0, 4]
    s = summarize(df, n_boot=50).set_index("method")
    assert list(s.index) == ["CubicSpline-k4 (assumed_delay_steps=0)", "CubicSpline-k4 (assumed_delay_steps=4)"]
    assert s.loc["CubicSpline-k4 (assumed_delay_steps=4)", "steps_success_mean"] == 900.0


def test_the_two_delay_samplings_are_two_controllers_and_older_rows_sampled_over_the_horizon(tmp_path: Path):
    write_results(tmp_path / "old", [row(seed=0, action_delay_steps=4, assumed_delay_steps=4, steps_to_goal=900)])
    write_results(tmp_path / "new", [row(seed=0, action_delay_steps=4, assumed_delay_steps=4, delay_sampling="after_sent",
                                         steps_to_goal=700)])
    df = load_runs([tmp_path / "old", tmp_path / "new"])
    assert sorted(df["delay_sampling"]) == ["after_sent", "horizon"]
    s = summarize(df, n_boot=50).set_index("method")
    assert s.loc["CubicSpline-k4 (delay_sampling=after_sent)", "steps_success_mean"] == 700.0
    assert s.loc["CubicSpline-k4 (delay_sampling=horizon)", "steps_success_mean"] == 900.0


def test_load_runs_missing_dir_names_path(tmp_path: Path):
    missing = tmp_path / "nope"
    with pytest.raises(FileNotFoundError, match="nope"):
        load_runs(missing)


def test_load_runs_without_results_names_path(tmp_path: Path):
    (tmp_path / "empty" / ".hydra").mkdir(parents=True)
    write_results(tmp_path / "empty" / ".hydra", [row()])
    with pytest.raises(ValueError, match="empty"):
        load_runs(tmp_path / "empty")


def test_load_runs_skips_corrupt_file_with_warning(tmp_path: Path):
    write_results(tmp_path / "good", [row()])
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "results.json").write_text("[{ not json")
    with pytest.warns(UserWarning, match="bad"):
        df = load_runs(tmp_path)
    assert len(df) == 1


# ---------------------------------------------------------------- statistics


def test_wilson_matches_closed_form_and_scipy():
    stats = pytest.importorskip("scipy.stats")
    low, high = wilson_interval(3, 5)
    # Hand computation of the Wilson score interval for 3/5.
    p, n = 0.6, 5
    centre = (p + Z**2 / (2 * n)) / (1 + Z**2 / n)
    half = Z / (1 + Z**2 / n) * math.sqrt(p * (1 - p) / n + Z**2 / (4 * n**2))
    assert (low, high) == pytest.approx((centre - half, centre + half), abs=1e-12)
    assert (low, high) == pytest.approx((0.2307, 0.8824), abs=1e-4)
    ci = stats.binomtest(3, 5).proportion_ci(confidence_level=0.95, method="wilson")
    assert (low, high) == pytest.approx((ci.low, ci.high), abs=1e-9)
    assert wilson_interval(5, 5)[1] == 1.0 and wilson_interval(0, 5)[0] == 0.0


def _hand_df() -> pd.DataFrame:
    rows = [
        # stairs / CubicSpline-k4: 3 successes (400, 500, 600), a timeout, a fall at 1000.
        row(task="stairs", seed=0, steps_to_goal=400, steps_run=400, ms_per_iter_mean=10.0, ms_per_iter_std=1.0),
        row(task="stairs", seed=1, steps_to_goal=500, steps_run=500, ms_per_iter_mean=12.0, ms_per_iter_std=2.0),
        row(task="stairs", seed=2, steps_to_goal=600, steps_run=600, ms_per_iter_mean=14.0, ms_per_iter_std=3.0),
        fail(4000, task="stairs", seed=3, ms_per_iter_mean=11.0, ms_per_iter_std=1.5),
        fail(1000, "fell", task="stairs", seed=4, ms_per_iter_mean=13.0, ms_per_iter_std=0.5),
        # stairs / Normal: all time out.
        fail(4000, task="stairs", method="Normal", seed=0),
        fail(4000, task="stairs", method="Normal", seed=1),
        # walk_straight: one episode of an unlisted method and one of a paper method.
        row(method="Zeta-x9", steps_to_goal=300, steps_run=300),
        row(method="LinearInterp-w10", steps_to_goal=700, steps_run=700),
        row(method="Alpha-y1", steps_to_goal=800, steps_run=800),
    ]
    return pd.DataFrame(rows)


def test_summarize_order_and_counts():
    s = summarize(_hand_df(), n_boot=200)
    assert list(zip(s["task"], s["method"])) == [
        ("walk_straight", "LinearInterp-w10"), ("walk_straight", "Alpha-y1"), ("walk_straight", "Zeta-x9"),
        ("stairs", "Normal"), ("stairs", "CubicSpline-k4"),
    ]
    cs = s[(s["task"] == "stairs") & (s["method"] == "CubicSpline-k4")].iloc[0]
    assert (cs["n"], cs["successes"], cs["success_pct"]) == (5, 3, 60.0)
    assert (cs["success_ci_low"], cs["success_ci_high"]) == pytest.approx((23.07, 88.24), abs=0.01)


def test_summarize_steps_hand_computed():
    s = summarize(_hand_df(), n_boot=500).set_index(["task", "method"])
    cs = s.loc[("stairs", "CubicSpline-k4")]
    assert cs["steps_success_mean"] == pytest.approx(500.0)
    assert cs["steps_success_std"] == pytest.approx(100.0)  # ddof=1 over 400, 500, 600
    capped = [400, 500, 600, 4000, 4000]  # the fall counts at the cap, not at step 1000
    assert cs["steps_capped_mean"] == pytest.approx(1900.0)
    assert cs["steps_capped_std"] == pytest.approx(statistics.stdev(capped))
    assert cs["steps_recorded_mean"] == pytest.approx(statistics.mean([400, 500, 600, 4000, 1000]))
    assert cs["steps_capped_ci_low"] <= 1900.0 <= cs["steps_capped_ci_high"]
    assert 400 <= cs["steps_capped_ci_low"] and cs["steps_capped_ci_high"] <= 4000

    normal = s.loc[("stairs", "Normal")]
    assert math.isnan(normal["steps_success_mean"]) and math.isnan(normal["steps_success_std"])
    assert (normal["steps_capped_mean"], normal["steps_capped_std"]) == (4000.0, 0.0)  # "4000 ± 0"
    assert (normal["steps_capped_ci_low"], normal["steps_capped_ci_high"]) == (4000.0, 4000.0)

    single = s.loc[("walk_straight", "Zeta-x9")]
    assert single["steps_capped_mean"] == 300.0
    for col in ("steps_capped_std", "steps_success_std", "steps_capped_ci_low", "ms_ci_high"):
        assert math.isnan(single[col]), col


def test_summarize_keeps_rows_of_other_controller_settings_apart():
    df = pd.DataFrame([row(seed=0), row(seed=1), row(seed=0, nominal_mode="knots", steps_to_goal=900),
                       fail(4000, seed=1, nominal_mode="knots"), row(method="Bezier-cp4", seed=0)])
    s = summarize(df, n_boot=50).set_index("method")
    # Bezier-cp4, run in one mode only, is named by it too: the table beside it varies the mode
    assert list(s.index) == ["CubicSpline-k4 (nominal_mode=knots)", "CubicSpline-k4 (nominal_mode=trajectory)",
                             "Bezier-cp4 (nominal_mode=trajectory)"]
    knots = s.loc["CubicSpline-k4 (nominal_mode=knots)"]
    assert (knots["successes"], knots["n"]) == (1, 2)
    assert s.loc["CubicSpline-k4 (nominal_mode=trajectory)", "steps_success_mean"] == 487.0
    labelled = label_setting_variants(df)
    assert label_setting_variants(labelled).equals(labelled)  # idempotent


def test_a_qualified_method_names_the_settings_it_differs_in_from_the_methods_other_rows():
    # a matched-noise run around the nominal beside paper-noise runs of both samplings
    df = pd.DataFrame([row(method="Bezier-cp4", sample_around="knots"), row(method="Bezier-cp4", sample_around="nominal", seed=1),
                       row(method="Bezier-cp4 (matched)", sample_around="nominal", seed=2),
                       row(method="Bezier-cp4 [task.noise_sigma.walk=[0.1]]", sample_around="nominal", seed=3)])
    labelled = label_setting_variants(df)
    assert list(labelled["method"]) == ["Bezier-cp4 (sample_around=knots)", "Bezier-cp4 (sample_around=nominal)",
                                        "Bezier-cp4 (matched, sample_around=nominal)",
                                        "Bezier-cp4 (sample_around=nominal) [task.noise_sigma.walk=[0.1]]"]
    assert label_setting_variants(labelled).equals(labelled)


def test_a_method_run_in_one_setting_is_named_by_it_where_the_task_varies_it():
    # k4 in both samplings beside Bezier around the nominal only, and a crash that recorded no setting
    df = pd.DataFrame([row(sample_around="knots"), row(sample_around="nominal", seed=1),
                       row(method="Bezier-cp4 (matched)", sample_around="nominal"),
                       {"task": "walk_straight", "method": "Linear-w10", "seed": 0, "success": False, "error": "boom"},
                       row(task="stairs", method="Bezier-cp4", sample_around="nominal")])
    labelled = label_setting_variants(df)
    assert list(labelled["method"]) == ["CubicSpline-k4 (sample_around=knots)", "CubicSpline-k4 (sample_around=nominal)",
                                        "Bezier-cp4 (matched, sample_around=nominal)", "Linear-w10",
                                        "Bezier-cp4"]  # the stairs' rows share their setting: the header says it
    assert label_setting_variants(labelled).equals(labelled)


def test_summarize_explicit_cap_and_population_std():
    s = summarize(_hand_df(), cap=3000, n_boot=50, ddof=0).set_index(["task", "method"])
    cs = s.loc[("stairs", "CubicSpline-k4")]
    capped = [400, 500, 600, 3000, 3000]
    assert cs["steps_capped_mean"] == pytest.approx(statistics.mean(capped))
    assert cs["steps_capped_std"] == pytest.approx(statistics.pstdev(capped))
    assert s.loc[("walk_straight", "Zeta-x9"), "steps_capped_std"] == 0.0  # ddof=0 defines it for n=1


def test_summarize_warns_when_one_row_mixes_step_caps():
    df = pd.DataFrame([row(), fail(50, max_steps=50, seed=1), fail(4000, seed=2)])
    with pytest.warns(UserWarning, match=r"walk_straight CubicSpline-k4: episodes with different step caps \[50, 4000\]"):
        mixed = summarize(df, n_boot=10)
    assert mixed.loc[0, "steps_capped_mean"] == pytest.approx((487 + 50 + 4000) / 3)  # each at its own cap
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # one cap given: nothing to warn about
        summarize(df, cap=4000, n_boot=10)


def test_summarize_pooled_ms_std_equals_std_over_all_iterations():
    rng = np.random.default_rng(7)
    lengths = [120, 300, 50]
    iters = [rng.normal(loc, sd, size=k) for loc, sd, k in zip([10.0, 20.0, 15.0], [1.0, 3.0, 2.0], lengths)]
    df = pd.DataFrame([
        row(steps_to_goal=k, steps_run=k, ms_per_iter_mean=x.mean(), ms_per_iter_std=x.std()) for k, x in zip(lengths, iters)
    ])
    s = summarize(df, n_boot=100).iloc[0]
    assert s["ms_std"] == pytest.approx(np.concatenate(iters).std(), rel=1e-12)
    assert s["ms_mean"] == pytest.approx(np.mean([x.mean() for x in iters]))  # plain mean over episodes
    assert pooled_iteration_std(np.array([5.0]), np.array([2.0])) == pytest.approx(2.0)


def test_summarize_bootstrap_is_seeded_and_per_group():
    df = _hand_df()
    a = summarize(df, n_boot=300, seed=1)
    b = summarize(df, n_boot=300, seed=1)
    c = summarize(df, n_boot=300, seed=2)
    pd.testing.assert_frame_equal(a, b)
    key = (a["method"] == "CubicSpline-k4")
    assert a.loc[key, "steps_capped_ci_low"].item() != c.loc[key, "steps_capped_ci_low"].item()
    # A group's CI does not depend on which other groups are in the frame.
    only = summarize(df[df["method"] == "CubicSpline-k4"], n_boot=300, seed=1)
    assert only["steps_capped_ci_low"].item() == a.loc[key, "steps_capped_ci_low"].item()


def test_summarize_tolerates_error_rows_without_metrics(sweep: Path):
    s = summarize(load_runs(sweep), n_boot=50).set_index(["task", "method"])
    bez = s.loc[("stairs", "Bezier-cp4")]
    assert (bez["n"], bez["successes"], bez["errors"]) == (1, 0, 1)
    assert math.isnan(bez["ms_mean"]) and math.isnan(bez["steps_success_mean"])
    assert bez["steps_capped_mean"] == 4000.0  # the crash lacks max_steps: counted at the sweep's cap


# ---------------------------------------------------------------- tables


def test_format_table_paper_layout_and_undefined_cells():
    s = summarize(_hand_df(), n_boot=200)
    md = format_table(s, "stairs")
    lines = md.strip().splitlines()
    assert lines[0] == "| Method | Success (%) | Steps to Goal | Time (ms) |"
    assert lines[2].startswith("| Normal | 0 | 4000.0 ± 0.0 |")
    assert lines[3].startswith("| CubicSpline-k4 | 60 | 1900.0 ± ")
    walk = format_table(s, "walk_straight", steps="success")
    assert "| Zeta-x9 | 100 | 300.0 | 19.26 ± 2.57 |" in walk  # n=1: no "± std" on steps
    assert "nan" not in (md + walk).lower()
    assert "| Normal | 0 | - |" in format_table(s, "stairs", steps="success")
    with pytest.raises(ValueError, match="big_box"):
        format_table(s, "big_box")


def test_format_table_ci_style():
    df = pd.DataFrame([row(seed=i, steps_to_goal=400 + i, steps_run=400 + i) for i in range(5)])
    md = format_table(summarize(df, n_boot=200), "walk_straight", ci=True)
    assert "| CubicSpline-k4 | 100 [57, 100] | 402.0 ± 1.6 [" in md


def test_csv_and_tables_never_contain_nan():
    s = summarize(_hand_df(), n_boot=50)
    text = to_csv_text(s) + format_tables(s, settings={"N": "30"}, source="x")
    assert "nan" not in text.lower()
    assert "## Stair climbing" in text and "N = 30" in text


def test_tables_of_a_batched_sweep_say_what_their_time_is():
    from mppi_torch.analysis.tables import sweep_settings

    df = pd.DataFrame([row(seed=i, batch_size=25) for i in range(3)])
    settings = sweep_settings(df)
    assert settings["batch_size"] == "25"
    assert "Batched run: its Time is one lockstep MPPI iteration" in format_tables(summarize(df, n_boot=20), settings=settings)
    single = pd.DataFrame([row(seed=i) for i in range(3)])
    assert "Batched run" not in format_tables(summarize(single, n_boot=20), settings=sweep_settings(single))


def test_tables_name_the_package_versions_and_warn_when_a_sweep_mixes_them():
    from mppi_torch.analysis.tables import sweep_settings

    one = pd.DataFrame([{**row(seed=i), "mujoco_version": "4.0.1", "torch_version": "2.15.0"} for i in range(3)])
    settings = sweep_settings(one)
    assert settings["mujoco"] == "4.0.1" and settings["torch"] == "2.15.0" and "warp-lang" not in settings
    text = format_tables(summarize(one, n_boot=20), settings=settings)
    assert "mujoco = 4.0.1" in text and "Mixed" not in text
    mixed = one.assign(mujoco_version=["4.0.1", "4.1.0", "4.1.0"])
    text = format_tables(summarize(mixed, n_boot=20), settings=sweep_settings(mixed))
    assert "Mixed mujoco versions (4.0.1, 4.1.0)" in text
    old_rows = pd.DataFrame([row(seed=i) for i in range(3)])  # written before versions were recorded
    assert "mujoco" not in sweep_settings(old_rows)


# ---------------------------------------------------------------- plots


@pytest.mark.parametrize("plot", [radar_plot, tradeoff_plot, steps_bar, success_bar])
def test_plots_written_non_empty(plot, tmp_path: Path):
    s = summarize(_hand_df(), n_boot=100)
    paths = plot(s, tmp_path / "figs", task="stairs")  # one task keeps the suite fast
    assert [p.name for p in paths] == [f"stairs_{paths[0].stem.split('_', 1)[1]}.{ext}" for ext in ("png", "svg")]
    for p in paths:
        assert p.is_file()
        if p.suffix == ".png":
            assert p.stat().st_size > 5000
        else:
            assert "<svg" in p.read_text()
    assert not list((tmp_path / "figs").glob(".*"))  # no temp files left behind
    with pytest.raises(ValueError, match="big_box"):
        plot(s, tmp_path / "figs", task="big_box")


def _crowded_summary() -> pd.DataFrame:
    """Eight methods with long names at (nearly) one point: the labels must be placed apart."""
    rows = [fail(4000, task="stairs", method=f"CubicSpline-k4 (planner=preset{i}, H=40)", seed=s,
                 ms_per_iter_mean=10.0 + 0.01 * i, ms_per_iter_std=1.0) for i in range(8) for s in range(2)]
    return summarize(pd.DataFrame(rows), n_boot=20)


@pytest.mark.parametrize("draw", ["_draw_tradeoff", "_draw_pareto"])
def test_point_labels_do_not_overlap_and_stay_in_the_axes(draw):
    from mppi_torch.analysis import plots

    summary = _crowded_summary()
    extra = {"x_label": "ms"} if draw == "_draw_pareto" else {}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "constrained_layout not applied"
        fig = getattr(plots, draw)(summary, "stairs", plots._colours(summary), **extra)
        fig.draw_without_rendering()
    from matplotlib.text import Text

    renderer = fig.canvas.get_renderer()
    (ax,) = fig.axes
    boxes = [Text.get_window_extent(t, renderer) for t in ax.texts]  # the text alone, not its leader line
    assert len(boxes) == 8
    assert not [(i, j) for i in range(8) for j in range(i) if boxes[i].overlaps(boxes[j])]
    frame = ax.get_window_extent(renderer)
    assert all(frame.x0 <= b.x0 and b.x1 <= frame.x1 + 1 for b in boxes)


def test_a_radar_of_many_long_method_names_keeps_its_layout(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        radar_plot(_crowded_summary(), tmp_path, task="stairs", formats=("png",))


def test_import_has_no_side_effects():
    code = "import sys, mppi_torch.analysis; print('matplotlib' in sys.modules, 'pandas' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


# ---------------------------------------------------------------- report / CLI


def test_write_report_files(sweep: Path):
    paths = write_report(sweep, n_boot=50)
    out = sweep / "report"
    for name in ("summary.csv", "tables.md", "episodes.csv"):
        assert (out / name).stat().st_size > 0
    assert paths["tables"] == out / "tables.md"
    assert len(paths["radar"]) == 4  # 2 tasks x PNG/SVG
    md = (out / "tables.md").read_text()
    assert str(sweep) in md and "N = 30" in md and "backend = cpu" in md and "lambda = 0.1" in md
    assert len(pd.read_csv(out / "episodes.csv")) == 7
    # The report folder holds no results.json, so re-running on the same sweep is stable.
    assert len(load_runs(sweep)) == 7


def test_cli_writes_report_and_prints_tables(sweep: Path, tmp_path: Path):
    out = tmp_path / "rep"
    proc = subprocess.run([*REPORT_CLI, str(sweep), "--out", str(out), "--n-boot", "50"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "| Method | Success (%) | Steps to Goal | Time (ms) |" in proc.stdout
    assert (out / "summary.csv").is_file() and (out / "walk_straight_radar.png").is_file()


@pytest.mark.parametrize("make_empty", [False, True])
def test_cli_bad_dir_one_line_error_exit_2(tmp_path: Path, make_empty: bool):
    target = tmp_path / "nothing_here"
    if make_empty:
        target.mkdir()
    proc = subprocess.run([*REPORT_CLI, str(target)], capture_output=True, text=True)
    assert_one_line_cli_error(proc, "mppi-report: error:", "nothing_here")


def test_load_runs_counts_a_repeated_episode_once(tmp_path):
    """Normal has no knots: a knot-count sweep runs it twice with identical settings."""
    import warnings

    normal = fail(4000, method="Normal", sampler="normal", num_knots=40)
    for knots in (4, 8):
        d = tmp_path / f"sampler=normal,sampler.num_knots={knots}"
        d.mkdir()
        (d / "results.json").write_text(json.dumps([normal]))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        df = load_runs(tmp_path)
    assert len(df) == 1
    assert any("repeated episode" in str(w.message) for w in caught)


def test_episodes_that_differ_only_in_the_plant_solref_are_both_kept(tmp_path):
    from mppi_torch.analysis.axes import swept_axes

    for solref in ("model", "0.04/1"):
        write_results(tmp_path / f"solref={solref}", [row(contact_solref=solref)])
    df = load_runs(tmp_path)
    assert sorted(df["contact_solref"]) == ["0.04/1", "model"]
    assert swept_axes(df) == ["contact_solref"]


def test_results_older_than_the_solref_column_take_it_from_their_config(tmp_path):
    old = row()
    old.pop("contact_solref", None)
    write_results(tmp_path / "nominal", [old])
    (tmp_path / "nominal" / "config.yaml").write_text("disturbance:\n  push_impulse: 0.0\n  contact_solref: null\n")
    write_results(tmp_path / "soft", [old])
    (tmp_path / "soft" / "config.yaml").write_text("disturbance:\n  contact_solref: [0.04, 1.0]\n")
    write_results(tmp_path / "no_config", [old])
    df = load_runs(tmp_path).set_index("run_dir")
    assert df.loc["nominal", "contact_solref"] == "model" and df.loc["soft", "contact_solref"] == "0.04/1"
    assert pd.isna(df.loc["no_config", "contact_solref"])


def test_paper_comparison_puts_paper_rows_beside_ours():
    from mppi_torch.analysis.paper_reference import format_paper_comparison, paper_tables

    paper = paper_tables()
    assert len(paper) == 15 and set(paper["task"]) == {"walk_straight", "stairs", "big_box"}
    md = format_paper_comparison(summarize(_hand_df(), n_boot=50, ddof=0))
    stairs = md.split("## Table II")[1]
    # stairs CubicSpline-k4: paper 100 % and 1010.6 ± 232.8; ours 3 of 5 with failures at the cap
    # (400, 500, 600, 4000, 4000: mean 1900, population std 1715.8).
    k4 = next(line for line in stairs.splitlines() if line.startswith("| CubicSpline-k4"))
    assert "| 100 |" in k4 and "| 60 [23, 88] (n=5) |" in k4 and "1010.6 ± 232.8" in k4
    assert f"1900.0 ± {statistics.pstdev([400, 500, 600, 4000, 4000]):.1f}" in k4
    # walking compares recorded steps; methods the paper lacks (Zeta-x9) are left out.
    walk = md.split("## Table I:")[1].split("## Table II")[0]
    assert "LinearInterp-w10 | 100 | 100" in walk and "Zeta-x9" not in md and "Table III" not in md


def test_paper_comparison_without_shared_cells_names_both_sides():
    from mppi_torch.analysis.paper_reference import format_paper_comparison

    df = pd.DataFrame([row(task="slalom", method="Zeta-x9")])
    with pytest.raises(ValueError, match="slalom.*Zeta-x9.*walk_straight"):
        format_paper_comparison(summarize(df, n_boot=20))


def test_qualified_method_names_keep_the_paper_order():
    from mppi_torch.analysis.tables import METHOD_ORDER, ordered

    names = ["Zeta-x9", "LinearInterp-w10 (matched)", "CubicSpline-k4 (matched)", "CubicSpline-k4", "Normal"]
    assert ordered(names, METHOD_ORDER) == ["Normal", "CubicSpline-k4", "CubicSpline-k4 (matched)", "LinearInterp-w10 (matched)", "Zeta-x9"]
    swept = ["CubicSpline-k4 (noise_correlation=13)", "CubicSpline-k4 (noise_correlation=26)",
             "CubicSpline-k4 (noise_correlation=6.5)", "CubicSpline-k4"]
    assert ordered(swept, METHOD_ORDER) == [swept[3], swept[2], swept[0], swept[1]]


def test_pooled_sweeps_count_each_backends_episodes(tmp_path: Path):
    """The same grid on two backends: 2 + 2 episodes per cell, not the first backend's only."""
    cpu, gpu = tmp_path / "cpu", tmp_path / "gpu"
    write_results(cpu / "task=walk", [row(seed=0), fail(4000, seed=1)])
    write_results(gpu / "task=walk", [row(seed=0, backend="warp", batch_size=25),
                                      row(seed=1, backend="warp", batch_size=25)])
    df = load_runs([cpu, gpu])
    assert len(df) == 4
    assert sorted(set(df["run_dir"])) == [f"{cpu.as_posix()}/task=walk", f"{gpu.as_posix()}/task=walk"]
    (cell,) = summarize(df, n_boot=50).itertuples()
    assert (cell.n, cell.successes) == (4, 3)

    out = tmp_path / "pooled"
    write_report([cpu, gpu], out, n_boot=50)
    md = (out / "tables.md").read_text()
    assert "backend = cpu, warp" in md and "Pooled backends" in md
    assert str(cpu) in md and str(gpu) in md
    assert "| 75 [" in md  # 3 of 4
    comparison = (out / "paper_comparison.md").read_text()
    assert "Pooled backends" in comparison and "Batched run" in comparison  # its "ms ours" is not one controller's


def test_a_globbed_list_of_run_dirs_is_named_by_its_folder_in_the_report(tmp_path: Path):
    from mppi_torch.analysis.report import describe_sources

    sweep, other = tmp_path / "sweep", tmp_path / "other"
    runs = [sweep / f"seed={s}" for s in range(4)]
    for s, run in enumerate(runs):
        write_results(run, [row(seed=s)])
    write_results(other / "seed=9", [row(seed=9)])
    assert describe_sources([other, *runs]) == f"{other}, {sweep}/ (4 run dirs)"
    # two run dirs, or folders that are not run dirs themselves, are named as given
    assert describe_sources(runs[:2]) == f"{runs[0]}, {runs[1]}"
    for name in ("a", "b", "c"):
        write_results(tmp_path / "sweeps" / name / "run", [row()])
    folders = [tmp_path / "sweeps" / name for name in ("a", "b", "c")]
    assert describe_sources(folders) == ", ".join(str(f) for f in folders)
    write_report([other, *runs], tmp_path / "report", n_boot=20)
    assert f"Sweep: `{other}, {sweep}/ (4 run dirs)`" in (tmp_path / "report" / "tables.md").read_text()


def test_pooled_report_needs_an_out_dir(tmp_path: Path):
    for name in ("a", "b"):
        write_results(tmp_path / name / "run", [row()])
    with pytest.raises(ValueError, match="out_dir"):
        write_report([tmp_path / "a", tmp_path / "b"], n_boot=50)
    proc = subprocess.run([*REPORT_CLI, str(tmp_path / "a"), str(tmp_path / "b")], capture_output=True, text=True)
    assert_one_line_cli_error(proc, "mppi-report: error:", "--out")
    proc = subprocess.run([*REPORT_CLI, str(tmp_path / "a"), str(tmp_path / "missing"), "--out", str(tmp_path / "r")],
                          capture_output=True, text=True)
    assert_one_line_cli_error(proc, "mppi-report: error:", "missing")


def test_a_sweep_over_n_is_not_set_beside_the_paper(tmp_path: Path):
    write_results(tmp_path / "sweep" / "n16", [row(N=16)])
    write_results(tmp_path / "sweep" / "n64", [row(N=64, seed=1)])
    paths = write_report(tmp_path / "sweep", tmp_path / "report", n_boot=20)
    assert "paper_comparison" not in paths and not (tmp_path / "report" / "paper_comparison.md").exists()
    assert (tmp_path / "report" / "tables_N.md").is_file()


def test_a_report_over_a_disturbance_draws_the_correlation_lengths_as_methods_not_as_an_axis(tmp_path: Path):
    """White and correlated Normal under two delays: the delay figure keeps them apart by label; a
    figure against the correlation length would pool both delays in each point."""
    rows = []
    for delay in (0, 12):
        for ell, label in ((0.0, "Normal"), (6.5, "Normal (noise_correlation=6.5)")):
            rows += [row(method=label, sampler="normal", num_knots=40, noise_correlation=ell, action_delay_steps=delay, seed=s)
                     for s in range(2)]
    write_results(tmp_path / "sweep" / "runs", rows)
    paths = write_report(tmp_path / "sweep", n_boot=50)
    assert "action_delay_steps" in paths and "noise_correlation" not in paths
    assert not list((tmp_path / "sweep" / "report").glob("*noise_correlation*"))
    table = (tmp_path / "sweep" / "report" / "tables_action_delay_steps.md").read_text()
    assert "| Normal | Normal (noise_correlation=6.5) |" in table and "pools" not in table


def test_an_axis_table_says_when_its_cells_pool_another_swept_axis(tmp_path: Path):
    rows = [row(action_delay_steps=d, friction_scale=f, seed=s) for d, f in ((0, 1.0), (12, 1.0), (0, 0.05)) for s in range(2)]
    write_results(tmp_path / "sweep" / "runs", rows)
    write_report(tmp_path / "sweep", n_boot=50)
    table = (tmp_path / "sweep" / "report" / "tables_friction_scale.md").read_text()
    assert "Each cell pools the episodes at every value of action_delay_steps" in table
