"""Writing results: atomic files (temp file in the same directory, then rename), and telling a full
disk (`is_disk_full`, `disk_full_line`) from the other errors a write can meet."""

from __future__ import annotations

import errno
import io
import json
import os
import shutil
import uuid
from pathlib import Path
from typing import Any, Callable

import numpy as np


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call write(tmp_path) then rename onto `path`, so readers never see a partial file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # a unique name opened with mode 0666 so the umask applies (mkstemp would make it 0600)
    tmp = str(path.parent / f".{path.name}.{uuid.uuid4().hex}.tmp")
    os.close(os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def write_json(path: str | os.PathLike, payload: Any) -> Path:
    def _write(tmp: str) -> None:
        with open(tmp, "w") as f:
            json.dump(payload, f, indent=2, sort_keys=True)
            f.write("\n")

    return atomic_write(path, _write)


def write_text(path: str | os.PathLike, text: str) -> Path:
    def _write(tmp: str) -> None:
        with open(tmp, "w") as f:
            f.write(text)

    return atomic_write(path, _write)


def write_npz(path: str | os.PathLike, arrays: dict[str, np.ndarray]) -> Path:
    def _write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            np.savez_compressed(f, **arrays)

    return atomic_write(path, _write)


def write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    def _write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            f.write(data)

    return atomic_write(path, _write)


def write_torch(path: str | os.PathLike, payload: Any) -> Path:
    """torch.save `payload` atomically. Serialised in memory first: torch's own file writer turns a full
    disk into a RuntimeError, a plain write gives the OSError (ENOSPC) that `is_disk_full` knows."""
    import torch

    buffer = io.BytesIO()
    torch.save(payload, buffer)
    return write_bytes(path, buffer.getvalue())


# a write that fails for want of space: the device is full (ENOSPC) or the user's quota is spent (EDQUOT)
DISK_FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT})


def is_disk_full(err: BaseException) -> bool:
    """Whether `err` (or an error it was raised from) is a write that found no space left."""
    while err is not None:
        if isinstance(err, OSError) and err.errno in DISK_FULL_ERRNOS:
            return True
        err = err.__cause__ or err.__context__
    return False


def free_bytes(path: str | os.PathLike) -> int:
    """The bytes free to this user on the filesystem holding `path` (or its nearest existing parent)."""
    path = Path(path).absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    return shutil.disk_usage(path).free


def human_bytes(n: int) -> str:
    """1536 -> '1.5 KiB'."""
    size = float(n)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if size < 1024 or unit == "TiB":
            return f"{size:.0f} {unit}" if unit == "B" else f"{size:.1f} {unit}"
        size /= 1024
    raise AssertionError("unreachable")


def disk_full_line(folder: str | os.PathLike, err: BaseException) -> str:
    """One line for a write a full disk refused: the folder, what is free there, the failed file."""
    failed = getattr(err, "filename", None)
    where = f" (writing {Path(failed).name})" if failed else ""
    return f"the disk is full: {folder} has {human_bytes(free_bytes(folder))} free{where}"
