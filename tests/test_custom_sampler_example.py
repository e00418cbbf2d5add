"""The out-of-tree sampler example (examples/custom_sampler) installs as a package of its own and
runs in a sweep beside a built-in sampler, from Hydra's config search path, into mppi-report.

It is installed as users get it, from a built wheel: an editable install or the source tree would
read the YAML from the sources and hide a config the package does not ship."""

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "custom_sampler"


@pytest.fixture(scope="module")
def installed_example(tmp_path_factory) -> dict:
    """The environment of a process that has the example's wheel installed (into a folder of its
    own: --target keeps the test environment as it was; --no-build-isolation builds it offline)."""
    site, dist = tmp_path_factory.mktemp("site"), tmp_path_factory.mktemp("dist")
    source = tmp_path_factory.mktemp("source") / "custom_sampler"
    shutil.copytree(EXAMPLE, source)  # the build writes beside the sources: not into the repository
    pip = [sys.executable, "-m", "pip", "--no-cache-dir"]
    build = subprocess.run([*pip, "wheel", "-v", "--no-deps", "--no-build-isolation", "-w", str(dist), str(source)],
                           check=True, capture_output=True, text=True)  # -v: the build backend's own output
    # a YAML-only config folder missing from the packages makes setuptools warn that it would be ignored
    assert "BuildBackendWarning" not in build.stdout + build.stderr, build.stdout + build.stderr
    (wheel,) = dist.glob("mppi_bspline-*.whl")
    with zipfile.ZipFile(wheel) as archive:  # what a plug-in's wheel needs for Hydra's pkg:// search path
        assert {"mppi_bspline/conf/__init__.py", "mppi_bspline/conf/sampler/bspline.yaml",
                "mppi_bspline/conf/optimizer/rank_mppi.yaml"} <= set(archive.namelist())
    subprocess.run([*pip, "install", "-q", "--no-deps", "--target", str(site), str(wheel)],
                   check=True, capture_output=True, text=True)
    assert not (site / "mppi_bspline.egg-link").exists() and (site / "mppi_bspline" / "bspline.py").is_file()
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")])}


@pytest.mark.study  # the sampler alone; the optimizer test below sweeps the plug-in sampler too, by default
def test_a_plugin_sampler_sweeps_beside_cubic_and_reaches_the_report(installed_example, tmp_path):
    sweep = tmp_path / "sweep"
    run = subprocess.run(
        [sys.executable, "-m", "mppi_torch.app", "-m", "hydra.searchpath=[pkg://mppi_bspline.conf]",
         "sampler=bspline,cubic", "max_steps=15", "mppi.num_samples=6", "progress=false", "save_trace=false",
         f"hydra.sweep.dir={sweep}"],
        cwd=tmp_path, env=installed_example, capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, run.stderr
    assert "is not available" not in run.stderr  # Hydra found the package's conf/ (it has an __init__.py)
    rows = [json.loads(p.read_text())[0] for p in sorted(sweep.glob("*/results.json"))]
    assert sorted((r["method"], r["sampler"], r["steps_run"]) for r in rows) == [
        ("BSpline-k6", "bspline", 15), ("CubicSpline-k4", "cubic", 15)]
    report = subprocess.run([sys.executable, "-m", "mppi_torch.analysis.report", str(sweep), "--out", str(tmp_path / "report")],
                            cwd=tmp_path, env=installed_example, capture_output=True, text=True, timeout=600)
    assert report.returncode == 0, report.stderr
    tables = (tmp_path / "report" / "tables.md").read_text()
    assert "| BSpline-k6 |" in tables and "| CubicSpline-k4 |" in tables


def test_a_plugin_optimizer_sweeps_beside_mppi_and_reaches_the_optimizer_table(installed_example, tmp_path):
    sweep = tmp_path / "sweep"
    run = subprocess.run(
        [sys.executable, "-m", "mppi_torch.app", "-m", "hydra.searchpath=[pkg://mppi_bspline.conf]",
         "optimizer=rank_mppi,mppi", "sampler=bspline,cubic", "max_steps=8", "mppi.num_samples=6", "progress=false",
         "save_trace=false", f"hydra.sweep.dir={sweep}"],
        cwd=tmp_path, env=installed_example, capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, run.stderr
    assert "is not available" not in run.stderr  # Hydra found the package's conf/ (it has an __init__.py)
    rows = [json.loads(p.read_text())[0] for p in sorted(sweep.glob("*/results.json"))]
    assert all(r["steps_run"] == 8 for r in rows)
    assert sorted((r["method"], r["optimizer"]) for r in rows) == [
        ("BSpline-k6", "mppi"), ("CubicSpline-k4", "mppi"), ("RankMPPI / BSpline-k6", "rank_mppi"),
        ("RankMPPI / CubicSpline-k4", "rank_mppi")]
    report = subprocess.run([sys.executable, "-m", "mppi_torch.analysis.report", str(sweep), "--out", str(tmp_path / "report")],
                            cwd=tmp_path, env=installed_example, capture_output=True, text=True, timeout=600)
    assert report.returncode == 0, report.stderr
    table = (tmp_path / "report" / "optimizers.md").read_text()
    assert "| BSpline-k6 | rank_mppi |" in table and "| CubicSpline-k4 | mppi |" in table
    tables = (tmp_path / "report" / "tables.md").read_text()
    assert "| BSpline-k6 |" in tables and "| RankMPPI / BSpline-k6 |" in tables


def test_an_unknown_sampler_target_is_one_line_naming_it(installed_example, tmp_path):
    run = subprocess.run([sys.executable, "-m", "mppi_torch.app", "sampler._target_=their_pkg.Missing", "max_steps=1"],
                         cwd=tmp_path, env=installed_example, capture_output=True, text=True, timeout=300)
    assert run.returncode == 2
    assert run.stderr.strip().count("\n") == 0
    assert "sampler._target_='their_pkg.Missing' cannot be imported" in run.stderr
