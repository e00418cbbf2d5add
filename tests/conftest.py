"""Shared test helpers."""

import shutil
import sys
from pathlib import Path


def assert_one_line_cli_error(proc, prefix: str, needle: str, code: int = 2) -> None:
    """A command-line tool rejected bad input cleanly: exit code, one stderr line, no traceback."""
    assert proc.returncode == code
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(prefix) and needle in lines[0], proc.stderr


def console_command(script: str, module: str) -> list[str]:
    """The installed console script beside this Python, else ``python -m module`` (an uninstalled checkout)."""
    found = shutil.which(script, path=str(Path(sys.executable).parent))
    return [found] if found else [sys.executable, "-m", module]
