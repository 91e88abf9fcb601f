"""1D SRGSPH engine: quiet lattices, exact conservation, determinism, shock tubes against the exact
solution, f32, and every numerics registry entry.

Sizes are the smallest that keep each assertion meaningful (one run is ~2 s of kernel set-up plus
~10 ms per step on a loaded 2-core CPU); the paper-resolution gates live in tools/validate1d.py.
"""
import math

import numpy as np
import pytest

from taichi_srsph import riemann, runner
from taichi_srsph.config import NUMERICS, Numerics
from taichi_srsph.simulation import Setup, Simulation
from taichi_srsph.state import FLUID, FROZEN

GAMMA = 5.0 / 3.0

# ---- shared runs --------------------------------------------------------------------------------
_RUNS: dict = {}


def _run(name, **over):
    """run_scene without outputs; identical requests share one run (results are host arrays).
    frames=2: no intermediate output times, so Δt is never shortened to land on one."""
    over = {"frames": 2, **over}
    key = (name, tuple(sorted(over.items())))
    if key not in _RUNS:
        _RUNS[key] = runner.run_scene(name, over)
    return _RUNS[key]


def _plateau(result, side):
    return result.summary["diagnostics"]["plateaus"][side]


def _row(n_fluid, n_frozen, dx=1.0 / 200, n=1.0, p=1.0, vx=0.0):
    """A uniform 1D row: n_frozen buffer particles, n_fluid fluid particles, n_frozen buffers."""
    m = n_fluid + 2 * n_frozen
    x = (np.arange(m) + 0.5) * dx
    kind = np.full(m, FLUID, np.int32)
    kind[:n_frozen] = FROZEN
    kind[m - n_frozen:] = FROZEN
    lab = n / math.sqrt(1.0 - vx * vx)
    return Setup(dim=1, vdim=1, x=x[:, None], vel=np.full((m, 1), vx), p=np.full(m, p),
                 nu=np.full(m, lab * dx), kind=kind, h0=np.full(m, dx), box=((0.0, m * dx),))


# ---- invariants ---------------------------------------------------------------------------------
def test_uniform_row_at_rest_stays_at_rest(ti_f64):
    sim = Simulation(_row(200, 24), Numerics(), GAMMA)
    for _ in range(50):
        sim.step()
    a = sim.state.to_numpy(["vel", "kind", "p", "n"])
    f = a["kind"] == FLUID
    # forces on a uniform lattice cancel pairwise up to the round-off of the lattice differences
    # x_i − x_j (~1e-16 relative); 50 steps of that stay far below 1e-13 (measured 4.2e-15)
    assert np.max(np.abs(a["vel"][f])) <= 1e-13
    # pressure and density unchanged to round-off as well (measured 5e-15 and 2.4e-14)
    assert np.max(np.abs(a["p"][f] - 1.0)) <= 1e-12
    assert np.ptp(a["n"][f]) <= 1e-12


def _blob(m=200, v_bulk=0.3):
    """Isolated gas column (no buffers: free vacuum edges at both ends), Gaussian pressure bump."""
    dx = 1.0 / m
    x = (np.arange(m) + 0.5) * dx
    p = 0.1 + np.exp(-((x - 0.5) / 0.08) ** 2)
    lab = 1.0 / math.sqrt(1.0 - v_bulk ** 2)
    return Setup(dim=1, vdim=1, x=x[:, None], vel=np.full((m, 1), v_bulk), p=p, nu=np.full(m, lab * dx),
                 kind=np.full(m, FLUID, np.int32), h0=np.full(m, dx), box=((0.0, 1.0),))


def test_isolated_blob_conserves_energy_and_momentum(ti_f64):
    sim = Simulation(_blob(), Numerics(), GAMMA)
    t0 = sim.totals()
    for _ in range(200):
        sim.step()
    t1 = sim.totals()
    a = sim.state.to_numpy(["vel", "x"])
    # the bump and the free edges really did move gas (measured spread of v: 1.24)
    assert np.all(np.isfinite(a["vel"])) and np.ptp(a["vel"]) > 0.05
    # each unordered pair is solved once and added to i and j with opposite signs (exact
    # antisymmetry), so only the round-off of the 200 forward-Euler sums remains (measured 0.0)
    assert abs(t1["energy"] - t0["energy"]) / abs(t0["energy"]) <= 1e-12
    assert abs(t1["momentum"][0] - t0["momentum"][0]) / abs(t0["momentum"][0]) <= 1e-12
    assert t1["baryons"] == t0["baryons"]  # ν is never changed


@pytest.mark.slow
def test_runs_are_bitwise_deterministic():
    first = _run("sod", n_left=200)
    again = runner.run_scene("sod", {"n_left": 200, "frames": 2})
    assert first.summary["steps"] == again.summary["steps"]
    for k in ("x", "vel", "S", "e", "n", "p", "h", "lorentz", "pid"):
        assert np.array_equal(first.state[k], again.state[k]), k


# ---- shock tubes against the exact solution --------------------------------------------------
def test_sod_plateau():
    r = _run("sod", n_left=400)
    assert r.summary["status"] == "completed"
    for side in ("left", "right"):
        e = _plateau(r, side)
        assert e["particles"] >= 15  # enough particles for a meaningful median
        # 400 | 50 particles (77 | 20 in the windows): measured p 0.08 %/0.13 %, v 0.04 %/0.02 %,
        # n 0.04 %/0.5 %; 1 % on P and v, 3 % on n (the right plateau abuts the smeared contact)
        assert e["p_relerr"] <= 0.01, (side, e)
        assert e["vx_relerr"] <= 0.01, (side, e)
        assert e["n_relerr"] <= 0.03, (side, e)


def test_blast_plateau():
    """400 | 40 particles: the same particle counts across the waves as 800 | 80 at half the
    time (self-similar), at half the cost."""
    r = _run("blast", n_left=400)
    assert r.summary["status"] == "completed"
    assert r.summary["particles"] == 440  # equal ν: the right side gets N_R/N_L = 1/10 as many
    for side in ("left", "right"):
        e = _plateau(r, side)
        assert e["particles"] >= 15
        # measured p 0.44 %/1.44 %, v 0.10 %/0.01 % (46 | 18 particles in the windows); 2 % is
        # the resolution error of the thin shell (800 | 80 to t = 0.4: 0.03 %/0.08 %)
        assert e["p_relerr"] <= 0.02, (side, e)
        assert e["vx_relerr"] <= 0.02, (side, e)


def test_vacuum_expansion():
    r = _run("vacuum1d", particles=200)
    d = r.summary["diagnostics"]
    assert r.summary["status"] == "completed"
    # the fastest particle is at least as fast as the γ above which half a particle's baryons
    # lie (docs/method.md §8.4; measured 2.285 against 2.001, +14 %, the same offset at 200–800 particles)
    # and never beyond the exact front γ = 3.78
    assert d["max_lorentz_prediction_half_particle"] < d["max_lorentz"] < d["lorentz_front_exact"]
    # the initial edge is sonic (v = c_s0, docs/method.md §8.1): measured 0.4491 against 0.4536 (1.0 %)
    assert abs(d["v_at_origin"] / d["v_at_origin_exact"] - 1.0) <= 0.03


def test_h_cap_is_the_larger_of_the_relative_and_the_length_cap(ti_f64):
    """h ≤ max(h_cap × largest initial h, h_max): the relative cap alone by default, the length
    h_max where a scene sets one (the vacuum scenes), whichever is larger."""
    assert Numerics().h_limit(0.01) == pytest.approx(0.04)
    assert Numerics(h_max=0.05).h_limit(0.01) == pytest.approx(0.05)
    assert Numerics(h_max=0.05).h_limit(0.02) == pytest.approx(0.08)
    m = 64
    x = (np.arange(m) + 0.5) / m
    setup = Setup(dim=1, vdim=1, x=x[:, None], vel=np.zeros((m, 1)), p=np.ones(m), nu=np.full(m, 1.0 / m),
                  kind=np.full(m, FLUID, np.int32), h0=np.full(m, 1.0 / m), box=((0.0, 1.0),))
    h_initial = max(Simulation(setup, Numerics(), 5.0 / 3.0).hydro.h_range(m)[1], 1e-300)
    for num, cap in ((Numerics(), 4.0 * h_initial), (Numerics(h_max=0.5), 0.5)):
        sim = Simulation(setup, num, 5.0 / 3.0)
        assert sim.hydro.h_max_abs[None] == pytest.approx(cap, rel=1e-12)


def test_vacuum_front_keeps_accelerating_with_resolution():
    """Regression: with h capped at 4 initial spacings the front particles decoupled at a fixed
    density ratio and max γ stopped at 2.234–2.244 from 400 particles on, whatever the count.
    With the scene's length cap (h_max = 0.05) it rises like the half-particle prediction
    (measured 2.285 → 2.484 for 200 → 400, prediction 2.001 → 2.172), and the resolved part of
    the fan is right: γ of the fastest 10⁻² of the fan's baryons 1.937 against 1.932 at 400."""
    d200 = _run("vacuum1d", particles=200).summary["diagnostics"]
    d400 = _run("vacuum1d", particles=400).summary["diagnostics"]
    gain = d400["max_lorentz"] - d200["max_lorentz"]
    predicted = d400["max_lorentz_prediction_half_particle"] - d200["max_lorentz_prediction_half_particle"]
    assert gain > 0.5 * predicted  # measured 0.199 against 0.170 (capped: 0.056)
    assert abs(d400["lorentz_at_fraction_0.01"] / d400["lorentz_at_fraction_0.01_exact"] - 1.0) <= 0.03


def test_strong_blast_completes():
    """p_L/p_R = 1e5 at 200 | 200 to t = 0.05 (306 steps): the shell (n* = 10.4) is only a few
    particles wide at this resolution (2 | 4 particles in the plateau windows, p off by 77 % /
    67 %; the full t_end = 0.16 takes 2733 steps and is still off by 65 % / 33 %), so we assert
    what must hold at any resolution: finite, physical states, a relativistic shell, and
    conservation while the waves are still far from the frozen buffers."""
    r = _run("strong_blast", n_left=200, n_right=200, t_end=0.05)
    s, a = r.summary, r.state
    assert s["status"] == "completed"
    for k in ("x", "vel", "n", "p", "e", "S", "lorentz"):
        assert np.all(np.isfinite(a[k])), k
    assert np.all(a["n"] > 0) and np.all(a["p"] >= 0) and np.all(np.abs(a["vel"]) < 1)
    v_star = s["diagnostics"]["exact_star"]["v_star"]  # 0.9604
    # measured max v_x 0.9527 (99.2 % of v*): the shell is accelerated to the exact contact speed
    assert np.max(a["vel"][:, 0]) >= 0.95 * v_star
    # the buffers sit in a uniform state at rest that no wave has reached (v* = 0 at them), so
    # Σνe is conserved to round-off (measured 1.5e-16)
    assert s["energy_drift_with_boundaries"] <= 1e-12


def test_tangential_velocity_blast():
    """vt_L = vt_R = 0.9 at 200 | 200 (KIS25 §4.5): with large v^t on the rarefaction side the
    scheme converges slowly (the paper needs up to 51 200 rarefaction particles); at 200 | 200 the
    shell pressure is measured 36.5 % high, v 15.4 % high, n 1.9 % high (a systematic, reproducible
    under-resolution error).  The tolerances guard that level and catch a broken solver."""
    r = _run("tangential", n_left=200, n_right=200)
    s = r.summary
    assert s["status"] == "completed"
    assert r.state["vel"].shape[1] == 2  # the tangential component is carried
    e = _plateau(r, "right")
    assert e["particles"] >= 20
    assert e["p_relerr"] <= 0.5, e  # measured 0.365
    assert e["vx_relerr"] <= 0.25, e  # measured 0.154
    assert e["n_relerr"] <= 0.06, e  # measured 0.019
    assert s["energy_drift_with_boundaries"] <= 1e-12  # waves never reach the buffers (measured 1.5e-16)


def test_sod_f32():
    r = _run("sod", n_left=200, precision="f32")
    assert r.summary["status"] == "completed" and r.summary["precision"] == "f32"
    assert r.state["p"].dtype == np.float32
    for side in ("left", "right"):
        e = _plateau(r, side)
        # the resolution error at 200 | 25 is ~1 % (f64: 0.16 %/1.06 %, f32 measured 0.18 %/1.06 %);
        # f32 round-off (1e-7 per operation, fast_math on) adds far less, so 2 % bounds both
        assert e["p_relerr"] <= 0.02, (side, e)


# ---- every registry entry ---------------------------------------------------------------------
REGISTRY_KEYS = ("riemann", "interp", "recon", "switch", "dissipation")
#: every choice other than the default, one run each; the defaults together in one run
REGISTRY = [("riemann", name) for name in sorted(riemann.SOLVERS) if name != NUMERICS["riemann"].default] + [
    (key, choice) for key in REGISTRY_KEYS[1:] for choice in NUMERICS[key].choices
    if choice != NUMERICS[key].default] + [("defaults", None)]


@pytest.mark.parametrize("key,choice", REGISTRY, ids=[f"{k}={c}" if c else k for k, c in REGISTRY])
def test_numerics_registry_sod(key, choice):
    over = {"n_left": 200}
    if choice is not None:
        over[key] = choice
    r = _run("sod", **over)
    assert r.summary["status"] == "completed"
    for k in REGISTRY_KEYS:
        want = choice if k == key else NUMERICS[k].default
        assert r.summary["parameters"][k] == want, (k, want)
    for side in ("left", "right"):
        e = _plateau(r, side)
        # 200 | 25 particles: the right plateau holds 10 particles next to the contact;
        # measured ≤ 1.23 % (muscl variants) and 2.76 % (first order); 3 % bounds that
        # resolution error
        assert e["p_relerr"] <= 0.03, (key, choice, side, e)
