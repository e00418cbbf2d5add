"""Method labels: the paper's name of a method, with the qualifiers that a run's settings add.

``"Normal (matched, noise_correlation=13)"`` is the method ``Normal`` with two qualifiers. The
runner writes labels with :func:`method_label`; the analysis adds the settings that vary within a
table with :func:`with_qualifiers` and takes one qualifier off again with :func:`without_qualifier`
to draw a method's points against the value that qualifier names. All live here so that the format
is written down once.
"""

from __future__ import annotations

import math
import numbers
import re
from typing import Sequence


def qualifier(key: str, value: object) -> str:
    """The qualifier that records a setting, e.g. ``noise_correlation=6.5`` or ``nominal_mode=knots``.

    Numbers print without trailing zeros, so a count read back as a float (4.0) reads as written (4).
    """
    is_number = isinstance(value, numbers.Real) and not isinstance(value, bool)
    return f"{key}={float(value):g}" if is_number and not math.isnan(value) else f"{key}={value}"


def method_label(name: str, qualifiers: Sequence[str] = ()) -> str:
    """``name`` with its qualifiers in parentheses, or ``name`` alone when there are none."""
    return f"{name} ({', '.join(qualifiers)})" if qualifiers else name


_QUALIFIED = re.compile(r"^(?P<name>.*?) \((?P<qualifiers>[^()]*)\)$")


def _parts(label: str) -> tuple[str, list[str], str]:
    """(name, qualifiers, variant) of ``name (q1, q2) [variant]``; the variant keeps its leading space."""
    head, bracket, variant = label.partition(" [")
    match = _QUALIFIED.match(head)
    if match is None:
        return head, [], bracket + variant
    return match["name"], match["qualifiers"].split(", "), bracket + variant


def with_qualifiers(label: str, qualifiers: Sequence[str]) -> str:
    """``label`` with ``qualifiers`` added after those it has, so a label keeps one pair of parentheses
    (before its variant in brackets, if any).

    ``with_qualifiers("Normal (matched)", ["nominal_mode=knots"])`` -> ``"Normal (matched, nominal_mode=knots)"``;
    a qualifier the label has already is not added again.
    """
    name, have, variant = _parts(label)
    return method_label(name, have + [q for q in dict.fromkeys(qualifiers) if q not in have]) + variant


def method_name(label: str) -> str:
    """The method's own name, without qualifiers or a variant in brackets.

    ``"Bezier-cp4 (matched) [task.noise_sigma.walk=[0.12]]"`` -> ``"Bezier-cp4"``.
    """
    return _parts(label)[0]


def qualifiers_of(label: str) -> list[str]:
    """The qualifiers of ``label``: ``"Normal (matched, noise_correlation=13)"`` -> ``["matched", "noise_correlation=13"]``."""
    return _parts(label)[1]


def without_qualifier(label: str, key: str) -> str:
    """``label`` without its ``key=...`` qualifier; the variant in brackets stays.

    ``"Normal (matched, noise_correlation=13) [dt 0.005]"`` -> ``"Normal (matched) [dt 0.005]"``;
    a label without that qualifier comes back unchanged.
    """
    name, have, variant = _parts(label)
    kept = [q for q in have if not q.startswith(f"{key}=")]
    return label if kept == have else method_label(name, kept) + variant


def sampler_label(sampler) -> str:
    """The method name of a `SamplerConfig`: its strategy's label (`Sampler.label_for`, e.g.
    'CubicSpline-k4') with the noise settings that differ from the paper's as qualifiers."""
    from .samplers import sampler_class

    cls = sampler_class(sampler._target_)
    name = cls.label_for(None if cls.one_knot_per_step else sampler.num_knots, **dict(sampler.params or {}))
    qualifiers = [] if sampler.noise_mode == "paper" else [sampler.noise_mode]
    if sampler.noise_correlation > 0:
        qualifiers.append(qualifier("noise_correlation", sampler.noise_correlation))
    if sampler.sigma_scale != 1:
        qualifiers.append(qualifier("sigma_scale", sampler.sigma_scale))
    return method_label(name, qualifiers)


def optimizer_label(optimizer) -> str:
    """The name an `OptimizerConfig` adds to a method label ('CEM'), or '' for one that adds none
    (MPPI, the paper's: its rows keep the sampler's label)."""
    from .optimizers import optimizer_class

    return optimizer_class(optimizer._target_).label_for(**dict(optimizer.params or {}))


def optimizer_parameters(target: str) -> dict[str, object]:
    """The constructor parameters of the optimizer class ``target`` names (a ``_target_`` or a config
    name) and their defaults (``inspect.Parameter.empty`` where it has none): the settings a label
    may qualify. ValueError for a class that is not known."""
    import inspect

    from .optimizers import optimizer_class

    return {name: p.default for name, p in inspect.signature(optimizer_class(target)).parameters.items()}


def optimizer_qualifiers(optimizer) -> list[str]:
    """The qualifiers of an `OptimizerConfig`'s params that differ from its class's label defaults
    (``std_floor=1``): two settings of one optimizer are two methods. The label defaults are the
    constructor's, except where the class keeps an older default for its labels
    (`Optimizer.label_defaults`: CEM's floor, whose rows at 0.2 carry the bare label); params that
    a result column records (`Optimizer.recorded_params`: MPPI's temperature in ``lambda``) are none."""
    import inspect

    from .optimizers import optimizer_class

    cls = optimizer_class(optimizer._target_)
    defaults = {name: default for name, default in optimizer_parameters(optimizer._target_).items()
                if default is not inspect.Parameter.empty}
    defaults.update(cls.label_defaults)
    return [qualifier(k, v) for k, v in sorted((optimizer.params or {}).items())
            if k not in cls.recorded_params and (k not in defaults or defaults[k] != v)]


def method_of(sampler, optimizer=None) -> str:
    """The method name of a sampler under an optimizer: 'CEM / CubicSpline-k4' (with the optimizer's
    params that differ from its defaults as qualifiers), or the sampler's label alone under MPPI
    (or no optimizer)."""
    name = sampler_label(sampler)
    if optimizer is None:
        return name
    prefix = optimizer_label(optimizer)
    method = f"{prefix} / {name}" if prefix else name
    return with_qualifiers(method, optimizer_qualifiers(optimizer))
