"""Config groups of mppi_bspline (a package, so Hydra can find it as pkg://mppi_bspline.conf)."""
