"""The robot map of a user's MJCF quadruped (docs/robot-map.md): every key in one list and no other,
the robot named by its map (or its file), a leg left out named as missing, the standing height read
from a standing keyframe, and the run folder recording the resolved map. A real MJCF: the built-in
Go2 written to a file."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from mppi_torch.compose import compose_config
from mppi_torch.config import ConfigError, build_robot
from mppi_torch.robots import go2
from mppi_torch.robots.map_keys import FOOT_KEYS, LEG_KEYS, MAP_KEYS
from mppi_torch.rows import variant_label

DOC = Path(__file__).resolve().parents[1] / "docs" / "robot-map.md"


def doc_map() -> dict:
    """The example map of docs/robot-map.md (its one yaml block)."""
    (block,) = re.findall(r"```yaml\n(.*?)```", DOC.read_text(), flags=re.S)
    return yaml.safe_load(block)


def go2_file(folder: Path, name: str = "my_go2.xml", drop_key: str | None = None, rename: dict | None = None) -> Path:
    """The built-in Go2 as an MJCF file; drop_key: a keyframe left out; rename: joints renamed."""
    root = ET.fromstring(go2.build_go2().to_xml())
    if drop_key:
        keyframe = root.find("keyframe")
        keyframe.remove(keyframe.find(f"key[@name='{drop_key}']"))
        for size in root.iter("size"):  # the file sizes its keyframes
            if size.get("nkey"):
                size.set("nkey", str(len(keyframe)))
    for element in root.iter():
        for attr in ("name", "joint"):
            if element.get(attr) in (rename or {}):
                element.set(attr, rename[element.get(attr)])
    path = folder / name
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


def write_map(folder: Path, data: dict) -> Path:
    path = folder / "map.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def compose(xml: Path, mapping: Path, *more: str):
    return compose_config(["robot=mjcf", f"robot.path={xml}", f"robot.map={mapping}", *more])


def test_the_docs_example_map_names_the_robot_and_reads_its_standing_height(tmp_path) -> None:
    data = doc_map()
    assert set(data) <= set(MAP_KEYS) and "stand_height" not in data
    cfg = compose(go2_file(tmp_path), write_map(tmp_path, data))
    assert cfg.robot.name == "my_go2"  # the map's name, not conf/robot/mjcf.yaml's placeholder
    assert cfg.robot.stand_height == pytest.approx(0.266, abs=0.001)  # the Go2's 'home' keyframe; its YAML says 0.27
    assert build_robot(cfg.robot).stand_height == cfg.robot.stand_height
    for key in (*MAP_KEYS, *LEG_KEYS, *FOOT_KEYS):  # every key is documented
        assert f"`{key}`" in DOC.read_text(), key


@pytest.mark.parametrize("change, message", [
    (lambda m: m.update(stand_heigth=0.27), r"robot\.map='.*' has an unknown key 'stand_heigth' \(did you mean 'stand_height'\?\); "
                                            r"the keys are \['name', 'path', 'legs'"),
    (lambda m: m["legs"]["FL"].update(joint=m["legs"]["FL"].pop("joints")), r"legs\.FL has an unknown key 'joint' \(did you mean 'joints'\?\)"),
    (lambda m: m["legs"]["RR"].update(foot={"sites": "RR_foot"}), r"legs\.RR\.foot has an unknown key 'sites' \(did you mean 'site'\?\)"),
    (lambda m: m["gaits"]["in_place"].update(period=0.5), r"gaits\.in_place has an unknown key 'period' \(did you mean 'period_s'\?\)"),
    (lambda m: m.update(colour="red"), r"has an unknown key 'colour'; the keys are"),
])
def test_an_unknown_map_key_is_refused_in_one_line_with_the_closest_valid_one(tmp_path, change, message) -> None:
    data = doc_map()
    change(data)
    with pytest.raises(ConfigError, match=message) as caught:
        compose(go2_file(tmp_path), write_map(tmp_path, data))
    assert "\n" not in str(caught.value)


def test_a_robot_without_a_map_name_is_named_by_its_file_and_no_path_reaches_the_variant(tmp_path) -> None:
    data = {k: v for k, v in doc_map().items() if k != "name"}
    mapping = write_map(tmp_path, data)
    assert compose(go2_file(tmp_path, "quad.xml"), mapping).robot.name == "quad"
    # Menagerie's go2.xml is not the built-in Go2: its rows keep apart
    assert compose(go2_file(tmp_path, "go2.xml"), mapping).robot.name == "go2.xml"
    assert compose(go2_file(tmp_path, "quad.xml"), mapping, "robot.name=mine").robot.name == "mine"
    overrides = ["robot=mjcf", f"robot.path={tmp_path / 'quad.xml'}", f"robot.map={mapping}", "seed=3"]
    assert variant_label(overrides) == ""


def test_a_leg_left_out_is_named_as_missing_with_the_default_names_tried(tmp_path) -> None:
    data = doc_map()
    del data["legs"]["RL"]
    xml = go2_file(tmp_path, rename={"RL_hip_joint": "rl_abduction"})
    with pytest.raises(ConfigError) as caught:
        compose(xml, write_map(tmp_path, data))
    assert str(caught.value).startswith("robot.legs.RL is missing: the map leaves leg RL out, and the MJCF has no joint "
                                        "'RL_hip_joint' (the default names tried: ")
    assert "the default names tried: joints ['RL_hip_joint', 'RL_thigh_joint', 'RL_calf_joint'], foot site 'RL_foot'" in str(caught.value)
    assert "\n" not in str(caught.value)
    # under its default names a leg needs no map
    assert compose(go2_file(tmp_path), write_map(tmp_path, data)).robot.legs["RL"].joints == [
        "RL_hip_joint", "RL_thigh_joint", "RL_calf_joint"]


def test_a_file_without_a_standing_keyframe_needs_the_maps_stand_height(tmp_path) -> None:
    xml = go2_file(tmp_path, drop_key="home")
    with pytest.raises(ConfigError, match=r"robot\.stand_height is missing, and the MJCF has no standing keyframe .* "
                                          r"it has \['sit'\]\): give stand_height") as caught:
        compose(xml, write_map(tmp_path, doc_map()))
    assert "\n" not in str(caught.value)
    assert compose(xml, write_map(tmp_path, {**doc_map(), "stand_height": 0.27})).robot.stand_height == 0.27


def test_the_run_folder_records_the_resolved_map_and_the_rows_name_the_robot(tmp_path) -> None:
    data = doc_map()
    del data["legs"]["FR"]  # under its default names
    xml, mapping, run = go2_file(tmp_path), write_map(tmp_path, data), tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "mppi_torch.app", "robot=mjcf", f"robot.path={xml}", f"robot.map={mapping}",
                           "max_steps=2", "mppi.num_samples=4", "mppi.horizon=10", "backend.nthread=1", "progress=false",
                           "save_trace=false", f"hydra.run.dir={run}"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    recorded = yaml.safe_load((run / "config.yaml").read_text())["robot"]
    assert recorded["name"] == "my_go2" and recorded["map"] is None and recorded["path"] == str(xml)
    assert recorded["stand_height"] == pytest.approx(0.266, abs=0.001)
    assert recorded["legs"]["FR"] == {"joints": ["FR_hip_joint", "FR_thigh_joint", "FR_calf_joint"], "actuators": None,
                                      "foot": {"site": "FR_foot", "geom": None, "body": None, "offset": None}}
    assert recorded["legs"]["RL"]["foot"] == {"site": None, "geom": None, "body": "RL_calf", "offset": [-0.002, 0.0, -0.213]}
    assert set(recorded["gaits"]) == {"in_place", "walk_fast"}
    (row,) = json.loads((run / "results.json").read_text())
    assert row["robot"] == "my_go2" and row["method"] == "CubicSpline-k4 (robot=my_go2)" and "variant" not in row
