"""The only place that calls ``ti.init``: architecture and precision selection.

Contract
--------
* ``init(arch, precision)`` initialises Taichi once for the process.  ``arch`` is one of
  ``cpu | cuda | vulkan | auto``; ``auto`` takes cuda, then a Vulkan GPU, then cpu (a Vulkan
  driver that runs on the CPU, such as lavapipe, only when asked for by name).  GPU archs are
  probed in a child process first (:mod:`taichi_srsph.probe`), because on a headless machine a
  failing GPU initialisation can crash or hang the interpreter.  Asking for an unavailable
  arch, or for f64 on a device without 64-bit floats, raises :class:`BackendUnavailable` (the
  CLI turns it into a one-line message).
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
import dataclasses
import functools
import io
import json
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
    device: str = ""  # GPU, driver or CPU model name
    device_kind: str = "cpu"  # gpu | cpu (the host, or a Vulkan driver running on the CPU)
    f64: bool = True  # the device has 64-bit floats ...
    i64: bool = True  # ... and 64-bit integers

    @property
    def spirv(self) -> bool:
        """Kernels are compiled to SPIR-V (Vulkan): no 64-bit exp/log/pow/tanh there."""
        return self.arch == "vulkan"


_current: BackendInfo | None = None
banner = ""  # what ti.init printed ("[Taichi] Starting on arch=...")


#: seconds a probe child may take (a driver that hangs must not hang the caller)
PROBE_TIMEOUT = float(os.environ.get("TAICHI_SRSPH_PROBE_TIMEOUT", "60"))


@dataclasses.dataclass(frozen=True)
class Device:
    """What :mod:`taichi_srsph.probe` found on one arch."""

    arch: str  # cpu | cuda | vulkan
    name: str  # GPU, driver or CPU model name
    kind: str  # "gpu", or "cpu" for the host and for a Vulkan driver that runs on the CPU
    f64: bool  # 64-bit float arithmetic in kernels
    i64: bool  # 64-bit integers (and their atomics) in kernels


def _run_probe(arch: str, timeout: float) -> dict | None:
    """Run ``python -m taichi_srsph.probe arch`` and parse its report (None if it failed)."""
    from .probe import vulkan_device_from_log

    env = {**os.environ, "TI_SKIP_VERSION_CHECK": "ON", "ENABLE_TAICHI_HEADER_PRINT": "False"}
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    try:
        out = subprocess.run([sys.executable, "-m", "taichi_srsph.probe", arch], capture_output=True,
                             text=True, timeout=timeout, env=env)
    except (subprocess.TimeoutExpired, OSError):
        return None
    text = out.stdout + "\n" + out.stderr
    report = None
    for line in text.splitlines():
        if line.startswith("PROBE "):
            try:
                report = json.loads(line[6:])
            except ValueError:
                report = None
    if report is None or not report.get("ok"):
        return None
    if arch == "vulkan":
        report["device"] = vulkan_device_from_log(text)
    return report


@functools.lru_cache(maxsize=None)
def device(arch: str, timeout: float | None = None) -> Device | None:
    """The device Taichi uses for ``arch`` on this machine, or None if it cannot run kernels
    there (checked in a child process; the answer is cached for the process)."""
    from .probe import cpu_name, device_type

    if arch == "cpu":
        return Device("cpu", cpu_name(), "cpu", True, True)
    if arch not in ("cuda", "vulkan"):
        raise ValueError(f"arch must be one of cpu, cuda, vulkan, got {arch!r}")
    report = _run_probe(arch, PROBE_TIMEOUT if timeout is None else timeout)
    if report is None:
        return None
    name = report.get("device") or arch
    return Device(arch, name, device_type(arch, report.get("device")), bool(report.get("f64")),
                  bool(report.get("i64")))


def probe(arch: str) -> bool:
    """True if Taichi can run a kernel on ``arch`` here."""
    return device(arch) is not None


def available_archs() -> list[str]:
    """The concrete archs usable here, in the order ``auto`` prefers them: cuda, a Vulkan GPU,
    cpu.  A Vulkan driver that runs on the CPU is usable by name but never chosen by ``auto``."""
    out = [a for a in ("cuda", "vulkan") if device(a) is not None and device(a).kind == "gpu"]
    return out + ["cpu"]


def resolve_arch(arch: str) -> str:
    if arch not in ARCHS:
        raise ValueError(f"arch must be one of {', '.join(ARCHS)}, got {arch!r}")
    if arch == "auto":
        return available_archs()[0]
    if not probe(arch):
        raise BackendUnavailable(f"arch {arch!r} is not available on this machine (try --arch cpu)")
    return arch


def needs(arch: str, precision: str) -> dict:
    """What a run asks of the device: 64-bit floats in f64; on Vulkan also 64-bit integers in
    f64 (the project's f64 exp/log build doubles from their bits, :mod:`taichi_srsph.fmath`).
    Everything else adapts: pair offsets use i32 and wall geometry the run's precision where
    the device lacks i64 or f64, and the movie renderer uses 32-bit atomics on Vulkan."""
    req = {"f64": precision == "f64", "i64": precision == "f64" and arch == "vulkan"}
    return {k: v for k, v in req.items() if v}


def select(arch: str, precision: str) -> Device:
    """The device a run on ``arch`` in ``precision`` uses; :class:`BackendUnavailable` (one
    line) if the arch is missing or the device lacks what the run needs (:func:`needs`)."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    concrete = resolve_arch(arch)
    dev = device(concrete)
    words = {"f64": "64-bit floats", "i64": "64-bit integers"}
    lacking = [words[k] for k in needs(concrete, precision) if not getattr(dev, k)]
    if lacking:
        raise BackendUnavailable(f"the {concrete} device {dev.name!r} has no {' or '.join(lacking)}, which "
                                 f"{precision} runs need there (try --precision f32 or --arch cpu)")
    return dev


def init(arch: str = "cpu", precision: str = "f64", fast_math: bool | None = None,
         debug: bool = False, fresh: bool = False) -> BackendInfo:
    """Initialise Taichi: once, or with ``fresh`` anew (every field made before is released).
    ``fast_math`` defaults to off in f64 (validation) and on in f32.

    A run starts on a fresh program (``runner.execute``): its fields then get the same ids as in
    a new process, so the kernels keep the keys under which Taichi's offline cache stored them,
    and a second run in one process loads them instead of compiling them again."""
    global _current
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    dev = select(arch, precision)
    concrete = dev.arch
    if fast_math is None:
        fast_math = precision == "f32"
    info = BackendInfo(concrete, precision, bool(fast_math), dev.name, dev.kind, dev.f64, dev.i64)
    if _current == info and not debug and not fresh:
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


def wide():
    """The Taichi float type for geometry that wants more than the run's precision (wall
    images, periodic wrapping): f64 wherever the device has it, else the run's precision."""
    import taichi as ti

    info = ensure_init()
    return ti.f64 if info.f64 else real()


def np_real():
    info = ensure_init()
    return np.float64 if info.precision == "f64" else np.float32
