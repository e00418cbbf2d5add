"""Command-line override keys checked against the run schema before Hydra composes them, so an
unknown key is named with the keys its level has and the closest one, and an optimizer parameter
with the optimizer's parameters."""

from __future__ import annotations

import dataclasses
import difflib
import typing
from typing import Any, Sequence

from .errors import ConfigError
from .paths import CONF_DIR


# settings users look for under another key: where they live
_KEYS_ELSEWHERE = {"sigma": "task.noise_sigma.<gait> (per gait: in_place, walk, walk_fast, trot; hip, thigh, calf), "
                              "or scaled for every gait by sampler.sigma_scale"}


def _default_choice(group: str) -> str | None:
    """The option conf/config.yaml's defaults list picks for ``group`` (None: none)."""
    from omegaconf import OmegaConf

    for entry in OmegaConf.load(CONF_DIR / "config.yaml").get("defaults", []):
        if isinstance(entry, str) or group not in entry:
            continue
        return entry[group]
    return None


def _check_optimizer_param(key: str, choice: str | None) -> None:
    """An ``optimizer.params.NAME=...`` override for the optimizer ``choice`` names (conf/optimizer/,
    the default's when None): ConfigError naming its parameters where it has no NAME. An option
    from another search path is left to the run's own check."""
    from omegaconf import OmegaConf

    from .optimizers import optimizer_class
    from .optimizers.settings import unknown_parameter

    choice = choice or _default_choice("optimizer")
    path = CONF_DIR / "optimizer" / f"{choice}.yaml"
    if not path.is_file():
        return
    try:
        cls = optimizer_class(OmegaConf.load(path)._target_)
    except ValueError:
        return  # the composed run names the bad _target_
    message = unknown_parameter("optimizer", cls, {key.split(".", 2)[2]: None})
    if message:
        raise ConfigError(message)


def check_override_keys(schema: Any, overrides: Sequence[str], groups: Sequence[str] = ()) -> None:
    """Raise ConfigError for a `key=value` override whose dotted key the run ``schema`` (RunConfig)
    does not have, naming the keys that level has and the closest one. Hydra rejects such a key
    too, but without the valid ones; `+key` / `~key` / `hydra.*` / `group@package` overrides are
    left to it, as are keys below a field that is not itself a schema (dicts, lists), except an
    optimizer's params, which must be the chosen optimizer's parameters. Also refuses `method=`
    beside `sampler=`: the named method sets the sampler and would override the other in silence."""
    chosen = {o.partition("=")[0]: o.partition("=")[2] for o in overrides if "=" in o}
    if "method" in chosen and "sampler" in chosen:
        raise ConfigError(f"method={chosen['method']} sets the sampler and would override sampler={chosen['sampler']}; "
                          "give one: method=NAME (a named method) or sampler=NAME with sampler.num_knots=K")
    for override in overrides:
        key, eq, _ = override.partition("=")
        if not eq or key.startswith(("+", "~", "-", "hydra")) or "@" in key or "/" in key:
            continue
        if key.startswith("optimizer.params.") and key.count(".") == 2:
            _check_optimizer_param(key, chosen.get("optimizer"))
        node: Any = schema
        path: list[str] = []
        for part in key.split("."):
            if not dataclasses.is_dataclass(node):
                break  # a dict, list or plain value: not ours to check
            fields = {f.name for f in dataclasses.fields(node)}
            if not path and part in groups and part not in fields:
                break  # a group that is not a field (method=..., experiment=...): Hydra checks its option
            if part not in fields:
                where = ".".join(path) or "the run config"
                valid = sorted(fields | (set(groups) if not path else set()))
                close = difflib.get_close_matches(part, valid, n=1)
                hint = f"; did you mean {'.'.join([*path, close[0]])!r}?" if close else ""
                if part in _KEYS_ELSEWHERE:
                    hint = f"; {part} is set by {_KEYS_ELSEWHERE[part]}"
                raise ConfigError(f"unknown key {key!r}: {where} has no {part!r}; its keys are {valid}{hint}")
            path.append(part)
            hint_type = typing.get_type_hints(node)[part]
            optional = [a for a in typing.get_args(hint_type) if a is not type(None)]
            node = optional[0] if typing.get_origin(hint_type) is typing.Union and len(optional) == 1 else hint_type

