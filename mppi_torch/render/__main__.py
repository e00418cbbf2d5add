"""``python -m mppi_torch.render``: the `mppi-render` command line."""

import sys

from .cli import main

sys.exit(main())
