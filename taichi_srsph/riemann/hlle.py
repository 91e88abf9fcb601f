"""SR HLLE pair solver: (p*, v*) are the pressure and normal velocity of the HLL state.

Registered as ``"hlle"``: ``solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad) -> (p*, v*)``.

Physics (c = 1, ideal gas, H = 1 + X p/n, X = Γ/(Γ−1))
-------------------------------------------------------
The HLL approximation (Harten, Lax & van Leer 1983; Einfeldt 1988; relativistic form as in
Schneider et al. 1993 and Mignone & Bodo 2005 §2) replaces the fan between the fastest left- and
right-going signals by one constant state, fixed by the integral conservation law,

    U_hll = (λ_R U_R − λ_L U_L + F_L − F_R)/(λ_R − λ_L),

for U = (D, m_n, m_t, τ) = (nγ, nHγ² v^n, nHγ² v^t, nHγ² − p − nγ) with fluxes
(D v^n, m_n v^n + p, m_t v^n, m_n − D v^n).  The wave speeds are those of :mod:`.hllc` (Davis
estimate of the fast characteristic speeds with v^t, MB05/MB06): λ± = (v^n ± r)/(1 ± v^n r),
r² = c_s² g/(c_s² g + (1 − c_s²)(1 − (v^n)²)), g = 1/γ².  p* and v* are the primitive pressure and
normal velocity of U_hll, recovered with the project's (S, e) → h equation (docs/method.md §4,
:mod:`taichi_srsph.con2prim`).

Why this choice
---------------
The alternative "v* = λ* from the HLLC quadratic, p* from the HLL state" is not a different
solver: the HLLC quadratic F_E λ*² − (E + F_m) λ* + m = 0 says exactly that m^hll = (E^hll + p)λ*
with p = F^hll_m − λ* F^hll_E, i.e. the pressure of the HLL (E, m) at velocity λ* *is* the HLLC
p*.  Full primitive recovery is the genuinely HLLE estimate, and the cheapest of the three
solvers here: no logarithm or exponential at all (the wave speeds are algebraic), eight square
roots in all, and a safeguarded Newton iteration on the thermal enthalpy h = H − 1 that converges in
1–4 steps.  It is robust because the HLL state has D > 0 by construction and is physical
(e² > 1 + S²) whenever λ_L, λ_R bound the signal speeds; otherwise h is floored, so p* > 0 and
|v*| < 1 always.

Evaluation.  Only per-baryon ratios of U_hll enter the recovery, so 1/(λ_R − λ_L) cancels except
in the density.  Every side contributes through q = λ_R − v^n_R or v^n_L − λ_L, formed without
cancellation: λ+ − v^n = r(1 − (v^n)²)/(1 + v^n r) for the side's own wave, and for the other side
(λ+ − v^n)_L + (v^n_L − v^n_R).  τ = E − D = Dγ²v²/(γ+1) + p(Xγ² − 1) keeps the thermal energy of
cold gas.  The recovery solves Q(h) = (h/Γ)(2 + (2−Γ)h) + (Hh/(XW))² − d = 0 with
d = e² − 1 − S² = ε(2 + ε) − S², ε = τ/D (no 1 − 1 cancellation), W = √(H² + S²); then
γ = W/H, v* = S_n/W, n = D_hll/γ, p* = n h/X.

Known weaknesses: the HLL state averages the whole fan (both star plateaus, the rarefaction and
the contact), so for large jumps p* and v* are poor (strong blast 1000|0.01: p* ≈ 250 against 18.6;
measured per published row in tests/unit/test_riemann_approx.py).  For small jumps the error is
second order (a contact jump does not change p or v to first order).  The lab-frame sums lose
relative precision ∝ γ² (d is a fraction ~1/γ² of e²), like the primitive recovery itself: in
f32 an HLL state with γ ≳ 10³ (test 4 at v_L = 0.999999999, rounded to γ ≈ 2900) lands on the
h floor (p* ≈ 1e-8 against 6.6 in f64).
Receding pairs give a rarefied HLL state with a small positive p*, not p* = 0.

**Not robust in SPH for strong jumps with tangential flow**: the tangential blast (KIS25 §4.5,
v^t = 0.9 | 0.9, p_L/p_R = 1e5) fails at step 18 at every resolution tried (200, 400, 1600 per
side: the first right-hand particles reach e < 0).  The HLL pressure there is 285 against the
exact 0.90, so those particles gain momentum p* at a work rate p* v* with v* = 0.15 far below
their own speed.  Taking v* = λ* (HLLC) with this p* fails the same way (step 23); the HLLC p*
with either velocity completes.  Sod and the standard blast wave run fine (docs/results/solvers.json).
"""
import taichi as ti

from . import register
from .. import con2prim, eos
from ._pair import _eps, _tiny, below_light, mirror_symmetric


# indices of the side vector built by _side()
_P, _V, _QP, _QM, _D, _M, _MT, _TAU = range(8)


@ti.func
def _side(n, p, vn, vt, gamma_ad):
    """[p, v^n, λ+ − v^n, v^n − λ−, D, m_n, m_t, τ] of one state."""
    eps = ti.static(_eps())
    x = eos.x_factor(gamma_ad)
    omv = ti.max(1.0 - vn, 0.5 * eps)
    opv = ti.max(1.0 + vn, 0.5 * eps)
    w2 = omv * opv  # 1 − (v^n)²
    g = w2 - vt * vt  # 1/γ²
    v2 = vn * vn + vt * vt
    if g < eps * w2:  # |v| rounded to 1: keep a consistent state at the largest γ we allow
        g = eps * w2
        v2 = 1.0 - g
    nh = eos.enthalpy_density(n, p, gamma_ad)
    cs2 = eos.sound_speed_sq(nh, p, gamma_ad)
    cg = cs2 * g
    r = ti.sqrt(cg / (cg + (1.0 - cs2) * w2))
    lor = 1.0 / ti.sqrt(g)
    d = n * lor
    return ti.Vector([p, vn, r * w2 / (1.0 + vn * r), r * w2 / (1.0 - vn * r), d,
                      nh * vn / g, nh * vt / g, d * lor * lor * v2 / (lor + 1.0) + p * (x / g - 1.0)])


@ti.func
def core(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
    """HLL-state (p, v^n) without the canonical orientation (module docstring)."""
    tiny = ti.static(_tiny())
    sl = _side(n_l, p_l, vn_l, vt_l, gamma_ad)
    sr = _side(n_r, p_r, vn_r, vt_r, gamma_ad)
    q_r = ti.max(sr[_QP], sl[_QP] + (sl[_V] - sr[_V]))  # λ_R − v^n_R ≥ 0
    q_l = ti.max(sl[_QM], sr[_QM] + (sl[_V] - sr[_V]))  # v^n_L − λ_L ≥ 0
    width = q_r + q_l + (sr[_V] - sl[_V])  # λ_R − λ_L
    sd = sr[_D] * q_r + sl[_D] * q_l
    p_star = 0.5 * (p_l + p_r)
    v_star = 0.5 * (vn_l + vn_r)
    if sd > tiny and width > 0.0:  # else both sides are cold and co-moving (no fan)
        s_n = (sr[_M] * q_r + sl[_M] * q_l + (p_l - p_r)) / sd
        s_t = (sr[_MT] * q_r + sl[_MT] * q_l) / sd
        ee = (sr[_TAU] * q_r + sl[_TAU] * q_l + (p_l * vn_l - p_r * vn_r)) / sd  # e − 1
        s2 = s_n * s_n + s_t * s_t
        d = ee * (2.0 + ee) - s2  # e² − 1 − S² without cancellation
        h = con2prim.solve_thermal_d(s2, d, 1.0 + d + s2, gamma_ad)
        big_h = 1.0 + h
        w = ti.sqrt(big_h * big_h + s2)  # γH
        n = sd / width * big_h / w  # D_hll / γ
        p_star = eos.pressure_thermal(n, h, gamma_ad)
        v_star = s_n / w
    return p_star, below_light(v_star)


solve = register("hlle")(mirror_symmetric(core, "HLL-state pressure and normal velocity (p*, v*), left = j, right = i."))
