"""Host-side exact solver of the special-relativistic Riemann problem with tangential velocity.

Pons, Martí & Müller 2000 (JFM 422, 125; "Pons+00"), generalising Martí & Müller 1994 ("MM94").
Units c = 1, ideal gas with Γ = ``gamma_ad``, X = Γ/(Γ−1), specific enthalpy H = 1 + X p/n and
sound speed c_s² = (Γ−1)(H−1)/H.  A state is the tuple ``(n, p, vx, vt)``: rest-frame baryon
density, pressure, normal velocity and the magnitude of the tangential velocity.  This module is
plain double-precision Python/NumPy, written for readability and accuracy (~1e-14), and is the
reference against which the Taichi solver (:mod:`taichi_srsph.riemann.exact`) is tested.

Variables used along the wave curves (docs/method.md §3.3):

* rapidity y = atanh v^x, so that strong boosts keep full precision;
* φ = arccosh √H = asinh √(H−1).  Along an isentrope H − 1 ∝ p^{1/X}.  φ is the sound-speed
  variable of the closed-form rarefaction: c_s = √(Γ−1) tanh φ and the spec's
  ψ(c_s) = (2/√(Γ−1)) atanh(c_s/√(Γ−1)) = k φ with k = 2/√(Γ−1).  Written as asinh √(H−1) it
  stays exact for very hot (H ≫ 1) and very cold (H − 1 ≪ 1) gas;
* A = H γ v^t, constant across rarefactions and shocks alike (Pons+00).

**Rarefaction with tangential velocity.**  Pons+00 (docs/method.md §3.3):
dv^x/dp = ∓ 1/[n H γ² c_s √(1+g)], g = (v^t)²(ξ²−1)/(1−ξ v^x)², with ξ the characteristic speed.
Inserting ξ and v^t = A√((1−v_x²)/(H²+A²)) the dependence on v^x cancels exactly:

    1 + g = 1 / (1 + α²(1 − c_s²)),   α ≡ A/H = γ v^t,

for either sign of ξ (this is why the spec found that flipping the ± in ξ changes nothing).  With
γ² = (1+α²)/(1−v_x²) and dp/(n H c_s) = (2/√(Γ−1)) dφ the ODE becomes a plain quadrature in
rapidity:

    dy/dφ = ∓ k F(φ),   F(φ) = √(1 + α²(1−c_s²)) / (1 + α²),   α = A / cosh²φ,

(upper sign: the wave moving into the left state).  F = 1 for v^t = 0, which gives the spec's
closed form y_b = y_a ± [ψ(c_a) − ψ(c_b)].  The quadrature is done with composite
Gauss-Legendre rules (10 nodes per panel of width ≤ 1/4 in φ; error ~1e-16).
``tests/unit/test_riemann.py`` checks the identity against the printed ODE, and also integrates the
printed ODE directly with RK4 in ln p.

**Shock.**  Taub adiabat (Pons+00) for H_b, n_b = X p_b/(H_b − 1), mass flux
j² = −(p_a − p_b)/(H_a/n_a − H_b/n_b), shock velocity V_s, v^x_b (all as listed in docs/method.md §3.3)
and v^t_b = A √((1−(v^x_b)²)/(H_b² + A²)) with A = H_a γ_a v^t_a.  Pons' printed v^{y,z}_b puts
v^{y,z} inside the square root; the spec (§3.3) notes this and uses A.

**Star state.**  p* solves f(p) = y_L*(p) − y_R*(p) = 0 (rapidity form of v_L* − v_R*,
monotonically decreasing), found with Brent's method in ln p.  If f(0⁺) ≤ 0 the two states
separate faster than their rarefactions can fill the gap: a vacuum forms, p* = 0.

**Range.**  The shock formulas are used as printed, in lab-frame velocities: a rapidity taken
from v^x near 1 loses about eps/(1 − |v^x|), so test 4 at γ = 22 360 comes out to ~1e-12
(checked against 60-digit arithmetic), and a trial shock whose v^x rounds to ±1 (γ ≳ 7e7) raises
``ValueError``.  The Taichi solver works with boost-invariant rapidity jumps and has neither limit.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ["StarState", "WaveState", "star_state", "sample", "wave_curve"]

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(10)
_PANEL_WIDTH = 0.25  # in φ; with 10 Gauss nodes per panel the quadrature error is ~1e-16
_XTOL = 1e-15  # Brent tolerance in ln p


@dataclasses.dataclass(frozen=True)
class StarState:
    """Solution of one Riemann problem.

    ``wave_l``/``wave_r`` are ``"shock"`` or ``"rarefaction"``.  ``xi_l``/``xi_r`` are the wave
    speeds (head, tail): the head faces the undisturbed state, the tail the star region; a shock
    has head == tail == V_s.  With ``vacuum`` True, p* = n* = 0, the rarefaction tails are the
    vacuum fronts, ``v_star`` is the velocity of rapidity midway between the two fronts (the
    value the Taichi solver returns) and ``vt_*_star`` are the limits at the fronts.
    """

    p_star: float
    v_star: float
    n_l_star: float
    n_r_star: float
    vt_l_star: float
    vt_r_star: float
    wave_l: str
    wave_r: str
    xi_l: tuple
    xi_r: tuple
    vacuum: bool


@dataclasses.dataclass(frozen=True)
class _Side:
    """The undisturbed state ahead of a wave, with the derived quantities the curves need."""

    n: float
    p: float
    vx: float
    vt: float
    gamma_ad: float
    sigma: int  # +1: wave moving right (into the right state); -1: into the left state

    @property
    def X(self):
        return self.gamma_ad / (self.gamma_ad - 1.0)

    @property
    def E(self):  # H − 1
        return self.X * self.p / self.n

    @property
    def H(self):
        return 1.0 + self.E

    @property
    def lorentz(self):
        return 1.0 / math.sqrt((1.0 - self.vx) * (1.0 + self.vx) - self.vt**2)

    @property
    def A(self):  # H γ v^t, invariant across the wave (Pons+00)
        return self.H * self.lorentz * self.vt

    @property
    def phi(self):
        return math.asinh(math.sqrt(self.E))

    @property
    def y(self):
        return math.atanh(self.vx)


def _k(gamma_ad):
    return 2.0 / math.sqrt(gamma_ad - 1.0)


def _char_speed(vx, vt, cs, sign, alpha=None):
    """Characteristic speed ξ (Pons+00; docs/method.md §3.3); ``sign`` −1 for the left wave (ξ−), +1 right.

    ξ = [v^x(1−c²) ± c √((1−v²)(1−v²c²−v_x²(1−c²)))]/(1−v²c²).  With ``alpha`` = γ v^t given,
    1 − v² = (1−v_x²)/(1+α²) is used, which keeps its digits when v^t → √(1−v_x²).
    """
    one_m_vx2 = (1.0 - vx) * (1.0 + vx)
    if alpha is None:
        one_m_v2 = one_m_vx2 - vt * vt
    else:
        one_m_v2 = one_m_vx2 / (1.0 + alpha * alpha)
    inner = one_m_vx2 - (one_m_vx2 - one_m_v2) * cs * cs  # 1 − v²c² − v_x²(1−c²) = 1 − v_x² − v_t² c²
    root = np.sqrt(one_m_v2 * inner)
    return (vx * (1.0 - cs * cs) + sign * cs * root) / (1.0 - cs * cs + cs * cs * one_m_v2)


def _rarefaction_integrand(phi, A, gamma_ad):
    """F(φ) of dy/dφ = ∓k F (module docstring): 1/[(1+α²)√(1+g)], α = A/H, H = cosh²φ."""
    alpha2 = (A / np.cosh(phi) ** 2) ** 2
    cs2 = (gamma_ad - 1.0) * np.tanh(phi) ** 2
    return np.sqrt(1.0 + alpha2 * (1.0 - cs2)) / (1.0 + alpha2)


def _rarefaction_integral(phi_b, phi_a, A, gamma_ad):
    """∫_{φ_b}^{φ_a} F dφ for an array of lower limits φ_b ≤ φ_a (composite Gauss-Legendre)."""
    phi_b = np.atleast_1d(np.asarray(phi_b, dtype=np.float64))
    if A == 0.0:
        return phi_a - phi_b
    m = max(1, int(math.ceil(float(np.max(phi_a - phi_b)) / _PANEL_WIDTH)))
    width = (phi_a - phi_b) / m  # per point
    # panel j of point i spans [φ_b + j w, φ_b + (j+1) w]; nodes mapped from [−1, 1]
    left = phi_b[:, None] + width[:, None] * np.arange(m)[None, :]
    nodes = left[:, :, None] + 0.5 * width[:, None, None] * (_GL_NODES + 1.0)
    vals = _rarefaction_integrand(nodes, A, gamma_ad)
    return 0.5 * width * np.einsum("ijk,k->i", vals, _GL_WEIGHTS)


@dataclasses.dataclass(frozen=True)
class WaveState:
    """State behind a wave (b) at one pressure, plus the wave's speeds."""

    n: float
    p: float
    vx: float
    vt: float
    y: float
    kind: str
    xi: tuple  # (head, tail)


def _rarefaction_at_phi(s: _Side, phi_b):
    """Fan states at φ_b ≤ φ_a (arrays): returns n, p, vx, vt, y, ξ (Pons+00, MM94)."""
    phi_b = np.atleast_1d(np.asarray(phi_b, dtype=np.float64))
    gam = s.gamma_ad
    E_b = np.sinh(phi_b) ** 2
    ratio = E_b / s.E  # (p_b/p_a)^{1/X} along the isentrope
    p_b = s.p * ratio**s.X
    n_b = s.n * ratio ** (1.0 / (gam - 1.0))  # n ∝ p^{1/Γ}
    H_b = 1.0 + E_b
    # dy/dφ = −σ k F  (σ = −1 left wave: y grows as p drops); F = 1 without v^t (closed form)
    y_b = s.y - s.sigma * _k(gam) * _rarefaction_integral(phi_b, s.phi, s.A, gam)
    vx_b = np.tanh(y_b)
    vt_b = s.A * np.sqrt((1.0 - vx_b) * (1.0 + vx_b) / (H_b**2 + s.A**2))
    cs_b = np.sqrt(gam - 1.0) * np.tanh(phi_b)
    xi_b = _char_speed(vx_b, vt_b, cs_b, s.sigma, alpha=s.A / H_b)
    return n_b, p_b, vx_b, vt_b, y_b, xi_b


def _rarefaction(s: _Side, p_b: float) -> WaveState:
    """State behind a rarefaction at p_b ≤ p_a (p_b = 0: the vacuum front)."""
    phi_b = math.asinh(math.sqrt(s.E * (p_b / s.p) ** (1.0 / s.X)))
    n_b, _, vx_b, vt_b, y_b, xi_b = _rarefaction_at_phi(s, phi_b)
    head = float(_char_speed(s.vx, s.vt, math.sqrt(s.gamma_ad - 1.0) * math.tanh(s.phi), s.sigma))
    return WaveState(float(n_b[0]), p_b, float(vx_b[0]), float(vt_b[0]), float(y_b[0]),
                      "rarefaction", (head, float(xi_b[0])))


def _shock(s: _Side, p_b: float) -> WaveState:
    """State behind a shock at p_b > p_a: Taub adiabat, mass flux, V_s, v^x_b (Pons+00)."""
    gam, X = s.gamma_ad, s.X
    n_a, p_a, H_a, E_a = s.n, s.p, s.H, s.E
    dp = p_b - p_a
    # Taub adiabat (Pons+00): a2 H_b² + a1 H_b + a0 = 0, a2 > 0, a1 > 0, a0 < 0, written
    # for E_b = H_b − 1 so that cold gas keeps its digits:  a2 E² + (2a2 + a1) E + (a2+a1+a0) = 0
    a2 = 1.0 + (gam - 1.0) * (p_a - p_b) / (gam * p_b)
    a1 = -(gam - 1.0) * (p_a - p_b) / (gam * p_b)
    c0 = E_a * (2.0 + E_a) + H_a * dp / n_a  # = −(a2 + a1 + a0) > 0
    b1 = 2.0 * a2 + a1
    E_b = 2.0 * c0 / (b1 + math.sqrt(b1 * b1 + 4.0 * a2 * c0))  # positive root, no cancellation
    H_b = 1.0 + E_b
    n_b = X * p_b / E_b
    j2 = -(p_a - p_b) / (H_a / n_a - H_b / n_b)  # mass flux (Pons+00)
    j = s.sigma * math.sqrt(j2)
    lor_a = s.lorentz
    D_a = n_a * lor_a
    # shock velocity (Pons+00)
    root = math.sqrt(j2 + D_a**2 * (1.0 - s.vx) * (1.0 + s.vx))
    V_s = (D_a**2 * s.vx + s.sigma * abs(j) * root) / (D_a**2 + j2)
    # γ_s from 1 ∓ V_s without cancellation (same eq, multiplied through by its conjugate):
    # 1 − σV_s = D²(1−σv)² / (D²(1−σv) + j² + |j| root),  1 + σV_s = (D²(1+σv) + j² + |j| root)/(D² + j²)
    sv = s.sigma * s.vx
    one_m = D_a**2 * (1.0 - sv) ** 2 / (D_a**2 * (1.0 - sv) + j2 + abs(j) * root)
    one_p = (D_a**2 * (1.0 + sv) + j2 + abs(j) * root) / (D_a**2 + j2)
    W_s = 1.0 / math.sqrt(one_m * one_p)
    # normal velocity behind the shock (Pons+00)
    vx_b = (H_a * lor_a * s.vx + W_s * dp / j) / (H_a * lor_a + dp * (W_s * s.vx / j + 1.0 / D_a))
    vt_b = s.A * math.sqrt((1.0 - vx_b) * (1.0 + vx_b) / (H_b**2 + s.A**2))  # A conserved (docs/method.md §3.3)
    return WaveState(n_b, p_b, vx_b, vt_b, math.atanh(vx_b), "shock", (V_s, V_s))


def wave_curve(state, gamma_ad, p_b, side):
    """State behind the wave into ``state`` = (n, p, vx, vt) at pressure ``p_b``.

    ``side`` is ``"left"`` (wave moving into the left state) or ``"right"``.  Returns a
    :class:`WaveState` (n, p, vx, vt, y = atanh vx, kind, xi).  Very weak shocks (p_b/p_a − 1 < 1e-9,
    where j² is 0/0 in floating point) use the isentrope, which agrees to O((Δp/p)³).
    """
    s = _Side(*map(float, state), float(gamma_ad), -1 if side == "left" else +1)
    if p_b <= s.p * (1.0 + 1e-9):
        return _rarefaction(s, p_b)
    return _shock(s, p_b)


def star_state(left, right, gamma_ad) -> StarState:
    """Exact star state of the Riemann problem between ``left`` and ``right`` = (n, p, vx, vt)."""
    left = tuple(map(float, left))
    right = tuple(map(float, right))
    gamma_ad = float(gamma_ad)

    def curves(x):
        p = math.exp(x)
        return wave_curve(left, gamma_ad, p, "left"), wave_curve(right, gamma_ad, p, "right")

    def f(x):
        wl, wr = curves(x)
        return wl.y - wr.y

    # vacuum: the fronts of the two full rarefactions separate (f(0+) ≤ 0)
    front_l = wave_curve(left, gamma_ad, 0.0, "left")
    front_r = wave_curve(right, gamma_ad, 0.0, "right")
    if front_l.y <= front_r.y:
        y_mid = 0.5 * (front_l.y + front_r.y)
        return StarState(0.0, math.tanh(y_mid), 0.0, 0.0, front_l.vt, front_r.vt,
                         "rarefaction", "rarefaction", front_l.xi, front_r.xi, True)

    # bracket in x = ln p around [ln p_min, ln p_max], expanding if both waves are of one kind
    x_lo, x_hi = math.log(min(left[1], right[1])), math.log(max(left[1], right[1]))
    f_lo, f_hi = f(x_lo), f(x_hi)
    step = 1.0
    while f_lo < 0.0:  # two rarefactions: p* < p_min
        x_hi, f_hi = x_lo, f_lo
        x_lo -= step
        step *= 2.0
        f_lo = f(x_lo)
    step = 1.0
    while f_hi > 0.0:  # two shocks: p* > p_max
        x_lo, f_lo = x_hi, f_hi
        x_hi += step
        step *= 2.0
        f_hi = f(x_hi)
    x = x_lo if f_lo == 0.0 else x_hi if f_hi == 0.0 else _brent(f, x_lo, x_hi, f_lo, f_hi)
    wl, wr = curves(x)
    return StarState(math.exp(x), 0.5 * (wl.vx + wr.vx), wl.n, wr.n, wl.vt, wr.vt,
                     wl.kind, wr.kind, wl.xi, wr.xi, False)


def _brent(f, a, b, fa, fb, xtol=_XTOL, maxiter=200):
    """Brent-Dekker root of f on [a, b] with f(a) f(b) < 0 (inverse quadratic/secant/bisection)."""
    eps = np.finfo(float).eps
    c, fc = a, fa
    d = e = b - a
    for _ in range(maxiter):
        if (fb > 0.0) == (fc > 0.0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * eps * abs(b) + 0.5 * xtol
        xm = 0.5 * (c - b)
        if abs(xm) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # secant
                p, q = 2.0 * xm * s, 1.0 - s
            else:  # inverse quadratic interpolation
                q, r = fa / fc, fb / fc
                p = s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * xm * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = xm
        else:
            d = e = xm
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, xm)
        fb = f(b)
    return b


def sample(left, right, gamma_ad, xi):
    """Exact self-similar solution at ξ = x/t (array): returns arrays (n, p, vx, vt).

    Inside a rarefaction fan the state is the point of the wave curve whose characteristic speed
    ξ(φ) equals the sample ξ (bisection in φ; ξ is monotonic across the fan).  Inside a vacuum
    n = p = 0, vx = ξ and vt = 0.
    """
    xi = np.atleast_1d(np.asarray(xi, dtype=np.float64))
    left, right = tuple(map(float, left)), tuple(map(float, right))
    st = star_state(left, right, gamma_ad)
    out = np.zeros((4, xi.size))
    if st.vacuum:
        regions = {"left": xi < st.xi_l[1], "right": xi > st.xi_r[1]}
    else:
        regions = {"left": xi < st.v_star, "right": xi >= st.v_star}
    sides = {"left": (left, st.wave_l, st.xi_l, st.n_l_star, st.vt_l_star, -1),
             "right": (right, st.wave_r, st.xi_r, st.n_r_star, st.vt_r_star, +1)}
    for name, (state, kind, (head, tail), n_star, vt_star, sigma) in sides.items():
        # σ ξ grows from the contact towards the undisturbed state of this side
        region = regions[name]
        ahead = region & (sigma * xi > sigma * head)
        out[:, ahead] = np.array(state)[:, None]
        behind = region & ~ahead
        fan = behind & (sigma * xi > sigma * tail) if kind == "rarefaction" else behind & False
        plateau = behind & ~fan
        out[:, plateau] = np.array([n_star, st.p_star, st.v_star, vt_star])[:, None]
        if np.any(fan):
            out[:, fan] = _fan_state(_Side(*state, float(gamma_ad), sigma), xi[fan], st.p_star)
    if st.vacuum:  # between the two fronts
        gap = ~regions["left"] & ~regions["right"]
        out[:, gap] = 0.0
        out[2, gap] = xi[gap]
    return out[0], out[1], out[2], out[3]


def _fan_state(s: _Side, xi, p_tail):
    """Fan states at the sample speeds ``xi`` by bisection in φ ∈ [φ_tail, φ_a]."""
    phi_tail = math.asinh(math.sqrt(s.E * (p_tail / s.p) ** (1.0 / s.X)))
    lo = np.full(xi.shape, phi_tail)  # σ ξ(φ) grows with φ, from the tail to the head (φ_a)
    hi = np.full(xi.shape, s.phi)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        too_high = s.sigma * _rarefaction_at_phi(s, mid)[5] > s.sigma * xi
        lo = np.where(too_high, lo, mid)
        hi = np.where(too_high, mid, hi)
    n, p, vx, vt, _, _ = _rarefaction_at_phi(s, 0.5 * (lo + hi))
    return np.array([n, p, vx, vt])
