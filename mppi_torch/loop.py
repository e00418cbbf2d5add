"""The one closed loop: S slots of episodes at the control rate, each slot its own episode.

Each control step: the plan that lands now is installed; if a plan starts, the task's references,
then for each round the samples of every controller group, one batched rollout of all S x N
worlds, the cost and the optimizer's update; then each slot's action to the plant, the trace, and
the end of the episodes that succeeded, fell, diverged or ran out of steps. A latency of 0 (the
world waits for its planner) and a latency-charged loop are the same loop (`RealtimeLoop`).

Two drivers run it: the lockstep runner (`mppi_torch.episode.run_episodes`, one episode per slot
from step 0) and the episode pool (`mppi_torch.pool`, which starts the next queued episode in a
slot once its episode ends). An episode lives in its slot as it would alone: its own generator,
controller rows, plant copy, tracker row and trace row, all indexed by its own step count, so on
the CPU backend its row is the same bit for bit whatever slot, step or neighbours it had.

Shapes: S slots (B episodes), N samples, H horizon, K knots, m action dimensions, T max_steps.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable, Sequence

import numpy as np
import torch

from .assembly import EpisodeSpec, Run
from .checkpoint import generator_states, set_generator_states
from .loop_parts import ControllerGroup, EpisodeResult, new_trace, steady
from .metrics import episode_metrics, smoothness_metrics
from .realtime import Latency, RealtimeLoop
from .sim.base import Plant, RolloutBackend

FREE = -1  # a slot without an episode

__all__ = ["FREE", "ClosedLoop", "ControllerGroup", "EpisodeResult", "new_trace", "steady"]


class ClosedLoop:
    """S slots of the closed loop over one `Run`; `start` puts episodes into free slots, `step`
    runs one control step of every slot in flight and returns the slots whose episodes ended,
    `finish` turns those into results and frees the slots.

    methods: every episode the loop will run, or one of each method (sampler and optimizer) among
    them: one controller group each, and the rollout buffer as wide as the widest group's round.
    """

    def __init__(self, run: Run, slots: int, methods: Sequence[EpisodeSpec], backend: RolloutBackend | None = None,
                 plant: Plant | None = None, plant_seeds: Sequence[int] | None = None) -> None:
        if slots < 1:
            raise ValueError(f"a closed loop needs at least one slot, got {slots}")
        self.run, self.S = run, int(slots)
        cfg, like = run.cfg, run.like
        self.like, self.device = like, like["device"]
        self.groups: dict[tuple, ControllerGroup] = {}
        for spec in methods:
            key = run.method_key(spec)
            if key not in self.groups:
                controller, scale = run.controller(spec)
                controller.reset(run.initial_nominal(), 0)
                self.groups[key] = ControllerGroup(controller, scale)
        N = max(g.controller.samples_per_iteration for g in self.groups.values())
        H, m = cfg.mppi.horizon, run.robot.action_dim
        self.horizon, self.stride = H, cfg.task.plan_steps_per_control
        self.owns = backend is None
        self.backend = backend if backend is not None else run.backend(self.S, N)
        self.plant = plant if plant is not None else run.plant(self.S, plant_seeds)
        self.cost = run.cost(self.S)
        self._launches: dict[int, tuple] = {}  # smaller launches of an emptying pool: size -> (backend, cost)
        self.tracker = run.tracker(self.S)
        self.controls = torch.empty(self.S, N, H, m, **like)
        self.T = cfg.max_steps
        qpos, qvel = self.plant.state()
        self.trace = new_trace(self.S, self.T, qpos.shape[1], qvel.shape[1], m)
        self.episode = np.full(self.S, FREE, dtype=np.int64)  # the driver's index of each slot's episode
        self.specs: list[EpisodeSpec | None] = [None] * self.S
        self.start_step = np.zeros(self.S, dtype=np.int64)
        self.steps_run = np.zeros(self.S, dtype=np.int64)
        self.failure = np.array([""] * self.S, dtype=object)
        self.active = np.zeros(self.S, dtype=bool)
        self.ended = np.zeros(self.S, dtype=bool)  # ended, not yet finished
        self.step_index = 0  # the next control step (the loop's clock; each slot counts its own from its start)
        self.first_step = 0  # the first step of this process: it captures graphs and loads kernels
        self.last_plan_s = 0.0  # the timed planning iteration of the last step (0 where none started)
        # a free slot's executed plan is never applied; `start` gives each episode its controller's
        self.realtime = RealtimeLoop(run.latency, cfg.realtime.plan_from, cfg.task.control_period,
                                     torch.zeros(self.S, H, m, **like),
                                     sent_offset=cfg.mppi.assumed_delay_steps)
        # a stream no episode owns: rows that sit out a round draw from it (see `_plan`)
        self._scratch = torch.Generator(device=self.device).manual_seed(0)
        self._sync = torch.cuda.current_stream(self.device).synchronize if self.device.type == "cuda" else (lambda: None)

    # ------------------------------------------------------------------ slots

    def can_start(self) -> bool:
        """Whether episodes may start at the coming control step: only where a plan starts, so that
        every slot plans at the same steps (at every step when the world waits)."""
        # the plan landing now is installed first, so that it cannot overwrite a new episode's row
        self.realtime.begin(self.step_index)
        return self.realtime.plans_at(self.step_index)

    def free_slots(self) -> list[int]:
        return [int(s) for s in np.nonzero(self.episode == FREE)[0]]

    def start(self, slots: Sequence[int], specs: Sequence[EpisodeSpec], indices: Sequence[int]) -> None:
        """Start episode ``specs[i]`` (the driver's index ``indices[i]``) in free slot ``slots[i]`` at
        the coming control step: fresh plant copy, tracker row, trace row, generator, controller
        rows and executed plan."""
        if not slots:
            return
        if not self.can_start():
            raise ValueError(f"episodes start only at a step a plan starts, not at {self.step_index}")
        busy = [s for s in slots if self.episode[s] != FREE]
        if busy:
            raise ValueError(f"slots {busy} still hold an episode")
        rows = np.asarray(slots, dtype=np.int64)
        fresh = self.step_index > 0 or self.active.any()
        self.plant.reset(rows if fresh else None)
        self.tracker.reset_rows(rows)
        for name, values in self.trace.items():
            values[rows] = 0
        self.start_step[rows] = self.step_index
        self.steps_run[rows] = 0
        self.failure[rows] = ""
        self.active[rows] = True
        self.ended[rows] = False
        starting: dict[tuple, list[tuple[int, EpisodeSpec]]] = {}
        for slot, spec, index in zip(slots, specs, indices):
            spec = self.run.spec(spec)
            self.episode[slot], self.specs[slot] = int(index), spec
            starting.setdefault(self.run.method_key(spec), []).append((int(slot), spec))
        for key, new in starting.items():
            group = self.groups[key]
            gens = [torch.Generator(device=self.device).manual_seed(int(spec.seed)) for _, spec in new]
            group.controller.keep_and_start(range(len(group.slots)), len(new), self.run.initial_nominal())
            group.set_slots(group.slots + [s for s, _ in new], group.generators + gens, self.device)
            # until its first plan lands an episode executes its controller's initial nominal
            initial = group.controller.nominal_trajectory()[-len(new):]
            self.realtime.start_rows(torch.tensor([s for s, _ in new], device=self.device), initial, self.step_index)

    def _drop(self, slots: Sequence[int]) -> None:
        """Take ended episodes' rows out of their groups' controllers."""
        gone = set(int(s) for s in slots)
        for group in self.groups.values():
            keep = [i for i, s in enumerate(group.slots) if s not in gone]
            if len(keep) == len(group.slots):
                continue
            group.controller.keep_and_start(keep, 0, self.run.initial_nominal())
            group.set_slots([group.slots[i] for i in keep], [group.generators[i] for i in keep], self.device)

    # ------------------------------------------------------------------ one control step

    def _plan(self, qpos: torch.Tensor, qvel: torch.Tensor, refs: dict, active_t: torch.Tensor, sent: int) -> torch.Tensor:
        """One plan of every slot in flight, the first ``sent`` actions pinned: for each round, the
        samples of every group that plans it, their rollouts' costs and the optimizer's update;
        returns the (S, H, m) trajectories (a fresh tensor: the plant follows it for a while).

        An episode's first control step may take more rounds (DIAL's warm-up). A row that has no
        round left sits out: it draws from a stream of its own (not its episode's, which then
        draws exactly what it would alone) and its nominal is kept."""
        like = self.like
        references = [torch.as_tensor(refs[k], **like) for k in ("joint_ref", "goal_pos", "quat_ref", "base_vel_ref")]
        self.cost.set_reference(*references)
        launch = self._launch(references)
        sigma = torch.as_tensor(refs["sigma"], **like)
        qpos, qvel = qpos.to(**like), qvel.to(**like)
        groups = [g for g in self.groups.values() if g.slots]
        for group in groups:
            group.controller.sent_steps = sent
        rounds = [group.controller.row_iterations() for group in groups]
        for iteration in range(max((max(r) for r in rounds), default=0)):
            batches = []
            for group, counts in zip(groups, rounds):
                if iteration >= max(counts):  # this group is done: its rows keep the last round's controls
                    continue
                in_round = [c > iteration for c in counts]
                generators = group.generators if all(in_round) else [
                    g if taking else self._scratch for g, taking in zip(group.generators, in_round)]
                batch = group.controller.sample(generators, sigma[group.index] * group.noise_scale, iteration)
                samples = batch.controls.shape[1]
                self.controls[group.index, :samples] = batch.controls
                if samples < self.controls.shape[1]:  # a group with fewer samples a round: pad with its first
                    self.controls[group.index, samples:] = batch.controls[:, :1]
                taking = None if all(in_round) else torch.tensor(in_round, device=self.device)
                batches.append((group, batch, samples, taking))
            costs = self._rollout_costs(qpos, qvel, launch)
            for group, batch, samples, taking in batches:
                active = active_t[group.index] if taking is None else active_t[group.index] & taking
                group.controller.refine(batch, costs[group.index, :samples], active)
        trajectory = torch.empty_like(self.controls[:, 0])
        for group in groups:
            trajectory[group.index] = group.controller.nominal_trajectory()
        return trajectory

    def _launch(self, references: list[torch.Tensor]):
        """Which worlds this plan rolls out: all S slots' (None), or, once the episodes in flight
        fit a smaller launch, their rows (R,) padded to that launch's size with a backend and cost of
        that size. The CPU backend steps exactly the rows in flight; the Warp backend keeps one
        graph for each of S, S/2, S/4, ... (built on first use), so that an emptying pool's tail
        does not simulate its idle slots."""
        in_flight = np.nonzero(self.active)[0]  # read on the host: no device sync in the planning iteration
        count = len(in_flight)
        if count == 0 or count == self.S:
            return None
        if self.run.cfg.backend.name == "cpu":
            size = count
        else:
            if not self.owns:  # a backend passed in has one size
                return None
            size = self.S
            while size // 2 >= count and size // 2 >= 1:
                size //= 2
            if size == self.S:
                return None
        if size not in self._launches:
            backend = self.backend if self.run.cfg.backend.name == "cpu" else self.run.backend(size, self.controls.shape[1])
            self._launches[size] = (backend, self.run.cost(size))
        backend, cost = self._launches[size]
        rows = torch.from_numpy(in_flight).to(self.device)
        index = torch.cat([rows, rows[:1].expand(size - count)]) if size > count else rows
        cost.set_reference(*(r[index] for r in references))
        return rows, index, backend, cost

    def _rollout_costs(self, qpos: torch.Tensor, qvel: torch.Tensor, launch) -> torch.Tensor:
        """(S, N) rollout costs of the plan's launch (`_launch`); rows not launched cost inf."""
        if launch is None:
            return self.backend.rollout_costs(qpos, qvel, self.controls, self.cost)
        rows, index, backend, cost = launch
        launched = backend.rollout_costs(qpos[index], qvel[index], self.controls[index], cost)
        costs = torch.full(self.controls.shape[:2], float("inf"), dtype=launched.dtype, device=launched.device)
        costs[rows] = launched[:len(rows)]
        return costs

    def _advance(self, control_steps: int) -> None:
        """Warm-start every controller by the control steps until its next plan."""
        for group in self.groups.values():
            if group.slots:
                group.controller.advance_plan(control_steps)

    def step(self) -> np.ndarray:
        """Control step `step_index` of every slot in flight: plan where a plan starts (timed),
        apply the actions, record them, and end the episodes that succeeded, fell, diverged or
        reached max_steps. Returns the slots whose episodes ended at this step."""
        step, plant, tracker, trace, active = self.step_index, self.plant, self.tracker, self.trace, self.active
        self.realtime.begin(step)
        qpos, qvel = plant.state()
        active_t = torch.from_numpy(active).to(self.device)
        sync = self._sync

        def plan_started_now(sent: int) -> tuple[torch.Tensor, float]:
            refs = tracker.references(qpos.cpu().numpy(), self.horizon, self.stride)  # outside the timed plan
            sync()
            start = time.perf_counter()
            trajectory = self._plan(qpos, qvel, refs, active_t, sent)
            sync()
            return trajectory, (time.perf_counter() - start) * 1e3

        action, elapsed_ms = self.realtime.action(step, plan_started_now, self._advance, warmup=step == self.first_step)
        self.last_plan_s = 0.0 if elapsed_ms is None else elapsed_ms / 1e3
        tracker.advance_phase(active)
        plant.step(action, active_t)

        qpos, qvel = plant.state()
        qpos_np = qpos.cpu().numpy()
        rows = np.nonzero(active)[0]
        local = step - self.start_step  # (S,) each slot's own step count
        at = local[rows]
        trace["qpos"][rows, at] = qpos_np[rows]
        trace["qvel"][rows, at] = qvel.cpu().numpy()[rows]
        trace["ctrl"][rows, at] = action.detach().cpu().numpy()[rows]
        trace["actuator_force"][rows, at] = plant.actuator_force().cpu().numpy()[rows]
        trace["goal_index"][rows, at] = tracker.goal_index[rows]
        trace["iter_ms"][rows, at] = 0.0 if elapsed_ms is None else elapsed_ms
        trace["planned"][rows, at] = elapsed_ms is not None
        trace["timing_warmup"][rows, at] = step == self.first_step
        self.steps_run[rows] = at + 1

        diverged = plant.diverged().cpu().numpy() | ~np.all(np.isfinite(qpos_np), axis=1)
        tracker.after_step(qpos_np, local, active)
        was_active = active.copy()
        self.failure[active & diverged] = "diverged"
        self.failure[active & ~diverged & tracker.fallen] = "fell"
        active &= ~(tracker.success | tracker.fallen | diverged)
        active &= self.steps_run < self.T  # the step limit: a timeout
        ended = was_active & ~active
        self.ended |= ended
        self.step_index = step + 1
        return np.nonzero(ended)[0]

    # ------------------------------------------------------------------ results

    def latency_summary(self, trace: dict[str, np.ndarray]) -> Latency:
        """The latency as an episode's row records it: a measured latency's median steps over the
        loop's plans (the first of a process, which loads kernels, left out) and the mean ms of the
        episode's plans."""
        latency = self.realtime.latency
        if latency.steps is not None:
            return latency
        planned = trace["planned"] & ~trace["timing_warmup"]
        ms = trace["iter_ms"][planned]
        steps = self.realtime.latencies[1:] or self.realtime.latencies
        return Latency(latency.model, int(np.median(steps)) if steps else 0, float(ms.mean()) if ms.size else 0.0,
                       latency.source)

    def finish(self, slots: Sequence[int], smoothness: bool = True) -> list[EpisodeResult]:
        """The results of the ended episodes in ``slots`` (metrics, smoothness from a contact replay
        on the plant model, trace), and the slots freed. smoothness=False leaves the replay to
        `complete`, which needs nothing of the loop but its plant's host model (an episode pool runs
        it beside the next control step)."""
        results = []
        tracker = self.tracker
        for slot in slots:
            if not self.ended[slot]:
                raise ValueError(f"slot {slot}'s episode has not ended")
            n = int(self.steps_run[slot])
            ep_trace = {k: v[slot, :n].copy() for k, v in self.trace.items()}
            success = bool(tracker.success[slot])
            failure = "none" if success else (str(self.failure[slot]) or "timeout")
            metrics = episode_metrics(
                success, failure, int(tracker.success_step[slot]) if success else n,
                steady(ep_trace["iter_ms"][ep_trace["planned"]], ep_trace["timing_warmup"][ep_trace["planned"]]),
                ep_trace["ctrl"], ep_trace["actuator_force"], ep_trace["qpos"],
            )
            spec = self.specs[slot]
            result = EpisodeResult(seed=spec.seed, sampler=spec.sampler, metrics=metrics, trace=ep_trace,
                                   optimizer=spec.optimizer, latency=self.latency_summary(ep_trace))
            results.append(self.complete(result) if smoothness else result)
        self._drop(slots)
        for slot in slots:
            self.episode[slot], self.specs[slot], self.ended[slot] = FREE, None, False
        return results

    def complete(self, result: EpisodeResult, smooth: dict | None = None) -> EpisodeResult:
        """The result with its smoothness metrics (jerk, torque peak, foot slip from a contact replay
        of its trace on the plant's host model; or ``smooth``, computed elsewhere from the same)."""
        if smooth is None:
            smooth = smoothness_metrics(result.trace, self.plant.model, self.run.cfg.task.control_period)
        return dataclasses.replace(result, metrics=dataclasses.replace(result.metrics, **smooth))

    # ------------------------------------------------------------------ checkpoints

    def capture(self) -> dict:
        """The loop's state before control step `step_index` (CPU tensors, lists, strings)."""
        longest = int(self.steps_run.max()) if self.S else 0
        return {
            "step": self.step_index,
            "plant": self.plant.state_dict(),
            "tracker": self.tracker.state_dict(),
            "groups": [{"slots": list(g.slots), "controller": g.controller.state_dict(),
                        "generators": generator_states(g.generators)} for g in self.groups.values()],
            "trace": {k: torch.from_numpy(v[:, :longest].copy()) for k, v in self.trace.items()},
            "episode": torch.from_numpy(self.episode.copy()),
            "start_step": torch.from_numpy(self.start_step.copy()),
            "steps_run": torch.from_numpy(self.steps_run.copy()),
            "failure": [str(f) for f in self.failure],
            "active": torch.from_numpy(self.active.copy()),
            "ended": torch.from_numpy(self.ended.copy()),
            "realtime": self.realtime.state_dict(),
        }

    def restore(self, saved: dict, specs_of: Callable[[int], EpisodeSpec]) -> None:
        """Load `capture`'s output; specs_of(index) gives the spec of the driver's episode ``index``."""
        if len(saved["groups"]) != len(self.groups):
            raise ValueError(f"checkpoint has {len(saved['groups'])} controller groups, this loop {len(self.groups)}")
        self.step_index = self.first_step = int(saved["step"])
        self.plant.load_state_dict(saved["plant"])
        self.tracker.load_state_dict(saved["tracker"])
        for group, state in zip(self.groups.values(), saved["groups"]):
            slots = [int(s) for s in state["slots"]]
            group.controller.reset(self.run.initial_nominal(), len(slots))
            group.controller.load_state_dict(state["controller"])
            generators = [torch.Generator(device=self.device) for _ in slots]
            set_generator_states(generators, state["generators"])
            group.set_slots(slots, generators, self.device)
        for name, values in saved["trace"].items():
            self.trace[name][:, :values.shape[1]] = values.numpy()
        self.episode[:] = saved["episode"].numpy()
        self.specs = [None if i == FREE else self.run.spec(specs_of(int(i))) for i in self.episode]
        self.start_step[:] = saved["start_step"].numpy()
        self.steps_run[:] = saved["steps_run"].numpy()
        self.failure[:] = saved["failure"]
        self.active[:] = saved["active"].numpy()
        self.ended[:] = saved["ended"].numpy()
        self.realtime.load_state_dict(saved["realtime"])

    def close(self) -> None:
        """Release the backend and plant if this loop built them."""
        for backend, _ in self._launches.values():
            if backend is not self.backend:
                backend.close()
        if self.owns:
            self.backend.close()
            self.plant.close()
