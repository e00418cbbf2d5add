"""A bare `mujoco.rollout` in a clean process: the floor the CPU backend's rollout phase is held to.

    python bench/bare_rollout.py MODEL.mjb NTHREAD < requests

Imports only mujoco and numpy (and the standard library): no torch, no mppi_torch, so no other
thread pool or process state is near the rollouts. Loads the model from MuJoCo's binary file (the
planning model exactly as compiled) and keeps one `Rollout` pool of NTHREAD threads and one MjData
per thread. Each request on stdin is a line "INITIAL_STATE.npy CONTROLS.npy": full-physics initial
states (n, nstate) and controls (n, H, nu), float64. It rolls them out once and answers one JSON
line: {"ms": the rollout's wall time, "qpos_sha1", "qvel_sha1": digests of the recorded qpos
(n, H, nq) and qvel (n, H, nv), to check the work was the same as the backend's}. An empty line
or end of input ends it. bench_cpu_floor.py drives it.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout


def digest(array: np.ndarray) -> str:
    return hashlib.sha1(np.ascontiguousarray(array).tobytes()).hexdigest()


def main() -> None:
    model_path, nthread = sys.argv[1], int(sys.argv[2])
    model = mujoco.MjModel.from_binary_path(model_path)
    pool = mj_rollout.Rollout(nthread=nthread)
    datas = [mujoco.MjData(model) for _ in range(nthread)]
    nstate = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    qpos, qvel = slice(1, 1 + model.nq), slice(1 + model.nq, 1 + model.nq + model.nv)  # after the time
    buffers: dict[tuple[int, int], tuple] = {}
    for line in sys.stdin:
        if not line.strip():
            break
        init_path, control_path = line.split()
        init, control = np.load(init_path), np.load(control_path)
        n, horizon = control.shape[:2]
        if (n, horizon) not in buffers:
            buffers[(n, horizon)] = ([model] * n, np.empty((n, horizon, nstate)))
        models, state = buffers[(n, horizon)]
        start = time.perf_counter()
        pool.rollout(models, datas, init, control, skip_checks=True, nstep=horizon, state=state,
                     control_spec=mujoco.mjtState.mjSTATE_CTRL.value)
        ms = (time.perf_counter() - start) * 1e3
        print(json.dumps({"ms": ms, "qpos_sha1": digest(state[..., qpos]), "qvel_sha1": digest(state[..., qvel])}),
              flush=True)
    pool.close()


if __name__ == "__main__":
    main()
