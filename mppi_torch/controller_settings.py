"""The receding-horizon shell's settings (`MPPIConfig`, read by `SamplingController`) and a run's
``mppi`` group (`MPPISettings`: those, plus the horizon H), with their value checks.

The group keeps its name from the paper's one planner: it holds what every update rule runs under
-- the budget N (``num_samples``, rollouts per control step), the horizon H, where the nominal lives,
what the noise perturbs, the delay the planner assumes. The update rule's own settings are
``optimizer.params``; MPPI's temperature and weighting moved there, and their old names
``mppi.temperature`` / ``mppi.weighting`` still work, with a one-line notice (`move_deprecated`).
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass
from typing import Any, Optional

from .errors import ConfigError, check as _check
from .optimizers.mppi import DEFAULT_TEMPERATURE, DEFAULT_WEIGHTING

NOMINAL_MODES = ("trajectory", "knots")
# where a delay-aware planner's knots lie: over the whole horizon, the steps already sent then
# overwritten; or over the steps from the last action sent on, that
# knot held, so every sample continues from what the plant will apply
DELAY_SAMPLINGS = ("horizon", "after_sent")
# what a trajectory-mode sample perturbs: the curve through the knots read off the nominal (the
# paper), or the nominal itself (Sampler.perturb); they differ where the basis does not reproduce
# the nominal from its knots -- Bezier always, the others once the warm start has shifted it
SAMPLE_AROUND = ("knots", "nominal")



@dataclass
class MPPIConfig:
    """The MPPI controller's settings (mppi_torch.mppi.MPPIController); the defaults are the paper's."""

    num_samples: int = 30
    # the default update rule's, when a controller is built without an optimizer (Python); a run's
    # are its optimizer.params (the MPPI optimizer's temperature and weighting)
    temperature: float = DEFAULT_TEMPERATURE
    weighting: str = DEFAULT_WEIGHTING
    nominal_mode: str = "trajectory"
    # the plant's actuation delay in control steps as the planner knows it (0: the paper's planner,
    # which assumes none); see MPPIController
    assumed_delay_steps: int = 0
    delay_sampling: str = "horizon"  # one of DELAY_SAMPLINGS; read only when assumed_delay_steps > 0
    sample_around: str = "knots"  # one of SAMPLE_AROUND; 'nominal' needs nominal_mode 'trajectory'

    @classmethod
    def from_settings(cls, settings) -> "MPPIConfig":
        """The controller's part of a run's `mppi` settings (MPPISettings: the same fields, plus H;
        a field it leaves unset, None, keeps this class's default)."""
        given = {f.name: getattr(settings, f.name, None) for f in dataclasses.fields(cls)}
        return cls(**{name: value for name, value in given.items() if value is not None})

    def validate(self, prefix: str = "") -> None:
        """Raise ValueError naming the bad value and the valid choices; prefix names the settings
        in the message as the caller knows them (``mppi.`` for a run's config)."""
        from .optimizers.mppi import WEIGHTINGS, check_temperature
        from .samplers.bases import is_integer

        p = prefix
        if not is_integer(self.num_samples) or self.num_samples < 1:
            raise ValueError(f"{p}num_samples N={self.num_samples} must be an integer >= 1")
        check_temperature(self.temperature, p)
        for name, valid in (("weighting", WEIGHTINGS), ("nominal_mode", NOMINAL_MODES),
                            ("delay_sampling", DELAY_SAMPLINGS), ("sample_around", SAMPLE_AROUND)):
            if getattr(self, name) not in valid:
                raise ValueError(f"{p}{name}={getattr(self, name)!r}; valid: {list(valid)}")
        if not is_integer(self.assumed_delay_steps) or self.assumed_delay_steps < 0:
            raise ValueError(f"{p}assumed_delay_steps={self.assumed_delay_steps} must be an integer >= 0")
        # the committed actions are steps of the nominal trajectory, and in knot space the nominal is its knots
        for name, off in (("assumed_delay_steps", 0), ("sample_around", "knots")):
            value = getattr(self, name)
            if value != off and self.nominal_mode != "trajectory":
                raise ValueError(f"{p}{name}={value!r} needs {p}nominal_mode='trajectory', got {self.nominal_mode!r}")


@dataclass
class MPPISettings(MPPIConfig):
    """A run's `mppi` settings: the controller's, and the horizon H its sampler is built over.

    ``temperature`` and ``weighting`` are MPPI's and live in ``optimizer.params``; set here (their
    old place) they are moved there when the run is composed (`move_deprecated`), and are None after.
    """

    horizon: int = 40
    temperature: Optional[float] = None  # deprecated: optimizer.params.temperature
    weighting: Optional[str] = None  # deprecated: optimizer.params.weighting



# the mppi.* settings that are MPPI's own parameters now: old name -> optimizer.params key
DEPRECATED_SETTINGS = {"temperature": "temperature", "weighting": "weighting"}
_noticed: set[str] = set()  # the deprecated names this process has told about


def move_deprecated(cfg: Any) -> None:
    """Move a run's ``mppi.temperature`` / ``mppi.weighting`` (their old place) into the params of
    its MPPI optimizers, telling once per process on stderr; ConfigError where the run's optimizer is
    not MPPI (the setting would change nothing) or its params set the same key too."""
    from .optimizers import MPPI, optimizer_class

    for name, key in DEPRECATED_SETTINGS.items():
        value = getattr(cfg.mppi, name)
        if value is None:
            continue
        if name not in _noticed:
            _noticed.add(name)
            print(f"mppi-run: mppi.{name} is deprecated: it is MPPI's own parameter, optimizer.params.{key}",
                  file=sys.stderr)
        configs = [("optimizer", cfg.optimizer)] + [(f"batch_optimizers[{i}]", o) for i, o in enumerate(cfg.batch_optimizers)]
        for where, optimizer in configs:
            cls = optimizer_class(optimizer._target_)
            if not issubclass(cls, MPPI):
                raise ConfigError(f"mppi.{name}={value!r} does not apply to {where} {cls.name!r} (it is MPPI's, "
                                  f"optimizer.params.{key}); leave it unset or set the optimizer's own {where}.params")
            params = dict(optimizer.params or {})
            default = getattr(MPPIConfig, name)
            if params.get(key, default) not in (default, value):
                raise ConfigError(f"mppi.{name}={value!r} and {where}.params.{key}={params[key]!r} disagree; "
                                  f"set only {where}.params.{key}")
            optimizer.params = {**params, key: value}
        setattr(cfg.mppi, name, None)


def check_mppi(m: Any) -> None:
    """mppi.*: the shell's settings, the horizon, and a delay the horizon can hold."""
    try:
        MPPIConfig.from_settings(m).validate(prefix="mppi.")
    except ValueError as err:
        raise ConfigError(str(err)) from None
    _check(m.horizon >= 2, f"mppi.horizon H={m.horizon} must be >= 2")
    _check(m.assumed_delay_steps < m.horizon,
           f"mppi.assumed_delay_steps={m.assumed_delay_steps} must be >= 0 and below mppi.horizon H={m.horizon}")
