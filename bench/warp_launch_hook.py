"""One place that intercepts Warp's kernel launches, for the bench scripts that inspect them."""

from __future__ import annotations

from typing import Callable


def hook_launches(on_launch: Callable[..., None]) -> Callable[[], None]:
    """Call on_launch(kernel, *args, **kwargs) before each Warp launch; returns the undo.

    Patches both warp.launch and the context's launch, which is what Warp's own code (mujoco_warp's
    included) calls, so every launch passes through it until the returned callable is called.
    """
    import warp as wp
    import warp._src.context as ctx

    real_launch = ctx.launch

    def hooked_launch(kernel, *args, **kwargs):
        on_launch(kernel, *args, **kwargs)
        return real_launch(kernel, *args, **kwargs)

    ctx.launch = wp.launch = hooked_launch

    def restore() -> None:
        ctx.launch = wp.launch = real_launch

    return restore
