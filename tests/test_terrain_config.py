"""task.terrain as config: the paper tasks' models are the ones the old scene names built, a task
YAML from a user config dir builds and runs its own terrain, and bad terrain values are one-line errors."""

from __future__ import annotations

import textwrap

import mujoco
import numpy as np
import pytest

from mppi_torch.compose import compose_config
from mppi_torch.config import ConfigError, ModelConfig, build_robot, paper_terrain
from mppi_torch.robots.go1 import SERVO_KP, SERVO_KV, build_go1
from mppi_torch.scenes import TERRAIN_KINDS, _add_viewing, add_big_box, add_flat_ground, add_stairs
from mppi_torch.sim.models import build_model

TASKS = ["walk_straight", "stairs", "big_box"]


def _paper_stairs(spec: mujoco.MjSpec, friction: float) -> None:
    add_stairs(spec, num_risers=10, riser_height=0.15, tread_depth=0.2, width=1.5, first_riser_x=1.1,
               landing_end_x=3.5, friction=friction)


def _paper_box(spec: mujoco.MjSpec, friction: float) -> None:
    add_big_box(spec, center=(1.0, 0.0), size=(0.8, 0.8, 0.35), friction=friction)


# the old code path: scene name -> (model name, terrain builder with the paper's explicit numbers)
_OLD_SCENE_OF_TASK = {
    "walk_straight": ("go1_flat", lambda spec, friction: None),
    "stairs": ("go1_stairs", _paper_stairs),
    "big_box": ("go1_big_box", _paper_box),
}


def _or_go1(value, go1_value):
    """A model config's gain, or the Go1's where it leaves it to the robot."""
    return go1_value if value is None else value


def _old_build_model(task: str, model: ModelConfig) -> tuple[mujoco.MjModel, str]:
    """sim.models.build_model as it was before task.terrain, with the terrain numbers written out."""
    modelname, add_terrain = _OLD_SCENE_OF_TASK[task]
    spec = mujoco.MjSpec()
    spec.modelname = modelname
    spec.compiler.degree = False
    add_flat_ground(spec, friction=model.terrain_friction)
    add_terrain(spec, model.terrain_friction)
    build_go1(spec, kp=_or_go1(model.kp, SERVO_KP), kv=_or_go1(model.kv, SERVO_KV), cone=model.cone, impratio=model.impratio, timestep=model.timestep,
              contact_override=model.contact_override, override_mode="geoms",
              override_solref=tuple(model.override_solref), robot_collision=model.robot_collision)
    _add_viewing(spec)
    compiled = spec.compile()
    if model.solver_iterations is not None:
        compiled.opt.iterations = model.solver_iterations
    if model.ls_iterations is not None:
        compiled.opt.ls_iterations = model.ls_iterations
    return compiled, spec.to_xml()


def _arrays(m: mujoco.MjModel) -> dict[str, np.ndarray]:
    out = {}
    for name in dir(m):
        if name.startswith("_"):
            continue
        try:
            value = getattr(m, name)
        except Exception:  # noqa: BLE001 - a property the binding cannot read here
            continue
        if isinstance(value, np.ndarray):
            out[name] = value
    return out


@pytest.mark.parametrize("which", ["planner_model", "plant_model"])
@pytest.mark.parametrize("task", TASKS)
def test_paper_task_models_are_bit_identical_to_the_old_scenes(task: str, which: str) -> None:
    cfg = compose_config([f"task={task}"])
    model_cfg = getattr(cfg.task, which)
    new = build_model(cfg.task.terrain, model_cfg)
    old, old_xml = _old_build_model(task, model_cfg)
    assert new.names == old.names  # model, body and geom names (go1_big_box, stair_0, ...)
    new_arrays, old_arrays = _arrays(new), _arrays(old)
    assert new_arrays.keys() == old_arrays.keys()
    for name, value in old_arrays.items():
        assert new_arrays[name].tobytes() == value.tobytes(), f"{task} {which}: {name} differs"
    for name in ("timestep", "impratio", "cone", "iterations", "ls_iterations", "solver", "enableflags"):
        assert getattr(new.opt, name) == getattr(old.opt, name), name
    # and the spec the model compiles from, as MJCF text (the scene-name path builds the same too)
    from mppi_torch.scenes import build_scene

    kwargs = dict(kp=_or_go1(model_cfg.kp, SERVO_KP), kv=_or_go1(model_cfg.kv, SERVO_KV), cone=model_cfg.cone, impratio=model_cfg.impratio,
                  timestep=model_cfg.timestep, contact_override=model_cfg.contact_override, override_mode="geoms",
                  override_solref=tuple(model_cfg.override_solref), terrain_friction=model_cfg.terrain_friction,
                  robot_collision=model_cfg.robot_collision)
    assert build_scene(cfg.task.terrain, build_robot(), **kwargs).to_xml() == old_xml
    scene = {"walk_straight": "flat", "stairs": "stairs", "big_box": "big_box"}[task]
    assert build_scene(paper_terrain(scene), build_robot(), **kwargs).to_xml() == old_xml


def test_paper_geoms_keep_the_old_numbers() -> None:
    stairs = build_model(compose_config(["task=stairs"]).task.terrain, ModelConfig())
    ids = [stairs.geom(f"stair_{i}").id for i in range(10)]
    np.testing.assert_allclose(stairs.geom_size[ids[0]], [0.1, 0.75, 0.075], atol=1e-15)
    np.testing.assert_allclose(stairs.geom_size[ids[-1]], [0.3, 0.75, 0.75], atol=1e-15)
    np.testing.assert_allclose(stairs.geom_pos[ids[-1]], [3.2, 0.0, 0.75], atol=1e-15)
    box = build_model(compose_config(["task=big_box"]).task.terrain, ModelConfig())
    np.testing.assert_array_equal(box.geom("big_box").size, [0.4, 0.4, 0.175])
    np.testing.assert_array_equal(box.geom("big_box").pos, [1.0, 0.0, 0.175])
    np.testing.assert_array_equal(box.geom_friction[box.geom("big_box").id], [1.0, 0.005, 0.0001])


MY_STAIRS = textwrap.dedent("""\
    # a staircase unlike the paper's: 6 risers of 0.12 m, 0.25 m treads
    name: my_stairs
    terrain:
      kind: stairs
      riser_height: 0.12
      tread_depth: 0.25
      num_risers: 6
      first_riser_x: 0.8
      landing_end_x: 2.3
      width: 1.2
    waypoints:
      - {position: [0.0, 0.0, 0.27], cmd_vel: [0.0, 0.0], gait: in_place, wait_steps: 5, threshold: 0.2}
      - {position: [2.0, 0.0, 0.99], cmd_vel: [0.3, 0.0], gait: walk, wait_steps: 0, threshold: 0.25}
    cost:
      position_l1: [5000.0, 2000.0, 5000.0]
      orientation: 300000.0
    noise_sigma:
      in_place: [0.05, 0.08, 0.08]
      walk: [0.05, 0.09, 0.09]
    fall_tilt_deg: 70.0
    planner_model: {cone: elliptic, kp: 60.0, contact_override: true}
    plant_model: {cone: elliptic, kp: 60.0}
    """)


def test_task_yaml_from_a_user_config_dir_composes_builds_and_runs(tmp_path) -> None:
    (tmp_path / "task").mkdir()
    (tmp_path / "task" / "my_stairs.yaml").write_text(MY_STAIRS)
    cfg = compose_config([f"hydra.searchpath=[file://{tmp_path}]", "task=my_stairs", "max_steps=5",
                          "mppi.num_samples=4", "mppi.horizon=8", "progress=false", "save_trace=false"])
    t = cfg.task
    assert (t.name, t.terrain.kind, t.terrain.num_risers, t.terrain.riser_height) == ("my_stairs", "stairs", 6, 0.12)
    assert t.noise_sigma["walk"] == [0.05, 0.09, 0.09] and t.cost.position_l1 == [5000.0, 2000.0, 5000.0]
    assert t.fall_tilt_deg == 70.0 and t.planner_model.kp == 60.0

    m = build_model(t.terrain, t.plant_model)
    assert m.names.startswith(b"go1_stairs\x00")
    with pytest.raises(KeyError):
        m.geom("stair_6")
    for i in range(6):
        g = m.geom(f"stair_{i}")
        x0 = 0.8 + 0.25 * i
        x1 = 2.3 if i == 5 else x0 + 0.25
        top = 0.12 * (i + 1)
        np.testing.assert_allclose(g.pos - g.size, [x0, -0.6, 0.0], atol=1e-12)
        np.testing.assert_allclose(g.pos + g.size, [x1, 0.6, top], atol=1e-12)

    from mppi_torch.episode import run_episodes

    (result,) = run_episodes(cfg, [0])
    assert result.metrics.steps_run == 5
    assert np.isfinite(result.metrics.final_z)
    assert result.trace["qpos"].shape[0] == 5


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("task.terrain.kind=hills", r"^task\.terrain\.kind='hills'; valid: \['box', 'flat', 'stairs'\] \(or module\.kind for a kind another package registers\)$"),
        ("task.terrain.riser_height=0", r"^task\.terrain\.riser_height=0\.0 must be > 0$"),
        ("task.terrain.landing_end_x=2.5",
         r"^task\.terrain\.landing_end_x=2\.5 must exceed the last riser's x=2\.9\d*$"),
        ("task.terrain.center=[1.0,0.0]",
         r"^task\.terrain\.center=\[1\.0, 0\.0\] is not a parameter of kind 'stairs' \(it is one of \['box'\]\); "
         r"kind 'stairs' takes \['riser_height', .*'width'\]$"),
        ("task.terrain.num_risers=null", r"^task\.terrain\.num_risers is missing: kind 'stairs' needs \['riser_height'"),
    ],
)
def test_bad_stairs_values_are_one_line_errors(override: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message) as err:
        compose_config(["task=stairs", override])
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("task.terrain.size=[0.8,0.8]", r"^task\.terrain\.size=\[0\.8, 0\.8\] must be 3 positive full extents \(x, y, z\)$"),
        ("task.terrain.size=[0.8,0.0,0.35]", r"^task\.terrain\.size=\[0\.8, 0\.0, 0\.35\] must be 3 positive"),
        ("task.terrain.center=[1.0]", r"^task\.terrain\.center=\[1\.0\] must be \(x, y\)$"),
        ("task.terrain.riser_height=0.1", r"^task\.terrain\.riser_height=0\.1 is not a parameter of kind 'box'"),
        ("+task.terrain.params.slope=0.2", r"^task\.terrain\.params=\{'slope': 0\.2\} is not a parameter of kind 'box'"),
    ],
)
def test_bad_box_values_are_one_line_errors(override: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        compose_config(["task=big_box", override])


def test_a_wrongly_typed_or_unknown_terrain_key_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"unknown key 'task\.terrain\.risers'.*did you mean 'task\.terrain\.num_risers'"):
        compose_config(["task=stairs", "task.terrain.risers=6"])
    with pytest.raises(ConfigError, match=r"task\.terrain\.num_risers='six' must be an integer or null, e.g. task\.terrain\.num_risers=1"):
        compose_config(["task=stairs", "task.terrain.num_risers=six"])


def test_a_registered_kind_is_one_builder_with_its_params_from_config() -> None:
    from mppi_torch.scenes import build_scene, terrain_geom, terrain_kind

    def check(terrain) -> None:
        if not terrain.params.get("height", 0) > 0:
            raise ValueError(f"params.height={terrain.params.get('height')!r} must be > 0")

    @terrain_kind("test_wall", check=check)
    def add_wall(spec, terrain, friction):
        h = terrain.params["height"]
        terrain_geom(spec, friction, name="wall", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.05, 1.0, h / 2],
                     pos=[1.5, 0.0, h / 2])

    try:
        cfg = compose_config(["task.terrain.kind=test_wall", "+task.terrain.params.height=0.3"])
        assert "test_wall" in TERRAIN_KINDS
        m = build_scene(cfg.task.terrain, build_robot()).compile()
        np.testing.assert_allclose(m.geom("wall").size, [0.05, 1.0, 0.15])
        assert m.names.startswith(b"go1_test_wall\x00")
        with pytest.raises(ConfigError, match=r"^task\.terrain\.params\.height=-1 must be > 0$"):
            compose_config(["task.terrain.kind=test_wall", "+task.terrain.params.height=-1"])
        with pytest.raises(ConfigError, match=r"kind='hill'; valid: \[.*'test_wall'\]"):
            compose_config(["task.terrain.kind=hill"])
    finally:
        del TERRAIN_KINDS["test_wall"]


def test_a_run_dir_written_with_task_scene_still_loads(tmp_path) -> None:
    """mppi-render reads config.yaml of runs made before task.terrain: scene names a paper terrain."""
    from omegaconf import OmegaConf

    from mppi_torch.render import load_run_config

    for task, scene in (("big_box", "big_box"), ("stairs", "stairs"), ("walk_straight", "flat")):
        cfg = compose_config([f"task={task}"])
        old = OmegaConf.to_container(OmegaConf.structured(cfg))
        del old["task"]["terrain"]
        old["task"]["scene"] = scene
        (tmp_path / "config.yaml").write_text(OmegaConf.to_yaml(old))
        assert load_run_config(tmp_path).task.terrain == cfg.task.terrain


def test_a_kind_from_another_module_is_named_module_dot_kind(tmp_path, monkeypatch) -> None:
    """A task names a kind its own package registers as ``module.kind``: the module is imported then."""
    from mppi_torch.scenes import build_scene

    (tmp_path / "their_terrains.py").write_text(
        "import mujoco\n"
        "from mppi_torch.scenes import terrain_geom, terrain_kind\n\n"
        "@terrain_kind('test_plank')\n"
        "def add_plank(spec, terrain, friction):\n"
        "    terrain_geom(spec, friction, name='plank', type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5, 0.5, 0.02], pos=[1.0, 0.0, 0.02])\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        cfg = compose_config(["task.terrain.kind=their_terrains.test_plank"])
        assert build_scene(cfg.task.terrain, build_robot()).compile().geom("plank").size[2] == pytest.approx(0.02)
        with pytest.raises(ConfigError, match=r"kind='no_such_pkg.ramp': its module 'no_such_pkg' cannot be imported"):
            compose_config(["task.terrain.kind=no_such_pkg.ramp"])
    finally:
        TERRAIN_KINDS.pop("test_plank", None)
