"""Exact SR Riemann solver: host reference against published tables, Taichi solver against reference.

Tables: docs/method.md §3.3 (Pons, Martí & Müller 2000, Table 1, recomputed)
and §6 (the SRGSPH test problems).  Every tolerance carries its reason.
"""
import math

import numpy as np
import pytest
import taichi as ti

from taichi_srsph import riemann
from taichi_srsph.riemann import batch, exact
from taichi_srsph.riemann import reference as ref

GAMMA = 5.0 / 3.0


def assert_printed(value, printed):
    """``value`` rounds to the printed decimal string: |value − printed| ≤ half a unit in its last digit."""
    mantissa, _, exponent = printed.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    half_unit = 0.5 * 10.0 ** (int(exponent or 0) - decimals)
    assert abs(value - float(printed)) <= half_unit * (1 + 1e-9), (value, printed)


# --- reference solver against tables -------------------------------------------------------------

# docs/method.md §3.3: p_L = 1000, p_R = 0.01, n_L = n_R = 1, vx = 0, Γ = 5/3
PONS_TABLE = """
0    0    18.5971  0.96041  0.0915518  10.4156 0 0
0    0.9  42.8235  0.912604 0.151011   14.6126 0 0.100714
0    0.99 126.57   0.766706 0.289333   23.5549 0 0.286366
0.9  0    0.1886   0.328134 0.00582539 3.44266 0.944512 0
0.9  0.9  0.903733 0.319371 0.014915   4.46466 0.947217 0.77209
0.9  0.99 8.48055  0.291927 0.057155   7.83188 0.953969 0.850185
0.99 0    0.0316057 0.0993684 0.00199461 1.90737 0.995048 0
0.99 0.9  0.0927297 0.0984927 0.0038048 2.90079 0.995132 0.886407
0.99 0.99 0.705741 0.0954   0.0128584  4.2853  0.995408 0.976806
"""


@pytest.mark.parametrize("row", PONS_TABLE.strip().splitlines())
def test_reference_pons_table(row):
    vt_l, vt_r, *printed = row.split()
    st = ref.star_state((1.0, 1000.0, 0.0, float(vt_l)), (1.0, 0.01, 0.0, float(vt_r)), GAMMA)
    got = (st.p_star, st.v_star, st.n_l_star, st.n_r_star, st.vt_l_star, st.vt_r_star)
    for value, text in zip(got, printed):
        assert_printed(value, text)  # to the printed digits (n*_R = 23.6 in the (0, 0.99) row)
    assert (st.wave_l, st.wave_r, st.vacuum) == ("rarefaction", "shock", False)


def test_reference_sod_1a():
    st = ref.star_state((1.0, 1.0, 0.0, 0.0), (0.125, 0.1, 0.0, 0.0), GAMMA)
    for value, text in [(st.p_star, "0.30891"), (st.v_star, "0.43707"), (st.n_l_star, "0.4942"),
                        (st.n_r_star, "0.2412"), (st.xi_r[0], "0.81859"), (st.xi_l[0], "-0.6901")]:
        assert_printed(value, text)  # docs/method.md §6 table, printed digits
    # the rarefaction head moves at −c_sL into gas at rest: c_s² = (Γ−1)(H−1)/H, H = 1 + X p/n
    h = 1.0 + GAMMA / (GAMMA - 1.0)
    assert st.xi_l[0] == pytest.approx(-math.sqrt((GAMMA - 1.0) * (h - 1.0) / h), abs=1e-15)  # round-off


def test_reference_blasts():
    st = ref.star_state((10.0, 40.0 / 3.0, 0.0, 0.0), (1.0, 1e-6, 0.0, 0.0), GAMMA)  # 2a
    for value, text in [(st.p_star, "1.44795"), (st.v_star, "0.71402"), (st.n_l_star, "2.639"),
                        (st.n_r_star, "5.071"), (st.xi_r[0], "0.82840")]:
        assert_printed(value, text)  # docs/method.md §6
    st = ref.star_state((1.0, 1000.0, 0.0, 0.0), (1.0, 0.01, 0.0, 0.0), GAMMA)  # 3
    for value, text in [(st.p_star, "18.60"), (st.v_star, "0.960"), (st.n_l_star, "0.0916"),
                        (st.n_r_star, "10.42"), (st.xi_r[0], "0.987"), (st.xi_l[0], "-0.816"),
                        (st.xi_l[1], "0.668")]:
        assert_printed(value, text)  # docs/method.md §6


# docs/method.md §6, test 4: left (1, 1, v_l, 0) into right (1, 1, 0, 0); two shocks, n* equal on both sides
TEST4_TABLE = [("0.9", "5.437", "0.6268", "2.62"), ("0.99", "19.07", "0.8676", "4.90"),
               ("0.999", "62.7", "0.9562", "8.67"), ("0.9999", "202", "0.98596", "15.2"),
               ("0.99999", "645", "0.99554", "26.8"), ("0.999999", "2050", "0.99859", "47.4"),
               ("0.999999999", "6.5e4", "0.999955", "265")]


@pytest.mark.parametrize("v_l, p_star, v_star, n_star", TEST4_TABLE)
def test_reference_ultrarelativistic_shocks(v_l, p_star, v_star, n_star):
    st = ref.star_state((1.0, 1.0, float(v_l), 0.0), (1.0, 1.0, 0.0, 0.0), GAMMA)
    assert (st.wave_l, st.wave_r) == ("shock", "shock")
    assert_printed(st.p_star, p_star)  # printed digits
    assert_printed(st.v_star, v_star)
    assert_printed(st.n_l_star, n_star)
    # equal by symmetry in the contact frame (same state, equal and opposite inflow); round-off
    assert st.n_r_star == pytest.approx(st.n_l_star, rel=1e-12)


def _conserved(n, p, vx, vt):
    """Lab-frame conserved densities and x-fluxes (D, S_x, S_t, E) of a state."""
    h = 1.0 + GAMMA / (GAMMA - 1.0) * p / n
    lor2 = 1.0 / ((1.0 - vx) * (1.0 + vx) - vt * vt)
    u = np.array([n * math.sqrt(lor2), n * h * lor2 * vx, n * h * lor2 * vt, n * h * lor2 - p])
    f = np.array([u[0] * vx, u[1] * vx + p, u[2] * vx, u[1]])
    return u, f


@pytest.mark.parametrize("state, p_b, side", [
    ((0.125, 0.1, 0.0, 0.0), 0.30891, "right"),  # Sod's shock
    ((1.0, 0.01, 0.0, 0.99), 126.57, "right"),  # Pons row (0, 0.99): shock with v^t
    ((1.0, 1.0, 0.999999, 0.0), 2049.6, "left"),  # test 4, γ = 707
    ((2.0, 3.0, -0.4, 0.6), 40.0, "left"),
])
def test_reference_rankine_hugoniot(state, p_b, side):
    """V_s [U] = [F] across the shock (mass, both momenta, energy)."""
    post = ref.wave_curve(state, GAMMA, p_b, side)
    assert post.kind == "shock"
    u_a, f_a = _conserved(*state)
    u_b, f_b = _conserved(post.n, post.p, post.vx, post.vt)
    v_s = post.xi[0]
    scale = np.abs(f_a) + np.abs(f_b) + np.abs(u_a) + np.abs(u_b)
    assert np.all(np.abs(v_s * (u_b - u_a) - (f_b - f_a)) <= 1e-11 * scale)  # round-off of O(γ²) terms


def test_rarefaction_identity_matches_printed_ode():
    """1 + g = 1/(1 + α²(1 − c_s²)) for the printed g and either sign of ξ (reference docstring)."""
    rng = np.random.default_rng(7)
    for _ in range(2000):
        gam = rng.uniform(1.05, 2.0)
        vx = rng.uniform(-0.999, 0.999)
        vt = rng.uniform(0.0, 0.999) * math.sqrt(1.0 - vx * vx)
        h = 1.0 + 10.0 ** rng.uniform(-8, 8)
        cs = math.sqrt((gam - 1.0) * (h - 1.0) / h)
        alpha = vt / math.sqrt((1.0 - vx) * (1.0 + vx) - vt * vt)  # A/H = γ v^t
        for sign in (-1.0, 1.0):
            xi = ref._char_speed(vx, vt, cs, sign)
            g = vt * vt * (xi * xi - 1.0) / (1.0 - xi * vx) ** 2  # Pons+00, as printed in the spec
            # rel 1e-9: the printed form loses digits in 1 − ξ² and 1 − ξ v^x as |v| → 1
            assert 1.0 + g == pytest.approx(1.0 / (1.0 + alpha**2 * (1.0 - cs * cs)), rel=1e-9)


@pytest.mark.parametrize("vt_a", [0.0, 0.9, 0.99])
def test_reference_rarefaction_against_printed_ode(vt_a):
    """Integrate the spec's dv^x/dp (RK4 in ln p, 4000 steps) and compare with the quadrature."""
    gam, X = GAMMA, GAMMA / (GAMMA - 1.0)
    n_a, p_a, vx_a = 1.0, 1000.0, 0.0
    lor_a = 1.0 / math.sqrt(1.0 - vt_a * vt_a)
    A = (1.0 + X * p_a / n_a) * lor_a * vt_a
    p_b = 0.05

    def rhs(lnp, vx):  # left wave (upper sign): dv^x/dp = −1/(n H γ² c_s √(1+g)), times p
        p = math.exp(lnp)
        n = n_a * (p / p_a) ** (1.0 / gam)
        h = 1.0 + X * p / n
        cs = math.sqrt((gam - 1.0) * (h - 1.0) / h)
        vt = A * math.sqrt((1.0 - vx * vx) / (h * h + A * A))
        lor2 = (1.0 + A * A / (h * h)) / (1.0 - vx * vx)
        xi = ref._char_speed(vx, vt, cs, -1.0)
        g = vt * vt * (xi * xi - 1.0) / (1.0 - xi * vx) ** 2
        return -p / (n * h * lor2 * cs * math.sqrt(1.0 + g))

    steps = 4000
    dx = (math.log(p_b) - math.log(p_a)) / steps
    x, v = math.log(p_a), vx_a
    for _ in range(steps):
        k1 = rhs(x, v)
        k2 = rhs(x + dx / 2, v + dx / 2 * k1)
        k3 = rhs(x + dx / 2, v + dx / 2 * k2)
        k4 = rhs(x + dx, v + dx * k3)
        v += dx / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        x += dx
    got = ref.wave_curve((n_a, p_a, vx_a, vt_a), gam, p_b, "left")
    assert got.vx == pytest.approx(v, abs=1e-12)  # measured 3e-14: RK4 error at 4000 steps is below round-off


# --- sampler ----------------------------------------------------------------------------------------

def test_sample_sod_plateaus_and_fan():
    left, right = (1.0, 1.0, 0.0, 0.0), (0.125, 0.1, 0.0, 0.0)
    st = ref.star_state(left, right, GAMMA)
    xi = np.linspace(-0.99, 0.99, 801)
    n, p, vx, vt = ref.sample(left, right, GAMMA, xi)
    head, tail = st.xi_l
    for mask, expect in [(xi < head, left), (xi > st.xi_r[0], right),
                         ((xi > tail) & (xi < st.v_star), (st.n_l_star, st.p_star, st.v_star, 0.0)),
                         ((xi > st.v_star) & (xi < st.xi_r[0]), (st.n_r_star, st.p_star, st.v_star, 0.0))]:
        assert mask.any()
        for arr, value in zip((n, p, vx, vt), expect):
            assert np.all(arr[mask] == value)  # plateaus are copied, not recomputed
    fan = (xi > head) & (xi < tail)
    assert np.all(np.diff(p[fan]) < 0) and np.all(np.diff(n[fan]) < 0) and np.all(np.diff(vx[fan]) > 0)
    # continuity at the head and the tail of the fan: 1e-9 inside, values differ by O(1) × 1e-9
    edge = ref.sample(left, right, GAMMA, np.array([head + 1e-9, tail - 1e-9]))
    assert edge[1][0] == pytest.approx(left[1], rel=1e-7) and edge[1][1] == pytest.approx(st.p_star, rel=1e-7)
    assert edge[2][1] == pytest.approx(st.v_star, abs=1e-7)


def test_sample_fan_with_tangential_velocity():
    """Pons row (0.9, 0.9): in the left fan the local characteristic speed ξ−(state) equals x/t."""
    left, right = (1.0, 1000.0, 0.0, 0.9), (1.0, 0.01, 0.0, 0.9)
    st = ref.star_state(left, right, GAMMA)
    head, tail = st.xi_l
    xi = np.linspace(head, tail, 41)[1:-1]
    n, p, vx, vt = ref.sample(left, right, GAMMA, xi)
    h = 1.0 + GAMMA / (GAMMA - 1.0) * p / n
    cs = np.sqrt((GAMMA - 1.0) * (h - 1.0) / h)
    assert np.allclose(ref._char_speed(vx, vt, cs, -1.0), xi, rtol=0, atol=1e-12)  # bisection in φ to 2^-64
    assert np.all(np.diff(p) < 0) and np.all(np.diff(vx) > 0)
    ends = ref.sample(left, right, GAMMA, np.array([tail - 1e-10, tail + 1e-10]))
    for arr, value in zip(ends, (st.n_l_star, st.p_star, st.v_star, st.vt_l_star)):
        # continuous at the tail: 1e-10 inside the fan, where the gradients are O(1e3) (deep fan)
        assert arr[0] == pytest.approx(value, rel=1e-6) and arr[1] == value
    # A = H γ v^t is constant across the fan (Pons+00)
    lor = 1.0 / np.sqrt(1.0 - vx**2 - vt**2)
    a_left = (1.0 + 2.5 * 1000.0) / math.sqrt(1.0 - 0.81) * 0.9
    assert np.allclose(h * lor * vt, a_left, rtol=1e-10)  # round-off in γ


@pytest.mark.parametrize("left, right", [((1.0, 1000.0, 0.0, 0.9), (1.0, 0.01, 0.0, 0.9)),
                                         ((1.0, 0.1, -0.9, 0.3), (2.0, 0.1, 0.9, 0.0))])
def test_sample_mirror(left, right):
    """The right-going fan/shock code gives the mirror image of the left-going one."""
    xi = np.linspace(-0.999, 0.999, 301)
    direct = ref.sample(left, right, GAMMA, xi)
    mirrored = ref.sample((right[0], right[1], -right[2], right[3]), (left[0], left[1], -left[2], left[3]),
                          GAMMA, -xi)
    for k, sign in enumerate((1.0, 1.0, -1.0, 1.0)):
        assert np.allclose(direct[k], sign * mirrored[k], rtol=1e-12, atol=1e-14)  # round-off


def test_sample_vacuum():
    left, right = (1.0, 0.1, -0.9, 0.3), (1.0, 0.1, 0.9, 0.3)
    st = ref.star_state(left, right, GAMMA)
    assert st.vacuum and st.p_star == 0.0 and st.v_star == 0.0  # symmetric: fronts at ±ξ_f
    front_l, front_r = st.xi_l[1], st.xi_r[1]
    assert front_l < 0.0 < front_r
    xi = np.linspace(-0.99, 0.99, 199)
    n, p, vx, vt = ref.sample(left, right, GAMMA, xi)
    gap = (xi > front_l) & (xi < front_r)
    assert np.all(n[gap] == 0.0) and np.all(p[gap] == 0.0)
    assert np.all(p[~gap] > 0.0)
    fan = (xi > st.xi_l[0]) & (xi < front_l)
    assert np.all(np.diff(p[fan]) < 0)


# --- Taichi solver ---------------------------------------------------------------------------------

def _random_states(rng, size, with_vt):
    """Physical states: n in [1e-2, 1e2], p in [1e-3, 1e3] (ratios up to 1e6), |v^n| < 0.95."""
    n = 10.0 ** rng.uniform(-2, 2, size)
    p = 10.0 ** rng.uniform(-3, 3, size)
    vn = rng.uniform(-0.95, 0.95, size)
    vt = rng.uniform(0.0, 0.99, size) * np.sqrt(1.0 - vn**2) if with_vt else np.zeros(size)
    return n, p, vn, vt


@pytest.mark.parametrize("with_vt", [False, True])
def test_exact_against_reference(ti_f64, with_vt):
    """Random pairs (both wave kinds on each side, vacua included) against the host solver.

    Measured (3000 pairs each): v^t = 0: |Δp*/p*| ≤ 7.1e-14, |Δv*| ≤ 1.4e-15;  v^t ≠ 0
    (Gauss-Legendre quadrature, 10 nodes per ½ in φ): |Δp*/p*| ≤ 3.6e-13, |Δv*| ≤ 1.9e-15.
    The worst p* are near-vacuum pairs (p* ~ 1e-10 p_min), where p* is ill-conditioned
    (dS/d ln p ∝ c_s* → 0); v* stays at round-off.
    """
    rng = np.random.default_rng(2024 + with_vt)
    size = 3000
    left = _random_states(rng, size, with_vt)
    right = _random_states(rng, size, with_vt)
    p, v = riemann.solve(*left, *right, GAMMA)
    assert p.dtype == np.float64
    stars = [ref.star_state([a[i] for a in left], [a[i] for a in right], GAMMA) for i in range(size)]
    p_ref = np.array([s.p_star for s in stars])
    v_ref = np.array([s.v_star for s in stars])
    vac = np.array([s.vacuum for s in stars])
    kinds = {(s.wave_l, s.wave_r) for s in stars if not s.vacuum}
    assert len(kinds) == 4 and 20 < vac.sum() < size // 5  # the sample exercises every branch
    assert np.all(p[vac] == 0.0) and np.all(p[~vac] > 0.0)
    assert np.max(np.abs(p[~vac] / p_ref[~vac] - 1.0)) < 1e-10  # spec'd 1e-10; measured 3.6e-13
    assert np.max(np.abs(v[~vac] - v_ref[~vac])) < 1e-12  # measured 1.5e-15
    # in a vacuum v* lies between the two fronts (reference takes the same rapidity midpoint)
    assert np.max(np.abs(v[vac] - v_ref[vac])) < 1e-12


@pytest.mark.parametrize("gamma_ad", [4.0 / 3.0, 1.4, 1.9])
def test_exact_other_gamma(ti_f64, gamma_ad):
    """Other adiabatic indices (measured: |Δp*/p*| ≤ 7e-13, |Δv*| ≤ 3e-15 for Γ = 1.1 ... 1.9)."""
    rng = np.random.default_rng(int(100 * gamma_ad))
    left, right = _random_states(rng, 300, True), _random_states(rng, 300, True)
    p, v = riemann.solve(*left, *right, gamma_ad)
    stars = [ref.star_state([a[i] for a in left], [a[i] for a in right], gamma_ad) for i in range(300)]
    vac = np.array([s.vacuum for s in stars])
    assert np.all(p[vac] == 0.0)
    p_ref = np.array([s.p_star for s in stars])[~vac]
    assert np.max(np.abs(p[~vac] / p_ref - 1.0)) < 1e-10  # as for Γ = 5/3
    assert np.max(np.abs(v - np.array([s.v_star for s in stars]))) < 1e-12  # as for Γ = 5/3


@ti.kernel
def _pair_kernel(n: ti.types.ndarray(), p: ti.types.ndarray(), v: ti.types.ndarray(),
                 out: ti.types.ndarray()):
    """How the SPH force loop uses a solver: bound at compile time by name; j = 0 left, i = 1 right."""
    for k in range(1):
        solver = ti.static(riemann.get("exact"))
        p_star, v_star = solver(n[0], p[0], v[0], 0.0, n[1], p[1], v[1], 0.0, GAMMA)
        out[0] = p_star
        out[1] = v_star


def test_exact_inside_a_kernel(ti_f64):
    out = np.zeros(2)
    _pair_kernel(np.array([1.0, 0.125]), np.array([1.0, 0.1]), np.zeros(2), out)
    assert out[0] == pytest.approx(0.30890995524408, rel=1e-12)  # Sod, as through the array API
    assert out[1] == pytest.approx(0.43706504026911, abs=1e-12)  # printed to 14 digits


def test_exact_tables_and_high_precision(ti_f64):
    """Pons table and the γ = 22 360 shock of test 4 through the Taichi function."""
    rows = [r.split() for r in PONS_TABLE.strip().splitlines()]
    vt_l = np.array([float(r[0]) for r in rows])
    vt_r = np.array([float(r[1]) for r in rows])
    p, v = riemann.solve(1.0, 1000.0, 0.0, vt_l, 1.0, 0.01, 0.0, vt_r, GAMMA)
    for i, r in enumerate(rows):
        assert_printed(p[i], r[2])
        assert_printed(v[i], r[3])
    # 60-digit decimal arithmetic on the Pons+00 shock formulas (bisection) gives
    # p* = 65147.90834447751244, v* = 0.99995527964104884 for v_l = 0.999999999 (as a double)
    p, v = riemann.solve(1.0, 1.0, 0.999999999, 0.0, 1.0, 1.0, 0.0, 0.0, GAMMA)
    assert float(p) == pytest.approx(65147.90834447751244, rel=1e-14)  # the shock jump has no cancellation
    assert float(v) == pytest.approx(0.99995527964104884, abs=1e-15)  # a few ulp of v near 1


def _extreme_states(rng, size):
    """Pressure ratios to 1e10, density ratios to 1e6, |v| to 1 − 5e-11, v^t = 0.999, p to 1e-12."""
    lp = rng.uniform(-12.0, 0.0, size)
    p_l = 10.0 ** lp
    p_r = 10.0 ** np.clip(lp + rng.uniform(-10.0, 10.0, size), -12.0, None)
    ln = rng.uniform(-3.0, 3.0, size)
    n_l, n_r = 10.0**ln, 10.0 ** (ln + rng.uniform(-6.0, 6.0, size))
    mags = np.array([0.0, 0.5, 0.999, 1.0 - 1e-6, 1.0 - 5e-11])

    def velocity():
        m = rng.choice(mags, size)
        angle = np.where(rng.random(size) < 0.5, rng.choice([0.0, 0.5 * np.pi, np.pi], size),
                         rng.uniform(0.0, np.pi, size))
        vn, vt = m * np.cos(angle), m * np.abs(np.sin(angle))
        tangential = rng.random(size) < 0.2  # v^t = 0.999 with a small normal component
        vt = np.where(tangential, 0.999, vt)
        vn = np.where(tangential, rng.uniform(-0.04, 0.04, size), vn)
        return vn, vt

    vn_l, vt_l = velocity()
    vn_r, vt_r = velocity()
    return n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r


def _check_extremes(size):
    states = _extreme_states(np.random.default_rng(11), size)
    assert np.all(states[2] ** 2 + states[3] ** 2 < 1.0) and np.all(states[6] ** 2 + states[7] ** 2 < 1.0)
    p, v = riemann.solve(*states, GAMMA)
    assert np.all(np.isfinite(p)) and np.all(np.isfinite(v))
    assert np.all(p >= 0.0) and np.all(np.abs(v) <= 1.0)
    return p, v


def test_exact_extremes_f64(ti_f64):
    p, _ = _check_extremes(40000)
    assert 0 < np.sum(p == 0.0) < p.size  # the sample contains vacua


def test_exact_extremes_f32(ti_f32):
    p, _ = _check_extremes(40000)
    assert p.dtype == np.float32


@pytest.mark.parametrize("fixture", ["ti_f64", "ti_f32"])
def test_exact_vacuum(fixture, request):
    request.getfixturevalue(fixture)
    # receding cold gas, with and without v^t, and an extreme one-sided expansion
    cases = [((1.0, 0.1, -0.9, 0.0), (1.0, 0.1, 0.9, 0.0)), ((1.0, 0.1, -0.9, 0.3), (1.0, 0.1, 0.9, 0.3)),
             ((1.0, 1e-12, -0.5, 0.0), (1e6, 1e-12, 0.5, 0.0)),
             ((1.0, 1.0, -0.9999, 0.0), (1.0, 1.0, 0.9999, 0.0)),
             ((1.0, 1.0, -0.999999, 5e-4), (10.0, 1.0, 0.999999, 0.0))]
    for left, right in cases:
        st = ref.star_state(left, right, GAMMA)
        assert st.vacuum
        p, v = riemann.solve(*left, *right, GAMMA)
        assert float(p) == 0.0
        assert st.xi_l[1] < float(v) < st.xi_r[1]  # between the vacuum fronts


@pytest.mark.parametrize("fixture", ["ti_f64", "ti_f32"])
def test_exact_zero_pressure(fixture, request):
    """p = 0 (cold gas, floored inside solve) gives the cold limit of p → 0, not NaN."""
    request.getfixturevalue(fixture)
    p0, v0 = riemann.solve([1.0, 1.0], [0.0, 0.0], [0.5, 0.0], 0.0, 1.0, 1.0, [-0.5, 0.0], 0.0, GAMMA)
    p1, v1 = riemann.solve([1.0, 1.0], [1e-20, 1e-20], [0.5, 0.0], 0.0, 1.0, 1.0, [-0.5, 0.0], 0.0, GAMMA)
    assert np.all(np.isfinite(p0)) and np.all(np.isfinite(v0)) and np.all(p0 > 0.0)
    assert np.allclose(p0, p1, rtol=1e-5) and np.allclose(v0, v1, atol=1e-5)  # p_a = 1e-20 is cold already


def test_exact_f32_sod_like(ti_f32):
    """Moderate jumps in single precision (fast math on): measured |Δp*/p*| ≤ 7e-6, |Δv*| ≤ 2.3e-7."""
    rng = np.random.default_rng(5)
    size = 400
    left = [10.0 ** rng.uniform(-1, 1, size), 10.0 ** rng.uniform(-1, 1, size),
            rng.uniform(-0.5, 0.5, size), rng.uniform(0.0, 0.6, size)]
    right = [10.0 ** rng.uniform(-1, 1, size), 10.0 ** rng.uniform(-1, 1, size),
             rng.uniform(-0.5, 0.5, size), rng.uniform(0.0, 0.6, size)]
    left[3][: size // 2] = 0.0
    right[3][: size // 2] = 0.0
    # compare on the f32-rounded inputs so only the solver's own error is measured
    left = [a.astype(np.float32).astype(np.float64) for a in left]
    right = [a.astype(np.float32).astype(np.float64) for a in right]
    p, v = riemann.solve(*left, *right, GAMMA)
    assert p.dtype == np.float32 and np.all(np.isfinite(p)) and np.all(np.isfinite(v))
    stars = [ref.star_state([a[i] for a in left], [a[i] for a in right], GAMMA) for i in range(size)]
    p_ref = np.array([s.p_star for s in stars])
    v_ref = np.array([s.v_star for s in stars])
    # f32 round-off (1.2e-7) in u, amplified by 1/(dS/d ln p) ~ 10 on p*; the Newton stop at 1e-6 in ln p
    assert np.max(np.abs(p / p_ref - 1.0)) < 3e-5
    assert np.max(np.abs(v - v_ref)) < 2e-6  # f32 round-off of O(1) rapidities, ×10 margin
    p, v = riemann.solve(1.0, 1.0, 0.0, 0.0, 0.125, 0.1, 0.0, 0.0, GAMMA)
    assert float(p) == pytest.approx(0.30891, abs=5e-6)  # Sod, to the printed digits
    assert float(v) == pytest.approx(0.43707, abs=5e-6)


@pytest.mark.parametrize("fixture", ["ti_f64", "ti_f32"])
def test_exact_mirror_antisymmetry(fixture, request):
    """solve(R mirrored, L mirrored) = (p*, −v*) bit for bit (SPH pair forces stay antisymmetric)."""
    request.getfixturevalue(fixture)
    rng = np.random.default_rng(3)
    size = 20000
    left, right = list(_random_states(rng, size, True)), list(_random_states(rng, size, True))
    left[3][::2] = 0.0
    right[3][::3] = 0.0
    ext = _extreme_states(rng, size)
    left = [np.concatenate([a, b]) for a, b in zip(left, ext[:4])]
    right = [np.concatenate([a, b]) for a, b in zip(right, ext[4:])]
    p, v = riemann.solve(*left, *right, GAMMA)
    p_m, v_m = riemann.solve(right[0], right[1], -right[2], right[3],
                             left[0], left[1], -left[2], left[3], GAMMA)
    assert np.array_equal(p, p_m) and np.array_equal(v, -v_m)  # exact, not approximate
    # a pair that is its own mirror has v* = 0 exactly
    _, v0 = riemann.solve(2.0, 3.0, 0.4, 0.1, 2.0, 3.0, -0.4, 0.1, GAMMA)
    assert float(v0) == 0.0


# --- registry and array API ------------------------------------------------------------------------

def test_registry():
    assert riemann.get("exact") is exact.solve
    assert "exact" in riemann.SOLVERS
    with pytest.raises(KeyError, match="allowed: .*exact"):
        riemann.get("no-such-solver")


def test_array_api_broadcasts(ti_f64):
    p, v = riemann.solve(1.0, 1.0, 0.0, 0.0, np.full((2, 3), 0.125), 0.1, 0.0, 0.0, GAMMA)
    assert p.shape == v.shape == (2, 3)
    assert np.all(p == p[0, 0]) and p[0, 0] == pytest.approx(0.30890995524408, rel=1e-12)  # Sod
    p, v = riemann.solve([], [], [], [], [], [], [], [], GAMMA)
    assert p.shape == (0,)


@pytest.mark.parametrize("solver", sorted(riemann.SOLVERS))
def test_array_api_takes_either_sign_of_vt(ti_f64, solver):
    """p* and v* depend on v^t only through γ and A = Hγ|v^t| (Pons+00): ``solve`` takes |v^t|, so a
    negative v^t gives the answer of its magnitude, for every registered solver."""
    rng = np.random.default_rng(17)
    left, right = _random_states(rng, 3000, True), _random_states(rng, 3000, True)
    p, v = riemann.solve(*left, *right, GAMMA, solver=solver)
    flip_l, flip_r = rng.random(3000) < 0.5, rng.random(3000) < 0.5
    vt_l, vt_r = np.where(flip_l, -left[3], left[3]), np.where(flip_r, -right[3], right[3])
    p_s, v_s = riemann.solve(*left[:3], vt_l, *right[:3], vt_r, GAMMA, solver=solver)
    assert np.array_equal(p, p_s) and np.array_equal(v, v_s)
    if solver == "exact":  # Pons+00 Table 1, v^t_L = v^t_R = 0.9, with the left one given as −0.9
        p9, v9 = riemann.solve(1.0, 1000.0, 0.0, -0.9, 1.0, 0.01, 0.0, 0.9, GAMMA)
        assert_printed(float(p9), "0.903733")
        assert_printed(float(v9), "0.319371")


def test_root_finder_options(ti_f64):
    """make_solver's defaults are solve (linear guess, tol 1e-8); the previous defaults (the
    two-rarefaction start, tol 1e-12) agree with it to the solver's accuracy and need more
    evaluations on weak pairs, and both find the same vacua (the linear guess skips the vacuum test
    only below strength ½ < X/2)."""
    rng = np.random.default_rng(21)
    n, p, vn, vt = _random_states(rng, 4000, True)
    jump = lambda: np.exp(0.02 * rng.standard_normal(4000))  # noqa: E731
    weak = (n, p, vn, vt, n * jump(), p * jump(), np.clip(vn + 0.01 * rng.standard_normal(4000), -0.95, 0.95),
            vt * 0.99)
    strong = _random_states(rng, 4000, True) + _random_states(rng, 4000, True)
    states = [np.ascontiguousarray(np.concatenate([a, b])) for a, b in zip(weak, strong)]
    size = len(states[0])
    out = {}
    for key, (tol, guess) in {"default": (None, "linear"), "two_rarefaction": (1e-12, "two_rarefaction"),
                              "tight": (1e-12, "linear")}.items():
        p_s, v_s, evals = np.zeros(size), np.zeros(size), np.zeros(size, dtype=np.int32)
        exact.solve_iter_batch_with(exact.make_solve_iter(tol, guess), *states, GAMMA, p_s, v_s, evals)
        out[key] = p_s, v_s, evals
    p_ref, v_ref = riemann.solve(*states, GAMMA)
    p_d, v_d = np.zeros(size), np.zeros(size)
    batch.solve_batch(exact.make_solver(), *states, GAMMA, p_d, v_d)
    assert np.array_equal(p_d, p_ref) and np.array_equal(v_d, v_ref)
    p_i, v_i, evals = np.zeros(size), np.zeros(size), np.zeros(size, dtype=np.int32)
    exact.solve_iter_batch(*states, GAMMA, p_i, v_i, evals)
    assert np.array_equal(evals, out["default"][2]) and np.array_equal(p_i, out["default"][0])
    vac = p_ref == 0.0
    assert vac.any()
    for key in ("two_rarefaction", "tight"):
        p_s, v_s, evals = out[key]
        assert np.array_equal(p_s == 0.0, vac)
        # another path to the same root, within the 1.3e-12 that tol 1e-12 and the two-rarefaction start
        # gave against the host reference
        assert np.max(np.abs(p_s[~vac] / p_ref[~vac] - 1.0)) < 1.3e-12 and np.max(np.abs(v_s - v_ref)) < 3e-15
    # fewer evaluations than the two-rarefaction start, most of all on the weak half
    assert out["default"][2][:4000].mean() < out["two_rarefaction"][2][:4000].mean() - 0.8
    assert out["default"][2].mean() < out["two_rarefaction"][2].mean()


def test_iteration_count(ti_f64):
    """Diagnostic kernel: the Newton iteration needs few wave-curve evaluations."""
    rng = np.random.default_rng(9)
    pairs = _random_states(rng, 2000, True) + _random_states(rng, 2000, True)
    states = [np.ascontiguousarray(a) for a in pairs]
    p = np.zeros(2000)
    v = np.zeros(2000)
    evals = np.zeros(2000, dtype=np.int32)
    exact.solve_iter_batch(*states, GAMMA, p, v, evals)
    assert evals.mean() < 8 and evals.max() <= 20  # measured: mean 5.7, max 13
