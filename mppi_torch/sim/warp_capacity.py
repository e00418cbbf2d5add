"""MuJoCo Warp set-up shared by the rollout backend and the plant: Warp's initialisation, the
device, the lock that serialises eager launches, and the contact / constraint capacity of a model.

Contact / constraint capacity (MuJoCo Warp 4.0 semantics, see `mjw.make_data`):
- ``nconmax`` is per world, but the contact buffer is ONE pool of ``naconmax = nconmax * nworld``
  contacts shared by all worlds (one world may use more than nconmax as long as the total fits).
  The broadphase candidate-pair buffer has the same total size, so nconmax must cover the average
  number of broadphase candidates per world as well as the average number of contacts.
- ``njmax`` is a hard per-world limit on constraint rows (nefc).
On overflow MuJoCo Warp drops contacts / rows (wrong physics) and ORs a bit into ``d.overflow``
(per world; the contact-pool bits are set in every world since the pool is shared), while the
counters ``d.nacon``, ``d.ncollision`` (totals) and ``d.nefc`` (per world) keep counting past the
capacity. The backend (1) gives every world whose step overflowed a +inf cost (weight 0, in the
graph), (2) tracks the peaks of those counters on the device, and (3) reads them on the host every
``check_every`` calls (and on `check_overflow()`), raising a RuntimeError with the value to use.
"""

from __future__ import annotations

import math
import threading

import mujoco
import numpy as np
import warp as wp

import mujoco_warp as mjw

_OT = mjw.OverflowType
# capacity overflows: the physics of the flagged worlds is wrong (dropped contacts / rows)
CAPACITY_OVERFLOWS = int(
    _OT.NEFC | _OT.NJMAX_NNZ | _OT.BROADPHASE | _OT.NARROWPHASE | _OT.CCD | _OT.HFIELD | _OT.NVMAX | _OT.EPA_HORIZON
)
BADQACC = 1e10  # MuJoCo's mjMAXVAL: |qacc| beyond it is mjWARN_BADQACC on the CPU

# Eager Warp launches (every launch on Warp's CPU device, or use_graph=False) from several threads
# at once can crash Warp (a segfault in its argument packing, seen in CI with three rollout
# threads), so eager launches of all backends and plants of a process take turns here. Graph
# replays do not need it: that is what lets episode threads overlap on CUDA streams.
EAGER_LAUNCHES = threading.RLock()


def default_device() -> str:
    _init_warp()
    return "cuda:0" if wp.is_cuda_available() else "cpu"


def _init_warp() -> None:
    wp.config.quiet = True
    wp.init()


# ----------------------------------------------------------------------------------------------
# capacity sizing
# ----------------------------------------------------------------------------------------------


def _collidable_pairs(model: mujoco.MjModel) -> list[tuple[int, int]]:
    ct, ca, body = model.geom_contype, model.geom_conaffinity, model.geom_bodyid
    pairs = []
    for i in range(model.ngeom):
        for j in range(i + 1, model.ngeom):
            if body[i] == body[j]:
                continue
            if (ct[i] & ca[j]) or (ct[j] & ca[i]):
                pairs.append((i, j))
    pairs += [(int(a), int(b)) for a, b in zip(model.pair_geom1, model.pair_geom2)]
    return pairs


class _PairCounter:
    """Broadphase candidates as MuJoCo Warp's default NXN filter (PLANE | SPHERE | OBB) counts them,
    mirrored in numpy (collision_driver._broadphase_filter) for one CPU MjData."""

    def __init__(self, model: mujoco.MjModel) -> None:
        pairs = np.array(_collidable_pairs(model), dtype=np.int64).reshape(-1, 2)
        self.n = len(pairs)
        i, j = pairs[:, 0], pairs[:, 1]
        self.i, self.j = i, j
        rb1, rb2 = model.geom_rbound[i], model.geom_rbound[j]
        self.rb1, self.rb2 = rb1, rb2
        self.plane1, self.plane2 = rb1 == 0.0, rb2 == 0.0
        self.margin = model.geom_margin[i] + model.geom_gap[i] + model.geom_margin[j] + model.geom_gap[j]
        aabb = model.geom_aabb.reshape(-1, 2, 3)
        self.c1, self.s1 = aabb[i, 0], aabb[i, 1]
        self.c2, self.s2 = aabb[j, 0], aabb[j, 1]

    def __call__(self, data: mujoco.MjData) -> int:
        if self.n == 0:
            return 0
        x1, x2 = data.geom_xpos[self.i], data.geom_xpos[self.j]
        R1, R2 = data.geom_xmat[self.i].reshape(-1, 3, 3), data.geom_xmat[self.j].reshape(-1, 3, 3)
        # planes
        d12 = ((x2 - x1) * R1[:, :, 2]).sum(-1)
        d21 = ((x1 - x2) * R2[:, :, 2]).sum(-1)
        plane_ok = np.where(self.plane1, d12 <= self.rb2 + self.margin, d21 <= self.rb1 + self.margin)
        # spheres
        sphere_ok = np.linalg.norm(x2 - x1, axis=-1) <= self.rb1 + self.rb2 + self.margin
        # oriented boxes: separating axes = the 6 face normals
        c1 = np.einsum("pij,pj->pi", R1, self.c1) + x1
        c2 = np.einsum("pij,pj->pi", R2, self.c2) + x2
        axes = np.concatenate([R1.transpose(0, 2, 1), R2.transpose(0, 2, 1)], axis=1)  # (P, 6, 3) rows = columns
        proj = np.abs(np.einsum("pai,pi->pa", axes, c2 - c1))
        rad1 = np.abs(np.einsum("pai,pik->pak", axes, R1) * self.s1[:, None, :]).sum(-1)
        rad2 = np.abs(np.einsum("pai,pik->pak", axes, R2) * self.s2[:, None, :]).sum(-1)
        obb_ok = (proj <= rad1 + rad2 + self.margin[:, None]).all(-1)
        ok = np.where(self.plane1 | self.plane2, plane_ok, sphere_ok & obb_ok)
        return int(ok.sum())


def _terrain_anchors(model: mujoco.MjModel, data: mujoco.MjData, max_anchors: int = 16) -> list[np.ndarray]:
    """Points on top of the static (world-body) collidable non-plane geoms: stairs, boxes, ..."""
    mujoco.mj_forward(model, data)
    anchors = []
    for g in range(model.ngeom):
        static = model.body_weldid[model.geom_bodyid[g]] == 0
        if not static or model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        if not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        top = data.geom_xpos[g, 2] + (model.geom_size[g, 2] if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX else model.geom_rbound[g])
        anchors.append(np.array([data.geom_xpos[g, 0], data.geom_xpos[g, 1], top]))
    if len(anchors) > max_anchors:
        anchors = [anchors[k] for k in np.linspace(0, len(anchors) - 1, max_anchors).round().astype(int)]
    return anchors


def scene_contact_stats(model: mujoco.MjModel, nstep: int = 60) -> dict[str, int]:
    """Peak per-world contacts, broadphase candidates and constraint rows, simulated on the CPU.

    Scenarios: every keyframe (or qpos0) where it is, and dropped onto the top of every static
    terrain geom (stairs, ...); each upright, lying on its side and upside down (a fallen robot
    is the contact-richest state a rollout reaches); `nstep` steps holding the keyframe's ctrl.
    """
    data = mujoco.MjData(model)
    count = _PairCounter(model)
    free = bool(model.njnt) and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    keys = list(range(model.nkey)) or [None]
    anchors = [None] + (_terrain_anchors(model, data) if free else [])
    rolls = (0.0, 0.5 * math.pi, math.pi) if free else (0.0,)
    peak = dict(ncon=0, ncandidates=0, nefc=0)
    for key in keys:
        for anchor in anchors:
            for roll in rolls:
                if key is None:
                    mujoco.mj_resetData(model, data)
                else:
                    mujoco.mj_resetDataKeyframe(model, data, key)
                if anchor is not None:
                    data.qpos[:2] = anchor[:2]
                    data.qpos[2] += anchor[2]
                if roll:
                    data.qpos[3:7] = [math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0]
                    data.qpos[2] = max(float(data.qpos[2]), 0.25 + (anchor[2] if anchor is not None else 0.0))
                ctrl = data.ctrl.copy()
                for k in range(nstep):
                    data.ctrl[:] = ctrl
                    mujoco.mj_step(model, data)
                    peak["ncon"] = max(peak["ncon"], int(data.ncon))
                    peak["nefc"] = max(peak["nefc"], int(data.nefc))
                    if k % 3 == 0:  # (numpy, the slow part)
                        peak["ncandidates"] = max(peak["ncandidates"], count(data))
    return peak


def default_capacity(model: mujoco.MjModel, safety: float = 2.0) -> tuple[int, int]:
    """(nconmax per world, njmax per world) = safety x the CPU peaks, rounded up to 8."""
    stats = scene_contact_stats(model)
    r8 = lambda x: int(8 * math.ceil(x / 8))  # noqa: E731
    nconmax = r8(max(16, safety * max(stats["ncon"], stats["ncandidates"])))
    njmax = r8(max(32, safety * stats["nefc"]))
    return nconmax, njmax


def _warn_mask(m) -> None:
    # print only capacity problems (solver iteration limits are routine, not errors)
    m.opt.warn_overflow = CAPACITY_OVERFLOWS
