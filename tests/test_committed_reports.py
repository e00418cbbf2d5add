"""A committed study's report is what `mppi-report` makes of the raw sweep data committed beside it."""

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STUDY = Path("docs/results/noise_level/matched")  # small (12 runs) and reported from its own sweep/ alone


def test_committed_tables_regenerate_from_the_committed_sweep(tmp_path, monkeypatch):
    from mppi_torch.analysis.report import main

    # tables.md names its sweep dirs as given, so run from the repository root with the README's paths
    monkeypatch.chdir(ROOT)
    assert main([str(STUDY / "sweep"), "--out", str(tmp_path / "report")]) == 0
    assert (tmp_path / "report" / "tables.md").read_text() == (ROOT / STUDY / "report" / "tables.md").read_text()
    assert os.fspath(STUDY / "sweep") in (ROOT / STUDY / "README.md").read_text()  # the README's command reads it
