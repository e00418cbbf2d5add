"""The installed versions of the packages a result depends on, recorded with every episode row.

A physics-engine release can move the numbers of an episode (MuJoCo 4.1, for one, dropped the geom
solmix and changed CPU stepping), so a report says which versions produced it, and when a sweep
mixes several.
"""

from __future__ import annotations

from importlib import metadata

# column name -> distribution name on PyPI
VERSION_COLUMNS: dict[str, str] = {
    "mujoco_version": "mujoco",
    "mujoco_warp_version": "mujoco-warp",
    "warp_version": "warp-lang",
    "torch_version": "torch",
}


def installed_versions() -> dict[str, str]:
    """{column: version} for VERSION_COLUMNS; "" for a package that is not installed."""
    out = {}
    for column, dist in VERSION_COLUMNS.items():
        try:
            out[column] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[column] = ""
    return out
