"""mppi_torch's Hydra launcher: sweep jobs as threads on separate CUDA streams of one GPU."""
