"""The error of a configuration value out of range, shared by every subsystem's checks."""

from __future__ import annotations


class ConfigError(ValueError):
    """A configuration value is out of range; the message names it and the valid choices."""


def check(ok: bool, message: str) -> None:
    """Raise ConfigError(message) unless ``ok``."""
    if not ok:
        raise ConfigError(message)
