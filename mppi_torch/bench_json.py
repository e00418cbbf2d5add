"""Reading `bench/bench_backends.py` JSON: the one reader, for the reports and for latencies.

A bench prints one JSON line per point as it finishes and the whole result (indented) at the end;
a file holding that output, or only the final object, reads the same.
"""

from __future__ import annotations

import json
import os
from pathlib import Path


def bench_document(path: str | os.PathLike) -> dict:
    """The bench's result object (its machine fields -- cpus, gpu, versions -- and ``points``).

    Raises FileNotFoundError for a missing file and ValueError for one that is not such a JSON.
    """
    file = Path(path)
    if not file.is_file():
        raise FileNotFoundError(f"bench timing file {str(file)!r} does not exist (write it with bench/bench_backends.py)")
    text = file.read_text()
    start = text.find('{\n "bench"')  # the summary object follows the per-point lines
    try:
        doc = json.loads(text[start:] if start >= 0 else text)
    except json.JSONDecodeError as err:
        raise ValueError(f"{str(file)!r} is not a bench_backends JSON: {err}") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{str(file)!r} is not a bench_backends JSON: it holds a {type(doc).__name__}")
    return doc


def bench_points(path: str | os.PathLike) -> list[dict]:
    """The points of a `bench/bench_backends.py` JSON (one dict per backend, task, planner, N, ...)."""
    return list(bench_document(path).get("points", []))


def bench_machine(doc: dict) -> str:
    """A bench's machine in words: its GPU for a GPU bench, else its CPU cores ('16 CPU cores')."""
    backends = {p.get("backend") for p in doc.get("points", [])}
    if doc.get("gpu") and "warp" in backends:
        return str(doc["gpu"])
    cores = doc.get("rollout_threads") or doc.get("cpus")
    return f"{cores} CPU cores" if cores else "unnamed machine"
