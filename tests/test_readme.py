"""The README's Python examples run as written (the episode one with a 3-step cap)."""

import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_python_examples_run(tmp_path, monkeypatch):
    from mppi_torch.scenes import TERRAIN_KINDS

    # the examples register a terrain kind: the tests after this one see the built-in kinds only
    kinds_before = dict(TERRAIN_KINDS)
    try:
        _run_blocks(tmp_path, monkeypatch)
    finally:
        TERRAIN_KINDS.clear()
        TERRAIN_KINDS.update(kinds_before)


def _run_blocks(tmp_path, monkeypatch):
    blocks = python_blocks()
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)  # the checkpoint example writes under runs/
    for block in blocks:
        assert "max_steps=4000" in block or "run_episodes" not in block
        namespace: dict = {}
        exec(compile(block.replace("max_steps=4000", "max_steps=3"), str(README), "exec"), namespace)
        if "run_episodes" in block:
            assert namespace["result"].metrics.steps_run == 3
        if "results" in namespace:
            assert [r.seed for r in namespace["results"]] == [0, 1, 2]
