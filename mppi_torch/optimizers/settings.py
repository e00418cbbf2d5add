"""A run's optimizer schema (conf/optimizer/*.yaml, typed `OptimizerConfig`) and its value checks.

An optimizer's settings are its constructor's keyword arguments, given as ``optimizer.params``;
the budget N (``mppi.num_samples``) is the run's, not the rule's. A parameter the class does not
take is refused with the parameters it does take and the closest of them.
"""

from __future__ import annotations

import difflib
import inspect
import json
from dataclasses import dataclass, field
from typing import Any, Dict, Mapping

from ..errors import ConfigError


@dataclass
class OptimizerConfig:
    """An optimizer, the update rule of the controller (conf/optimizer/*.yaml: one file per rule)."""

    # the optimizer class, a mppi_torch.optimizers.Optimizer subclass, by module path (Hydra's _target_)
    _target_: str = "mppi_torch.optimizers.MPPI"
    # its own constructor arguments (MPPI: temperature, weighting; CEM: elite_fraction, ...)
    params: Dict[str, Any] = field(default_factory=dict)


def parameter_defaults(cls: type) -> dict[str, Any] | None:
    """The parameters an optimizer class takes besides the budget ``num_samples``, with their
    defaults (``inspect.Parameter.empty`` where it has none); None when it takes any keyword."""
    parameters = inspect.signature(cls).parameters
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values()):
        return None
    return {name: p.default for name, p in parameters.items() if name != "num_samples"}


def unknown_parameter(key: str, cls: type, params: Mapping[str, Any]) -> str | None:
    """The one-line message for the first of ``params`` that ``cls`` does not take (``key``: how the
    config names the optimizer, 'optimizer'), naming its parameters and the closest; None if all fit."""
    valid = parameter_defaults(cls)
    if valid is None:
        return None
    for name in params:
        if name not in valid:
            close = difflib.get_close_matches(name, list(valid), n=1)
            hint = f"; did you mean {key}.params.{close[0]}?" if close else ""
            takes = f"its parameters are {sorted(valid)}" if valid else "it takes none"
            return f"{key}.params.{name}: {cls.__name__} ({cls.name}) has no parameter {name!r}; {takes}{hint}"
    return None


def params_json(params: Mapping[str, Any]) -> str:
    """An optimizer's parameters as a result column: compact JSON, keys sorted ('{}' for none)."""
    return json.dumps(dict(params or {}), sort_keys=True, separators=(",", ":"), default=str)


def check_optimizer(key: str, o: Any, mppi: Any) -> None:
    """The checks of one optimizer config, `key` naming it ('optimizer', 'batch_optimizers[0]'): its
    params are the class's own, and it is built once for the run's budget, so its own checks of
    its params apply."""
    from . import optimizer_class

    try:
        cls = optimizer_class(o._target_)
    except ValueError as err:
        raise ConfigError(f"{key}.{err}" if str(err).startswith("_target_") else f"{key}: {err}") from None
    params = dict(o.params or {})
    message = unknown_parameter(key, cls, params)
    if message:
        raise ConfigError(message)
    try:
        cls(num_samples=mppi.num_samples, **params)
    except TypeError as err:  # a required parameter left out
        raise ConfigError(f"{key}.params={params} do not fit {cls.__name__}: {err}") from None
    except ValueError as err:
        raise ConfigError(f"{key} ({cls.__name__}): {err}") from None
