"""Exact SR Riemann solver with the tangential velocities neglected (registered as ``"exact_novt"``).

``solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad)`` returns the exact star state of the
problem with v^t_L = v^t_R = 0 (Martí & Müller 1994; docs/method.md §3.3 with A = 0): the same
:func:`.exact.solve` with vt set to 0, so that on both sides the wave curves are those of purely
normal flow.  In :mod:`.exact` v^t = 0 gives α = γ v^t = 0 exactly, and the rarefaction branch
``if s[_ALPHA] > 0.0`` then skips the Gauss-Legendre quadrature at run time and uses the closed
form u_b = u_a − (ψ(c_a) − ψ(c_b)) (MM94, docs/method.md §3.3: y_b = y_a ± [ψ(c_a) − ψ(c_b)]); shocks use the
v^t = 0 Taub adiabat and mass flux (1 + α² = 1).  No other code path changes, so results for
v^t = 0 input are bit-identical to ``"exact"`` (tested in f64), except that |v*| is capped at the
largest float below 1 (``exact`` can return |v*| = 1.0 in f32 for |v^n| rounded to 1).

What is neglected: v^t enters the real problem through the Lorentz factor and through
A = H γ v^t, conserved across every wave; with large v^t on the rarefaction side the exact star
pressure is several times lower (Pons+00 table: p* = 0.19 for v^t_L = 0.9 against 18.6 without).
Use it where |v^t| ≪ 1 (tests/unit/test_riemann_approx.py measures the error per published row).
"""
import taichi as ti

from . import exact, register
from ._pair import below_light


@register("exact_novt")
@ti.func
def solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
    """Exact (p*, v*) of the pair with vt_l = vt_r = 0 (the given vt are ignored)."""
    p_star, v_star = exact.solve(n_l, p_l, vn_l, 0.0, n_r, p_r, vn_r, 0.0, gamma_ad)
    return p_star, below_light(v_star)
