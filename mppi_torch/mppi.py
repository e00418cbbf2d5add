"""The paper's MPPI, by the names it has always had here.

MPPI is one optimizer among several (`mppi_torch.optimizers`), inside the receding-horizon shell
every optimizer shares (`mppi_torch.controller`). This module gathers what a user of the paper's
controller reaches for: the weights and the update (eq. 3), the warm-start shift, the settings,
and ``MPPIController``, the shell, whose default optimizer is MPPI.
Shapes: B controllers, N samples, H horizon, K knots, m action dimensions.
"""

from __future__ import annotations

# re-exports: each name is defined once, where it belongs
from .config import DELAY_SAMPLINGS, NOMINAL_MODES, SAMPLE_AROUND, MPPIConfig  # noqa: F401
from .controller import SamplingController, shift_trajectory  # noqa: F401
from .optimizers.mppi import MPPI, WEIGHTINGS, check_temperature, mppi_weights, weighted_mean  # noqa: F401

# the shell under the name the paper's controller has: with no optimizer given it runs MPPI
MPPIController = SamplingController
