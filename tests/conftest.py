"""Shared test helpers."""


def assert_one_line_cli_error(proc, prefix: str, needle: str, code: int = 2) -> None:
    """A command-line tool rejected bad input cleanly: exit code, one stderr line, no traceback."""
    assert proc.returncode == code
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(prefix) and needle in lines[0], proc.stderr
