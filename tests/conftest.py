"""Shared pytest set-up: no network version check, Taichi initialised per test on demand, and the
command line as a fixture.

Fields created before a later ``ti.init`` must never be read (docs/design.md §5), so every test that
needs Taichi asks for one of the fixtures below and creates its fields inside the test.

Layout: ``unit/`` (functions and passes against references), ``scene/`` (whole runs through the
Python API), ``cli/`` (the commands as a user types them, each a subprocess), ``device/`` (device
against cpu; ``device_checks.py`` here is the script each device child runs).  Tests marked
``slow`` (whole-scene runs of more than ~20 s) can be left out on a developer's machine with
``-m "not slow"``; CI runs them all.
"""
import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")

import pytest  # noqa: E402

from taichi_srsph import backend  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def run_cli(*args, timeout=300, env=None, unset=(), cwd=ROOT):
    """``python -m taichi_srsph ARGS`` in a subprocess with this checkout first on PYTHONPATH (as a
    user runs it from the repository), ``env`` added to the environment and the names in ``unset``
    removed from it; returns the CompletedProcess (text stdout and stderr)."""
    env = {**os.environ, "TI_SKIP_VERSION_CHECK": "ON", **(env or {}),
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
    for name in unset:
        env.pop(name, None)
    return subprocess.run([sys.executable, "-m", "taichi_srsph", *map(str, args)], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=timeout)


@pytest.fixture(scope="session")
def cli():
    """The command line: ``cli("scene", "sod", "--out", d)`` (see :func:`run_cli`)."""
    return run_cli


@pytest.fixture
def ti_f64():
    """Taichi on cpu in double precision (validation precision), a fresh program per test."""
    return backend.init("cpu", "f64", fresh=True)


@pytest.fixture
def ti_f32():
    """Taichi on cpu in single precision, a fresh program per test."""
    return backend.init("cpu", "f32", fresh=True)


def pytest_collection_modifyitems(config, items):
    """Skip tests marked ``gpu`` unless a CUDA or Vulkan device answers the probe."""
    if not any(item.get_closest_marker("gpu") for item in items):
        return
    have_gpu = backend.probe("cuda") or backend.probe("vulkan")
    if have_gpu:
        return
    skip = pytest.mark.skip(reason="no CUDA or Vulkan device on this machine")
    for item in items:
        if item.get_closest_marker("gpu"):
            item.add_marker(skip)
