"""The only place that calls ``ti.init``: architecture and precision selection.

Contract
--------
* ``init(arch, precision)`` initialises Taichi once for the process.  ``arch`` is one of
  ``cpu | cuda | vulkan | auto``; ``auto`` tries cuda, then vulkan, then cpu.  GPU archs are
  probed in a child process first, because on a headless machine a failing GPU probe can
  crash the interpreter (design.md §5).  Asking for an unavailable GPU arch raises
  :class:`BackendUnavailable` (the CLI turns it into a one-line message).
* ``precision`` is ``f32`` or ``f64``; it becomes Taichi's ``default_fp`` so that literals,
  ``ti.Vector`` and ``0.0`` accumulators inside kernels carry it.  ``real()`` returns the
  matching Taichi dtype for field creation and ``np_real()`` the NumPy dtype.
* Calling ``init`` again with the same arguments is a no-op; with different arguments it
  re-initialises Taichi, which invalidates every field created before (callers recreate them).
* ``ensure_init()`` initialises cpu/f64 if nothing was initialised yet; the array APIs
  (``riemann.solve``, ``con2prim.recover``...) call it so they work from a plain script.
"""
from __future__ import annotations

import contextlib
import io
import dataclasses
import functools
import os
import subprocess
import sys

import numpy as np

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")

ARCHS = ("cpu", "cuda", "vulkan", "auto")
PRECISIONS = ("f32", "f64")


class BackendUnavailable(RuntimeError):
    """The requested Taichi architecture cannot be used on this machine."""


@dataclasses.dataclass(frozen=True)
class BackendInfo:
    arch: str  # the arch actually running: cpu | cuda | vulkan
    precision: str  # f32 | f64
    fast_math: bool


_current: BackendInfo | None = None
banner = ""  # what ti.init printed ("[Taichi] Starting on arch=...")


_PROBE = """
import os, sys
os.environ['TI_SKIP_VERSION_CHECK'] = 'ON'
os.environ['ENABLE_TAICHI_HEADER_PRINT'] = 'False'
import taichi as ti
ti.init(arch=getattr(ti, sys.argv[1]), log_level=ti.ERROR)
from taichi.lang import impl
got = impl.current_cfg().arch
x = ti.field(ti.f32, shape=4)
@ti.kernel
def k():
    for i in x:
        x[i] = i * 2.0
k()
assert abs(float(x.to_numpy().sum()) - 12.0) < 1e-6
print('ARCH_OK', got == getattr(ti, sys.argv[1]))
"""


@functools.lru_cache(maxsize=None)
def probe(arch: str, timeout: float = 120.0) -> bool:
    """True if Taichi can run a kernel on ``arch`` (checked in a child process)."""
    if arch == "cpu":
        return True
    try:
        out = subprocess.run(
            [sys.executable, "-c", _PROBE, arch],
            capture_output=True,
            text=True,
            timeout=timeout,
            env={**os.environ, "TI_SKIP_VERSION_CHECK": "ON"},
        )
    except (subprocess.TimeoutExpired, OSError):
        return False
    return out.returncode == 0 and "ARCH_OK True" in out.stdout


def available_archs() -> list[str]:
    """The concrete archs usable here, in order of preference for ``auto``."""
    return [a for a in ("cuda", "vulkan", "cpu") if probe(a)]


def resolve_arch(arch: str) -> str:
    if arch not in ARCHS:
        raise ValueError(f"arch must be one of {', '.join(ARCHS)}, got {arch!r}")
    if arch == "auto":
        return available_archs()[0]
    if not probe(arch):
        raise BackendUnavailable(f"arch {arch!r} is not available on this machine (try --arch cpu)")
    return arch


def init(arch: str = "cpu", precision: str = "f64", fast_math: bool | None = None,
         debug: bool = False) -> BackendInfo:
    """Initialise Taichi (once).  ``fast_math`` defaults to off in f64 (validation) and on in f32."""
    global _current
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    concrete = resolve_arch(arch)
    if fast_math is None:
        fast_math = precision == "f32"
    info = BackendInfo(concrete, precision, bool(fast_math))
    if _current == info and not debug:
        return info
    import taichi as ti

    fp = ti.f64 if precision == "f64" else ti.f32
    # ti.init prints "Starting on arch=..." on stdout; keep stdout for the program's own output
    # and hold the line back (``banner``): a run shows it once its input has been accepted
    global banner
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        ti.init(arch=getattr(ti, concrete), default_fp=fp, default_ip=ti.i32,
                fast_math=bool(fast_math), debug=debug, log_level=ti.ERROR,
                offline_cache=True)
    banner = buf.getvalue().strip()
    _current = info
    return info


def ensure_init() -> BackendInfo:
    """Initialise cpu/f64 unless Taichi was already initialised through :func:`init`."""
    return _current if _current is not None else init("cpu", "f64")


def current() -> BackendInfo | None:
    return _current


def real():
    """Taichi float dtype of the current precision."""
    import taichi as ti

    info = ensure_init()
    return ti.f64 if info.precision == "f64" else ti.f32


def np_real():
    info = ensure_init()
    return np.float64 if info.precision == "f64" else np.float32
