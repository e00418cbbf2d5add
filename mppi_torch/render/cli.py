"""`mppi-render`: an episode's video and its trajectory plot, from a finished mppi-run directory."""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from .plot import trajectory_plot
from .video import render_episode


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mppi-render", description="Video and trajectory plot of an mppi-run directory.")
    p.add_argument("run_dir", help="an mppi-run output directory (config.yaml + trace_*.npz)")
    p.add_argument("--out", default=None, help="video file, .mp4 or .gif (default RUN_DIR/<episode>.mp4; .gif without imageio-ffmpeg)")
    p.add_argument("--episode", default=None, help="trace name, e.g. seed0 or Normal_seed0 (default: the first)")
    p.add_argument("--plot", default=None, help="also write the trajectory plot to this PNG")
    p.add_argument("--no-video", action="store_true", help="skip the video (with --plot: the plot only)")
    p.add_argument("--fps", type=float, default=None, help="frames per second (default real time)")
    p.add_argument("--stride", type=int, default=2, help="render every STRIDE-th control step (default 2)")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--camera", default="tracking", help="model camera name (default tracking)")
    p.add_argument("--shadows", action="store_true", help="render shadows (slow on software OpenGL)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: 0 on success, 2 on bad input, 1 when no OpenGL backend works."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.no_video and args.plot is None:
        parser.error("--no-video leaves nothing to write; add --plot FILE.png for the trajectory plot")
    try:
        if not args.no_video:
            path = render_episode(
                args.run_dir, episode=args.episode, out=args.out, fps=args.fps, width=args.width,
                height=args.height, stride=args.stride, camera=args.camera, shadows=args.shadows,
            )
            print(f"video written to {path}")
        if args.plot is not None:
            print(f"plot written to {trajectory_plot([args.run_dir], args.plot)}")
    except (FileNotFoundError, ValueError) as err:
        # a user error, not a bug: one line, no traceback
        print(f"mppi-render: error: {err}", file=sys.stderr)
        sys.exit(2)
    except RuntimeError as err:
        print(f"mppi-render: error: {err}", file=sys.stderr)
        sys.exit(1)
    return 0
