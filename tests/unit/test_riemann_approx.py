"""Approximate pair solvers ("hllc", "hlle", "exact_novt") against the exact solver.

Published rows (Pons+00 table, KIS25 tests 1, 2, 4: docs/method.md §3.3, §6), the textbook lab-frame
formulas, the weak-wave limit, extreme pairs in f64 and f32, mirror antisymmetry, and one short SPH
Sod run each.  Every bound is a measured number with its reason; f64 tests come first so that Taichi
is initialised twice only.
"""
import numpy as np
import pytest

from taichi_srsph import riemann

GAMMA = 5.0 / 3.0
X = GAMMA / (GAMMA - 1.0)
APPROX = ("exact_novt", "hllc", "hlle")


# --- published rows -------------------------------------------------------------------------------

def _rows():
    rows = {}
    for a in (0.0, 0.9, 0.99):  # Pons+00 Table 1 (docs/method.md §3.3)
        for b in (0.0, 0.9, 0.99):
            rows[f"pons_{a}_{b}"] = ((1.0, 1000.0, 0.0, a), (1.0, 0.01, 0.0, b))
    rows["sod"] = ((1.0, 1.0, 0.0, 0.0), (0.125, 0.1, 0.0, 0.0))  # KIS25 test 1
    rows["blast"] = ((10.0, 40.0 / 3.0, 0.0, 0.0), (1.0, 1e-6, 0.0, 0.0))  # KIS25 test 2
    for v in ("0.9", "0.99", "0.999", "0.9999", "0.99999", "0.999999", "0.999999999"):  # test 4
        rows[f"test4_{v}"] = ((1.0, 1.0, float(v), 0.0), (1.0, 1.0, 0.0, 0.0))
    return rows


ROWS = _rows()

# Measured |p/p_exact − 1| and |v/v_exact − 1| (f64).  What they show:
# * exact_novt equals exact bit for bit where v^t = 0 and ignores v^t otherwise (Pons rows: p* off
#   by up to ×590, v* by ×10: A = Hγv^t dominates the rarefaction);
# * hllc: 20-90 % low/high p* for large jumps; the Davis speeds cannot reach contacts faster than
#   max(λ+) (strong blast: λ_R = 0.82 < v* = 0.96); with v^t = 0.9/0.99 on the rarefaction side
#   p* is 40-46 % low and v* 47-59 % low; test 4 is symmetric in the contact frame, so v* = tanh of
#   the mean rapidity in both solvers (round-off), while p* is 20-24 % high;
# * hlle: the HLL state averages the whole fan, p* off by up to ×9500 in the Pons rows and
#   → p_L, p_R-like values in test 4 (the ultra-relativistic left matter dominates the average).
MEASURED = """
row                 exact_novt_p exact_novt_v  hllc_p  hllc_v  hlle_p   hlle_v
pons_0.0_0.0        0        0        0.891   0.153   12.5     0.363
pons_0.0_0.9        0.566    0.0524   0.761   0.121   4.90     0.333
pons_0.0_0.99       0.853    0.253    0.418   0.0600  1.19     0.242
pons_0.9_0.0        97.6     1.93     0.460   0.522   1520     0.544
pons_0.9_0.9        19.6     2.01     0.455   0.509   314      0.531
pons_0.9_0.99       1.19     2.29     0.458   0.466   32.6     0.489
pons_0.99_0.0       587      8.67     0.421   0.587   9490     0.589
pons_0.99_0.9       200      8.75     0.422   0.584   3220     0.586
pons_0.99_0.99      25.4     9.07     0.396   0.570   422      0.572
sod                 0        0        0.214   0.0849  0.354    0.174
blast               0        0        0.517   0.195   1.88     0.337
test4_0.9           0        0        0.211   0       0.335    0.134
test4_0.99          0        0        0.239   0       0.695    0.0979
test4_0.999         0        0        0.231   0       0.897    0.0402
test4_0.9999        0        0        0.220   0       0.967    0.0137
test4_0.99999       0        0        0.212   0       0.990    0.00443
test4_0.999999      0        0        0.207   0       0.997    0.00141
test4_0.999999999   0        0        0.201   0       1.00     4.47e-05
"""


def _measured():
    lines = MEASURED.strip().splitlines()
    cols = lines[0].split()[1:]
    return {ln.split()[0]: dict(zip(cols, map(float, ln.split()[1:]))) for ln in lines[1:]}


def test_published_rows(ti_f64):
    """Each error lies within a factor 1.2 of the measured one (3 printed digits), both ways: an
    approximate solver is pinned to its measured quality, good or poor."""
    table = _measured()
    assert set(table) == set(ROWS)
    left = np.array([ROWS[k][0] for k in table]).T
    right = np.array([ROWS[k][1] for k in table]).T
    p_ex, v_ex = riemann.solve(*left, *right, GAMMA, solver="exact")
    for solver in APPROX:
        p, v = riemann.solve(*left, *right, GAMMA, solver=solver)
        for i, row in enumerate(table):
            for name, got in (("p", abs(p[i] / p_ex[i] - 1.0)), ("v", abs(v[i] / v_ex[i] - 1.0))):
                m = table[row][f"{solver}_{name}"]
                if m == 0.0 and solver == "exact_novt":  # v^t = 0: the exact solver's own code path
                    assert got == 0.0, (solver, row, name, got)
                elif m == 0.0:  # hllc v* of test 4: both are tanh of the mean rapidity
                    assert got <= 4e-16, (solver, row, name, got)  # a few ulp
                else:
                    assert m / 1.2 <= got <= 1.2 * m, (solver, row, name, got, m)


# --- textbook formulas -----------------------------------------------------------------------------

def _lab(n, p, vn, vt):
    """Lab-frame (D, m_n, m_t, E) and their normal fluxes, fast speeds λ−, λ+ (MB05, MB06)."""
    g2 = 1.0 / (1.0 - vn**2 - vt**2)
    h = 1.0 + X * p / n
    u = np.array([n * np.sqrt(g2), n * h * g2 * vn, n * h * g2 * vt, n * h * g2 - p])
    f = np.array([u[0] * vn, u[1] * vn + p, u[2] * vn, u[1]])
    cs2 = GAMMA * p / (n * h)
    v2 = vn**2 + vt**2
    root = np.sqrt(cs2 * (1.0 - v2) * (1.0 - v2 * cs2 - vn**2 * (1.0 - cs2)))
    return u, f, (vn * (1.0 - cs2) - root) / (1.0 - v2 * cs2), (vn * (1.0 - cs2) + root) / (1.0 - v2 * cs2)


def _hll(left, right):
    ul, fl, ml, pl_ = _lab(*left)
    ur, fr, mr, pr_ = _lab(*right)
    lo, hi = np.minimum(ml, mr), np.maximum(pl_, pr_)
    u = (hi * ur - lo * ul + fl - fr) / (hi - lo)
    f = (hi * fl - lo * fr + hi * lo * (ur - ul)) / (hi - lo)
    return u, f


def _textbook_hllc(left, right):
    """MB05 as printed: λ* = root of F_E λ² − (E + F_m) λ + m = 0 with |λ| < 1, p* = F_m − λ* F_E."""
    u, f = _hll(left, right)
    a, b, c = f[3], u[3] + f[1], u[1]
    lam = (b - np.sqrt(b * b - 4.0 * a * c)) / (2.0 * a)
    return f[1] - lam * f[3], lam


def _textbook_hlle(left, right):
    """Pressure and v^n of U_hll by bisection on the recovery equation (h = H − 1)."""
    u, _ = _hll(left, right)
    s2 = (u[1] ** 2 + u[2] ** 2) / u[0] ** 2
    e = u[3] / u[0]
    d = e * e - 1.0 - s2
    lo, hi = np.zeros_like(d), GAMMA * d  # Q(0) = −d < 0, Q(Γd) > 0
    for _ in range(200):
        h = 0.5 * (lo + hi)
        big_h = 1.0 + h
        q = h / GAMMA * (2.0 + (2.0 - GAMMA) * h) + (big_h * h) ** 2 / (X * X * (big_h**2 + s2)) - d
        lo, hi = np.where(q > 0, lo, h), np.where(q > 0, h, hi)
    w = np.sqrt(big_h**2 + s2)
    return u[0] * big_h / w * h / X, u[1] / u[0] / w


def _moderate_pairs(seed, vmax, f32=False):
    rng = np.random.default_rng(seed)
    size = 2000
    states = []
    for _ in range(2):
        vn = rng.uniform(-vmax, vmax, size)
        s = [10.0 ** rng.uniform(-1, 1, size), 10.0 ** rng.uniform(-1, 1, size), vn,
             rng.uniform(0.0, 0.6, size) * np.sqrt(1.0 - vn**2)]
        states.append([a.astype(np.float32).astype(np.float64) for a in s] if f32 else s)
    return states


def _compare_textbook(states, tol):
    """hllc and hlle against the printed formulas (f64 NumPy); ``tol`` per solver:
    (|Δp/p|, |Δp|/max(p_L, p_R), |Δv|).  Receding pairs where the printed HLLC p* turns negative
    (7 % of the sample) must give p* = 0."""
    scale = np.maximum(states[0][1], states[1][1])
    for solver, textbook in (("hllc", _textbook_hllc), ("hlle", _textbook_hlle)):
        p, v = riemann.solve(*states[0], *states[1], GAMMA, solver=solver)
        p_ref, v_ref = textbook(states[0], states[1])
        pos = p_ref > 0.0
        if solver == "hllc":
            assert 50 < np.sum(~pos) < 300 and np.all(p[~pos] == 0.0)
        else:
            assert np.all(pos)
        rel, ab, dv = tol[solver]
        assert np.max(np.abs(p[pos] / p_ref[pos] - 1.0)) < rel, solver
        assert np.max(np.abs(p - np.maximum(p_ref, 0.0)) / scale) < ab, solver
        assert np.max(np.abs(v - v_ref)) < dv, solver


def test_against_textbook_formulas(ti_f64):
    """The rapidity form of hllc and the cancellation-free sums of hlle are algebraically the
    printed lab-frame formulas.  Measured: hllc |Δp/p| ≤ 2.1e-13 (at p* ≪ p_L, p_R, where the
    printed form cancels), |Δp|/p_max ≤ 3.6e-14, |Δv| ≤ 2.2e-13; hlle 1.9e-14, 1.4e-15; bounds
    are ~5× those round-off levels."""
    _compare_textbook(_moderate_pairs(17, 0.7), {"hllc": (1e-12, 2e-13, 1e-12), "hlle": (1e-13, 1e-13, 1e-14)})


# --- weak waves ------------------------------------------------------------------------------------

def _weak_pairs(base, jumps):
    """Left = base, right = base with a jump of size ε in every variable (both wave families)."""
    n, p, vn, vt = base
    left = [np.full(len(jumps), x) for x in base]
    right = [n * (1.0 + 0.3 * jumps), p * (1.0 + jumps), vn - 0.2 * jumps * (1.0 - vn**2),
             vt + 0.1 * jumps * (1.0 - vt**2) if vt > 0.0 else np.zeros(len(jumps))]
    return left, right


@pytest.mark.parametrize("base", [(1.0, 1.0, 0.3, 0.4), (2.0, 0.01, -0.8, 0.5), (1.0, 1.0, 0.3, 0.0),
                                  (0.5, 30.0, 0.95, 0.0)])
def test_weak_wave_limit(ti_f64, base):
    """Halving the jump ε = 4e-3 ... 1e-3 cuts the error by 4 (hllc, hlle: measured orders
    1.99-2.05 in p* and v*).  exact_novt is exact for v^t = 0 and first order otherwise (measured
    0.99-1.00): neglecting v^t changes the wave impedances, so p* − p is wrong at O(ε)."""
    jumps = np.array([4e-3, 2e-3, 1e-3])
    left, right = _weak_pairs(base, jumps)
    p_ex, v_ex = riemann.solve(*left, *right, GAMMA, solver="exact")
    for solver in APPROX:
        p, v = riemann.solve(*left, *right, GAMMA, solver=solver)
        err_p, err_v = np.abs(p / p_ex - 1.0), np.abs(v - v_ex)
        if solver == "exact_novt" and base[3] == 0.0:
            assert np.all(err_p == 0.0) and np.all(err_v == 0.0)
            continue
        for err in (err_p, err_v):
            order = np.log2(err[:-1] / err[1:])
            expect = 1.0 if solver == "exact_novt" else 2.0
            assert np.all(np.abs(order - expect) < 0.1), (solver, base, order)  # measured within 0.045
        # and small at ε = 1e-3: measured ≤ 1.5e-3 in p* (exact_novt), ≤ 8.5e-6 (hllc, hlle)
        assert max(err_p[-1], err_v[-1]) < (2e-3 if solver == "exact_novt" else 1e-5), (solver, base)


# --- extremes and symmetry ------------------------------------------------------------------------

def _extreme_states(rng, size):
    """Pressure ratios to 1e10, density ratios to 1e6, |v| to 1 − 5e-11, v^t = 0.999 both sides,
    p to 1e-12, and strongly receding (vacuum-forming) pairs (as in tests/unit/test_riemann.py)."""
    lp = rng.uniform(-12.0, 0.0, size)
    p_l = 10.0**lp
    p_r = 10.0 ** np.clip(lp + rng.uniform(-10.0, 10.0, size), -12.0, None)
    ln = rng.uniform(-3.0, 3.0, size)
    n_l, n_r = 10.0**ln, 10.0 ** (ln + rng.uniform(-6.0, 6.0, size))
    mags = np.array([0.0, 0.5, 0.999, 1.0 - 1e-6, 1.0 - 1e-10])

    def velocity(sign):
        m = rng.choice(mags, size)
        angle = np.where(rng.random(size) < 0.5, rng.choice([0.0, 0.5 * np.pi, np.pi], size),
                         rng.uniform(0.0, np.pi, size))
        vn, vt = m * np.cos(angle), m * np.abs(np.sin(angle))
        tangential = rng.random(size) < 0.2  # v^t = 0.999 with a small normal component
        vt = np.where(tangential, 0.999, vt)
        vn = np.where(tangential, rng.uniform(-0.04, 0.04, size), vn)
        receding = rng.random(size) < 0.15  # |v^n| → 1 away from the other side
        vn = np.where(receding, sign * rng.choice([0.9, 0.999999, 1.0 - 1e-10], size), vn)
        vt = np.where(receding, 0.0, vt)
        return vn, vt

    vn_l, vt_l = velocity(-1.0)
    vn_r, vt_r = velocity(1.0)
    return n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r


def _check_extremes_and_mirror(size):
    states = _extreme_states(np.random.default_rng(23), size)
    assert np.all(states[2] ** 2 + states[3] ** 2 < 1.0) and np.all(states[6] ** 2 + states[7] ** 2 < 1.0)
    mirrored = (states[4], states[5], -states[6], states[7], states[0], states[1], -states[2], states[3])
    for solver in APPROX:
        p, v = riemann.solve(*states, GAMMA, solver=solver)
        assert np.all(np.isfinite(p)) and np.all(np.isfinite(v)), solver
        assert np.all(p >= 0.0) and np.all(np.abs(v) < 1.0), solver
        p_m, v_m = riemann.solve(*mirrored, GAMMA, solver=solver)
        assert np.array_equal(p, p_m) and np.array_equal(v, -v_m), solver  # bit for bit
        _, v0 = riemann.solve(2.0, 3.0, 0.4, 0.1, 2.0, 3.0, -0.4, 0.1, GAMMA, solver=solver)
        assert float(v0) == 0.0  # a pair that is its own mirror
        if solver == "hllc":
            # receding pairs get p* = 0 (no vacuum detection in HLLC, the formula turns negative)
            assert np.any(p == 0.0)


def test_extremes_and_mirror_f64(ti_f64):
    _check_extremes_and_mirror(100_000)


def _novt_equals_exact():
    """exact_novt is the exact solver's own v^t = 0 path: identical output for v^t = 0 input."""
    states = _extreme_states(np.random.default_rng(31), 20_000)
    states = (*states[:3], np.zeros_like(states[3]), *states[4:7], np.zeros_like(states[7]))
    p, v = riemann.solve(*states, GAMMA, solver="exact")
    p_n, v_n = riemann.solve(*states, GAMMA, solver="exact_novt")
    assert np.array_equal(p, p_n)
    keep = np.abs(v) < 1.0  # exact may round |v*| to 1 in f32; exact_novt caps it below 1
    assert np.array_equal(v[keep], v_n[keep]) and np.all(np.abs(v_n) < 1.0)


def test_novt_equals_exact_f64(ti_f64):
    _novt_equals_exact()


# --- SPH ------------------------------------------------------------------------------------------

# sod at 200 | 25 (frames = 2): L1 of n, p, v_x of each solver over the exact solver's run.
# Measured hllc 0.9960 / 0.9981 / 1.0022, hlle 1.0133 / 1.0136 / 1.0086, exact_novt identical
# (v^t = 0): the pair solver matters little once the jump is spread over a few particles.
SPH_L1_RATIO = {"hllc": (0.9960, 0.9981, 1.0022), "hlle": (1.0133, 1.0136, 1.0086)}


def _sod(solver):
    from taichi_srsph import runner

    return runner.run_scene("sod", {"n_left": 200, "riemann": solver, "frames": 2})


@pytest.mark.slow
def test_sph_sod_each_solver():
    ref = _sod("exact")
    l1_ref = ref.summary["diagnostics"]["l1"]
    for solver in APPROX:
        r = _sod(solver)
        assert r.summary["status"] == "completed"
        assert r.summary["parameters"]["riemann"] == solver
        l1 = r.summary["diagnostics"]["l1"]
        if solver == "exact_novt":
            assert all(np.array_equal(r.state[k], ref.state[k]) for k in ("x", "n", "p", "vel"))
            continue
        for k, measured in zip(("n", "p", "vx"), SPH_L1_RATIO[solver]):
            ratio = l1[k] / l1_ref[k]
            # within 1 % of the measured ratio (the runs are deterministic; 1 % allows other
            # compilers' rounding), and never more than 2 % worse than the exact solver
            assert abs(ratio / measured - 1.0) <= 0.01 and ratio <= 1.02, (solver, k, ratio)
        for side in ("left", "right"):
            # measured p plateau errors 0.12 % / 1.12 % (hllc), 0.22 % / 1.05 % (hlle) against the
            # exact solver's 0.16 % / 1.06 % (the 200 | 25 resolution error): 1.2 × the largest
            assert r.summary["diagnostics"]["plateaus"][side]["p_relerr"] <= 0.0135, (solver, side)


# --- f32 last -------------------------------------------------------------------------------------

def test_extremes_and_mirror_f32(ti_f32):
    _check_extremes_and_mirror(100_000)


def test_novt_equals_exact_f32(ti_f32):
    _novt_equals_exact()


def test_f32_moderate_pairs(ti_f32):
    """Single precision (fast math) on f32-rounded inputs against the f64 printed formulas: f32
    round-off (6e-8) amplified by the conditioning of p*.  Measured: hllc |Δp/p| ≤ 1.4e-5 (the
    largest where p* ≪ p_max: a difference of two O(p_max) terms), |Δp|/p_max ≤ 2.1e-6,
    |Δv| ≤ 2.8e-7; hlle 1.9e-6, 1.5e-6, 3.5e-7; bounds ~3× measured."""
    _compare_textbook(_moderate_pairs(29, 0.5, f32=True), {"hllc": (5e-5, 6e-6, 1e-6), "hlle": (6e-6, 5e-6, 1e-6)})


def test_registry_names():
    for name in APPROX:
        assert name in riemann.SOLVERS
        assert riemann.get(name).__doc__
