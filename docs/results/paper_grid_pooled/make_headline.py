"""The README's headline figure: success and steps to goal per task and method on the pooled paper grid.

    python docs/results/paper_grid_pooled/make_headline.py   # from the repository root; writes docs/media/headline.png

Reads the committed sweep data of the pooled grid (the same directories as its report) through
`mppi_torch.analysis`, so the figure and `report/tables.md` come from one summary.
"""

from __future__ import annotations

import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
RESULTS = ROOT / "docs" / "results"
SWEEPS = [RESULTS / p for p in ("paper_grid_cpu/sweep", "paper_grid_h200/sweep", "paper_grid_h100/sweep",
                                "paper_grid_pooled/box_more_seeds_cpu/sweep", "paper_grid_pooled/more_seeds_cpu/sweep")]
TASKS = {"walk_straight": "Flat ground (1 m)", "stairs": "Stairs (to x = 3.3 m)", "big_box": "Box (0.35 m)"}
METHODS = ["Normal", "CubicSpline-k4", "CubicSpline-k8", "Bezier-cp4", "LinearInterp-w10"]
COLORS = ["#9e9e9e", "#1f77b4", "#6baed6", "#d62728", "#2ca02c"]


def main(out: Path = ROOT / "docs" / "media" / "headline.png") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from mppi_torch.analysis import load_runs, summarize

    with warnings.catch_warnings():  # the three grids share seeds on purpose: each run is a sample of its own
        warnings.simplefilter("ignore", UserWarning)
        summary = summarize(load_runs(SWEEPS)).set_index(["task", "method"])
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.6), sharex=True, constrained_layout=True)
    x = np.arange(len(TASKS))
    width = 0.16
    for i, (method, color) in enumerate(zip(METHODS, COLORS)):
        rows = summary.loc[[(task, method) for task in TASKS]]
        pos = x + (i - 2) * width
        pct = rows["success_pct"].to_numpy()
        axes[0].bar(pos, pct, width, color=color, label=method)
        axes[0].errorbar(pos, pct, yerr=[pct - rows["success_ci_low"], rows["success_ci_high"] - pct],
                         fmt="none", ecolor="black", elinewidth=1, capsize=2)
        steps = rows["steps_capped_mean"].to_numpy()
        axes[1].bar(pos, steps, width, color=color)
        axes[1].errorbar(pos, steps, yerr=[steps - rows["steps_capped_ci_low"], rows["steps_capped_ci_high"] - steps],
                         fmt="none", ecolor="black", elinewidth=1, capsize=2)
    n = summary["n"]
    axes[0].set_ylabel("success (%)\n95 % Wilson CI")
    axes[0].set_ylim(0, 105)
    axes[0].set_title(f"The paper's grid, CPU + H200 + H100 pooled ({n.min()}-{n.max()} episodes per cell)")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside upper center", ncol=5, fontsize=9, frameon=False)
    axes[1].set_ylabel("steps to goal\n(failures at the 4000 cap)")
    axes[1].axhline(4000, color="black", lw=0.8, ls="--")
    axes[1].set_ylim(0, 4300)
    axes[1].set_xticks(x, list(TASKS.values()))
    for ax in axes:
        ax.grid(axis="y", alpha=0.3)
        ax.tick_params(labelsize=10)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


if __name__ == "__main__":
    print(main())
