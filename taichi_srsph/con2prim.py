"""Primitive recovery (S, e, N) → (γ, v, H, n, P) for the ideal gas (KIS25 §4; docs/method.md §4).

The equation
------------
KIS25 §4 eliminates H from S = γHv, e = γH − (H−1)/(Xγ) (X = Γ/(Γ−1)) and gets the quartic
(γ²−1)(Xeγ−1)² − S²(Xγ²−1)² = 0 with H = (Xeγ−1)/(Xγ²−1).  We solve the same equation with the
thermal part h = H − 1 as the unknown.  With W = γH = sqrt(H² + S²), e(h) = W − Hh/(XW), and
squaring gives [VER]

    Q(h) ≡ e(h)² − e² = (h/Γ)(2 + (2−Γ)h) + (Hh/(XW))² − d,     d ≡ e² − 1 − S².

Why h rather than γ:

* cold gas: P/n = 1e-8 makes H = 1 + 2.5e-8, so H−1 formed from H keeps only 8 digits; h keeps 16;
* slow flow: v = S/W is exact for |v| = 1e-9, while γ − 1 = 5e-19 is below round-off of γ;
* Q has no square root and no term larger than O(e²), so nothing overflows in f32 for γH < 1e19;
* Q'(h) ≥ 2/Γ > 0 for Γ ≤ 2: one root when d > 0, none when d ≤ 0 (then h → the floor);
* bracket: the middle term is h²/(Xγ)² at the root; γ → 1 and γ → ∞ give two quadratics whose
  roots enclose it, h_lo = Γd/(1 + sqrt(1+d)) ≤ h ≤ h_hi = Γd/(1 + sqrt(1 + Γ(2−Γ)d)).  This is the
  image of the paper's γ ∈ [1, sqrt(1+S²)] and much tighter: h_hi/h_lo ≤ (Γ(2−Γ))^(-1/2) = 1.34 at
  Γ = 5/3.  The initial guess is the same quadratic with 1/γ² = 1 − S²/e² (v ≈ S/e).

Newton from that guess, falling back to bisection whenever a step leaves the bracket, converges in
≤ 4 iterations (mean 1.5 over γ ≤ 1e6, P/n ∈ [1e-10, 1e8]; ≤ 3 in f32).  It stops at relative step
``tol`` (1e-9 in f64, 1e-4 in f32: Newton is quadratic, so the returned iterate is at round-off) or
once |Q| is at round-off.

Accuracy
--------
The recovered state reproduces (S, e) to a few ulp (backward stable).  The forward error is then set
by the conditioning of the map, not by the solver: e² − S², which carries the rest-frame state, is a
fraction ~1/γ² of e², and e carries the rest mass, so a one-ulp change of e moves H by ~γ²·ulp·H and
P/n by ~γ²·ulp·H/Γ.  Hence in f64 the relative error of γ, n and P stays below 1e-10 only for γ up
to a few hundred (and P/n ≳ 1e-6·γ²); beyond, f64 itself cannot separate thermal from kinetic energy
and h may land on the floor (cold ultra-relativistic states return H ≈ 1).  tests/unit/test_con2prim.py
measures this boundary; in f32 the 1e-5 range is much smaller (see there).

Floors and guarantees: h ≥ H_FLOOR (1e-14 in f64, 1e-7 in f32, i.e. ~45 and ~1 ulp of the rest
mass that e includes, below which e cannot resolve the thermal energy anyway), so P > 0 and c_s > 0;
|v|² ≤ 1 − 4 ulp (vfac is reduced if round-off pushes S²/W² over it; the returned γ is W/H, the
accurate value, not (1−v²)^(-1/2)); never NaN or inf for finite physical input.
"""

from typing import NamedTuple

import numpy as np
import taichi as ti

from . import backend, eos
from .eos import conserved_np

H_FLOOR_F64 = 1e-14
H_FLOOR_F32 = 1e-7
_MAX_ITER = 64  # bisection alone from a 1.34-wide bracket reaches 1 ulp in < 55 halvings


class _Prec(NamedTuple):
    tol: float  # relative Newton step at which to stop
    ulp: float  # unit round-off
    h_floor: float  # floor on H − 1
    v2_max: float  # largest |v|² returned


_F64 = _Prec(1e-9, 2.0**-53, H_FLOOR_F64, 1.0 - 2.0**-51)
_F32 = _Prec(1e-4, 2.0**-24, H_FLOOR_F32, 1.0 - 2.0**-22)


def _prec() -> _Prec:
    """Constants of the current default precision (read when a kernel is compiled)."""
    return _F64 if backend.real() == ti.f64 else _F32


@ti.func
def solve_thermal(S2, e, gamma_ad):
    """h = H − 1 ≥ H_FLOOR from (|S|², e): safeguarded Newton on Q(h) = 0 (module docstring)."""
    d = (e - 1.0) * (e + 1.0) - S2  # e² − 1 − S², > 0 for every physical state
    return solve_thermal_d(S2, d, e * e, gamma_ad)


@ti.func
def solve_thermal_d(S2, d, e2, gamma_ad):
    """:func:`solve_thermal` from d = e² − 1 − S² and e² given separately, for callers that
    know d without cancellation (e.g. the HLLE pair solver, from e − 1)."""
    g = gamma_ad
    x2 = eos.x_factor(g) ** 2
    h = 0.0
    if d > 0.0:
        slack = ti.static(16.0 * _prec().ulp)  # analytic bracket ends are exact only to round-off
        lo = g * d / (1.0 + ti.sqrt(1.0 + d)) * (1.0 - slack)  # root of Q at γ = 1
        hi = g * d / (1.0 + ti.sqrt(1.0 + g * (2.0 - g) * d)) * (1.0 + slack)  # at γ = ∞
        a = (2.0 - g) / g + (1.0 + d) / (x2 * e2)  # h² coefficient with 1/γ² = 1 − S²/e²
        h = d / (1.0 / g + ti.sqrt(1.0 / (g * g) + a * d))
        q_noise = ti.static(4.0 * _prec().ulp) * e2  # round-off level of Q
        for _ in range(_MAX_ITER):
            H = 1.0 + h
            c = H * h / (H * H + S2)  # Hh/W²
            q = h / g * (2.0 + (2.0 - g) * h) + H * h * c / x2 - d
            dq = 2.0 / g * (1.0 + (2.0 - g) * h) + 2.0 * c / x2 * (H + h - c * H)
            if q > 0.0:
                hi = h
            else:
                lo = h
            h_new = h - q / dq
            done = False
            if lo <= h_new and h_new <= hi:
                done = ti.abs(h_new - h) <= ti.static(_prec().tol) * h_new or ti.abs(q) <= q_noise
            elif ti.abs(q) <= q_noise:
                h_new = h  # Newton left the bracket on round-off: h is already the root
                done = True
            else:
                h_new = 0.5 * (lo + hi)  # safeguard: bisection
            h = h_new
            if done:
                break
    return ti.max(h, ti.static(_prec().h_floor))


@ti.func
def _kinematics(S2, h):
    """(γ, H, vfac) from |S|² and h: W = γH = sqrt(H² + S²), γ = W/H, v = S/W."""
    H = 1.0 + h
    w = ti.sqrt(H * H + S2)
    vfac = 1.0 / w
    if vfac * vfac * S2 > ti.static(_prec().v2_max):  # |v| < 1 despite round-off (γ > 1/sqrt(ulp))
        vfac = ti.sqrt(ti.static(_prec().v2_max) / S2)
    return w / H, H, vfac


@ti.func
def recover_one(S2, e, gamma_ad):
    """(γ, H, vfac) from (|S|², e) with v = vfac·S, for any number of velocity components.

    KIS25 §4.  H satisfies H = (Xeγ−1)/(Xγ²−1).  Callers that need P should use
    :func:`primitives`, which forms P from H − 1 without the cancellation of (1 + h) − 1.
    """
    return _kinematics(S2, solve_thermal(S2, e, gamma_ad))


@ti.func
def primitives(S2, e, N, gamma_ad):
    """(γ, H, vfac, n, P, c_s) from (|S|², e, N): n = N/γ, P = n(H−1)/X, c_s² = (Γ−1)(H−1)/H."""
    h = solve_thermal(S2, e, gamma_ad)
    lorentz, H, vfac = _kinematics(S2, h)
    n = N / lorentz
    p = eos.pressure_thermal(n, h, gamma_ad)
    cs = eos.sound_speed_thermal(h, H, gamma_ad)
    return lorentz, H, vfac, n, p, cs


@ti.kernel
def recover_kernel(S: ti.types.ndarray(ndim=2), e: ti.types.ndarray(ndim=1),
                   N: ti.types.ndarray(ndim=1), gamma_ad: ti.template(),
                   n: ti.types.ndarray(ndim=1), v: ti.types.ndarray(ndim=2),
                   p: ti.types.ndarray(ndim=1), lorentz: ti.types.ndarray(ndim=1),
                   H: ti.types.ndarray(ndim=1), cs: ti.types.ndarray(ndim=1)):
    """Batched :func:`primitives` over rows of S (M, d); Γ is a compile-time constant."""
    for i in range(e.shape[0]):
        S2 = 0.0
        for k in range(S.shape[1]):
            S2 += S[i, k] * S[i, k]
        lorentz_i, H_i, vfac, n_i, p_i, cs_i = primitives(S2, e[i], N[i], gamma_ad)
        lorentz[i], H[i], n[i], p[i], cs[i] = lorentz_i, H_i, n_i, p_i, cs_i
        for k in range(S.shape[1]):
            v[i, k] = vfac * S[i, k]


# ----------------------------------------------------------------------------- host API


class Primitives(NamedTuple):
    n: np.ndarray  # rest-frame baryon density
    v: np.ndarray  # velocity, same shape as S
    p: np.ndarray  # pressure
    lorentz: np.ndarray  # γ
    H: np.ndarray  # enthalpy per baryon
    cs: np.ndarray  # sound speed


def _check_gamma(gamma_ad) -> float:
    g = float(gamma_ad)
    if not 1.0 < g <= 2.0:
        raise ValueError(f"gamma_ad must satisfy 1 < gamma_ad <= 2 (causal ideal gas), got {g}")
    return g


def recover_all(S, e, N, gamma_ad) -> Primitives:
    """All primitives from S (M,) or (M, d ≤ 3), e (M,), N (M,), through :func:`recover_kernel`."""
    backend.ensure_init()
    g = _check_gamma(gamma_ad)
    dt = backend.np_real()
    S = np.asarray(S)
    if S.ndim not in (1, 2) or (S.ndim == 2 and not 1 <= S.shape[1] <= 3):
        raise ValueError(f"S must have shape (M,) or (M, d) with d in 1..3, got {S.shape}")
    e, N = np.asarray(e), np.asarray(N)
    m = S.shape[0]
    for name, arr in (("e", e), ("N", N)):
        if arr.shape != (m,):
            raise ValueError(f"{name} must have shape ({m},) to match S {S.shape}, got {arr.shape}")
    S2d = np.ascontiguousarray(S.reshape(m, S.shape[1] if S.ndim == 2 else 1), dtype=dt)
    out = {k: np.empty(m, dt) for k in ("n", "p", "lorentz", "H", "cs")}
    v = np.empty_like(S2d)
    if m:
        recover_kernel(S2d, np.ascontiguousarray(e, dtype=dt), np.ascontiguousarray(N, dtype=dt),
                       g, out["n"], v, out["p"], out["lorentz"], out["H"], out["cs"])
    return Primitives(v=v.reshape(S.shape), **out)


def recover(S, e, N, gamma_ad):
    """(n, v, p, lorentz) from (S, e, N); S is (M,) or (M, d) and v has its shape.  KIS25 §4."""
    r = recover_all(S, e, N, gamma_ad)
    return r.n, r.v, r.p, r.lorentz


def to_conserved_np(n, v, p, gamma_ad):
    """(S, e, N) from (n, v, p) on the host: S = γHv, e = γH − P/N, N = γn.

    v is (M,) or (M, d); S has its shape.  γ comes from 1 − v², so |v| → 1 costs ~γ²·ulp in γ.
    """
    g = _check_gamma(gamma_ad)
    n, v, p = (np.asarray(a, dtype=np.float64) for a in (n, v, p))
    v2 = v * v if v.ndim <= 1 else np.sum(v * v, axis=-1)
    if np.any(v2 >= 1.0) or np.any(n <= 0.0) or np.any(p < 0.0):
        raise ValueError("need |v| < 1, n > 0 and p >= 0")
    lorentz, H, e = conserved_np(n, p, v2, g)
    wH = lorentz * H
    S = wH * v if v.ndim <= 1 else wH[..., None] * v
    return S, e, lorentz * n
