"""taichi_srsph: special-relativistic Godunov SPH (SRGSPH; Kitajima, Inutsuka & Seno 2025) on Taichi.

Importing the package never initialises Taichi; :mod:`taichi_srsph.backend` does, once.
"""
import os as _os

_os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
_os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")

__version__ = "0.1.0"


def run_scene(name, **overrides):
    """Run scene ``name`` with ``key=value`` overrides; returns a :class:`taichi_srsph.runner.Result`."""
    from .runner import run_scene as _run

    return _run(name, **overrides)
