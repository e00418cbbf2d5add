"""A sampling strategy for mppi_torch that lives outside it: clamped uniform B-splines.

Use it from the command line with the package's config dir on Hydra's search path:

    mppi-run hydra.searchpath=[pkg://mppi_bspline.conf] sampler=bspline sampler.num_knots=6
"""

from .bspline import BSplineSampler, bspline_basis

__all__ = ["BSplineSampler", "bspline_basis"]
