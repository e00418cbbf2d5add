"""What a sampler draws, before any rollout: sample trajectories around a nominal, the per-step
noise level along the horizon, and a table of both (for notebooks and docs).

The samples come from `MPPIController.sample`, the call an episode makes, so a figure shows what
the planner rolls out for that sampler, noise mode and `sample_around`, clipping included.
Figures are matplotlib `Figure`s on an Agg canvas (no pyplot state; a notebook displays them as
they are returned); `save_figure` writes one atomically as PNG and SVG.
Shapes: N samples, H horizon, K knots, m action dimensions.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np
import torch

from ..mppi import MPPIConfig, MPPIController
from ..samplers import NOISE_SCALE_MODES, Sampler, per_step_variance_ratio
from .plots import FORMATS, _new_figure, _save

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure


def _check_choice(name: str, value: str, valid: Sequence[str]) -> None:
    if value not in valid:
        raise ValueError(f"{name}={value!r}; valid: {list(valid)}")


def per_step_noise_std(sampler: Sampler, noise_mode: str = "paper") -> np.ndarray:
    """Std of u_t over sigma along the horizon, (H,): sqrt(sum_k noise_basis[t, k]^2) times the
    mode's knot-sigma factor. All ones for Normal; the paper's interpolating samplers reach 1 at
    their knots and dip (linear, Bezier) or swing either side (cubic) between them."""
    _check_choice("noise_mode", noise_mode, NOISE_SCALE_MODES)
    return np.sqrt(per_step_variance_ratio(sampler.noise_basis)) * sampler.noise_scale_for(noise_mode)


def noise_level_table(samplers: Sequence[Sampler]) -> "pd.DataFrame":
    """One row per sampler: K, the variance-matching factor, and the per-step std over sigma
    (min, horizon mean, max) with the paper's sigma; rows in the order given."""
    import pandas as pd

    rows = []
    for s in samplers:
        std = per_step_noise_std(s, "paper")
        rows.append({"method": s.label, "K": s.num_knots, "matched_scale": s.noise_scale_for("matched"),
                     "std_min": float(std.min()), "std_mean": float(std.mean()), "std_max": float(std.max())})
    return pd.DataFrame(rows)


def draw_samples(
    sampler: Sampler,
    nominal: torch.Tensor,
    num_samples: int,
    generator: torch.Generator,
    *,
    sample_around: str = "knots",
    noise_mode: str = "paper",
) -> tuple[torch.Tensor, torch.Tensor]:
    """N clipped control trajectories around a nominal as one MPPI iteration draws them.

    nominal: (H, m) in the sampler's dtype and device. Returns (controls (N, H, m), centre (H, m)):
    the trajectory the noise is added to -- the curve through the knots read off the nominal
    ('knots', the paper's sampling), or the nominal itself ('nominal').
    """
    controller = MPPIController(sampler, MPPIConfig(num_samples=num_samples, sample_around=sample_around))
    controller.reset(nominal, batch_size=1)
    sigma = sampler.sigma * sampler.noise_scale_for(noise_mode)
    batch = controller.sample(generator, sigma=sigma)
    trajectory = controller.nominal_trajectory()
    centre = trajectory if sample_around == "nominal" else sampler.clip(sampler.interpolate(sampler.knots_of(trajectory)))
    return batch.controls[0], centre[0]


def samples_figure(
    samplers: Sequence[Sampler],
    nominal: torch.Tensor,
    *,
    joint: int = 1,
    joint_name: str | None = None,
    num_samples: int = 16,
    seed: int = 0,
    sample_around: str = "knots",
    noise_mode: str = "paper",
) -> "Figure":
    """One panel per sampler: `num_samples` draws of one joint around the nominal (H, m), the
    nominal (dashed), the trajectory the noise is added to, and the knot values read off it (dots:
    for Bezier, control points off its curve). Every panel draws from its own generator seeded
    with `seed`, so panels are comparable and the figure is reproducible."""
    if not samplers:
        raise ValueError("samples_figure needs at least one sampler")
    m = samplers[0].action_dim
    if not 0 <= joint < m:
        raise ValueError(f"joint={joint} is not an action index; valid: 0..{m - 1}")
    cols = min(len(samplers), 3)
    rows = -(-len(samplers) // cols)
    fig, ax = _new_figure(3.6 * cols, 2.8 * rows)
    ax.remove()
    axes = fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False).ravel()
    steps = np.arange(samplers[0].horizon)
    for a, sampler in zip(axes, samplers):
        like = nominal.to(device=sampler.sigma.device, dtype=sampler.sigma.dtype)
        generator = torch.Generator(device=like.device).manual_seed(seed)
        controls, centre = draw_samples(sampler, like, num_samples, generator,
                                        sample_around=sample_around, noise_mode=noise_mode)
        a.plot(steps, controls[..., joint].cpu().numpy().T, color="tab:blue", alpha=0.35, linewidth=0.8)
        a.plot(steps, like[:, joint].cpu().numpy(), "k--", linewidth=1.2, label="nominal")
        a.plot(steps, centre[:, joint].cpu().numpy(), color="tab:red", linewidth=1.6, label=f"around ({sample_around})")
        index = sampler.knot_index.cpu().numpy()
        if sampler.num_knots < sampler.horizon:  # Normal's "knots" are every step
            a.plot(index, sampler.knots_of(like)[:, joint].cpu().numpy(), "o", color="tab:red", markersize=4)
        a.set_title(sampler.label, fontsize=9)
        a.grid(True, alpha=0.3)
    for a in axes[len(samplers):]:
        a.remove()
    axes[0].legend(fontsize=7, loc="best")
    fig.supxlabel("control step")
    fig.supylabel(f"{joint_name or f'action {joint}'} target (rad)")
    fig.suptitle(f"{num_samples} samples per method, noise {noise_mode}, around the {sample_around}", fontsize=10)
    return fig


def noise_std_figure(samplers: Sequence[Sampler], noise_modes: Sequence[str] = NOISE_SCALE_MODES) -> "Figure":
    """Per-step control std over sigma along the horizon, one line per sampler, one panel per noise
    mode; the Normal sampler's level (1) is the dotted line."""
    if not samplers:
        raise ValueError("noise_std_figure needs at least one sampler")
    for mode in noise_modes:
        _check_choice("noise_mode", mode, NOISE_SCALE_MODES)
    fig, ax = _new_figure(4.2 * len(noise_modes), 3.4)
    ax.remove()
    axes = np.atleast_1d(fig.subplots(1, len(noise_modes), sharey=True))
    for a, mode in zip(axes, noise_modes):
        for sampler in samplers:
            a.plot(per_step_noise_std(sampler, mode), label=sampler.label, linewidth=1.3)
        a.axhline(1.0, color="k", linestyle=":", linewidth=1)
        a.set_title(f"noise_mode={mode}", fontsize=9)
        a.set_xlabel("control step")
        a.grid(True, alpha=0.3)
    axes[0].set_ylabel("std of u_t / sigma")
    axes[-1].legend(fontsize=7, loc="best")
    return fig


def save_figure(fig: "Figure", out_dir: str | os.PathLike, stem: str, formats: Sequence[str] = FORMATS) -> list[Path]:
    """Write a figure of this module as <out_dir>/<stem>.<format> (atomically); returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return _save(fig, out, stem, formats)
