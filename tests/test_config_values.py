"""Every field of the run schema, set to NaN, +-inf, a negative, zero, a huge or a wrongly typed value:
either the run is refused in one line naming the key, or it composes and its episodes' rows hold
only finite numbers (mppi_torch.checks, mppi_torch.type_errors, mppi_torch.memory)."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mppi_torch.compose import compose_config
from mppi_torch.config import ConfigError
from mppi_torch.experiments import sweep_run_configs
from mppi_torch.memory import check_run_memory

# values of each kind the issue names, as the command line writes them: a list field gets a list
# of its length holding the value; a wrong type is a string for a number, a list for a scalar
NON_FINITE = ["nan", "inf", "-inf"]
NEGATIVE = ["-1", "-1e-9", "-1e300"]
ZERO = ["0"]
HUGE = ["1e300", "1000000000000000000000000000000"]
WRONG_TYPE = ["abc", "[1,2]", "{a: 1}"]
VALUES = NON_FINITE + NEGATIVE + ZERO + HUGE + WRONG_TYPE

# settings of the config groups' own schemas that the default run leaves empty: (group choice, key)
GROUP_PARAMS = [
    ("optimizer=cem", "optimizer.params.elite_fraction"),
    ("optimizer=cem", "optimizer.params.std_floor"),
    ("optimizer=dial", "optimizer.params.temperature"),
    ("optimizer=dial", "optimizer.params.iterations"),
    ("optimizer=adaptive_cov", "optimizer.params.prior_weight"),
    ("task=stairs", "task.terrain.riser_height"),
    ("task=stairs", "task.terrain.num_risers"),
    ("task=big_box", "task.terrain.size"),
    ("realtime.latency=fixed", "realtime.steps"),
    ("disturbance.push_impulse=1", "disturbance.push_interval_steps"),
]

EPISODE_LIMIT = 6  # real episodes per test run: a bounded sample of the accepted configs
BUDGET_KEYS = {"max_steps", "num_episodes", "mppi.num_samples", "mppi.horizon", "backend.nthread"}


def schema_leaves(value, key=""):
    """(key, value) of every leaf of a composed config: the fields of its schemas, the first
    element of a list of schemas (task.waypoints.0.*), every entry of a mapping (robot.gaits.walk.*)."""
    if dataclasses.is_dataclass(value):
        for f in dataclasses.fields(value):
            yield from schema_leaves(getattr(value, f.name), f"{key}.{f.name}" if key else f.name)
    elif isinstance(value, dict) and value:
        for name, item in value.items():
            yield from schema_leaves(item, f"{key}.{name}")
    elif isinstance(value, list) and value and dataclasses.is_dataclass(value[0]):
        yield from schema_leaves(value[0], f"{key}.0")
    else:
        yield key, value


DEFAULT = compose_config()
LEAVES = dict(schema_leaves(DEFAULT))
FIELDS = [((), key) for key in LEAVES if not key.startswith(("hydra", "output_dir"))] + [((g,), k) for g, k in GROUP_PARAMS]


def override_value(text: str, default) -> str:
    """The value as a list of the field's length when the field holds a list of numbers."""
    if isinstance(default, list) and default and not isinstance(default[0], (list, dict)) and not text.startswith(("[", "{")):
        return "[" + ",".join([text] * len(default)) + "]"
    return text


def names_the_key(message: str, key: str, value: str) -> bool:
    """The message names the key: as given (task.waypoints.0.threshold), as the checks write an
    index ([0]), or as a check of a whole group does, by the group and the setting or its value
    ("task.planner_model: kp=-1.0 must be > 0", "optimizer (CEM): elite_fraction=0 ...",
    "sampler: unknown sampler 'abc'")."""
    if key in message or re.sub(r"\.(\d+)(?=\.|$)", r"[\1]", key) in message:
        return True
    group, leaf = key.split(".")[0], key.rsplit(".", 1)[-1]
    return message.startswith(group) and (re.search(rf"\b{re.escape(leaf)}\b", message) or f"'{value}'" in message)


def check_refusal_or_rows(chosen, key, values, ran, tmp_path_factory):
    from mppi_torch.jobs import run_job

    sweep = f"{key}=" + ",".join(override_value(v, LEAVES.get(key)) for v in values)
    for job, result, _ in sweep_run_configs([*chosen, sweep], compositions=COMPOSITIONS):
        if not isinstance(result, ConfigError):
            try:
                check_run_memory(result)
            except ConfigError as err:
                result = err
        if isinstance(result, ConfigError):
            message = str(result)
            assert "\n" not in message and names_the_key(message, key, job[-1].partition("=")[2]), (job, message)
            continue
        if ran[0] >= EPISODE_LIMIT or key in BUDGET_KEYS or LEAVES.get(key) == result_value(result, key):
            continue  # a valid long run, or the default's own value: not this test's episodes
        ran[0] += 1
        short = dataclasses.replace(result, max_steps=3, progress=False, save_trace=False, checkpoint_every_s=0.0,
                                    output_dir=None)
        rows = run_job(short, tmp_path_factory.mktemp("run"))
        assert rows and all(row.get("failure_reason") != "error" for row in rows), (job, rows)
        for row in rows:
            bad = {k: v for k, v in row.items() if isinstance(v, float) and not math.isfinite(v)}
            assert not bad, (job, bad)


def result_value(cfg, key):
    node = cfg
    for part in key.split("."):
        node = node[int(part)] if part.isdigit() else node.get(part) if isinstance(node, dict) else getattr(node, part, None)
    return node


COMPOSITIONS: dict = {}  # one composition per group choice for the whole test
_RAN = [0]


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(field=st.sampled_from(FIELDS),
       values=st.lists(st.sampled_from(VALUES), min_size=1, max_size=4).map(lambda drawn: list(dict.fromkeys(drawn))))
def test_every_field_refuses_in_one_line_or_runs_finite(field, values, tmp_path_factory):
    chosen, key = field
    check_refusal_or_rows(chosen, key, values, _RAN, tmp_path_factory)


def test_the_fields_drawn_cover_every_group_schema():
    groups = {key.split(".")[0] for _, key in FIELDS}
    assert {"task", "robot", "sampler", "optimizer", "backend", "mppi", "disturbance", "realtime", "seed"} <= groups
    assert "task.waypoints.0.threshold" in LEAVES and "robot.gaits.walk.period_s" in LEAVES


def schema_classes(schema=None, found=None):
    """The schema dataclasses a RunConfig is made of, by name."""
    import typing

    from mppi_torch.config import RunConfig

    schema, found = schema or RunConfig, found if found is not None else {}
    found[schema.__name__] = schema
    for hint in typing.get_type_hints(schema).values():
        for inner in (hint, *typing.get_args(hint), *(a for arg in typing.get_args(hint) for a in typing.get_args(arg))):
            if dataclasses.is_dataclass(inner) and inner.__name__ not in found:
                schema_classes(inner, found)
    return found


def test_every_range_names_a_field_of_the_run_schema():
    from mppi_torch.checks import RANGES

    classes = schema_classes()
    for entry in RANGES:
        schema, _, name = entry.partition(".")
        assert schema in classes and name in {f.name for f in dataclasses.fields(classes[schema])}, entry


def test_a_field_may_opt_out_of_finiteness_by_its_metadata():
    from mppi_torch.checks import check_values

    @dataclasses.dataclass
    class Settings:
        horizon_s: float = dataclasses.field(default=math.inf, metadata={"finite": False})  # inf: no limit
        gain: float = 1.0

    check_values(Settings())
    with pytest.raises(ValueError, match=r"^gain=nan must be a finite number$"):
        check_values(Settings(gain=math.nan))


@pytest.mark.parametrize("override,message", [
    ("disturbance.push_impulse=inf", "disturbance.push_impulse=inf must be a finite number"),
    ("disturbance.payload_mass=inf", "disturbance.payload_mass=inf must be a finite number >= 0 (kg)"),
    ("task.fall_tilt_deg=nan", "task.fall_tilt_deg=nan must be a finite number in (0, 90] (degrees of trunk tilt)"),
    ("task.fall_tilt_deg=120", "task.fall_tilt_deg=120.0 must be a number in (0, 90] (degrees of trunk tilt)"),
    ("robot.gaits.walk.duty_factor=1", "robot.gaits.walk.duty_factor=1.0 must be a number in (0, 1) (the stance fraction)"),
    ("task.waypoints.0.position=[0,0,inf]", "task.waypoints[0].position[2]=inf must be a finite number (m)"),
    ("seed=-1", "seed=-1 must be an integer in [0, 9223372036854775807]"),
    ("sampler.num_knots=abc", "sampler.num_knots='abc' must be an integer or null, e.g. sampler.num_knots=4"),
    ("task.noise_sigma=0.1", "task.noise_sigma=0.1 must be a mapping of names to lists of numbers or null, "
                             "e.g. task.noise_sigma.in_place=[0.1,0.1,0.1]"),
    ("task.cost.position_l1=[1,a,1]", "task.cost.position_l1[1]='a' must be a number; task.cost.position_l1 must be "
                                      "a list of numbers, e.g. task.cost.position_l1=[300.0,300.0,500.0]"),
])
def test_bad_values_are_one_line_naming_the_key_the_value_and_the_range_or_type(override, message):
    with pytest.raises(ConfigError) as err:
        compose_config([override])
    assert str(err.value) == message


def test_a_plugin_params_value_of_the_wrong_type_is_named():
    with pytest.raises(ConfigError, match=r"^optimizer.params.std_floor='abc' must be a number, e.g. optimizer.params.std_floor=1.0$"):
        compose_config(["optimizer=cem", "optimizer.params.std_floor=abc"])


@pytest.mark.parametrize("override", ["mppi.num_samples=1", "mppi.num_samples=3000", "mppi.temperature=1e-320",
                                      "mppi.temperature=1e300", "backend.nthread=1000"])
def test_valid_extremes_pass_every_check(override):
    check_run_memory(compose_config([override]))


def test_the_memory_estimate_counts_the_rollout_buffers():
    from mppi_torch.memory import run_memory

    cfg = compose_config(["mppi.num_samples=1000", "num_episodes=2", "max_steps=100", "backend.nthread=2"])
    estimate = run_memory(cfg)
    B, N, H, m = 2, 1000, 40, 12
    assert estimate.host["controls and noise"] == 2 * B * N * H * m * 8
    assert estimate.host["rollout states"] % (B * N * H * 8) == 0 and estimate.host["rollout states"] > B * N * H * 8 * 19
    assert not estimate.device  # the CPU backend on the CPU device: all on the host
    doubled = run_memory(compose_config(["mppi.num_samples=2000", "num_episodes=2", "max_steps=100", "backend.nthread=2"]))
    assert doubled.host["rollout states"] == 2 * estimate.host["rollout states"]


def test_a_run_bigger_than_the_machine_is_refused_before_its_first_step():
    from mppi_torch.episode import run_episodes

    from mppi_torch.memory import machine_memory, run_memory

    cfg = compose_config(["mppi.num_samples=100000000"])
    if machine_memory("cpu")[0] > sum(run_memory(cfg).host.values()):
        pytest.skip("this machine holds a run of 10^8 samples")
    with pytest.raises(ConfigError, match=r"^B=1 episodes x mppi.num_samples=100000000 x mppi.horizon=40, max_steps=4000 "
                                          r"needs at least \d.*TB .* of RAM; this machine has [\d.]+ [GT]B; lower"):
        check_run_memory(cfg)
    with pytest.raises(ConfigError, match="needs at least"):
        run_episodes(cfg, [0])


def test_the_values_a_robot_map_fills_in_are_checked_too(tmp_path):
    import yaml

    from mppi_torch.config import CONF_DIR
    from mppi_torch.robots import go2

    (tmp_path / "robot.xml").write_text(go2.build_go2().to_xml())  # a real MJCF: the map's file must exist
    facts = yaml.safe_load((CONF_DIR / "robot" / "go2.yaml").read_text())
    for key in ("name", "model"):
        facts.pop(key)
    facts["gaits"]["walk"]["period_s"] = float("inf")
    mapping = tmp_path / "map.yaml"
    mapping.write_text(yaml.safe_dump(facts))
    with pytest.raises(ConfigError) as err:
        compose_config(["robot=mjcf", f"robot.path={tmp_path / 'robot.xml'}", f"robot.map={mapping}"])
    # the map is resolved into the run's robot config when composed (compose.resolve_robot), so its value is named there
    assert str(err.value).startswith("robot.gaits.walk.period_s=inf must be a finite number in (0, 10] (s, one cycle)")
