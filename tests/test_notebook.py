"""notebooks/analysis.ipynb runs top to bottom on a tiny sweep passed through MPPI_SWEEP_DIR."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "analysis.ipynb"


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
    # The kernel inherits this process's environment, which is how the parameter cell gets the dir.
    monkeypatch.setenv("MPPI_SWEEP_DIR", str(sweep))
    monkeypatch.setenv("MPPI_REPORT_DIR", str(out))

    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOK.parent)}}
    )
    client.execute()  # raises CellExecutionError on any failing cell

    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
    text = json.dumps([c.get("outputs", []) for c in nb.cells])
    assert "| Method | Success (%) | Steps to Goal | Time (ms) |" in text
    assert "image/png" in text
    # the comparison cell: k4 2/2 first, Normal 1/2 against it (Fisher p = 1 for so few episodes)
    assert "| CubicSpline-k4 | 2/2 |" in text and "| Normal | 1/2 | 50% [9, 91] | 1.000 |" in text
    assert (out / "tables.md").is_file() and (out / "walk_straight_radar.png").is_file()
