"""A sampling strategy and an update rule for mppi_torch that live outside it: clamped uniform
B-splines, and MPPI weighted by rank.

Use them from the command line with the package's config dir on Hydra's search path:

    mppi-run 'hydra.searchpath=[pkg://mppi_bspline.conf]' sampler=bspline sampler.num_knots=6
    mppi-run 'hydra.searchpath=[pkg://mppi_bspline.conf]' optimizer=rank_mppi
"""

from .bspline import BSplineSampler, bspline_basis
from .rank_mppi import RankMPPI

__all__ = ["BSplineSampler", "RankMPPI", "bspline_basis"]
