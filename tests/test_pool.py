"""The episode pool: a queue of episodes through fewer slots, each row the episode's own."""

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import assert_one_line_cli_error
from mppi_torch.assembly import EpisodeSpec
from mppi_torch.compose import compose_config, sampler_config
from mppi_torch.config import OptimizerConfig
from mppi_torch.episode import run_episodes
from mppi_torch.pool import EpisodeRows, PoolStats, WallBudgetSpent, run_pool

SHORT = ["max_steps=14", "mppi.num_samples=8", "mppi.horizon=12", "sampler.num_knots=3", "backend.nthread=1"]
DIAL = OptimizerConfig("mppi_torch.optimizers.DIAL", {"iterations": 2, "initial_iterations": 3})


def _specs():
    """Five episodes of three methods, one of them with a longer first control step (DIAL's warm-up)."""
    return [EpisodeSpec(0), EpisodeSpec(1, sampler_config("normal")), EpisodeSpec(2, None, DIAL),
            EpisodeSpec(3), EpisodeSpec(4, sampler_config("bezier", num_knots=3))]


def _pooled(cfg, specs, folder, slots, **kwargs):
    """{index: result} of a pool run (rows written as the job runner writes them)."""
    results, sink = {}, EpisodeRows(folder)

    def on_episode(index, result):
        results[index] = result
        sink.write(index, {"seed": result.seed, "steps_run": result.metrics.steps_run})

    run_pool(cfg, specs, folder, on_episode, slots=slots, **kwargs)
    return results


def _assert_same(result, alone):
    for name in ("qpos", "qvel", "ctrl", "actuator_force", "goal_index", "planned"):
        np.testing.assert_array_equal(result.trace[name], alone.trace[name], err_msg=name)
    ours, theirs = result.metrics.as_dict(), alone.metrics.as_dict()
    assert {k: v for k, v in ours.items() if not k.startswith("ms_")} == \
        {k: v for k, v in theirs.items() if not k.startswith("ms_")}


@pytest.mark.parametrize("latency", [[], ["realtime.latency=fixed", "realtime.steps=2"]], ids=["waits", "fixed2"])
def test_every_pooled_episode_equals_the_same_episode_alone_whatever_the_slots_and_order(tmp_path, latency):
    cfg = compose_config(SHORT + latency)
    specs = _specs()
    alone = run_episodes(cfg, specs)  # a lockstep batch equals each episode alone (test_episode.py)
    for slots, order in ((2, specs[::-1]), (3, specs)):
        stats = PoolStats()
        pooled = _pooled(cfg, order, tmp_path / f"pool{slots}", slots, stats=stats)
        assert sorted(pooled) == list(range(len(specs)))
        for index, result in pooled.items():
            _assert_same(result, alone[specs.index(order[index])])
        # two or three slots for five episodes: later episodes started where earlier ones ended
        assert stats.episodes == 5 and stats.steps > cfg.max_steps and 0 < stats.occupancy <= 1


def test_a_killed_pool_resumes_from_its_checkpoint_and_finished_rows_with_the_same_rows(tmp_path):
    cfg = compose_config(SHORT)
    specs = _specs()
    uninterrupted = _pooled(cfg, specs, tmp_path / "whole", 2)

    class Killed(Exception):
        pass

    def kill(step, active):
        if step == 20:  # after the first two episodes' rows are written, within the next two
            raise Killed

    folder, checkpoint = tmp_path / "cut", tmp_path / "cut" / "checkpoint.pt"
    with pytest.raises(Killed):
        _pooled(cfg, specs, folder, 2, checkpoint=checkpoint, checkpoint_every_s=1e-9, progress=kill)
    assert len(EpisodeRows(folder).finished()) == 2 and checkpoint.exists()
    resumed = _pooled(cfg, specs, folder, 2, checkpoint=checkpoint, checkpoint_every_s=1e-9)
    assert sorted(resumed) == [2, 3, 4]  # the finished two are not run again
    for index, result in resumed.items():
        _assert_same(result, uninterrupted[index])


def test_a_wall_budget_stops_the_pool_after_a_save_and_the_same_call_continues_it(tmp_path):
    cfg = compose_config(SHORT)
    specs = _specs()[:3]
    uninterrupted = _pooled(cfg, specs, tmp_path / "whole", 2)
    folder, checkpoint = tmp_path / "budget", tmp_path / "budget" / "checkpoint.pt"
    with pytest.raises(WallBudgetSpent) as spent:
        _pooled(cfg, specs, folder, 2, checkpoint=checkpoint, max_wall_s=1e-9)
    assert spent.value.step == 1 and checkpoint.exists()
    resumed = _pooled(cfg, specs, folder, 2, checkpoint=checkpoint)
    for index, result in resumed.items():
        _assert_same(result, uninterrupted[index])


def test_pushes_cannot_start_an_episode_beside_others(tmp_path):
    cfg = compose_config(SHORT + ["disturbance.push_impulse=2"])
    with pytest.raises(ValueError, match="pool.slots=0"):
        _pooled(cfg, [EpisodeSpec(0), EpisodeSpec(1)], tmp_path, 1)


def test_mppi_run_pool_rows_equal_the_lockstep_jobs_rows(tmp_path):
    """The job's rows through `pool.slots` equal the lockstep job's, column for column but timing."""
    common = [sys.executable, "-m", "mppi_torch.app", "-m", "+batch=paper_methods", "hydra/launcher=basic",
              "num_episodes=1", "max_steps=12", "mppi.num_samples=8", "mppi.horizon=12", "backend.nthread=1",
              "progress=false", "save_trace=false"]
    rows = {}
    for name, extra in (("lockstep", []), ("pool", ["pool.slots=2"])):
        proc = subprocess.run(common + extra + [f"hydra.sweep.dir={tmp_path / name}"], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr[-2000:]
        (results,) = (tmp_path / name).glob("*/results.json")
        rows[name] = json.loads(results.read_text())
        assert not (results.parent / "episodes").exists()  # results.json holds every finished row
    timing = {"ms_per_iter_mean", "ms_per_iter_std"}
    assert len(rows["pool"]) == 5
    assert [{k: v for k, v in r.items() if k not in timing} for r in rows["pool"]] == \
        [{k: v for k, v in r.items() if k not in timing} for r in rows["lockstep"]]


def test_a_bad_pool_setting_is_one_line():
    proc = subprocess.run([sys.executable, "-m", "mppi_torch.app", "pool.slots=-1"], capture_output=True, text=True)
    assert_one_line_cli_error(proc, "mppi-run:", "pool.slots=-1")
