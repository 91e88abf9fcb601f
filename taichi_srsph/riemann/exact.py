"""Exact special-relativistic Riemann solver with tangential velocity, as a Taichi function.

``solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad) -> (p_star, v_star)`` is called per
particle pair inside kernels (right state = particle i, left = particle j, vt ≥ 0 magnitudes).
It solves the problem of Pons, Martí & Müller 2000 ("Pons+00", docs/method.md §3.3) in the
default float type of ``ti.init`` (f32 or f64), and never returns NaN/inf for physical inputs
(n, p > 0, vn² + vt² < 1).  The host reference (:mod:`.reference`) derives the formulas; here
they are rewritten so that no step cancels catastrophically:

* **Wave frame.**  For the wave moving into side s (σ = −1 left, +1 right) use w = σ v^n and the
  rapidity u = atanh w.  The wave curve u_s(p) increases with p for both sides, the same code
  serves both, and the star pressure solves S(x) = u_L(x) + u_R(x) = 0 in x = ln p
  (S = −(y_L* − y_R*), y = lab rapidity).
* **Pair antisymmetry.**  Mirroring the pair (L ↔ R, v^n → −v^n) must give the same p* and −v*
  bit for bit.  :func:`solve` puts each pair into a canonical orientation first, so this holds
  under fast math too (which may reassociate left/right sums); in f64 without fast math the
  wave-frame formulation is mirror-exact by itself.
* **Rarefaction.**  With φ = asinh √(H−1) (c_s = √(Γ−1) tanh φ, H − 1 ∝ p^{1/X} on the isentrope)
  the rarefaction ODE of Pons+00 (docs/method.md §3.3) is the quadrature u_b = u_a − k ∫_{φ_b}^{φ_a} F dφ,
  k = 2/√(Γ−1), F = √(1+α²(1−c_s²))/(1+α²), α = A/H (see :mod:`.reference`).  v^t = 0 gives
  F = 1, the closed form of MM94 [u_b = u_a − (ψ(c_a) − ψ(c_b))].  v^t ≠ 0 uses composite
  Gauss-Legendre: panels of width ≤ ``PANEL_WIDTH`` in φ (the integrand varies on a scale of
  ~¼ in φ, where α crosses 1), ``GAUSS_NODES_F64``/``_F32`` nodes per panel (compile time),
  at most ``MAX_PANELS`` panels.  This replaces RK4: the ODE right-hand side does not depend
  on v^x, and RK4 on a quadrature is just Simpson's rule.
* **Shock.**  Taub adiabat solved for H_b − H_a and mass flux j² (Pons+00, docs/method.md §3.3) with
  the common factor p_b − p_a divided out (no 0/0 for weak shocks).  Eliminating V_s with
  j = γ_s n_a γ_a (V_s − v_a) and the V_s formula from the v^x_b formula leaves the rapidity jump
  across the shock in boost-invariant form,

      tanh(u_b − u_a) = Δp (1 + K) / (n_a H_a (1+α_a²) + Δp),  K = G/(j (√(j²+G) + j)),
      G = n_a² (1 + α_a²),

  (for v^t = 0 the relative velocity of MM94), evaluated as ½ log1p(2Δp(1+K)/(n_a H_a(1+α²) − ΔpK)).
* **Root.**  Safeguarded Newton in ln p inside a bracket that falls back to bisection (or step
  doubling on a half-open bracket, capped so that exp(x) and the shock formulas stay finite); du/dx
  is exact for rarefactions (F c_s/Γ) and a forward difference of the jump u_b − u_a (kept to full
  relative precision) for shocks.  It starts from the linearised star state (:func:`_linear`)
  where the two linearised waves change ln p by less than ``LINEAR_GUESS_MAX`` (the weak pairs of
  a resolved flow: one or two evaluations; such a pair cannot be a vacuum, so the S(−∞) test is
  skipped), else from the cold-gas two-rarefaction estimate.  Stops at |Δ ln p| ≤ tol (1 + |ln p|),
  tol = 1e-8 (f64) or 1e-6 (f32), or when S is zero to round-off.  Newton converges
  quadratically, so the accepted last step leaves an error ~(S″/2S′) tol², at round-off in f64;
  the inputs (recovered primitives, ≲ 1e-12–1e-10 relative) are coarser than that.
  :func:`make_solve_iter` / :func:`make_solver` build the same root finder with another
  tolerance or starting point (compile-time options, for measurements).
* **Vacuum.**  If the two full rarefactions separate (S(−∞) ≥ 0): p* = 0 and v* = the velocity
  of rapidity midway between the two vacuum fronts.

The batched kernel :func:`taichi_srsph.riemann.batch.solve_batch` runs any pair solver with this
signature over NumPy arrays (``ti.types.ndarray()`` arguments, no fields), see
:func:`taichi_srsph.riemann.solve`.
"""

import numpy as np
import taichi as ti
from taichi.lang import impl

from .. import eos, fmath
from . import register

# --- compile-time settings --------------------------------------------------------------------
PANEL_WIDTH = 0.5  # φ width of one quadrature panel
GAUSS_NODES_F64 = 10  # Gauss-Legendre nodes per panel in f64 (quadrature error ~1e-16)
GAUSS_NODES_F32 = 4  # in f32 (error ≲ 3e-7 in u, at f32 round-off)
MAX_PANELS = 64  # caps the cost of extreme vacuum checks (Δφ > 32)
MAX_ITER_F64 = 60  # Newton/bisection iterations (weak pairs use 1-2, strong ones a few more)
MAX_ITER_F32 = 40
TOL_F64 = 1e-8  # on |Δ ln p| / (1 + |ln p|): the accepted Newton step leaves ~(S″/2S′) tol² ≲ 1e-15
TOL_F32 = 1e-6
FD_STEP_F64 = 1e-7  # forward-difference step in ln p for du/dx of a shock
FD_STEP_F32 = 1e-3
MAX_NEWTON_STEP = 16.0  # in ln p
GUESSES = ("two_rarefaction", "linear")  # starting points of the root finder (make_solve_iter)
LINEAR_GUESS_MAX = 0.5  # guess="linear": largest linearised |Δ ln p| of a wave started from it
LNP_MAX_F64, LNP_MAX_F32 = 600.0, 57.0  # ln p* ceiling, keeps the shock formulas finite
_FAR = 1e30  # |x| beyond this stands for ±∞ (x = −_FAR evaluates the vacuum front)

# Narrow rarefactions (the common case between SPH neighbours) need far fewer nodes: the
# integrand is analytic with a radius ~¼ in φ, so q-node Gauss-Legendre over a width w errs by
# ~w^{2q+1} 4^{2q} (q!)⁴ / ((2q+1)((2q)!)²): (width limit, nodes) tiers keep that below 1e-14
# in f64 (3 nodes to Δφ = 0.01, 5 to 0.05) and below f32 round-off (2 nodes to 0.02).
NARROW_TIERS_F64 = ((0.01, 3), (0.05, 5))
NARROW_TIERS_F32 = ((0.02, 2),)

_GL = {q: tuple(map(tuple, np.polynomial.legendre.leggauss(q))) for q in (2, 3, 5, GAUSS_NODES_F64, GAUSS_NODES_F32)}

# indices of the side vector built by _side()
_N, _P, _LNP, _E, _PHI, _U, _ALPHA = range(7)


def _is_f64() -> bool:
    return impl.get_runtime().default_fp == ti.f64


def _eps():
    return 2.220446049250313e-16 if _is_f64() else 1.1920929e-07


def _tiny():
    return 1e-300 if _is_f64() else 1e-37


def _nodes():
    return _GL[GAUSS_NODES_F64 if _is_f64() else GAUSS_NODES_F32]


def _tol(option):
    return option if option is not None else (TOL_F64 if _is_f64() else TOL_F32)


def _log1p_terms():
    return 8 if _is_f64() else 4


@ti.func
def _log1p(z):
    """ln(1+z), z > −1, to full relative precision also for small z and under fast math.

    |z| < 0.1: ln(1+z) = 2 atanh t = 2t Σ t^{2i}/(2i+1), t = z/(2+z) (|t| < 0.05, series
    truncated below round-off); otherwise ln(1+z) directly.  (The (1+z)−1 trick is folded away
    by fast math.)
    """
    r = 0.0
    if ti.abs(z) < 0.1:
        t = z / (2.0 + z)
        t2 = t * t
        acc = 0.0
        for i in ti.static(range(_log1p_terms())):  # Horner, highest term first
            acc = acc * t2 + ti.static(1.0 / (2 * (_log1p_terms() - 1 - i) + 1))
        r = 2.0 * t * acc
    else:
        r = fmath.log(1.0 + z)
    return r


@ti.func
def _expm1(y):
    """e^y − 1 for y ≤ 0 to full relative precision (:func:`taichi_srsph.fmath.expm1`)."""
    return fmath.expm1(y)


@ti.func
def _asinh(z):
    """asinh z for z ≥ 0 to full relative precision: log1p(z + z²/(1 + √(1+z²)))."""
    return _log1p(z + z * z / (1.0 + ti.sqrt(1.0 + z * z)))


@ti.func
def _side(n, p, vn, vt, sigma, gamma_ad):
    """State ahead of the wave in the wave frame (σ = −1 left wave, +1 right wave).

    Returns the vector [n, p, ln p, E = H−1, φ, u = atanh(σ v^n), α = γ v^t].
    """
    eps = ti.static(_eps())
    X = eos.x_factor(gamma_ad)
    w = sigma * vn
    omw = ti.max(1.0 - w, 0.5 * eps)  # clamps only |v^n| rounded to 1 (f32)
    opw = ti.max(1.0 + w, 0.5 * eps)
    one_m_w2 = omw * opw
    inv_lor2 = ti.max(one_m_w2 - vt * vt, eps * one_m_w2)  # 1/γ²
    e = X * p / n
    phi = _asinh(ti.sqrt(e))  # φ = asinh √(H−1), relative precision even for cold gas
    u = 0.5 * fmath.log(opw / omw)
    return ti.Vector([n, p, fmath.log(p), e, phi, u, vt / ti.sqrt(inv_lor2)])


@ti.func
def _integrand(phi, alpha_a, cosh_a, gamma_ad):
    """F(φ) = √(1+α²(1−c_s²))/(1+α²), α = A/cosh²φ, written without overflow for α ≫ 1."""
    ep = fmath.exp(phi)
    r = cosh_a / (0.5 * (ep + 1.0 / ep))  # cosh φ_a / cosh φ
    alpha = alpha_a * r * r
    th = fmath.tanh(phi)
    one_m_cs2 = 1.0 - eos.sound_speed_sq_tanh(th, gamma_ad)
    f = 0.0
    if alpha <= 1.0:
        f = ti.sqrt(1.0 + alpha * alpha * one_m_cs2) / (1.0 + alpha * alpha)
    else:
        b = 1.0 / alpha
        f = b * ti.sqrt(b * b + one_m_cs2) / (1.0 + b * b)
    return f


def _tiers():
    return NARROW_TIERS_F64 if _is_f64() else NARROW_TIERS_F32


def _node_table():
    """Gauss-Legendre nodes and weights of every rule the quadrature uses, one after another:
    the narrow tiers, then the composite rule.  Returns (nodes, weights, [(offset, count)])."""
    rules = [q for _, q in _tiers()] + [len(_nodes()[0])]
    nodes, weights, spans = [], [], []
    for q in rules:
        spans.append((len(nodes), q))
        nodes += list(_GL[q][0])
        weights += list(_GL[q][1])
    return nodes, weights, spans


@ti.func
def _rarefaction_integral(phi_a, dphi, alpha_a, cosh_a, gamma_ad):
    """∫ F dφ over [φ_a − Δφ, φ_a]: few-node Gauss-Legendre for narrow waves (NARROW_TIERS),
    else composite Gauss-Legendre (panels ≤ PANEL_WIDTH, ≤ MAX_PANELS).

    One loop over panels and nodes (the rule is chosen at run time, its nodes read from a
    table), so that the integrand is compiled once: the solver is inlined into every kernel
    that calls it, and on Vulkan f64 every copy of the integrand carries the software exp."""
    table = ti.static(_node_table())
    nodes = ti.Vector(table[0])
    weights = ti.Vector(table[1])
    first = table[2][-1][0]  # run-time choice (Taichi variables)
    count = table[2][-1][1]
    m = ti.min(ti.max(ti.cast(ti.ceil(dphi / PANEL_WIDTH), ti.i32), 1), MAX_PANELS)
    chosen = False
    for t in ti.static(range(len(_tiers()))):
        if not chosen and dphi <= ti.static(_tiers()[t][0]):
            first = table[2][t][0]
            count = table[2][t][1]
            m = 1
            chosen = True
    h = dphi / m
    total = 0.0
    for j in range(m):
        left = phi_a - dphi + j * h
        for k in range(count):
            node = left + 0.5 * h * (nodes[first + k] + 1.0)
            total += weights[first + k] * _integrand(node, alpha_a, cosh_a, gamma_ad)
    return 0.5 * h * total


@ti.func
def _rarefaction(x, s, gamma_ad):
    """Jump u_b − u_a ≤ 0 across a rarefaction to x = ln p_b ≤ ln p_a, and its x-derivative.

    x = −∞ (any x ≤ −_FAR) gives the vacuum front.
    """
    X = eos.x_factor(gamma_ad)
    k = 2.0 / eos.sound_speed_limit(gamma_ad)
    # isentrope: z = √(H−1) ∝ p^{1/(2X)}, z_b = r z_a.  Δφ = φ_a − φ_b without cancellation:
    # Δφ = asinh(z_a √(1+z_b²) − z_b √(1+z_a²)) = asinh(z_a (1 − r²) / (√(1+z_b²) + r √(1+z_a²)))
    y = (x - s[_LNP]) / X
    r = fmath.exp(0.5 * y)
    z_a = ti.sqrt(s[_E])
    z_b = r * z_a
    sq_a = ti.sqrt(1.0 + s[_E])  # cosh φ_a
    dphi = _asinh(z_a * (-_expm1(y)) / (ti.sqrt(1.0 + z_b * z_b) + r * sq_a))
    phi_b = s[_PHI] - dphi
    integral = dphi  # v^t = 0: MM94 closed form, ψ(c_a) − ψ(c_b) = k (φ_a − φ_b)
    f_b = 1.0
    if s[_ALPHA] > 0.0:  # Pons+00 rarefaction ODE as a quadrature (module docstring)
        integral = _rarefaction_integral(s[_PHI], dphi, s[_ALPHA], sq_a, gamma_ad)
        f_b = _integrand(phi_b, s[_ALPHA], sq_a, gamma_ad)
    cs_b = eos.sound_speed_limit(gamma_ad) * fmath.tanh(phi_b)
    return -k * integral, f_b * cs_b / gamma_ad  # du/d ln p = F c_s / Γ


@ti.func
def _shock(x, s, gamma_ad):
    """Jump u_b − u_a > 0 across a shock to x = ln p_b > ln p_a (module docstring)."""
    eps = ti.static(_eps())
    tiny = ti.static(_tiny())
    X = eos.x_factor(gamma_ad)
    n_a, p_a, e_a = s[_N], s[_P], s[_E]
    h_a = 1.0 + e_a
    p_b = fmath.exp(x)  # p_a e^{x − ln p_a} keeps Δp exact for weak shocks, unless it overflows
    if x - s[_LNP] < 80.0:
        p_b = p_a * fmath.exp(x - s[_LNP])
    dp = p_b - p_a
    ratio = 1.0 + p_a / p_b  # (p_a + p_b)/p_b
    # Taub adiabat (Pons+00; docs/method.md §3.3) for δH = H_b − H_a:  a δH² + B δH − C = 0, a, B, C > 0
    b = dp / (X * p_b)
    a = 1.0 - b
    big_b = 2.0 * a * h_a + b
    c = dp * h_a * ratio / n_a
    q = 2.0 * h_a * ratio / (n_a * (big_b + ti.sqrt(big_b * big_b + 4.0 * a * c)))  # δH/Δp
    # j² = Δp / (H_a/n_a − H_b/n_b) (Pons+00; docs/method.md §3.3) with the factor Δp divided out
    den = ti.max(h_a * X / n_a - q * (2.0 * e_a + 1.0 + q * dp), eps * h_a * X / n_a)
    j2 = X * p_b / den
    j = ti.sqrt(j2)
    g = n_a * n_a * (1.0 + s[_ALPHA] * s[_ALPHA])  # D_a² (1 − v_a²) = n_a² (1 + α_a²)
    kk = g / (j * (ti.sqrt(j2 + g) + j))
    nh = n_a * h_a * (1.0 + s[_ALPHA] * s[_ALPHA])
    # u_b − u_a = atanh T = ½ ln((1+T)/(1−T)), T = Δp (1+K)/(nh + Δp)
    return 0.5 * _log1p(2.0 * dp * (1.0 + kk) / ti.max(nh - dp * kk, tiny * nh))


@ti.func
def _curve(x, s, gamma_ad):
    """Jump u_b − u_a across the wave into s at x = ln p_b, and its derivative in x."""
    du = 0.0
    slope = 0.0
    if x <= s[_LNP]:
        du, slope = _rarefaction(x, s, gamma_ad)
    else:
        fd = ti.static(FD_STEP_F64 if _is_f64() else FD_STEP_F32)
        for k in range(2):  # a loop, not two calls: one inlined copy of _shock
            jump = _shock(x + k * fd, s, gamma_ad)
            if k == 0:
                du = jump
            else:
                slope = (jump - du) / fd
    return du, slope


@ti.func
def _odd_tanh(y):
    """tanh with tanh(−y) = −tanh(y) bit for bit (pair antisymmetry)."""
    t = fmath.tanh(ti.abs(y))
    return t if y >= 0.0 else -t


@ti.func
def _slope(s, gamma_ad):
    """du/d ln p of the wave curve into s at its own state, p_b = p_a, without quadrature.

    The rarefaction slope F c_s/Γ (Pons+00 ODE, module docstring) at φ_b = φ_a, where α = γ v^t
    and c_s² = (Γ−1) tanh²φ, tanh²φ = (H−1)/H: F = √(1+α²(1−c_s²))/(1+α²).  The shock curve has
    the same slope there (the Taub adiabat and the isentrope osculate: the entropy jump of a weak
    shock is third order in its strength; Landau & Lifshitz, Fluid Mechanics ch. IX, and Thorne
    1973 for the Taub adiabat), so this is the slope of the whole wave curve.
    """
    cs2 = eos.sound_speed_sq_tanh(ti.sqrt(s[_E] / (1.0 + s[_E])), gamma_ad)
    one_m_cs2 = 1.0 - cs2
    alpha = s[_ALPHA]
    f = 0.0
    if alpha <= 1.0:
        f = ti.sqrt(1.0 + alpha * alpha * one_m_cs2) / (1.0 + alpha * alpha)
    else:  # no overflow of α² for α ≫ 1
        b = 1.0 / alpha
        f = b * ti.sqrt(b * b + one_m_cs2) / (1.0 + b * b)
    return f * ti.sqrt(cs2) / gamma_ad


@ti.func
def _linear(sl, sr, vn_l, vn_r, gamma_ad, limit):
    """Star state of the two wave curves linearised at their own states (weak waves).

    u_s(x) ≈ u_s + k_s (x − x_s), k_s = :func:`_slope`, makes S(x) = u_L(x) + u_R(x) = 0 linear:

        x* − x_L = (k_R Δx − s0)/(k_L + k_R),   x* − x_R = (−k_L Δx − s0)/(k_L + k_R),

    Δx = x_R − x_L = ln(p_R/p_L), s0 = u_L + u_R, and the contact rapidity is
    y* = ½[(u_R + k_R (x* − x_R)) − (u_L + k_L (x* − x_L))].  s0 = atanh(v^n_R) − atanh(v^n_L) is
    formed as atanh of the relative velocity (v^n_R − v^n_L)/(1 − v^n_L v^n_R), to full relative
    precision: the difference of the two rapidities would carry an absolute error ε|u|, which 1/k
    amplifies in x* for cold gas.  Returns (x* − x_L, x* − x_R, y*, weak), weak = both
    |x* − x_s| < ``limit`` (strict: limit 0 is never weak); the values are 0 otherwise.  The error
    in x* is second order in the strength max|x* − x_s| (the wave curves' curvature).

    No vacuum below strength X/2 (> ½ for every Γ): along a rarefaction curve d ln k/dx < 2/X
    (d ln c_s/dx = 1/(2XH), d ln α/dx = −(H−1)/(XH), |∂ ln F/∂ ln α| < 2; the c_s in F only lowers
    it), so the full rarefaction to p = 0 spans U_s ≥ k_s X/2 in u; a vacuum needs s0 ≥ U_L + U_R,
    and then one of |x* − x_s| ≥ s0/(k_L + k_R) ≥ X/2.
    """
    k_l = _slope(sl, gamma_ad)
    k_r = _slope(sr, gamma_ad)
    dx = sr[_LNP] - sl[_LNP]
    if ti.abs(dx) < 0.1:  # ln(p_R/p_L) to full relative precision
        dx = _log1p((sr[_P] - sl[_P]) / sl[_P])
    # 1 − ab = ½[(1−a)(1+b) + (1+a)(1−b)]: no cancellation for |v^n| → 1 (factors clamped as in
    # _side for |v^n| rounded to 1)
    eps = ti.static(_eps())
    one_m_ab = 0.5 * (ti.max(1.0 - vn_l, 0.5 * eps) * ti.max(1.0 + vn_r, 0.5 * eps)
                      + ti.max(1.0 + vn_l, 0.5 * eps) * ti.max(1.0 - vn_r, 0.5 * eps))
    z = ti.min(ti.max((vn_r - vn_l) / one_m_ab, eps - 1.0), 1.0 - eps)
    s0 = 0.5 * _log1p(2.0 * z / (1.0 - z))  # atanh z
    den = k_l + k_r
    num_l = k_r * dx - s0
    num_r = -k_l * dx - s0
    weak = den > 0.0 and ti.abs(num_l) < limit * den and ti.abs(num_r) < limit * den
    d_l, d_r, y = 0.0, 0.0, 0.0
    if weak:
        d_l = num_l / den
        d_r = num_r / den
        y = 0.5 * ((sr[_U] + k_r * d_r) - (sl[_U] + k_l * d_l))
    return d_l, d_r, y, weak


def make_solve_iter(tol=None, guess="linear"):
    """The root finder :func:`solve_iter` with compile-time options (defaults: the registered solver).

    ``tol`` replaces the Newton tolerance TOL_F64/TOL_F32 on |Δ ln p| / (1 + |ln p|); ``guess`` is
    ``"two_rarefaction"`` (the cold-gas two-rarefaction estimate) or ``"linear"``: pairs whose
    linearised waves (:func:`_linear`) change ln p by less than ``LINEAR_GUESS_MAX`` start from the
    linearised star pressure, evaluated first even below p_min and with no vacuum test (a vacuum
    needs a strength ≥ X/2 > LINEAR_GUESS_MAX), the others from the two-rarefaction estimate.
    """
    if guess not in GUESSES:
        raise ValueError(f"guess={guess!r}: expected one of {', '.join(GUESSES)}")
    if tol is not None and not tol > 0.0:
        raise ValueError(f"tol={tol!r}: expected a positive number")
    tol_option, guess_option = tol, guess

    @ti.func
    def solve_iter(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
        """:func:`solve` without the canonical orientation, also returning the number of evaluations.

        One loop evaluates both wave curves at x_next, in this order: the two-rarefaction estimate
        if it lies above p_min (when the root lies above it, neither p_min nor the vacuum needs a
        test); else x = ln p_min (which side of p_min the root lies); x = −∞ if p* < p_min (vacuum
        test); the two-rarefaction estimate; then Newton steps.  A single call site per side keeps the inlined code small.
        """
        tol = ti.static(_tol(tol_option))
        max_iter = ti.static(MAX_ITER_F64 if _is_f64() else MAX_ITER_F32)
        lnp_max = ti.static(LNP_MAX_F64 if _is_f64() else LNP_MAX_F32)
        eps = ti.static(_eps())
        sl = _side(n_l, p_l, vn_l, vt_l, -1.0, gamma_ad)
        sr = _side(n_r, p_r, vn_r, vt_r, 1.0, gamma_ad)
        # root of S(x) = u_L(x) + u_R(x) = s0 + Δu_L(x) + Δu_R(x), increasing in x = ln p
        s0 = sl[_U] + sr[_U]
        x_min = ti.min(sl[_LNP], sr[_LNP])
        x_max = ti.max(sl[_LNP], sr[_LNP])
        lo = -_FAR
        hi = ti.max(lnp_max, x_max)
        x = x_min  # last evaluated point (not the vacuum probe) and its data
        du_l, d_l, du_r, d_r = 0.0, 0.0, 0.0, 0.0
        x_next = x_min
        first, probe, try_guess, vacuum = True, False, True, False
        guess = x_min
        guess_ok = False
        no_vacuum = False
        if ti.static(guess_option == "linear"):  # weak waves: the linearised star state
            lin_l, lin_r, lin_y, weak = _linear(sl, sr, vn_l, vn_r, gamma_ad, LINEAR_GUESS_MAX)
            if weak:
                guess, guess_ok, no_vacuum = sl[_LNP] + lin_l, True, True
        if not no_vacuum:
            # two-rarefaction estimate with the cold-gas law φ ∝ p^κ, κ = 1/(2X) (cf. Toro's TRRS)
            kappa = eos.isentrope_exponent(gamma_ad)
            big_phi = sl[_PHI] + sr[_PHI] - 0.5 * eos.sound_speed_limit(gamma_ad) * s0
            psi = (sl[_PHI] * fmath.exp(-kappa * (sl[_LNP] - x_min))
                   + sr[_PHI] * fmath.exp(-kappa * (sr[_LNP] - x_min)))
            guess_ok = big_phi > 0.0 and psi > 0.0
            if guess_ok:
                guess = ti.min(x_min + (fmath.log(big_phi) - fmath.log(psi)) / kappa, x_max + MAX_NEWTON_STEP)
        # a guess above p_min is evaluated first and Newton goes on from it: the p_min evaluation is
        # saved (weak waves take 2 evaluations, not 3); should an iterate fall below p_min, the
        # vacuum test S(−∞) ≥ 0 is made before it is evaluated
        vac_checked = False  # set once S(−∞) has been evaluated
        if ti.static(guess_option == "linear"):
            # strength < LINEAR_GUESS_MAX < X/2 rules a vacuum out (_linear): no S(−∞), and the
            # guess goes first even below p_min
            vac_checked = no_vacuum
        pending = 2.0 * _FAR  # a Newton iterate waiting for the vacuum test
        if guess_ok and (guess > x_min + tol * (1.0 + ti.abs(x_min)) or vac_checked) and guess < hi:
            try_guess, first = False, False
            x_next = guess
        step = 1.0  # step doubling while the bracket is open below
        dx = 0.0
        v_star = 0.0
        evals = 0
        for _ in range(max_iter + 3):
            # both wave curves at x_next; a loop, not two calls: one inlined copy of _curve
            a, da, b, db = 0.0, 0.0, 0.0, 0.0
            for side in range(2):
                s = sl
                if side == 1:
                    s = sr
                jump, slope = _curve(x_next, s, gamma_ad)
                if side == 0:
                    a, da = jump, slope
                else:
                    b, db = jump, slope
            evals += 1
            newton = True
            if probe:  # S(−∞) ≥ 0: the vacuum fronts separate
                probe = False
                vac_checked = True
                if s0 + (a + b) >= 0.0:
                    vacuum = True
                    v_star = _odd_tanh(0.5 * ((sr[_U] + b) - (sl[_U] + a)))
                    break
                if pending < _FAR:  # no vacuum: go on to the Newton iterate that asked for the test
                    x_next = pending
                    pending = 2.0 * _FAR
                    newton = False
            else:
                x = x_next
                du_l, d_l, du_r, d_r = a, da, b, db
                if s0 + (du_l + du_r) > 0.0:
                    hi = x
                else:
                    lo = x
                if first:
                    first = False
                    if s0 + (du_l + du_r) > 0.0:  # p* < p_min: two rarefactions, or a vacuum
                        probe = True
                        x_next = -_FAR
                        newton = False
            if newton and try_guess:
                try_guess = False
                if guess_ok and guess > lo and guess < hi and ti.abs(guess - x) > tol * (1.0 + ti.abs(x)):
                    x_next = guess
                    newton = False
            if newton:
                s_x = s0 + (du_l + du_r)
                # S is known to round-off only: stop when it is zero to that precision
                if ti.abs(s_x) <= 8.0 * eps * (ti.abs(sl[_U]) + ti.abs(sr[_U]) + ti.abs(du_l) + ti.abs(du_r)):
                    dx = 0.0
                    break
                dx = MAX_NEWTON_STEP  # a non-positive slope (never seen) forces the fallback
                if d_l + d_r > 0.0:
                    dx = ti.min(ti.max(-s_x / (d_l + d_r), -MAX_NEWTON_STEP), MAX_NEWTON_STEP)
                if ti.abs(dx) <= tol * (1.0 + ti.abs(x)):
                    break
                x_new = x + dx
                if not (x_new > lo and x_new < hi):  # Newton left the bracket
                    if lo > -_FAR:
                        x_new = 0.5 * (lo + hi)
                    else:
                        x_new = hi - step
                        step *= 2.0
                dx = x_new - x
                if ti.abs(dx) <= tol * (1.0 + ti.abs(x)):  # bracket collapsed
                    break
                x_next = x_new
                if x_new < x_min and not vac_checked:  # below p_min (guess-first path): vacuum?
                    probe = True
                    pending = x_new
                    x_next = -_FAR
        p_star = 0.0
        if not vacuum:
            # the last (tiny) step is taken to first order, without another evaluation
            p_star = fmath.exp(x + dx)
            v_star = _odd_tanh(0.5 * ((sr[_U] + (du_r + d_r * dx)) - (sl[_U] + (du_l + d_l * dx))))
        return p_star, v_star, evals

    return solve_iter


solve_iter = make_solve_iter()


@register("exact")
@ti.func
def solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
    """Exact SR Riemann solver (Pons+00): returns (p*, v*) for left = j, right = i.

    v* is the normal velocity of the contact along +e_ij; p* = 0 in a vacuum.  The pair is
    first put in a canonical orientation (the mirrored problem R' = (n_r, p_r, −vn_r, vt_r) as
    left, L' as right, when that orders first), so that solve(j, i) returns exactly (p*, −v*)
    even under fast math, which may reassociate the left/right sums differently.  n and p are
    floored at a tiny positive number, so that p = 0 (cold gas) still gives finite output.
    """
    tiny = ti.static(_tiny())
    n_l, p_l, n_r, p_r = ti.max(n_l, tiny), ti.max(p_l, tiny), ti.max(n_r, tiny), ti.max(p_r, tiny)
    # lexicographic order of (p, n, v^n, v^t) of the left state against the mirrored right state
    mirror = (p_l > p_r) or (p_l == p_r and (n_l > n_r or (n_l == n_r and (
        vn_l > -vn_r or (vn_l == -vn_r and vt_l > vt_r)))))
    self_mirror = p_l == p_r and n_l == n_r and vn_l == -vn_r and vt_l == vt_r  # v* = 0 by symmetry
    a_n, a_p, a_vn, a_vt = n_l, p_l, vn_l, vt_l
    b_n, b_p, b_vn, b_vt = n_r, p_r, vn_r, vt_r
    if mirror:
        a_n, a_p, a_vn, a_vt = n_r, p_r, -vn_r, vt_r
        b_n, b_p, b_vn, b_vt = n_l, p_l, -vn_l, vt_l
    p_star, v_star, _ = solve_iter(a_n, a_p, a_vn, a_vt, b_n, b_p, b_vn, b_vt, gamma_ad)
    if mirror:
        v_star = -v_star
    if self_mirror:
        v_star = 0.0
    return p_star, v_star


@ti.kernel
def solve_iter_batch(n_l: ti.types.ndarray(), p_l: ti.types.ndarray(), vn_l: ti.types.ndarray(),
                     vt_l: ti.types.ndarray(), n_r: ti.types.ndarray(), p_r: ti.types.ndarray(),
                     vn_r: ti.types.ndarray(), vt_r: ti.types.ndarray(), gamma_ad: float,
                     p_star: ti.types.ndarray(), v_star: ti.types.ndarray(),
                     evals: ti.types.ndarray()):
    """Diagnostics: like ``solve_batch(solve, ...)`` plus the wave-curve evaluation count."""
    for i in range(n_l.shape[0]):
        p, v, m = solve_iter(n_l[i], p_l[i], vn_l[i], vt_l[i], n_r[i], p_r[i], vn_r[i], vt_r[i], gamma_ad)
        p_star[i] = p
        v_star[i] = v
        evals[i] = m


def make_solver(tol=None, guess="linear"):
    """A pair solver (registry signature) like :func:`solve`, built on ``make_solve_iter(tol, guess)``.

    The canonical orientation is that of :func:`solve` (:func:`._pair.mirror_symmetric`), so the
    defaults give :func:`solve`'s results; the options are for measuring their cost and accuracy.
    """
    from ._pair import mirror_symmetric  # _pair imports this module

    iterate = make_solve_iter(tol, guess)

    @ti.func
    def core(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
        p_star, v_star, _ = iterate(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad)
        return p_star, v_star

    return mirror_symmetric(core, f"Exact SR Riemann solver, tol={tol}, guess={guess}.")


@ti.kernel
def solve_iter_batch_with(iterate: ti.template(), n_l: ti.types.ndarray(), p_l: ti.types.ndarray(),
                          vn_l: ti.types.ndarray(), vt_l: ti.types.ndarray(), n_r: ti.types.ndarray(),
                          p_r: ti.types.ndarray(), vn_r: ti.types.ndarray(), vt_r: ti.types.ndarray(),
                          gamma_ad: float, p_star: ti.types.ndarray(), v_star: ti.types.ndarray(),
                          evals: ti.types.ndarray()):
    """:func:`solve_iter_batch` for a root finder made by :func:`make_solve_iter`."""
    for i in range(n_l.shape[0]):
        p, v, m = iterate(n_l[i], p_l[i], vn_l[i], vt_l[i], n_r[i], p_r[i], vn_r[i], vt_r[i], gamma_ad)
        p_star[i] = p
        v_star[i] = v
        evals[i] = m
