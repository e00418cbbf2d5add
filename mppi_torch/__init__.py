"""mppi_torch: sampling-strategy design for MPPI control of legged robots.

Importing this package has no side effects: no simulator is built, no device is touched.
"""

__version__ = "0.1.0"
