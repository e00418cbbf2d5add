"""Stopping a run cleanly on SIGINT (Ctrl-C) and SIGTERM (what a job scheduler sends before it
pre-empts or times out a job).

`StopSignals` turns the first such signal into a request that the control loop reads at the end
of a control step (`run_episodes(..., should_stop=...)`), where the episodes in flight are in a
state a checkpoint can hold; the loop then saves them and raises `Interrupted`. A second signal
stops at once (KeyboardInterrupt), for a step that does not end.
"""

from __future__ import annotations

import signal
from pathlib import Path
from types import FrameType

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(BaseException):
    """The episodes were stopped by a signal at a control step boundary.

    A BaseException, like KeyboardInterrupt: a job that was stopped did not crash, and the handlers
    that record a crash as failure rows (`jobs.execute`) must not catch it.
    signum: the signal; step: the control step the episodes would have continued from;
    checkpoint: the file they were saved to, or None when checkpoints are off.
    """

    def __init__(self, signum: int, step: int, checkpoint: Path | None) -> None:
        super().__init__(f"stopped by {signal.Signals(signum).name} before control step {step}")
        self.signum, self.step, self.checkpoint = signum, step, checkpoint

    @property
    def exit_code(self) -> int:
        """128 + the signal's number, as a shell reports a process a signal ended: 130, 143."""
        return 128 + self.signum


class StopSignals:
    """While entered, SIGINT and SIGTERM request a stop (`requested`) instead of ending the process;
    a second one raises KeyboardInterrupt. Leaving restores the previous handlers."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self.forced: int | None = None  # the second signal, which stopped at once
        self._previous: dict[int, object] = {}

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is not None:
            self.forced = signum
            raise KeyboardInterrupt
        self.signum = signum

    def __enter__(self) -> "StopSignals":
        self._previous = {s: signal.signal(s, self._handle) for s in STOP_SIGNALS}
        return self

    def __exit__(self, *exc) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)


# The process's SIGINT / SIGTERM requests while `mppi-run` runs its jobs: `app.main` enters it, and the
# jobs read it, those a launcher runs in threads too (`hydra/launcher=streams`). It lives here, not in
# the app, so that `python -m mppi_torch.app` (whose module is then __main__, a second copy of the
# app) and its launcher share one.
STOP = StopSignals()
