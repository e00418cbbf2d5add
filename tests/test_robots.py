"""Robots as config: the Go2 beside the Go1, a user's MJCF quadruped, and tasks that follow the robot."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

from mppi_torch.compose import compose_config
from mppi_torch.config import CONF_DIR, ConfigError, build_robot, robot_config
from mppi_torch.episode import build_plant_model, run_episodes
from mppi_torch.gait import make_gait_table
from mppi_torch.robots import go2
from mppi_torch.tasks.on_robot import task_for_robot

GO2 = build_robot(robot_config("go2"))
LEG_JOINTS = {leg: [f"{leg}_{kind}_joint" for kind in ("hip", "thigh", "calf")] for leg in ("FL", "FR", "RL", "RR")}


def _write_map(path: Path, legs: dict | None = None, **fields) -> Path:
    """A robot map YAML: conf/robot/go2.yaml's controller fields, `legs`, and `fields` on top."""
    facts = yaml.safe_load((CONF_DIR / "robot" / "go2.yaml").read_text())
    for key in ("name", "model"):
        facts.pop(key)
    if legs is not None:
        facts["legs"] = legs
    facts.update(fields)
    path.write_text(yaml.safe_dump(facts))
    return path


def _go2_files(tmp_path: Path) -> tuple[Path, Path]:
    """The built-in Go2 written to MJCF, and a map naming its joints, actuators and foot geoms."""
    xml = tmp_path / "go2.xml"
    xml.write_text(go2.build_go2().to_xml())
    legs = {leg: {"joints": joints, "actuators": [j.removesuffix("_joint") for j in joints], "foot": {"geom": f"{leg}_foot"}}
            for leg, joints in LEG_JOINTS.items()}
    return xml, _write_map(tmp_path / "go2_map.yaml", legs)


# --- the Go2 -------------------------------------------------------------------------------------


def test_go2_model_holds_menageries_numbers() -> None:
    m = go2.build_go2().compile()
    assert (m.nq, m.nv, m.nu, m.nkey) == (19, 18, 12, 2)
    assert m.body_subtreemass[m.body("trunk").id] == pytest.approx(go2.TOTAL_MASS, rel=1e-12)
    assert go2.TOTAL_MASS == pytest.approx(15.206408)
    np.testing.assert_allclose(m.actuator_forcerange[:, 1], [23.7, 23.7, 45.43] * 4)
    np.testing.assert_allclose(m.jnt_range[1:4], [[-1.0472, 1.0472], [-1.5708, 3.4907], [-2.7227, -0.83776]])
    np.testing.assert_allclose(m.jnt_range[8], [-0.5236, 4.5379])  # a rear thigh: its own range
    np.testing.assert_allclose(m.dof_damping[6:], 2.0)
    geom_types = {int(t) for t in m.geom_type}
    assert geom_types <= {mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_SPHERE}
    np.testing.assert_allclose(m.key("home").qpos[7:], [0.0, 0.9, -1.8] * 4)
    # the robot reads its legs, limits and gains off that model
    assert GO2.leg_names == ("FR", "FL", "RR", "RL") and (GO2.kp, GO2.kv) == (60.0, 5.0)
    assert GO2.legs[0].hip_lateral == 0.0955 and GO2.legs[0].thigh_length == 0.213
    assert GO2.legs[0].calf_length == pytest.approx(np.hypot(0.002, 0.213))
    assert GO2.legs[2].thigh_lower == -0.5236 and GO2.ctrl_max[7] == 4.5379


def test_go2_stands_up_from_its_crouch_on_flat_ground() -> None:
    cfg = compose_config(["robot=go2"])
    m = build_plant_model(cfg)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("sit").id)
    start, stand = d.qpos[7:].copy(), make_gait_table(GO2.gait("in_place"), GO2.legs)[0, :12]
    for i in range(300):
        d.ctrl[:] = start + min(1.0, i / 100) * (stand - start)
        mujoco.mj_step(m, d)
    # feet 0.27 m below the hips, plus the foot radius
    assert d.qpos[2] == pytest.approx(0.27 + go2.FOOT_RADIUS, abs=0.03)
    # the trunk's z axis within 3 degrees of vertical: cos(tilt) = 1 - 2 (qx^2 + qy^2)
    cos_tilt = 1 - 2 * (d.qpos[4] ** 2 + d.qpos[5] ** 2)
    assert cos_tilt > np.cos(np.deg2rad(3.0))


# --- a user's MJCF --------------------------------------------------------------------------------


def test_the_mjcf_route_equals_the_builtin_go2_step_for_step(tmp_path) -> None:
    xml, mapping = _go2_files(tmp_path)
    steps = ["max_steps=30", "backend.nthread=1"]
    builtin = compose_config(["robot=go2", *steps])
    mjcf = compose_config(["robot=mjcf", f"robot.path={xml}", f"robot.map={mapping}", *steps])
    robot = build_robot(mjcf.robot)
    assert robot.ctrl_min == GO2.ctrl_min and robot.legs == GO2.legs and (robot.kp, robot.kv) == (GO2.kp, GO2.kv)
    (a,), (b,) = run_episodes(builtin, [3]), run_episodes(mjcf, [3])
    assert a.metrics.steps_run == b.metrics.steps_run == 30
    for name in ("qpos", "qvel", "ctrl", "actuator_force"):
        np.testing.assert_array_equal(a.trace[name], b.trace[name], err_msg=name)


def _reordered_go2(tmp_path: Path) -> Path:
    """The Go2's MJCF as another file might declare it: base body 'base', legs FL, FR, RL, RR,
    actuators in reverse, feet geoms 'FL', 'FR', ..., a foot site on FR only."""
    root = ET.fromstring(go2.build_go2().to_xml())
    trunk = root.find("./worldbody/body[@name='trunk']")
    trunk.set("name", "base")
    hips = {b.get("name")[:2]: b for b in trunk.findall("body")}
    for hip in hips.values():
        trunk.remove(hip)
    for leg in ("FL", "FR", "RL", "RR"):
        trunk.append(hips[leg])
    for leg, hip in hips.items():
        calf = hip.find("./body/body")
        calf.find(f"geom[@name='{leg}_foot']").set("name", leg)
        if leg != "FR":
            calf.remove(calf.find(f"site[@name='{leg}_foot']"))
    actuator = root.find("actuator")
    servos = list(actuator)
    for servo in servos:
        actuator.remove(servo)
    for servo in reversed(servos):
        actuator.append(servo)
    path = tmp_path / "go2_reordered.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


def test_an_mjcf_in_its_own_order_with_feet_as_site_geom_or_body(tmp_path) -> None:
    xml = _reordered_go2(tmp_path)
    feet = {"FL": {"geom": "FL"}, "FR": {"site": "FR_foot"}, "RL": {"body": "RL_calf", "offset": [-0.002, 0.0, -0.213]},
            "RR": {"geom": "RR"}}
    legs = {leg: {"joints": joints, "foot": feet[leg]} for leg, joints in LEG_JOINTS.items()}
    mapping = _write_map(tmp_path / "map.yaml", legs, trunk="base")
    cfg = compose_config(["robot=mjcf", f"robot.path={xml}", f"robot.map={mapping}", "max_steps=5", "backend.nthread=1"])
    robot = build_robot(cfg.robot)
    assert robot.leg_names == ("FL", "FR", "RL", "RR")
    assert robot.joint_names == tuple(j for leg in ("FL", "FR", "RL", "RR") for j in LEG_JOINTS[leg])
    # the same legs in the file's order: limits and gait tables are the built-in Go2's, permuted
    perm = [GO2.leg_names.index(leg) for leg in robot.leg_names]
    cols = np.array([3 * p + k for p in perm for k in range(3)])
    np.testing.assert_array_equal(np.array(robot.ctrl_min), np.array(GO2.ctrl_min)[cols])
    np.testing.assert_array_equal(np.array(robot.initial_nominal), np.array(GO2.initial_nominal)[cols])
    for gait in ("walk", "trot"):
        mine = make_gait_table(robot.gait(gait), robot.legs)
        theirs = make_gait_table(GO2.gait(gait), GO2.legs)
        np.testing.assert_array_equal(mine, theirs[:, np.concatenate([cols, 12 + cols])])
    # in the scene: the contract's names, actuator i on joint i, the servos holding the crouch
    model = build_plant_model(cfg)
    assert model.body(1).name == "trunk"
    assert [model.actuator_trnid[i, 0] for i in range(12)] == list(range(1, 13))
    for leg in robot.leg_names:
        assert model.geom(f"{leg}_foot").type == mujoco.mjtGeom.mjGEOM_SPHERE
        np.testing.assert_allclose(model.site(f"{leg}_foot").pos, [-0.002, 0.0, -0.213])
    np.testing.assert_array_equal(model.key("sit").ctrl, model.key("sit").qpos[7:])
    # the same physics as the built-in Go2: a passive second from the crouch, the servos at the stance
    builtin = build_plant_model(compose_config(["robot=go2"]))
    runs = []
    for m, order in ((builtin, np.arange(12)), (model, cols)):
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, m.key("sit").id)
        d.ctrl[:] = np.tile([0.0, 0.9, -1.8], 4)
        for _ in range(100):
            mujoco.mj_step(m, d)
        runs.append((d.qpos[:7].copy(), d.qpos[7:][np.argsort(order)] if m is model else d.qpos[7:].copy()))
    np.testing.assert_allclose(runs[1][0], runs[0][0], atol=1e-6)
    np.testing.assert_allclose(runs[1][1], runs[0][1], atol=1e-6)
    (result,) = run_episodes(cfg, [0])
    assert result.metrics.steps_run == 5 and np.all(np.isfinite(result.trace["qpos"]))


@pytest.mark.parametrize("change, message", [
    (lambda legs, extra: legs["FL"].update(joints=["FL_hip", "FL_thigh_joint", "FL_calf_joint"]),
     r"robot\.legs\.FL\.joints: the MJCF has no joint 'FL_hip'; its hinge joints are \['FR_hip_joint'"),
    (lambda legs, extra: legs["RR"].update(foot={"site": "RR_toe"}), r"robot\.legs\.RR\.foot\.site: the MJCF has no site 'RR_toe'"),
    (lambda legs, extra: legs["FR"].update(foot={"geom": "FR_paw"}), r"robot\.legs\.FR\.foot\.geom: the MJCF has no geom 'FR_paw'"),
    (lambda legs, extra: legs["RL"].update(foot={"body": "RL_calf"}), r"robot\.legs\.RL\.foot\.body='RL_calf' needs offset"),
    (lambda legs, extra: legs.update(LF=legs.pop("FL")), r"robot\.legs has \['LF'\]; the legs are \['FL', 'FR', 'RL', 'RR'\]"),
    (lambda legs, extra: extra.update(trunk="torso"), r"robot\.trunk='torso': the MJCF has no such body"),
    (lambda legs, extra: extra.update(start_keyframe="lie"), r"robot\.start_keyframe='lie' is not a keyframe .* \['home', 'sit'\]"),
])
def test_bad_maps_get_one_line_errors_naming_the_missing_part(tmp_path, change, message) -> None:
    xml = tmp_path / "go2.xml"
    xml.write_text(go2.build_go2().to_xml())
    legs = {leg: {"joints": list(joints), "foot": {"geom": f"{leg}_foot"}} for leg, joints in LEG_JOINTS.items()}
    extra: dict = {}
    change(legs, extra)
    mapping = _write_map(tmp_path / "map.yaml", legs, **extra)
    with pytest.raises(ConfigError, match=message) as caught:
        compose_config(["robot=mjcf", f"robot.path={xml}", f"robot.map={mapping}"])
    assert "\n" not in str(caught.value)


def test_bad_files_get_one_line_errors(tmp_path) -> None:
    mapping = _write_map(tmp_path / "map.yaml")
    for text, message in [
        (None, r"robot\.path='.*nowhere\.xml': no such file"),
        ("<mujoco><worldbody><body><freejoint/></body>", r"is not an MJCF MuJoCo reads"),
        ("<mujoco><compiler angle='radian'/><worldbody><geom type='plane' size='1 1 1'/></worldbody></mujoco>",
         r"has geoms of its own in the world \(\[''\]\): give the robot's file, not a scene"),
        ("<mujoco><worldbody><body><freejoint/><geom size='.1'/></body></worldbody></mujoco>",
         r'gives its angles in degrees .* add <compiler angle="radian"/>'),
    ]:
        path = tmp_path / "nowhere.xml"
        if text is not None:
            path = tmp_path / "robot.xml"
            path.write_text(text)
        with pytest.raises(ConfigError, match=message) as caught:
            compose_config(["robot=mjcf", f"robot.path={path}", f"robot.map={mapping}"])
        assert "\n" not in str(caught.value)
    with pytest.raises(ConfigError, match=r"robot\.map='.*none\.yaml': no such file"):
        compose_config(["robot=mjcf", f"robot.path={path}", f"robot.map={tmp_path / 'none.yaml'}"])


def test_torque_motors_take_the_servo_gains_from_the_map(tmp_path) -> None:
    """A file with torque motors (as Menagerie's Go2): their limit is the servo's force limit, the map gives the gains."""
    root = ET.fromstring(go2.build_go2().to_xml())
    for servo in root.find("actuator"):
        limit = servo.get("forcerange").split()[1]
        for key in list(servo.attrib):
            if key not in ("name", "joint"):
                del servo.attrib[key]
        servo.tag = "motor"
        servo.set("ctrlrange", f"-{limit} {limit}")
    xml = tmp_path / "go2_motors.xml"
    xml.write_text(ET.tostring(root, encoding="unicode"))
    with pytest.raises(ConfigError, match=r"robot\.legs\.FL: actuator 'FL_hip' is a torque motor; give the servo gains"):
        compose_config(["robot=mjcf", f"robot.path={xml}", f"robot.map={_write_map(tmp_path / 'a.yaml')}"])
    cfg = compose_config(["robot=mjcf", f"robot.path={xml}", f"robot.map={_write_map(tmp_path / 'b.yaml', servo_gains=[60.0, 5.0])}"])
    robot = build_robot(cfg.robot)
    assert (robot.kp, robot.kv) == (60.0, 5.0) and robot.ctrl_min == GO2.ctrl_min
    np.testing.assert_allclose(build_plant_model(cfg).actuator_forcerange, build_plant_model(compose_config(["robot=go2"])).actuator_forcerange)


# --- tasks per robot -------------------------------------------------------------------------------


def test_waypoint_heights_follow_the_robots_standing_height(tmp_path) -> None:
    xml, mapping = _go2_files(tmp_path)
    go1 = compose_config(["task=stairs"])
    taller = compose_config(["task=stairs", "robot=mjcf", f"robot.path={xml}", f"robot.map={mapping}",
                             "robot.stand_height=0.30"])
    on_go1 = task_for_robot(go1.task, build_robot(go1.robot))
    robot = build_robot(taller.robot)
    on_taller = task_for_robot(taller.task, robot)
    assert [w.position for w in on_go1.waypoints] == [w.position for w in go1.task.waypoints]  # unchanged, exactly
    written = np.array([w.position for w in taller.task.waypoints])
    moved = np.array([w.position for w in on_taller.waypoints])
    np.testing.assert_array_equal(moved[:, :2], written[:, :2])
    np.testing.assert_allclose(moved[:, 2] - written[:, 2], 0.03, atol=1e-12)
    assert task_for_robot(on_taller, robot) == on_taller  # a second pass changes nothing
    assert robot.gait("walk").stand_height == 0.30
    assert on_taller.terrain == taller.task.terrain  # terrain stays in metres


def test_the_robot_fills_in_what_the_task_leaves_to_it() -> None:
    cfg = compose_config(["robot=go2", "task.noise_sigma.walk=[0.1,0.2,0.2]"])
    task = task_for_robot(cfg.task, GO2)
    assert task.noise_sigma["walk"] == [0.1, 0.2, 0.2] and task.noise_sigma["trot"] == [0.06, 0.2, 0.2]
    assert task.initial_nominal == list(GO2.initial_nominal) and task.start_keyframe == "sit"
    assert build_plant_model(cfg).actuator_gainprm[0, 0] == 60.0  # the Go2's servos
    assert build_plant_model(compose_config(["robot=go2", "task=stairs"])).actuator_gainprm[0, 0] == 60.0
    with pytest.raises(ConfigError, match=r"robot='go3'; valid: \['go1', 'go2', 'mjcf'\]"):
        robot_config("go3")
    with pytest.raises(ConfigError, match=r"task\.waypoints\[1\]\.gait='gallop'; valid: \['in_place', 'trot', 'walk', 'walk_fast'\]"):
        compose_config(["robot=go2", "task.waypoints.1.gait=gallop"])


def test_go2_rolls_out_on_mujoco_warp_as_on_the_cpu() -> None:
    """The Go2's geoms (spheres, capsules, boxes) against the stairs: MuJoCo Warp (its CPU device)
    follows the CPU backend's rollouts, as it does for the Go1 (tests/test_warp_backend.py)."""
    pytest.importorskip("warp")
    pytest.importorskip("mujoco_warp")
    import torch

    from mppi_torch.config import ModelConfig
    from mppi_torch.sim.models import build_model
    from mppi_torch.sim.mujoco_cpu import CpuRolloutBackend
    from mppi_torch.sim.mujoco_warp import WarpRolloutBackend

    B, N, H = 2, 2, 20
    model = build_model("stairs", ModelConfig(cone="elliptic", contact_override=True), GO2)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    qpos0 = torch.tensor(np.tile(data.qpos, (B, 1)))
    first_step = model.geom("stair_0")
    qpos0[1, :3] = torch.tensor([first_step.pos[0], 0.0, 2 * first_step.size[2] + data.qpos[2]])  # on the first step
    qvel0 = torch.zeros(B, model.nv, dtype=torch.float64)
    rng = np.random.default_rng(0)
    controls = torch.tensor(model.key("home").ctrl + 0.15 * rng.standard_normal((B, N, H, model.nu)))
    cpu = CpuRolloutBackend(model, nthread=1)
    try:
        ref_qpos, _ = cpu.rollout_states(qpos0, qvel0, controls)
    finally:
        cpu.close()
    seen = []
    warp = WarpRolloutBackend(model, B, N, H, device="cpu")
    try:
        warp.rollout_costs(qpos0, qvel0, controls, lambda qpos, qvel, ctrl, steps: seen.append(qpos.clone()) or qpos[..., 2].double())
        warp.check_overflow()
    finally:
        warp.close()
    qpos = torch.cat(seen, dim=2).double()
    assert (qpos - ref_qpos).abs().max().item() < 1e-3  # float32 and Warp's solver tolerance against float64 MuJoCo
