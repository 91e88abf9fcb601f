"""SR HLLC pair solver (Mignone & Bodo 2005, "MB05"; tangential velocity as in Mignone & Bodo 2006).

Registered as ``"hllc"``: ``solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad) -> (p*, λ*)``,
the contact pressure and contact speed of the three-wave HLLC approximation, in the default float
type of ``ti.init``.  No iteration: a fixed sequence of 5 logarithms, 7 exp/tanh and 3 square roots.

Physics (c = 1, ideal gas, H = 1 + X p/n, X = Γ/(Γ−1), c_s² = Γ p/(n H))
--------------------------------------------------------------------------
* **Wave speeds** (MB05 §3.3, Davis estimate; MB06 with tangential velocity).  The fast
  characteristic speeds of a state are

      λ± = [v^n (1 − c_s²) ± c_s √((1 − v²)(1 − v² c_s² − (v^n)²(1 − c_s²)))] / (1 − v² c_s²),

  v² = (v^n)² + (v^t)², equivalently λ± = [v^n ± √(σ_s(1 − (v^n)² + σ_s))]/(1 + σ_s) with
  σ_s = c_s²/(γ²(1 − c_s²)) (γ with v^t).  Both are the relativistic sum of v^n and a relative
  speed ±r [VER, by rationalising]:  λ± = tanh(y ± atanh r), y = atanh v^n,

      r² = σ_s / (1 − (v^n)² + σ_s) = c_s² g / (c_s² g + (1 − c_s²)(1 − (v^n)²)),  g = 1/γ².

  (v^t = 0: r = c_s.)  λ_L = min(λ−(L), λ−(R)), λ_R = max(λ+(L), λ+(R)).
* **Contact** (MB05 §3.1–3.2).  With the HLL state and flux of (E, m) (E = nHγ² − p includes the
  rest mass here, as in MB05; only E and m enter p* and λ*, so D and m_t are never formed)

      U_hll = (λ_R U_R − λ_L U_L + F_L − F_R)/(λ_R − λ_L),
      F_hll = (λ_R F_L − λ_L F_R + λ_R λ_L (U_R − U_L))/(λ_R − λ_L),

  λ* is the root in (−1, 1) of  F^hll_E λ*² − (E^hll + F^hll_m) λ* + m^hll = 0, and
  p* = −F^hll_E λ* + F^hll_m.  Tangential velocities change only λ_L, λ_R and the states
  (γ includes v^t); the contact conditions are the same (MB06 §3 with B = 0).  Equivalently
  (MB05) p* = (A λ* − B)/(1 − λ λ*) on either side, A = λE − m, B = m(λ − v^n) − p.

How it is evaluated (no step cancels catastrophically; [VER] derivations, checked against the
textbook lab-frame formulas above in tests/unit/test_riemann_approx.py)
-------------------------------------------------------------------------------------------
The HLLC conditions (Rankine–Hugoniot for (E, m) across λ_L and λ_R, p and v^n continuous at λ*)
are Lorentz covariant along the normal, so everything is written with rapidity differences only.
Per side s: c_s = atanh v^n_s, ρ_s = atanh r_s, W_s = n_s H_s (1 + α_s²) with α = γ v^t
(1 + α² = γ²(1 − (v^n)²)).  With Δc = c_R − c_L the wave rapidities relative to the states are

    a_R = y_R − c_R = max(ρ_R, ρ_L − Δc),  b_R = c_R − y_L = max(ρ_R, ρ_L + Δc),
    a_L = c_L − y_L = max(ρ_L, ρ_R − Δc),  b_L = y_R − c_L = max(ρ_L, ρ_R + Δc),

and 2δ = y_R − y_L = a_R + b_R.  Substituting λ = tanh y into the quadratic and multiplying by
cosh y_L cosh y_R e^{±(y_L+y_R)} turns it into  P₋ ŝ² − 2C ŝ + P₊ = 0  for ŝ = e^{−2u},
u = y* − (y_L + y_R)/2 (the contact rapidity relative to the centre of the fan), with

    P₊ = (p_L − p_R) − W_R e^{a_R} sinh a_R − W_L e^{−a_L} sinh a_L   (< 0: the quadratic at λ = 1),
    P₋ = (p_L − p_R) + W_L e^{a_L} sinh a_L + W_R e^{−a_R} sinh a_R   (> 0: at λ = −1),
    C  = (p_R − p_L) cosh 2δ − W_R sinh a_R sinh b_R + W_L sinh a_L sinh b_L   (F^hll_E − m^hll),

(the signs of P± hold for Γ < 2 because W > X p; a pair that violates them, e.g. two cold
receding states with ρ = 0, falls back to u = 0).  The positive root is taken in the
cancellation-free form, ŝ = (C + R)/P₋ for C ≥ 0 and ŝ = −P₊/(R − C) otherwise,
R = √(C² − P₊P₋) (a sum of two non-negative terms), and u is clamped to the fan, |u| ≤ δ.
The side relation p* = (Aλ* − B)/(1 − λλ*) becomes

    p* = p_R + W_R sinh(y* − c_R) sinh a_R / cosh(y_R − y*)
       = p_L + W_L sinh(c_L − y*) sinh a_L / cosh(y* − y_L),

both algebraically equal to −F^hll_E λ* + F^hll_m (MB05).  The side with the larger
compression (the shock side, where both terms are positive) is used, so p* carries no
cancellation of O(γ² n H) terms; it is floored at 0.  λ* = tanh(y*) with
y* = (c_L + c_R)/2 + ((a_R − b_R) + (b_L − a_L))/4 + u, and |λ*| ≤ 1 − ε/2.  All W and p are
divided by max(W_L, W_R) first so that nothing overflows in f32.

Known weaknesses: the Davis speeds do not bound strong shocks (a contact faster than max λ+ is
out of reach: strong blast 1000 | 0.01 has λ_R = 0.82 < v* = 0.96) and the Rankine–Hugoniot form
across λ_L misrepresents a wide rarefaction, so p* of large jumps is biased (Sod: −21 %, strong
blast: −89 %, Pons+00 v^t = 0.9 | 0.9: −45 %; tests/unit/test_riemann_approx.py measures every
published row).  For small jumps (neighbouring SPH particles) the error is second order in the
jump.  HLLC has no vacuum: receding pairs get p* = 0 once the formula turns negative, or a small
positive p*.
"""
import math

import taichi as ti

from .. import eos, fmath
from . import register
from ._pair import _eps, _tiny, below_light, hyp, mirror_symmetric
from .exact import LNP_MAX_F32, LNP_MAX_F64, _is_f64, _log1p


def _p_max():
    return math.exp(LNP_MAX_F64 if _is_f64() else LNP_MAX_F32)


@ti.func
def _state(n, p, vn, vt, gamma_ad):
    """(W = nH(1+α²), ρ = atanh r, c = atanh v^n) of one side (module docstring)."""
    eps = ti.static(_eps())
    omv = ti.max(1.0 - vn, 0.5 * eps)  # clamps only |v^n| rounded to 1 (f32)
    opv = ti.max(1.0 + vn, 0.5 * eps)
    w2 = omv * opv  # 1 − (v^n)²
    g = ti.max(w2 - vt * vt, eps * w2)  # 1/γ²
    nh = eos.enthalpy_density(n, p, gamma_ad)
    cs2 = eos.sound_speed_sq(nh, p, gamma_ad)
    cg = cs2 * g
    r = ti.min(ti.sqrt(cg / (cg + (1.0 - cs2) * w2)), 1.0 - eps)
    rho = 0.5 * _log1p(2.0 * r / (1.0 - r))
    return nh * (w2 / g), rho, 0.5 * fmath.log(opv / omv)


@ti.func
def core(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
    """HLLC (p*, λ*) without the canonical orientation (module docstring)."""
    tiny = ti.static(_tiny())
    w_l, rho_l, c_l = _state(n_l, p_l, vn_l, vt_l, gamma_ad)
    w_r, rho_r, c_r = _state(n_r, p_r, vn_r, vt_r, gamma_ad)
    dc = c_r - c_l
    a_r = ti.max(rho_r, rho_l - dc)
    b_r = ti.max(rho_r, rho_l + dc)
    a_l = ti.max(rho_l, rho_r - dc)
    b_l = ti.max(rho_l, rho_r + dc)
    delta = 0.5 * (a_r + b_r)
    scale = ti.max(w_l, w_r)
    wl, wr, pl, pr = w_l / scale, w_r / scale, p_l / scale, p_r / scale
    sar, car = hyp(a_r)
    sbr, cbr = hyp(b_r)
    sal, cal = hyp(a_l)
    sbl, cbl = hyp(b_l)
    dp = pl - pr
    p_plus = dp - wr * sar * (car + sar) - wl * sal / (cal + sal)
    p_minus = dp + wl * sal * (cal + sal) + wr * sar / (car + sar)
    cc = -dp * (car * cbr + sar * sbr) - wr * sar * sbr + wl * sal * sbl
    u = 0.0
    if p_minus > 0.0 and p_plus < 0.0:
        rr = ti.sqrt(cc * cc - p_plus * p_minus)
        s = 0.0
        if cc >= 0.0:
            s = (cc + rr) / p_minus
        else:
            s = -p_plus / (rr - cc)
        u = -0.5 * fmath.log(ti.max(s, tiny))
    u = ti.min(ti.max(u, -delta), delta)
    # p* from the side with the larger compression (module docstring)
    k_r = u + 0.5 * (a_r - b_r)  # y* − c_R
    k_l = 0.5 * (a_l - b_l) - u  # c_L − y*
    k, arm, ws, sa, p0 = k_r, delta - u, wr, sar, pr
    if k_l > k_r:
        k, arm, ws, sa, p0 = k_l, delta + u, wl, sal, pl
    sk, _ = hyp(k)
    _, ca = hyp(arm)
    ps = ti.min(ti.max(p0 + ws * sk * (sa / ca), 0.0), ti.static(_p_max()) / scale)
    y_star = 0.5 * (c_l + c_r) + 0.25 * ((a_r - b_r) + (b_l - a_l)) + u
    return ps * scale, below_light(fmath.tanh(y_star))


solve = register("hllc")(mirror_symmetric(core, "HLLC (MB05) contact pressure and speed (p*, λ*), left = j, right = i."))
