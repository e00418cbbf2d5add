"""The optimizer base class: the update rule of a sampling-based controller, ``ask`` then ``tell``.

An optimizer decides two things and nothing else: the distribution the next samples are drawn from
(``draw_noise``: the knot noise around the nominal) and how their costs move the nominal
(``update``), with whatever state it keeps between the two and across control steps (a spread per
knot, a covariance). Everything the samples go through on their way -- knot- or trajectory-space
nominals, actions already sent under a delay, the warm-start shift, clipping -- is the shell's,
`mppi_torch.controller.SamplingController`, the same for every optimizer.

Shapes: B controllers, N samples, H horizon steps, K knots, m action dimensions.
"""

from __future__ import annotations

import abc
from typing import Any, ClassVar, Mapping, Sequence

import torch

from ..registry import LeafRegistry
from ..samplers import SampleBatch, Sampler

# config name -> optimizer class, filled by Optimizer.__init_subclass__
REGISTRY = LeafRegistry("optimizer", "mppi_torch.optimizers.Optimizer", "mppi_torch.optimizers.CEM",
                        "their_pkg.module.TheirOptimizer")


def registered_optimizers() -> dict[str, type]:
    """The optimizer classes defined so far by config name (the built-in ones once
    `mppi_torch.optimizers` is imported; a plug-in's once its module is)."""
    return REGISTRY.known()


class Optimizer(abc.ABC):
    """Base class of an update rule; a leaf class declares what differs (see `mppi_torch.optimizers`):

    - ``name``: its config name, recorded in the result rows' ``optimizer`` column;
    - ``label``: its name in method labels, ``"CEM"`` giving ``"CEM / CubicSpline-k4"`` (MPPI, the
      paper's and the default, has none: its rows keep the sampler's label);
    - ``update(nominal, values, batch, costs, active)``: the new nominal from one iteration's samples;
    - optionally ``draw_noise`` (default: the sampler's own noise), ``iterations`` (default 1 per
      control step), ``includes_nominal`` (sample 0 is the unperturbed nominal), ``reset`` and
      ``state_dict`` / ``load_state_dict`` for state kept across control steps, and
      ``label_defaults``: the parameter values its method labels leave out where they differ
      from today's defaults (the values its first rows ran at, so that a label names one setting).

    An optimizer is built as ``cls(num_samples=N, **params)``: N is the budget, rollouts per
    control step, split evenly over the iterations of a step (`samples_per_iteration`), and
    ``params`` are its own keyword arguments (a config's ``optimizer.params``). Defining a subclass
    with a ``name`` registers it for `make_optimizer`.
    """

    name: ClassVar[str] = ""
    label: ClassVar[str] = ""
    # sample 0 of every iteration is the nominal itself, so the update can keep it (predictive sampling)
    includes_nominal: ClassVar[bool] = False
    # parameter values a method label leaves out, where they are not the constructor's defaults: a
    # default changed after rows were written keeps its old value here, so that the old rows' label
    # ("CEM / ...") still means the setting they ran at, and the new default is qualified
    label_defaults: ClassVar[dict[str, Any]] = {}
    # parameters a result column of their own records (MPPI's temperature: `lambda`): no label qualifiers
    recorded_params: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if cls.name:
            REGISTRY.register(cls)

    def __init__(self, num_samples: int) -> None:
        from ..samplers.bases import is_integer

        if not is_integer(num_samples) or num_samples < 1:
            raise ValueError(f"num_samples N={num_samples} must be an integer >= 1 (rollouts per control step)")
        self.num_samples = int(num_samples)
        if self.num_samples % self.iterations(first=False):
            raise ValueError(f"num_samples N={self.num_samples} must be a multiple of {type(self).__name__}'s "
                             f"{self.iterations(first=False)} iterations per control step: the budget is split evenly")
        if self.includes_nominal and self.samples_per_iteration < 2:
            raise ValueError(f"{type(self).__name__} keeps the nominal as sample 0 and needs at least one more: "
                             f"{self.samples_per_iteration} sample(s) per iteration from N={self.num_samples}")

    @classmethod
    def from_settings(cls, settings: Any, params: Mapping[str, Any] | None = None) -> "Optimizer":
        """The optimizer for a run's budget (``settings.num_samples``, an MPPIConfig or the run's
        ``mppi`` settings) and its own params (an ``optimizer.params``)."""
        return cls(num_samples=settings.num_samples, **dict(params or {}))

    def iterations(self, first: bool) -> int:
        """Sample-and-update rounds per control step; ``first``: the episode's first control step."""
        return 1

    @property
    def samples_per_iteration(self) -> int:
        """Samples per round: the budget N split evenly over the steady iterations of a control step."""
        return self.num_samples // self.iterations(first=False)

    def reset(self, sampler: Sampler, batch_size: int, like: torch.Tensor) -> None:
        """Start a new episode batch of B controllers whose noise `sampler` shapes; ``like`` gives the
        device and dtype of the nominal. Optimizers with state (re)build it here."""

    def draw_noise(
        self,
        sampler: Sampler,
        like: torch.Tensor,
        num_samples: int,
        generator: torch.Generator | Sequence[torch.Generator] | None,
        sigma: torch.Tensor | None,
        iteration: int,
    ) -> torch.Tensor:
        """The knot noise (B, N, K, m) of one iteration's N samples (``ask``); iteration counts the
        rounds of this control step from 0. Default: the sampler's own, sigma * eps."""
        return sampler.draw_noise(like, num_samples, generator, sigma)

    @abc.abstractmethod
    def update(
        self, nominal: torch.Tensor, values: torch.Tensor, batch: SampleBatch, costs: torch.Tensor,
        active: torch.Tensor | None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The new nominal from one iteration's costs (``tell``).

        nominal: the shell's nominal, (B, H, m) trajectory or (B, K, m) knots; values: each sample in
        the same space, (B, N, H, m) clipped controls or (B, N, K, m) knots; batch: the samples
        (their ``noise`` as drawn by `draw_noise`); costs: (B, N), non-finite for a diverged
        rollout; active: optional (B,) bool, the controllers still running (state of the others is
        to be left as it is). Returns the proposed nominal (shaped as ``nominal``) and a (B,) bool,
        which rows' proposal is valid (a row with no finite cost keeps its nominal).
        """

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The state carried across control steps (for checkpoints); none by default. Every tensor
        leads with B, one entry per controller: an episode pool keeps some controllers' rows and
        starts others fresh (`SamplingController.keep_and_start`) by slicing and joining them."""
        return {}

    def load_state_dict(self, state: Mapping[str, torch.Tensor]) -> None:
        """Continue from `state_dict()`'s output (after `reset` with the same batch size)."""
        for key, value in state.items():
            current = getattr(self, key)
            if tuple(value.shape) != tuple(current.shape):
                raise ValueError(f"{type(self).__name__} state {key!r} has shape {tuple(value.shape)}, "
                                 f"expected {tuple(current.shape)}")
            setattr(self, key, value.to(device=current.device, dtype=current.dtype))

    @classmethod
    def label_for(cls, **params: Any) -> str:
        """The optimizer's name in method labels ('' for none)."""
        return cls.label.format(**params) if cls.label else ""


def masked(active: torch.Tensor | None, valid: torch.Tensor) -> torch.Tensor:
    """(B,) bool: the rows whose state an update may change, valid and (if given) active."""
    return valid if active is None else valid & active
