"""Stopping a run cleanly on SIGINT (Ctrl-C), SIGTERM (what a job scheduler sends before it
pre-empts or times out a job) and SIGUSR2 (the warning a SLURM job asks for with
``--signal=USR2@SECONDS``, and that submitit asks for with ``hydra.launcher.signal_delay_s``).

`StopSignals` turns the first such signal into a request that the control loop reads at the end
of a control step (`run_episodes(..., should_stop=...)`), where the episodes in flight are in a
state a checkpoint can hold; the loop then saves them and raises `Interrupted`. A second signal
stops at once (KeyboardInterrupt), for a step that does not end; a SIGTERM after a SIGUSR2 does
not count as one, since a scheduler's SIGTERM follows its warning.

Under submitit (``hydra/launcher=submitit_slurm``, ``submitit_local``) the job process has submitit's
handlers: SIGTERM is ignored, and SIGUSR2 requeues the job. Entered there, `StopSignals` takes the
signal first, so the checkpoint holds the step at which the job was warned, and `pass_on` then gives
the signal to submitit's handler, which requeues the job; the requeued job continues from that step.
"""

from __future__ import annotations

import signal
import threading
from pathlib import Path
from types import FrameType

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGUSR2)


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
        """128 + the signal's number, as a shell reports a process a signal ended: 130, 143, 140."""
        return 128 + self.signum


class StopSignals:
    """While entered, SIGINT, SIGTERM and SIGUSR2 request a stop (`requested`) instead of ending the
    process; a second one raises KeyboardInterrupt. Leaving restores the previous handlers.

    Entering again while entered (the app's main, then a job's task function) changes nothing, so the
    handlers it restores and passes on (`pass_on`) are those from before the first entry. Only the main
    thread can set handlers: entered elsewhere, it reads the requests of an entry there.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self.forced: int | None = None  # the second signal, which stopped at once
        self._previous: dict[int, object] = {}
        self._depth = 0

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum == signal.SIGUSR2 and signum == signal.SIGTERM:
            return  # the scheduler's SIGTERM after its warning: the stop is already on its way
        if self.signum is not None:
            self.forced = signum
            raise KeyboardInterrupt
        self.signum = signum

    def pass_on(self) -> None:
        """Give the stop's signal to the handler it had before this one took it, where that is a
        handler of its own (submitit's SIGUSR2 requeue, which may exit); the default ones are left out."""
        previous = self._previous.get(self.signum) if self.signum is not None else None
        if callable(previous) and previous is not signal.default_int_handler:
            previous(self.signum, None)

    def __enter__(self) -> "StopSignals":
        if self._depth == 0 and threading.current_thread() is threading.main_thread():
            self._previous = {s: signal.signal(s, self._handle) for s in STOP_SIGNALS}
        self._depth += 1
        return self

    def __exit__(self, *exc) -> None:
        self._depth -= 1
        if self._depth == 0:
            for s, handler in self._previous.items():
                signal.signal(s, handler)
            self._previous = {}


# The process's SIGINT / SIGTERM / SIGUSR2 requests while `mppi-run` runs its jobs: `app.main` enters it, and the
# jobs read it, those a launcher runs in threads too (`hydra/launcher=streams`). It lives here, not in
# the app, so that `python -m mppi_torch.app` (whose module is then __main__, a second copy of the
# app) and its launcher share one.
STOP = StopSignals()
