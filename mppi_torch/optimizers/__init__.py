"""Sampling-based optimizers: the update rule inside the receding-horizon shell.

An optimizer is a leaf class of `Optimizer` (``ask``: `Optimizer.draw_noise`, ``tell``:
`Optimizer.update`); a config names its class by ``_target_`` (conf/optimizer/*.yaml), which
`build_optimizer` builds with the run's budget and the config's ``params``. The shell around it
(`mppi_torch.controller.SamplingController`) is the same for all: nominals in knot or trajectory
space, actions already sent under a delay, the warm-start shift.

Built in: `MPPI` (the paper's, the default), `PredictiveSampling`, `CEM`, `DIAL` (DIAL-MPC's
annealed MPPI) and `AdaptiveCovariance` (rank-mu learning of the knot covariance).
Shapes: B controllers, N samples, H horizon steps, K knots, m action dimensions.
"""

from __future__ import annotations

from typing import Any, Mapping

from .adaptive import COVARIANCES, AdaptiveCovariance
from .base import REGISTRY, Optimizer, registered_optimizers
from .cem import CEM
from .dial import DIAL
from .mppi import MPPI, WEIGHTINGS, check_temperature, mppi_weights, weighted_mean, weighted_update
from .predictive import PredictiveSampling


def optimizer_class(target: str) -> type[Optimizer]:
    """The optimizer class a config's ``_target_`` names ("mppi_torch.optimizers.CEM", imported by
    Hydra's `get_class`), or a registered config name ("cem"). ValueError otherwise."""
    return REGISTRY.resolve(target, Optimizer)


def make_optimizer(name: str, settings: Any, **params: Any) -> Optimizer:
    """Build an optimizer by config name ('cem', ...) or class path for a run's ``mppi`` settings
    (an MPPIConfig: the budget num_samples, and what the optimizer reads of them); ``params`` are
    its own arguments."""
    return optimizer_class(name).from_settings(settings, params)


def build_optimizer(config: Any, settings: Any) -> Optimizer:
    """The optimizer an `OptimizerConfig` describes (its ``_target_`` and ``params``)."""
    params: Mapping[str, Any] = config.params or {}
    return make_optimizer(config._target_, settings, **dict(params))


__all__ = [
    "AdaptiveCovariance", "CEM", "COVARIANCES", "DIAL", "MPPI", "Optimizer", "PredictiveSampling", "WEIGHTINGS",
    "build_optimizer", "check_temperature", "make_optimizer", "mppi_weights", "optimizer_class", "registered_optimizers",
    "weighted_mean", "weighted_update",
]
