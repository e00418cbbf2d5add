"""Two runs of one grid, seed by seed (mppi_torch.analysis.replicate), and how load_runs counts them."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import pytest
from test_analysis import fail, row, write_results

from mppi_torch.analysis import load_runs
from mppi_torch.analysis.replicate import format_agreement, replicate_agreement


def two_runs(tmp_path: Path) -> tuple[Path, Path]:
    """The same 4 seeds of two methods on two devices: k4 agrees on 3 seeds (2 to the step), Bezier on 1
    (to the step)."""
    first, second = tmp_path / "h100", tmp_path / "h200"
    write_results(first / "task=walk_straight", [
        row(seed=0, steps_to_goal=450, backend="warp"), row(seed=1, steps_to_goal=500, backend="warp"),
        row(seed=2, steps_to_goal=480, backend="warp"), fail(4000, seed=3, backend="warp"),
        *(row(method="Bezier-cp4", seed=s, backend="warp") for s in range(4)),
    ])
    write_results(second / "task=walk_straight", [
        row(seed=0, steps_to_goal=450, backend="warp", batch_size=25), row(seed=1, steps_to_goal=500, backend="warp"),
        row(seed=2, steps_to_goal=610, backend="warp"), row(seed=3, steps_to_goal=700, backend="warp"),
        row(method="Bezier-cp4", seed=0, backend="warp"),
        *(fail(4000, method="Bezier-cp4", seed=s, backend="warp") for s in (1, 2, 3)),
    ])
    return first, second


def test_agreement_counts_outcomes_steps_and_the_independent_expectation(tmp_path: Path):
    first, second = two_runs(tmp_path)
    agreement = replicate_agreement(load_runs(first), load_runs(second)).set_index("cell")
    k4 = agreement.loc["walk_straight, CubicSpline-k4"]
    assert (k4.n, k4.successes_a, k4.successes_b, k4.same_outcome, k4.same_steps) == (4, 3, 4, 3, 2)
    # pooled rate 7/8: 4 (p^2 + (1-p)^2) = 4 (49 + 1) / 64
    assert k4.same_if_independent == pytest.approx(4 * 50 / 64)
    bezier = agreement.loc["walk_straight, Bezier-cp4"]
    assert (bezier.successes_a, bezier.successes_b, bezier.same_outcome) == (4, 1, 1)
    assert bezier.same_if_independent == pytest.approx(4 * (25 + 9) / 64)
    total = agreement.loc["all"]
    assert (total.n, total.same_outcome, total.same_steps) == (8, 4, 3)
    text = format_agreement(agreement.reset_index(), "H100", "H200")
    assert "| walk_straight, CubicSpline-k4 | 4 | 3 | 4 | 3 | 3.1 | 2 |" in text
    assert "successes H100 | successes H200" in text


def test_a_swept_column_names_the_cells(tmp_path: Path):
    for name in ("a", "b"):
        write_results(tmp_path / name, [row(seed=0, push_impulse=p, success=p < 20, failure_reason="none" if p < 20
                                            else "fell") for p in (8.0, 24.0)])
    agreement = replicate_agreement(load_runs(tmp_path / "a"), load_runs(tmp_path / "b"))
    assert list(agreement["cell"]) == ["walk_straight, CubicSpline-k4, push_impulse=8",
                                       "walk_straight, CubicSpline-k4, push_impulse=24", "all"]
    assert list(agreement["same_outcome"]) == [1, 1, 2]


def test_runs_without_a_common_episode_say_so(tmp_path: Path):
    write_results(tmp_path / "a", [row(seed=0)])
    write_results(tmp_path / "b", [row(seed=7)])
    with pytest.raises(ValueError, match=r"share no episode.*\['0'\] against \['7'\]"):
        replicate_agreement(load_runs(tmp_path / "a"), load_runs(tmp_path / "b"))


def test_cli_prints_the_table_and_a_bad_dir_is_one_line(tmp_path: Path):
    first, second = two_runs(tmp_path)
    module = [sys.executable, "-m", "mppi_torch.analysis.replicate"]
    ok = subprocess.run([*module, str(first), str(second), "--name-a", "H100"], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert "| **all** | 8 | 7 | 5 | 4 |" in ok.stdout
    bad = subprocess.run([*module, str(first), str(tmp_path / "missing")], capture_output=True, text=True)
    assert bad.returncode == 2
    assert bad.stderr.startswith("error:") and "missing" in bad.stderr and "Traceback" not in bad.stderr


def test_load_runs_counts_one_episode_from_two_sweep_dirs_twice_with_a_warning(tmp_path: Path):
    first, second = two_runs(tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pooled = load_runs([first, second])
    assert len(pooled) == 16
    assert any("different sweep dirs" in str(w.message) and "replicate" in str(w.message) for w in caught)
    assert "_sweep_index" not in pooled.columns


def test_load_runs_refuses_a_sweep_dir_given_twice(tmp_path: Path):
    first, _ = two_runs(tmp_path)
    with pytest.raises(ValueError, match="given more than once: .*h100"):
        load_runs([first, tmp_path / "." / "h100"])


def test_ignore_pairs_the_seeds_of_sweeps_that_differ_in_one_setting(tmp_path: Path):
    write_results(tmp_path / "paper", [row(seed=s, nominal_mode="trajectory") for s in (0, 1)])
    write_results(tmp_path / "knots", [row(seed=0, nominal_mode="knots"), fail(4000, seed=1, nominal_mode="knots")])
    paper, knots = load_runs(tmp_path / "paper"), load_runs(tmp_path / "knots")
    with pytest.raises(ValueError, match="share no episode"):
        replicate_agreement(paper, knots)
    agreement = replicate_agreement(paper, knots, ignore=["nominal_mode"]).set_index("cell")
    total = agreement.loc["all"]
    assert (total.n, total.successes_a, total.successes_b, total.same_outcome) == (2, 2, 1, 1)
    with pytest.raises(ValueError, match=r"cannot ignore \['nominal_modes'\].*valid: .*'nominal_mode'"):
        replicate_agreement(paper, knots, ignore=["nominal_modes"])
