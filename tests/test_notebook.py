"""The notebooks run top to bottom: analysis.ipynb on a tiny sweep passed through MPPI_SWEEP_DIR,
samplers.ipynb with short real episodes (MPPI_NOTEBOOK_STEPS)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def _execute(name: str) -> tuple[list, str]:
    """Run a notebook in a kernel that inherits this process's environment (how the parameter
    cells get their inputs); returns its code cells' outputs and those outputs as JSON text."""
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}})
    client.execute()  # raises CellExecutionError on any failing cell
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    return outputs, json.dumps(outputs)


def _row(method: str, seed: int, success: bool, steps: int) -> dict:
    return {
        "task": "walk_straight", "method": method, "sampler": "x", "num_knots": 4, "seed": seed, "backend": "cpu",
        "N": 30, "H": 40, "lambda": 0.1, "weighting": "minmax", "nominal_mode": "trajectory", "max_steps": 4000,
        "batch_size": 1, "success": success, "failure_reason": "none" if success else "timeout",
        "steps_to_goal": steps, "steps_run": steps, "ms_per_iter_mean": 20.0 + seed, "ms_per_iter_std": 2.0,
        "action_rate": 0.03, "torque_rms": 6.0, "final_x": 1.0, "final_z": 0.3,
    }


def test_notebook_executes_without_errors(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    sweep = tmp_path / "sweep"
    for method, rows in {
        "Normal": [_row("Normal", 0, False, 4000), _row("Normal", 1, True, 900)],
        "CubicSpline-k4": [_row("CubicSpline-k4", 0, True, 450), _row("CubicSpline-k4", 1, True, 480)],
    }.items():
        (sweep / method).mkdir(parents=True)
        (sweep / method / "results.json").write_text(json.dumps(rows))
    out = tmp_path / "report"
    monkeypatch.setenv("MPPI_SWEEP_DIR", str(sweep))
    monkeypatch.setenv("MPPI_REPORT_DIR", str(out))

    _, text = _execute("analysis.ipynb")
    assert "| Method | Success (%) | Steps to Goal | Time (ms) |" in text
    assert "image/png" in text
    # the comparison cell: k4 2/2 first, Normal 1/2 against it (Fisher p = 1 for so few episodes)
    assert "| CubicSpline-k4 | 2/2 |" in text and "| Normal | 1/2 | 50% [9, 91] | 1.000 |" in text
    assert (out / "tables.md").is_file() and (out / "walk_straight_radar.png").is_file()


def test_samplers_notebook_draws_the_samplers_and_runs_two_episodes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    out = tmp_path / "figures"
    monkeypatch.setenv("MPPI_NOTEBOOK_STEPS", "12")
    monkeypatch.setenv("MPPI_REPORT_DIR", str(out))

    outputs, text = _execute("samplers.ipynb")
    assert "CubicSplineSampler(H=40, K=4, m=12)" in text
    # the noise table: Bezier-cp4's variance-matching factor (test_fair_noise.py checks it against sampled noise)
    assert "Bezier-cp4" in text and "1.456552" in text
    assert "controls (1, 8, 40, 12)" in text
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 4
    for stem in ("noise_std", "samples_around_knots", "samples_around_nominal", "episodes"):
        assert (out / f"{stem}.png").stat().st_size > 10_000
    # both episodes ran the cap of real steps (a 12-step walk reaches no goal)
    assert text.count("timeout") >= 2 and "CubicSpline-k4" in text and "Bezier-cp4" in text
