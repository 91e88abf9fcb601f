"""The adaptive pair solver ("adaptive"): linearised waves for weak pairs, the exact solver otherwise.

Registry and numerics binding, the documented error law on weak pairs (docs/adaptive_solver.md),
bitwise identity with "exact" on strong pairs and at threshold 0, mirror antisymmetry bit for bit,
extreme pairs.  f64 tests first, f32 last (Taichi initialised twice only).
"""
import numpy as np
import pytest
from test_riemann_approx import _extreme_states

from taichi_srsph import riemann
from taichi_srsph.config import ConfigError, numerics_from
from taichi_srsph.riemann import adaptive, batch, exact

GAMMA = 5.0 / 3.0

# docs/adaptive_solver.md: |Δ ln p*| ≤ C_P s², |Δy*| ≤ C_Y k̄ s² for strengths s ≤ 0.03, with the
# constants measured by tools/adaptive_error.py (4 × 10⁵ pairs per Γ, largest ratio in the bins up
# to 0.032: 0.125/0.062, 0.211/0.105, 0.508/0.247; 0.509 in another sample at Γ = 2) rounded up
BOUND = {4.0 / 3.0: (0.13, 0.063), 5.0 / 3.0: (0.22, 0.11), 2.0: (0.52, 0.25)}


def _weak_pairs(rng, size, gamma):
    """Neighbour-like pairs: any thermal state (H − 1 from 1e-7 to 1e7), Lorentz factor to 100
    in a random direction, ln P and the normal rapidity shifted by δ ≤ 0.1 (× c_s), a contact."""
    n = 10.0 ** rng.uniform(-3, 3, size)
    p = 10.0 ** rng.uniform(-4, 4, size)
    v = np.sqrt(1.0 - 10.0 ** (-2.0 * rng.uniform(0, 2, size)))
    angle = rng.uniform(0.0, np.pi, size)
    vn, vt = v * np.cos(angle), v * np.sin(angle)
    cs = np.sqrt(gamma * p / (n + gamma / (gamma - 1.0) * p))
    delta = 10.0 ** rng.uniform(-4, -1, size)
    p2 = p * np.exp(delta * rng.standard_normal(size))
    vn2 = np.tanh(np.arctanh(vn) + delta * cs * rng.standard_normal(size))
    vt2 = vt * np.exp(0.1 * delta * rng.standard_normal(size))
    ok = vn2**2 + vt2**2 < 1.0
    return [np.ascontiguousarray(a[ok]) for a in (n, p, vn, vt, n * np.exp(rng.uniform(-2, 2, size)), p2, vn2, vt2)]


def _strength(states, gamma):
    s = np.zeros(len(states[0]), dtype=states[0].dtype)
    adaptive.strength_batch(*states, gamma, s)
    return s


def _slope(n, p, vn, vt, gamma):
    """du/d ln p = F c_s/Γ, F = √(1+α²(1−c_s²))/(1+α²), α = γ v^t (Pons+00)."""
    cs2 = gamma * p / (n + gamma / (gamma - 1.0) * p)
    a2 = vt**2 / (1.0 - vn**2 - vt**2)
    return np.sqrt(1.0 + a2 * (1.0 - cs2)) / (1.0 + a2) * np.sqrt(cs2) / gamma


def _mixed(rng, size):
    """Weak neighbour pairs, large random jumps and the extreme pairs (vacua included)."""
    weak = _weak_pairs(rng, size, GAMMA)
    ext = _extreme_states(rng, size)
    return [np.concatenate([a, b]) for a, b in zip(weak, ext)]


def _solve(func, states, gamma=GAMMA):
    dtype = states[0].dtype
    p, v = np.zeros(len(states[0]), dtype), np.zeros(len(states[0]), dtype)
    batch.solve_batch(func, *states, gamma, p, v)
    return p, v


# --- registry and numerics ------------------------------------------------------------------------

def test_registry_and_numerics_binding():
    assert riemann.get("adaptive") is adaptive.solve is adaptive.make()
    assert adaptive.solve.__doc__
    assert adaptive.DEFAULT_THRESHOLD == numerics_from({}).riemann_threshold
    num = numerics_from({"riemann": "adaptive", "riemann_threshold": "0.1"})
    assert riemann.get("adaptive", num) is adaptive.make(0.1)
    assert riemann.get("exact", num) is exact.solve  # solvers without settings ignore them
    for bad in ("-0.01", "2", "nan"):
        with pytest.raises(ConfigError, match="riemann_threshold"):
            numerics_from({"riemann_threshold": bad})


# --- f64 ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("gamma", sorted(BOUND))
def test_weak_pairs_within_documented_bound(ti_f64, gamma):
    """Below s = 0.03 every pair is linearised, and errs by at most the documented C s²."""
    states = _weak_pairs(np.random.default_rng(5), 60000, gamma)
    s = _strength(states, gamma)
    weak = s < 0.03
    assert weak.mean() > 0.5
    p, v = _solve(adaptive.make(0.03), states, gamma)
    p_ex, v_ex = riemann.solve(*states, gamma)
    assert not np.array_equal(p[weak], p_ex[weak])  # the linear branch did run
    k = 0.5 * (_slope(*states[:4], gamma) + _slope(*states[4:], gamma))
    c_p, c_y = BOUND[gamma]
    assert np.all(np.abs(np.log(p[weak] / p_ex[weak])) <= c_p * s[weak] ** 2)
    assert np.all(np.abs(np.arctanh(v[weak]) - np.arctanh(v_ex[weak])) <= c_y * k[weak] * s[weak] ** 2)
    # above the threshold the exact solver, bit for bit
    assert np.array_equal(p[s > 0.0301], p_ex[s > 0.0301]) and np.array_equal(v[s > 0.0301], v_ex[s > 0.0301])


def test_strong_pairs_and_threshold_zero_equal_exact(ti_f64):
    states = _mixed(np.random.default_rng(7), 40000)
    s = _strength(states, GAMMA)
    p_ex, v_ex = riemann.solve(*states, GAMMA)
    p, v = riemann.solve(*states, GAMMA, solver="adaptive")
    strong = s > adaptive.DEFAULT_THRESHOLD * 1.001
    assert strong.mean() > 0.4 and (~strong).mean() > 0.2
    assert np.array_equal(p[strong], p_ex[strong]) and np.array_equal(v[strong], v_ex[strong])
    assert np.all(p[p_ex == 0.0] == 0.0) and np.any(p_ex == 0.0)  # vacua stay exact
    p0, v0 = riemann.solve(*states, GAMMA, solver="adaptive", numerics=numerics_from({"riemann_threshold": 0}))
    assert np.array_equal(p0, p_ex) and np.array_equal(v0, v_ex)


def _check_mirror_and_extremes():
    states = _mixed(np.random.default_rng(3), 30000)
    dtype = riemann.solve(1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, GAMMA)[0].dtype
    states = [a.astype(dtype) for a in states]
    ok = (states[2].astype(float) ** 2 + states[3].astype(float) ** 2 < 1.0) & \
         (states[6].astype(float) ** 2 + states[7].astype(float) ** 2 < 1.0)
    states = [a[ok] for a in states]
    mirrored = (states[4], states[5], -states[6], states[7], states[0], states[1], -states[2], states[3])
    for theta in (adaptive.DEFAULT_THRESHOLD, 0.3):
        func = adaptive.make(theta)
        p, v = _solve(func, states)
        assert np.all(np.isfinite(p)) and np.all(np.isfinite(v))
        assert np.all(p >= 0.0) and np.all(np.abs(v) < 1.0)
        p_m, v_m = _solve(func, list(mirrored))
        assert np.array_equal(p, p_m) and np.array_equal(v, -v_m)  # bit for bit
        _, v0 = _solve(func, [np.array([x], dtype) for x in (2.0, 3.0, 0.4, 0.1, 2.0, 3.0, -0.4, 0.1)])
        assert v0[0] == 0.0  # its own mirror
        weak = _strength(states, GAMMA) < 0.5 * theta
        assert np.all(p[weak] > 0.0)


def test_mirror_antisymmetry_and_extremes_f64(ti_f64):
    _check_mirror_and_extremes()


def test_sph_threshold_zero_is_exact():
    """riemann_threshold reaches the pair pass: 0 reproduces the exact solver's run bit for bit."""
    from taichi_srsph import runner

    ref = runner.run_scene("sod", {"n_left": 100, "frames": 2})
    run = runner.run_scene("sod", {"n_left": 100, "frames": 2, "riemann": "adaptive", "riemann_threshold": 0})
    assert run.summary["parameters"]["riemann_threshold"] == 0.0
    assert all(np.array_equal(run.state[k], ref.state[k]) for k in ("x", "n", "p", "vel"))


# --- f32 ------------------------------------------------------------------------------------------

def test_mirror_antisymmetry_and_extremes_f32(ti_f32):
    _check_mirror_and_extremes()
