"""Where the package's config groups are (conf/: task, robot, sampler, optimizer, ...)."""

from __future__ import annotations

from pathlib import Path

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"  # the config groups mppi-run composes
