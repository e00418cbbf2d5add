"""The OpenGL backend for offscreen frames, chosen once per process.

MUJOCO_GL is respected when set; otherwise EGL then OSMesa are each tried in a fresh
subprocess (a failed backend leaves PyOpenGL bound to its platform, so the process that tried it
could not fall back) and the first that renders is loaded here. mujoco.Renderer binds its backend
when ``mujoco`` is first imported, which this package does long before any rendering, so frames
are drawn with MuJoCo's own mjr_* calls on an explicitly chosen GL context instead.
"""

from __future__ import annotations

import functools
import importlib
import os
import subprocess
import sys

GL_BACKENDS: tuple[str, ...] = ("egl", "osmesa")  # tried in this order when MUJOCO_GL is unset
GL_INSTALL_HINT = (
    "install one, e.g. `apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri` (EGL) or `apt-get install libosmesa6` "
    "(OSMesa), or set MUJOCO_GL to a backend that works here"
)
_GL_MODULES = {"egl": "mujoco.egl", "osmesa": "mujoco.osmesa"}  # anything else: MuJoCo's glfw
# A whole mujoco.Renderer round trip: what a render needs from the backend, nothing less.
_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\".1\"/></worldbody></mujoco>')\n"
    "r = mujoco.Renderer(m, 16, 16)\n"
    "d = mujoco.MjData(m); mujoco.mj_forward(m, d); r.update_scene(d)\n"
    "assert r.render().shape == (16, 16, 3)\n"
    "r.close()\n"
)


def _probe_backend(name: str, timeout_s: float = 60.0) -> str | None:
    """None when a fresh Python can render with MUJOCO_GL=name, else the last line of its error."""
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env["MUJOCO_GL"] = name
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return f"timed out after {timeout_s:.0f} s"
    if proc.returncode == 0:
        return None
    lines = [line for line in proc.stderr.strip().splitlines() if line.strip()]
    return lines[-1] if lines else f"exit code {proc.returncode}"


def _load_gl_context(name: str) -> type:
    """The GLContext class of backend `name` loaded into this process, checked with a 1x1 context."""
    module = _GL_MODULES.get(name, "mujoco.glfw")
    try:
        cls = importlib.import_module(module).GLContext
        probe = cls(1, 1)
        probe.make_current()
        probe.free()
    except Exception as err:  # ImportError, GL errors, mujoco.FatalError: all mean "not usable"
        raise RuntimeError(f"OpenGL backend MUJOCO_GL={name!r} failed in this process: {err}; {GL_INSTALL_HINT}") from err
    return cls


@functools.lru_cache(maxsize=1)
def gl_context_class() -> tuple[str, type]:
    """(backend name, GLContext class) for offscreen rendering; chosen once per process.

    Candidates: MUJOCO_GL when set, else GL_BACKENDS in order. Each is first tried in a fresh
    subprocess (with MUJOCO_GL=osmesa and no libOSMesa even ``import mujoco`` fails, and a failed
    backend cannot be unloaded), then the first that renders there is loaded here and
    os.environ["MUJOCO_GL"] is set to it. Call it before this process imports mujoco when you can:
    mujoco reads MUJOCO_GL at import. Raises RuntimeError naming each backend tried, its error,
    and how to install one.
    """
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    candidates = (requested,) if requested else GL_BACKENDS
    errors = {}
    for name in candidates:
        error = _probe_backend(name)
        if error is None:
            os.environ["MUJOCO_GL"] = name
            return name, _load_gl_context(name)
        errors[name] = error
    tried = "; ".join(f"MUJOCO_GL={name}: {error}" for name, error in errors.items())
    raise RuntimeError(f"no OpenGL backend works (tried {tried}); {GL_INSTALL_HINT}")
