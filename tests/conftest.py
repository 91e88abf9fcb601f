"""Shared pytest set-up: no network version check, Taichi initialised per test on demand.

Fields created before a later ``ti.init`` must never be read (docs/design.md §5), so every test that
needs Taichi asks for one of the fixtures below and creates its fields inside the test.
"""
import os

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")

import pytest  # noqa: E402

from taichi_srsph import backend  # noqa: E402


@pytest.fixture
def ti_f64():
    """Taichi on cpu in double precision (validation precision)."""
    return backend.init("cpu", "f64")


@pytest.fixture
def ti_f32():
    """Taichi on cpu in single precision."""
    return backend.init("cpu", "f32")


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
