"""The README's and the reference pages' examples run as written: their Python blocks (episodes with
a 3-step cap), their single-run `mppi-run` command lines (composed and validated, not run) and the
packaging table the example package builds with."""

import re
import shlex
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = ["README.md", "docs/configuration.md", "docs/python-api.md", "docs/extending.md", "docs/studies.md",
         "docs/testing.md", "docs/robot-map.md", "examples/custom_sampler/README.md"]


def blocks(page: str, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", (ROOT / page).read_text(), flags=re.S)


def test_every_reference_page_is_checked_here():
    reference = {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")} - {"docs/design.md"}
    assert reference <= set(PAGES)


@pytest.mark.parametrize("page", [p for p in PAGES if blocks(p, "python")])
def test_python_examples_run(page, tmp_path, monkeypatch):
    from mppi_torch.scenes import TERRAIN_KINDS

    # the examples register a terrain kind: the tests after this one see the built-in kinds only
    kinds_before = dict(TERRAIN_KINDS)
    monkeypatch.chdir(tmp_path)  # the checkpoint example writes under runs/
    try:
        for block in blocks(page, "python"):
            assert "max_steps=4000" in block or "run_episodes" not in block
            namespace: dict = {}
            exec(compile(block.replace("max_steps=4000", "max_steps=3"), str(ROOT / page), "exec"), namespace)
            if "run_episodes" in block:
                assert namespace["result"].metrics.steps_run == 3
            if "results" in namespace:
                assert [r.seed for r in namespace["results"]] == [0, 1, 2]
    finally:
        TERRAIN_KINDS.clear()
        TERRAIN_KINDS.update(kinds_before)


def single_run_command_lines() -> list[tuple[str, list[str]]]:
    """(page, overrides) of each `mppi-run` line of the pages' bash blocks that runs one job from the
    built-in configs: not a sweep (-m), no placeholder (<...>), no other package's search path."""
    found = []
    for page in PAGES:
        for block in blocks(page, "bash"):
            for line in block.splitlines():
                words = shlex.split(line.split("#")[0]) if line.startswith("mppi-run") else []
                if words and "-m" not in words and not any("<" in w or "pkg://" in w for w in words):
                    found.append((page, words[1:]))
    return found


def test_the_pages_have_single_run_command_lines():
    assert "docs/configuration.md" in {page for page, _ in single_run_command_lines()}


def test_single_run_command_lines_compose():
    from mppi_torch.compose import compose_config

    for page, overrides in single_run_command_lines():
        compose_config(overrides)  # raises on an unknown key, group choice or invalid value


def test_sweep_command_lines_name_existing_experiments():
    for page in PAGES:
        for experiment in re.findall(r"mppi-run -m experiment=(\w+)", (ROOT / page).read_text()):
            assert (ROOT / "conf" / "experiment" / f"{experiment}.yaml").is_file(), (page, experiment)


def test_the_packaging_table_is_the_one_the_example_builds_with():
    (snippet,) = blocks("docs/extending.md", "toml")
    documented = tomllib.loads(snippet.replace("their_pkg", "mppi_bspline"))["tool"]["setuptools"]
    example = tomllib.loads((ROOT / "examples/custom_sampler/pyproject.toml").read_text())["tool"]["setuptools"]
    assert documented == example


def test_no_page_states_a_test_count():
    for page in PAGES:
        assert not re.search(r"\b\d+ tests\b", (ROOT / page).read_text()), page
