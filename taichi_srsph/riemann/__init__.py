"""Riemann solvers for the SPH pair interaction, registered by name.

Every solver is a Taichi ``@ti.func`` with one signature,

    solver(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad) -> (p_star, v_star)

taking rest-frame density, pressure, normal and (non-negative) tangential velocity of the left
(particle j) and right (particle i) states, and returning the contact pressure and normal contact
velocity (docs/method.md §3.2).  A module adds one with ``@register("name")`` above ``@ti.func``;
kernels bind it at compile time (``ti.static(riemann.get(name))`` or a ``ti.template()``
argument), never through integer codes.  A solver with numerics of its own (``"adaptive"``:
``riemann_threshold``) registers a ``factory(numerics) -> ti.func`` too, and
``get(name, numerics)`` returns the function bound to those settings.  :func:`solve` runs any
registered solver on NumPy arrays through the same Taichi function the simulation uses.  The host-side exact solver and sampler
are in :mod:`taichi_srsph.riemann.reference`.
"""
from __future__ import annotations

import numpy as np

SOLVERS: dict = {}  # name -> ti.func (with default settings)
FACTORIES: dict = {}  # name -> factory(numerics) -> ti.func, for solvers with settings


def register(name: str, factory=None):
    """Decorator storing a pair-solver ``ti.func`` under ``name`` in :data:`SOLVERS`.

    ``factory(numerics)``, if given, builds the solver for a :class:`~taichi_srsph.config.Numerics`
    (the decorated function is the one with default settings)."""

    def deco(func):
        if name in SOLVERS and SOLVERS[name] is not func:
            raise ValueError(f"Riemann solver {name!r} is already registered")
        SOLVERS[name] = func
        if factory is not None:
            FACTORIES[name] = factory
        return func

    return deco


def get(name: str, numerics=None):
    """The registered pair solver ``name``, bound to ``numerics`` if it has settings of its own;
    ``KeyError`` lists the allowed names."""
    if name not in SOLVERS:
        raise KeyError(f"unknown Riemann solver {name!r}; allowed: {', '.join(sorted(SOLVERS))}")
    if numerics is not None and name in FACTORIES:
        return FACTORIES[name](numerics)
    return SOLVERS[name]


def solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad, solver: str = "exact", numerics=None):
    """Star pressure and contact velocity for arrays of pair states (broadcast together).

    ``vt_l``, ``vt_r`` may have either sign: p* and v* depend on the tangential speeds only
    through the Lorentz factor and A = H γ |v^t| (Pons+00), so |v^t| is passed to the solver.
    ``numerics`` binds the solver's own settings (:func:`get`).  Returns ``(p_star, v_star)`` as
    NumPy arrays of the broadcast shape in the current precision
    (:func:`taichi_srsph.backend.np_real`); initialises Taichi (cpu/f64) if needed.
    """
    from .. import backend
    from .batch import solve_batch

    func = get(solver, numerics)
    backend.ensure_init()
    dtype = backend.np_real()
    inputs = (n_l, p_l, vn_l, np.abs(vt_l), n_r, p_r, vn_r, np.abs(vt_r))
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=dtype) for a in inputs))
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(a.reshape(-1)) for a in arrays]
    p_star = np.zeros(flat[0].size, dtype=dtype)
    v_star = np.zeros(flat[0].size, dtype=dtype)
    if p_star.size:
        solve_batch(func, *flat, float(gamma_ad), p_star, v_star)
    return p_star.reshape(shape), v_star.reshape(shape)


from . import exact  # noqa: E402,F401  (registers "exact")
from . import adaptive, exact_novt, hllc, hlle  # noqa: E402,F401  (register the others)
