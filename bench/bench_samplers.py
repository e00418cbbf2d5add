"""What sampling and the update cost without any physics, per paper method and optimizer; prints JSON.

    python bench/bench_samplers.py [--samples 30,1024,16384] [--horizon 40] [--device cpu] [--repeats 50]
                                   [--optimizers mppi,predictive,cem,dial,adaptive_cov]

The paper reports LinearInterp-w10 at about half the ms per iteration of the spline methods. Here
one control step = for each of the optimizer's rounds controller.sample (knot noise -> (B, N', H, m)
controls through the sampler's basis) + controller.refine on a cost vector that stands in for the
rollouts', then controller.advance (action and warm start), for B = 1 controller at a budget of N
rollouts per step; compare it with bench_backends.py's full iteration (physics included) at the same N.
"""

from __future__ import annotations

import argparse
import json

import torch
from timing import median_seconds

from mppi_torch.compose import compose_config
from mppi_torch.config import ConfigError, MPPIConfig
from mppi_torch.controller import SamplingController
from mppi_torch.episode import build_sampler
from mppi_torch.optimizers import build_optimizer

METHODS = {"Normal": ("normal", None), "CubicSpline-k4": ("cubic", 4), "CubicSpline-k8": ("cubic", 8),
           "Bezier-cp4": ("bezier", 4), "LinearInterp-w10": ("linear", 10), "ZOH-k4": ("zoh", 4)}


def bench_method(method: str, N: int, H: int, device: str, repeats: int, optimizer: str = "mppi") -> dict:
    name, knots = METHODS[method]
    overrides = [f"sampler={name}", f"optimizer={optimizer}", f"mppi.num_samples={N}", f"mppi.horizon={H}",
                 f"backend.device={device}"]
    if knots is not None:
        overrides.append(f"sampler.num_knots={knots}")
    if device != "cpu":
        overrides.append("backend=warp")  # the float32 CUDA path of the Warp backend, for its device/dtype
    cfg = compose_config(overrides)
    sampler = build_sampler(cfg)
    settings = MPPIConfig.from_settings(cfg.mppi)
    controller = SamplingController(sampler, settings, optimizer=build_optimizer(cfg.optimizer, settings))
    like = {"device": sampler.sigma.device, "dtype": sampler.sigma.dtype}
    controller.reset(0.5 * (sampler.u_min + sampler.u_max), 1)  # mid-range: clipping as rare as it gets
    controller.advance()  # past the first control step, which an optimizer may plan with more rounds
    gen = torch.Generator(device=device).manual_seed(0)
    costs = torch.rand(1, controller.samples_per_iteration, generator=gen, **like)
    sync = torch.cuda.synchronize if device.startswith("cuda") else (lambda: None)
    sample_s = median_seconds(lambda: controller.sample(gen), repeats, sync)

    def control_step() -> None:
        for iteration in range(controller.iterations):
            controller.refine(controller.sample(gen, iteration=iteration), costs)
        controller.advance()

    step_s = median_seconds(control_step, repeats, sync)
    return {"method": method, "optimizer": optimizer, "N": N, "H": H, "device": device,
            "iterations": controller.iterations, "sample_ms": sample_s * 1e3, "sample_update_ms": step_s * 1e3}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", default="30,1024,16384")
    parser.add_argument("--horizon", type=int, default=40)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--repeats", type=int, default=50)
    parser.add_argument("--optimizers", default="mppi", help="comma-separated conf/optimizer/ names")
    args = parser.parse_args()
    if args.device.startswith("cuda") and not torch.cuda.is_available():
        raise SystemExit(f"bench_samplers: --device {args.device!r} needs CUDA, which this machine lacks; use --device cpu")
    try:
        points = [bench_method(method, int(n), args.horizon, args.device, args.repeats, optimizer)
                  for n in args.samples.split(",") for optimizer in args.optimizers.split(",") for method in METHODS]
    except ConfigError as err:  # e.g. --horizon shorter than LinearInterp-w10's 10 waypoints
        raise SystemExit(f"bench_samplers: {err}") from None
    from mppi_torch.versions import installed_versions

    print(json.dumps({"bench": "samplers", "torch_threads": torch.get_num_threads(), **installed_versions(), "points": points},
                     indent=1))


if __name__ == "__main__":
    main()
