"""Claims: one worker of several works on a thing, the others pass it by.

Workers that share a folder (two `mppi-run -m` of one sweep, SLURM array tasks, machines on a
shared filesystem) each take a job only after claiming it: `claim(path)` creates the lock file
``path`` atomically (``O_CREAT | O_EXCL``, which NFS v3 and later honour too) holding the claimant's
host, pid and a token, or answers None while another live claimant holds it. `Claim.release`
removes it when the work ends. While held, a thread touches the file every `HEARTBEAT_S` seconds.

A claim whose claimant is gone is taken over: on the claimant's own host when its pid is no longer
alive, on any host when its file is older than `STALE_AFTER_S` (its heartbeat stopped: the process
or its machine died, or the claim is unreadable). The takeover moves the stale file aside by
``rename``, which only one of several workers can do to one file, and then claims afresh.
"""

from __future__ import annotations

import json
import os
import socket
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

HEARTBEAT_S = 30.0  # how often a held claim's file is touched
STALE_AFTER_S = 300.0  # a claim untouched this long is taken over, from any host: ten missed heartbeats


@dataclass(frozen=True)
class Holder:
    """Who holds a claim, as its file says: host, pid, token, and the seconds since its last heartbeat."""

    host: str
    pid: int
    token: str
    age_s: float

    def alive(self, stale_after_s: float = STALE_AFTER_S) -> bool:
        """Whether the claimant may still be at work: its heartbeat is recent, and on this host its pid lives."""
        if self.age_s > stale_after_s:
            return False
        if self.host != socket.gethostname() or self.pid <= 0:
            return True
        try:
            os.kill(self.pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:  # another user's live process
            return True
        return True

    def describe(self) -> str:
        return f"{self.host} pid {self.pid} (heartbeat {self.age_s:.0f} s ago)"


def holder(path: str | os.PathLike) -> Holder | None:
    """The holder of the claim file at `path`, None if there is none. A file still being written (or
    not a claim) reads as an unknown holder whose age is the file's."""
    path = Path(path)
    try:
        age = max(0.0, time.time() - path.stat().st_mtime)
        text = path.read_text()
    except FileNotFoundError:
        return None
    except OSError:
        return Holder("unknown", 0, "", 0.0)
    try:
        data = json.loads(text)
        return Holder(str(data["host"]), int(data["pid"]), str(data["token"]), age)
    except (ValueError, KeyError, TypeError):
        return Holder("unknown", 0, "", age)


@dataclass
class Claim:
    """A held claim: its file, and the token that tells this claim's file from a later one's."""

    path: Path
    token: str
    heartbeat_s: float = HEARTBEAT_S
    _stop: threading.Event = field(default_factory=threading.Event, repr=False)
    _thread: threading.Thread | None = field(default=None, repr=False)

    def held(self) -> bool:
        """Whether the file is still this claim's (a takeover after a missed heartbeat replaces it)."""
        found = holder(self.path)
        return found is not None and found.token == self.token

    def refresh(self) -> bool:
        """Touch the claim's file (its heartbeat); False if it is no longer this claim's."""
        if not self.held():
            return False
        try:
            os.utime(self.path)
        except OSError:
            return False
        return True

    def start_heartbeat(self) -> None:
        """Refresh the claim every heartbeat_s seconds from a daemon thread, until released."""
        def beat() -> None:
            while not self._stop.wait(self.heartbeat_s) and self.refresh():
                pass

        self._thread = threading.Thread(target=beat, name=f"claim-heartbeat {self.path.name}", daemon=True)
        self._thread.start()

    def release(self) -> None:
        """Stop the heartbeat and remove the claim's file, if it is still this claim's."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join()
        if self.held():
            self.path.unlink(missing_ok=True)

    def __enter__(self) -> "Claim":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _create(path: Path, heartbeat_s: float) -> Claim | None:
    token = uuid.uuid4().hex
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666)
    except FileExistsError:
        return None
    with os.fdopen(fd, "w") as f:
        json.dump({"host": socket.gethostname(), "pid": os.getpid(), "token": token,
                   "claimed_at": time.strftime("%Y-%m-%dT%H:%M:%S%z")}, f)
    return Claim(path, token, heartbeat_s)


def _take_over(path: Path, stale: Holder) -> None:
    """Move the stale claim `stale` out of the way; a file that is no longer it is put back."""
    aside = path.with_name(f"{path.name}.{uuid.uuid4().hex}.stale")
    try:
        os.rename(path, aside)
    except FileNotFoundError:  # another worker moved it first
        return
    moved = holder(aside)
    if moved is not None and moved.token != stale.token:  # a fresh claim was made meanwhile: restore it
        try:
            os.link(aside, path)
        except FileExistsError:
            pass
    aside.unlink(missing_ok=True)


def claim(path: str | os.PathLike, *, stale_after_s: float = STALE_AFTER_S, heartbeat_s: float = HEARTBEAT_S,
          heartbeat: bool = True) -> Claim | None:
    """Claim `path` (a lock file; its folder is made), or None while a live claimant holds it.

    A stale claim (`Holder.alive`) is taken over. heartbeat: start the heartbeat thread (a claim
    held for less than stale_after_s needs none). The returned claim must be released.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(3):  # a takeover that races another's takes a try or two
        made = _create(path, heartbeat_s)
        if made is not None:
            if heartbeat:
                made.start_heartbeat()
            return made
        found = holder(path)
        if found is not None and found.alive(stale_after_s):
            return None
        if found is not None:
            _take_over(path, found)
    return None
