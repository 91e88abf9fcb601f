"""Adaptive pair solver: linearised waves for weak pairs, the exact solver otherwise (``"adaptive"``).

``solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad) -> (p_star, v_star)`` as every
registered solver.  In the exact solver's variables (:mod:`.exact`: wave-frame rapidity
u = atanh(σ v^n), x = ln p, star pressure the root of S(x) = u_L(x) + u_R(x)) each wave curve is
replaced by its tangent at its own state,

    u_s(x) ≈ u_s + k_s (x − x_s),   k_s = F_s c_s/Γ,   F = √(1+α²(1−c_s²))/(1+α²),  α = γ v^t,

the slope of the rarefaction curve of Pons, Martí & Müller 2000 (their rarefaction ODE; for
v^t = 0 the Martí & Müller 1994 closed form, du/dp = 1/(n H c_s)), which the shock curve shares at
p = p_s (:func:`.exact._slope`).  The linear S(x) = 0 gives x* and the contact rapidity y* in
closed form (:func:`.exact._linear`): no quadrature, no iteration, one exp and one tanh.

**Switch.**  A pair is weak when both linearised waves change ln p by less than the threshold,
max(|x* − x_L|, |x* − x_R|) < θ (numerics key ``riemann_threshold``).  That strength combines the
pressure jump and the velocity jump in the units that set the error: the neglected curvature
terms are ½ k'_s (x* − x_s)², so ln p* errs by O(θ²) and y* by O(k θ²)
(docs/adaptive_solver.md measures the constants).  A pure contact (equal p and v^n) has
strength 0 and is solved exactly by both.  Strong pairs go to :func:`.exact.solve_iter`, so they
are bit for bit the exact solver.  A vacuum needs a strength ≥ X/2 (:func:`.exact._linear`), and
the linear branch also requires θ < X/2, so vacuum pairs always get the exact solver.
θ = 0 makes every pair strong (strict inequality): identical to ``"exact"``.

**Orientation.**  The pair is first put into the exact solver's canonical orientation
(:func:`._pair.mirror_symmetric`), so solve(j, i) = (p*, −v*) bit for bit on both branches.
p* = p_L e^{x* − x_L} > 0 keeps full relative precision; |v*| is capped below 1.
"""

import functools

import taichi as ti

from .. import eos, fmath
from ..config import NUMERICS
from . import register
from ._pair import below_light, mirror_symmetric
from .exact import _P, _linear, _odd_tanh, _side, solve_iter

DEFAULT_THRESHOLD = NUMERICS["riemann_threshold"].default


def make(threshold: float = DEFAULT_THRESHOLD):
    """The adaptive pair solver for switch threshold θ = ``threshold`` (a compile-time constant);
    one function object per value, so kernels compiled for it are reused."""
    theta = float(threshold)
    if not theta >= 0.0:
        raise ValueError(f"threshold={threshold!r}: expected a number >= 0")
    return _make(theta)


@functools.lru_cache(maxsize=None)
def _make(theta: float):

    @ti.func
    def core(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
        sl = _side(n_l, p_l, vn_l, vt_l, -1.0, gamma_ad)
        sr = _side(n_r, p_r, vn_r, vt_r, 1.0, gamma_ad)
        d_l, d_r, y, weak = _linear(sl, sr, vn_l, vn_r, gamma_ad, ti.static(theta))
        p_star, v_star = 0.0, 0.0
        if weak and ti.static(2.0 * theta) < eos.x_factor(gamma_ad):  # θ < X/2: no vacuum
            p_star = sl[_P] * fmath.exp(d_l)
            v_star = _odd_tanh(y)
        else:
            p_star, v_star, evals = solve_iter(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad)
        return p_star, below_light(v_star)

    return mirror_symmetric(core, f"Adaptive SR pair solver (threshold {theta:g}): linearised waves for "
                                  "weak pairs, the exact solver (Pons+00) for the others.")


solve = register("adaptive", factory=lambda numerics: make(numerics.riemann_threshold))(make())


@ti.func
def strength(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
    """The switch's wave strength max(|x* − x_L|, |x* − x_R|) of one pair (any orientation; 1e30
    where it exceeds 1e30 or the linearised waves have no slope)."""
    sl = _side(n_l, p_l, vn_l, vt_l, -1.0, gamma_ad)
    sr = _side(n_r, p_r, vn_r, vt_r, 1.0, gamma_ad)
    d_l, d_r, y, weak = _linear(sl, sr, vn_l, vn_r, gamma_ad, 1e30)
    s = 1e30
    if weak:
        s = ti.max(ti.abs(d_l), ti.abs(d_r))
    return s


@ti.kernel
def strength_batch(n_l: ti.types.ndarray(), p_l: ti.types.ndarray(), vn_l: ti.types.ndarray(),
                   vt_l: ti.types.ndarray(), n_r: ti.types.ndarray(), p_r: ti.types.ndarray(),
                   vn_r: ti.types.ndarray(), vt_r: ti.types.ndarray(), gamma_ad: float,
                   out: ti.types.ndarray()):
    """Diagnostics: :func:`strength` of each pair."""
    for i in range(n_l.shape[0]):
        out[i] = strength(n_l[i], p_l[i], vn_l[i], vt_l[i], n_r[i], p_r[i], vn_r[i], vt_r[i], gamma_ad)
