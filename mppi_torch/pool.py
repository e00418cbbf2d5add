"""The episode pool: a queue of episodes through S slots of the one closed loop.

A job's episodes (methods x optimizers x seeds, on one scene) wait in a queue; `pool.slots` S of
them run at once in `mppi_torch.loop.ClosedLoop`. When an episode ends (goal, fall, divergence or
timeout) its row goes to disk at once and its slot takes the next queued episode at the next
step a plan starts (every step unless the loop pays for planning time): its plant copy, tracker,
trace, generator, controller rows and executed plan start afresh, and no graph is recaptured.
This is how vectorised RL environments auto-reset, and it keeps the worlds busy where a lockstep
batch waits for its longest episode.

Robust to being cut into pieces: each finished episode is a file of its own (`EpisodeRows`), the
pool checkpoints every slot and the queue's position, and a wall-time budget (`pool.max_wall_s`)
stops it cleanly after a save, so a job killed or stopped resumes, in a new process or on another
machine from the copied folder, losing at most the control steps since its last save and never a
finished episode. On the CPU backend every pooled row equals the same episode run alone, bit for
bit, whatever S and the queue order.

Shapes: S slots, N samples, H horizon, m action dimensions.
"""

from __future__ import annotations

import json
import multiprocessing
import pickle
import time
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .assembly import EpisodeSpec, resolve
from .checkpoint import job_fingerprint, load_checkpoint, save_checkpoint
from .config import RunConfig, check_device_present
from .interrupts import Interrupted, StopSignals
from .io import write_json
from .loop import ClosedLoop, EpisodeResult
from .memory import check_run_memory
from .sim.cuda_sections import CUDA_SECTIONS
from .sim.threads import set_torch_threads, torch_threads_for

ROWS_DIR = "episodes"  # a pool job's finished episodes, one row file each, until results.json holds them all
REPLAY_WORKERS = 2  # processes replaying ended episodes' contacts for their smoothness metrics
REPLAYED = ("ctrl", "actuator_force", "qpos")  # the trace records the replay reads

_REPLAY_MODEL = None  # a replay worker's plant model and control period (`_replay_init`)
_REPLAY_DT = 0.0


def _replay_init(model: bytes, control_period: float) -> None:
    global _REPLAY_MODEL, _REPLAY_DT
    _REPLAY_MODEL, _REPLAY_DT = pickle.loads(model), float(control_period)


def _replay_ready() -> bool:
    return _REPLAY_MODEL is not None


def _replay(trace: dict) -> dict:
    """An ended episode's smoothness metrics, in a replay worker (`metrics.smoothness_metrics`)."""
    from .metrics import smoothness_metrics

    return smoothness_metrics(trace, _REPLAY_MODEL, _REPLAY_DT)


class WallBudgetSpent(Exception):
    """The pool's wall-time budget ran out; its episodes in flight are in the checkpoint."""

    def __init__(self, budget_s: float, step: int, checkpoint: Path | None, finished: int, total: int) -> None:
        super().__init__(f"pool.max_wall_s={budget_s:g} s spent at control step {step}: {finished} of {total} "
                         f"episodes finished")
        self.budget_s, self.step, self.checkpoint, self.finished, self.total = budget_s, step, checkpoint, finished, total


class EpisodeRows:
    """The rows of a pool job's finished episodes on disk: ``<folder>/episodes/<index>.json``, each
    written atomically the control step its episode ends."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder) / ROWS_DIR

    def path(self, index: int) -> Path:
        return self.folder / f"{index:06d}.json"

    def finished(self) -> dict[int, dict]:
        """{episode index: row} of every readable row file (a torn one is left to be run again)."""
        rows = {}
        for path in sorted(self.folder.glob("*.json")) if self.folder.exists() else []:
            try:
                rows[int(path.stem)] = json.loads(path.read_text())
            except (OSError, ValueError):
                continue
        return rows

    def write(self, index: int, row: dict) -> None:
        write_json(self.path(index), row)


@dataclass
class PoolStats:
    """What the pool did: control steps, slot-steps that ran an episode, wall time, and the time
    spent in the planning iteration (the rest is the plant step, bookkeeping and host transfers)."""

    steps: int = 0
    slot_steps: int = 0
    busy_slot_steps: int = 0
    wall_s: float = 0.0
    plan_s: float = 0.0
    episodes: int = 0
    planned_slot_steps: int = 0  # slot-steps at which an episode in flight was planned for

    @property
    def occupancy(self) -> float:
        return self.busy_slot_steps / self.slot_steps if self.slot_steps else 0.0

    def as_dict(self) -> dict:
        return {"steps": self.steps, "slot_steps": self.slot_steps, "busy_slot_steps": self.busy_slot_steps,
                "occupancy": self.occupancy, "wall_s": self.wall_s, "plan_s": self.plan_s,
                "outside_iteration_fraction": 1.0 - self.plan_s / self.wall_s if self.wall_s else 0.0,
                "episodes": self.episodes, "planned_slot_steps": self.planned_slot_steps}


def pool_fingerprint(cfg: RunConfig, specs: Sequence[EpisodeSpec], slots: int) -> str:
    """The job's fingerprint with its slot count: a checkpoint's layout is the slots'."""
    return job_fingerprint(cfg, list(specs) + [("pool.slots", int(slots))])


def run_pool(cfg: RunConfig, specs: Sequence[EpisodeSpec], folder: Path,
             on_episode: Callable[[int, EpisodeResult], None], *, slots: int | None = None,
             checkpoint: Path | None = None, checkpoint_every_s: float = 0.0, stop: StopSignals | None = None,
             max_wall_s: float | None = None, progress: Callable[[int, np.ndarray], None] | None = None,
             stats: PoolStats | None = None,
             before_close: Callable[[ClosedLoop], None] | None = None) -> dict[int, dict]:
    """Run the queue ``specs`` through ``slots`` slots (default cfg.pool.slots); returns {index: row}
    of every episode once all are finished.

    on_episode(index, result) turns an ended episode into its row and writes it (its trace too),
    the control step it ends; the rows found in ``folder`` (`EpisodeRows`) are not run again.
    checkpoint / checkpoint_every_s / stop: as `mppi_torch.episode.run_episodes`. max_wall_s
    (default cfg.pool.max_wall_s; 0: none): the budget after which the pool saves its checkpoint
    and raises `WallBudgetSpent`. stats: filled in with what the pool did. before_close(loop): called
    once the queue is done, before the loop's backend is released (a bench times the raw engine on it).
    """
    check_device_present(cfg.backend.device)
    started_at = time.monotonic()
    specs = [s if isinstance(s, EpisodeSpec) else EpisodeSpec(int(s)) for s in specs]
    slots = int(cfg.pool.slots if slots is None else slots) or len(specs)
    budget = float(cfg.pool.max_wall_s if max_wall_s is None else max_wall_s)
    stats = stats if stats is not None else PoolStats()
    rows_on_disk = EpisodeRows(folder)
    done = rows_on_disk.finished()
    queue = [i for i in range(len(specs)) if i not in done]
    if not queue:
        return done
    slots = min(slots, len(queue))
    check_run_memory(cfg, batch_size=slots)  # before an allocation the machine cannot hold
    run = resolve(cfg)
    with CUDA_SECTIONS.exclusive():  # allocation and kernel loading: no other thread may be capturing
        loop = ClosedLoop(run, slots, specs, plant_seeds=[specs[i].seed for i in queue[:slots]])
    fingerprint = pool_fingerprint(cfg, specs, slots)
    saved = load_checkpoint(checkpoint, fingerprint) if checkpoint is not None else None
    position = 0
    if saved is not None:
        with CUDA_SECTIONS.exclusive():
            loop.restore(saved, lambda i: specs[i])
        queue, position = [int(i) for i in saved["queue"]], int(saved["queue_position"])

    def save() -> None:
        save_checkpoint(checkpoint, fingerprint, {**loop.capture(), "queue": queue, "queue_position": position})

    # an ended episode's contact replay (host MuJoCo, per step of the episode) runs in worker
    # processes while the next control step waits for the GPU (processes, so that the replay's
    # Python does not hold the loop's interpreter lock); its row is on disk by the end of that step
    replays = ProcessPoolExecutor(max_workers=REPLAY_WORKERS, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_replay_init, initargs=(pickle.dumps(loop.plant.model), cfg.task.control_period))
    in_replay: list[tuple[int, EpisodeResult, Future | None]] = []
    for started in [replays.submit(_replay_ready) for _ in range(REPLAY_WORKERS)]:
        started.result()  # the workers start (import, load the model) now, not at the first episode's end

    def replayed(result: EpisodeResult, future: Future | None) -> EpisodeResult:
        try:
            return loop.complete(result, future.result() if future is not None else None)
        except (BrokenProcessPool, OSError, pickle.PicklingError):  # a lost worker costs time, never an episode
            return loop.complete(result)

    def rows_due() -> None:
        for index, result, future in in_replay:
            on_episode(index, replayed(result, future))
        in_replay.clear()

    def submit(trace: dict) -> Future | None:
        try:
            return replays.submit(_replay, {k: trace[k] for k in REPLAYED})
        except (BrokenProcessPool, RuntimeError):  # the workers are gone: the loop replays it itself
            return None

    eager_warp = cfg.backend.name == "warp" and not loop.backend.use_graph
    previous_threads = set_torch_threads(torch_threads_for(cfg.backend.name, cfg.backend.torch_threads))
    last_save = time.monotonic()
    try:
        while True:
            if loop.can_start():
                free = loop.free_slots()
                take_slots, take = [], []
                while free and position < len(queue):
                    index = queue[position]
                    position += 1
                    if index in done:  # finished after the checkpoint this run resumed from
                        continue
                    take_slots.append(free.pop(0))
                    take.append(index)
                if take:
                    with CUDA_SECTIONS.exclusive():
                        loop.start(take_slots, [specs[i] for i in take], take)
            if not loop.active.any():
                break
            step = loop.step_index
            tick = time.perf_counter()
            with CUDA_SECTIONS.exclusive() if step == loop.first_step or eager_warp else CUDA_SECTIONS.shared():
                busy = int(loop.active.sum())
                planned = loop.can_start()  # a plan starts at this step
                ended = [int(s) for s in loop.step()]
                indices = [int(loop.episode[s]) for s in ended]
                rows_due()  # the episodes that ended a step ago
                for index, result in zip(indices, loop.finish(ended, smoothness=False)):
                    in_replay.append((index, result, submit(result.trace)))
                    done[index] = None
                    stats.episodes += 1
            stats.wall_s += time.perf_counter() - tick
            stats.plan_s += loop.last_plan_s
            stats.planned_slot_steps += busy if planned else 0
            stats.steps += 1
            stats.slot_steps += slots
            stats.busy_slot_steps += busy
            if progress is not None:
                progress(step, loop.active)
            if stop is not None and stop.requested:
                rows_due()
                saving = checkpoint is not None and checkpoint_every_s > 0
                if saving:
                    save()
                raise Interrupted(stop.signum, step + 1, Path(checkpoint) if saving else None)
            if budget > 0 and time.monotonic() - started_at >= budget:
                rows_due()
                if checkpoint is not None:
                    save()
                raise WallBudgetSpent(budget, step + 1, checkpoint, len(done), len(specs))
            if checkpoint is not None and checkpoint_every_s > 0 and time.monotonic() - last_save >= checkpoint_every_s:
                rows_due()  # a checkpoint holds no ended episode: its row must be on disk first
                save()
                last_save = time.monotonic()
        rows_due()
        if before_close is not None:
            before_close(loop)
    finally:
        replays.shutdown(wait=True)
        set_torch_threads(previous_threads)
        with CUDA_SECTIONS.exclusive():
            loop.close()
    return rows_on_disk.finished()
