"""The finite-volume grid baseline (taichi_srsph.baselines): exactness properties, convergence
against the exact SR and Newtonian Riemann solutions, primitive recovery, floors and failures.

Bounds used below and where they come from (docs/results/grid_convergence.json, produced by
tools/grid_convergence.py):
* relativistic Sod at 400 cells, minmod: L1(n) = 3.6e-3 (HLLC) and 3.8e-3 (HLLE); the first-order
  scheme gives 1.2e-2.  The bound 4.5e-3 passes the PLM scheme and fails the first-order one.
* the star-plateau medians of n, P, v are within 0.12 % of the exact star state at 400 cells;
  the bound is 0.3 % (the first-order scheme misses the plateau density by 0.6–0.9 %).
* order of L1(n) between 200 and 400 cells: 0.87 (HLLC) and 0.85 (HLLE); 0.79 from 400 to 800.
  A second-order scheme smears a contact over a width ∝ (Δx² t)^{1/3}, so its L1 error falls as
  Δx^{2/3}, while shocks stay O(Δx) wide (LeVeque 2002, "Finite Volume Methods for Hyperbolic
  Problems", ch. 8); the order of the sum lies between 2/3 and 1.  The test asks ≥ 0.6, below
  2/3 to allow the pre-asymptotic mix.
"""
import functools

import numpy as np
import pytest

from taichi_srsph import diagnostics
from taichi_srsph.baselines import fv1d, fv1d_newton
from taichi_srsph.baselines.fv1d import SolverFailure, SRHydro, run
from taichi_srsph.baselines.fv1d_newton import NewtonHydro
from taichi_srsph.riemann import reference

GAMMA = 5.0 / 3.0
SOD_L, SOD_R, SOD_T = (1.0, 1.0, 0.0, 0.0), (0.125, 0.1, 0.0, 0.0), 0.35


def _riemann_init(left, right, x0=0.0):
    return lambda x: (np.where(x < x0, left[0], right[0]), np.where(x < x0, left[2], right[2]),
                      np.where(x < x0, left[1], right[1]))


@functools.lru_cache(maxsize=None)
def _sod(cells, flux="hllc", limiter="minmod"):
    return run(SRHydro(GAMMA), (-0.5, 0.5), cells, _riemann_init(SOD_L, SOD_R), SOD_T, flux=flux, limiter=limiter)


def _l1_n(r):
    n, _, _, _ = reference.sample(SOD_L, SOD_R, GAMMA, r.x / SOD_T)
    return float(np.mean(np.abs(r.n - n)))


# ---- exactness ---------------------------------------------------------------------------------
@pytest.mark.parametrize("hydro,v", [(SRHydro(GAMMA), 0.9), (NewtonHydro(1.4), 1.5)])
@pytest.mark.parametrize("flux", fv1d.FLUXES)
@pytest.mark.parametrize("bc", ["outflow", "periodic"])
def test_uniform_state_stays_uniform(hydro, v, flux, bc):
    r = run(hydro, (0.0, 1.0), 40, lambda x: (2.0, v, 0.7), 0.3, flux=flux, bc=(bc, bc))
    for got, want in ((r.n, 2.0), (r.v, v), (r.p, 0.7)):
        assert np.max(np.abs(got / want - 1.0)) < 1e-14


def _wavy(x):
    bump = np.exp(-((x - 0.3) / 0.1) ** 2)
    return 1.0 + 0.5 * bump + 0.3 * (x > 0.6), 0.6 * np.sin(2 * np.pi * x), 0.5 + bump


@pytest.mark.parametrize("hydro", [SRHydro(GAMMA), NewtonHydro(1.4)])
@pytest.mark.parametrize("flux", fv1d.FLUXES)
def test_conservation_periodic(hydro, flux):
    """Periodic: Σ U Δx is conserved to summation round-off (the two boundary fluxes are the same
    number, so the flux differences telescope)."""
    r0 = run(hydro, (0.0, 1.0), 80, _wavy, 1e-12, flux=flux, bc=("periodic", "periodic"))
    r = run(hydro, (0.0, 1.0), 80, _wavy, 0.4, flux=flux, bc=("periodic", "periodic"))
    assert r.steps > 40 and r.floored == 0
    tot0, tot = r0.U.sum(axis=1), r.U.sum(axis=1)
    scale = np.abs(r0.U).sum(axis=1)
    assert np.all(np.abs(tot - tot0) <= 1e-13 * scale)


def test_conservation_closed_box():
    """Reflecting walls: no baryon or energy flux through a wall (D and τ conserved); momentum
    is not (the walls push)."""
    r0 = run(SRHydro(GAMMA), (0.0, 1.0), 80, _wavy, 1e-12, bc=("reflect", "reflect"))
    r = run(SRHydro(GAMMA), (0.0, 1.0), 80, _wavy, 0.4, bc=("reflect", "reflect"))
    for k in (0, 2):
        assert abs(r.U[k].sum() - r0.U[k].sum()) <= 1e-13 * np.abs(r0.U[k]).sum()


@pytest.mark.parametrize("hydro", [SRHydro(GAMMA), NewtonHydro(1.4)])
def test_hllc_keeps_a_stationary_contact(hydro):
    """Equal P, v = 0, a density jump: HLLC resolves it exactly, HLLE smears it."""
    init = lambda x: (np.where(x < 0.5, 1.0, 0.1), 0.0 * x, 1.0 + 0.0 * x)  # noqa: E731
    exact = init(np.linspace(0.0125, 0.9875, 40))[0]
    hllc = run(hydro, (0.0, 1.0), 40, init, 0.2, flux="hllc")
    hlle = run(hydro, (0.0, 1.0), 40, init, 0.2, flux="hlle")
    assert np.max(np.abs(hllc.n - exact)) < 1e-13
    assert np.max(np.abs(hlle.n - exact)) > 1e-2


# ---- relativistic Sod ----------------------------------------------------------------------------
@pytest.mark.parametrize("flux", fv1d.FLUXES)
def test_sod_l1_and_plateaus(flux):
    r = _sod(400, flux)
    assert _l1_n(r) < 4.5e-3
    star = reference.star_state(SOD_L, SOD_R, GAMMA)

    def exact_at(xi):
        n, p, v, _ = reference.sample(SOD_L, SOD_R, GAMMA, xi)
        return {"n": n, "p": p, "vx": v}

    pl = diagnostics.plateau_medians(r.x / SOD_T, {"n": r.n, "p": r.p, "vx": r.v},
                                     diagnostics.plateau_windows(star), exact_at)
    for side in ("left", "right"):
        assert pl[side]["particles"] > 10
        for q in ("n", "p", "vx"):
            assert pl[side][q + "_relerr"] < 3e-3, (side, q, pl[side])


def test_sod_first_order_fails_the_bound():
    """The L1 bound above separates the PLM scheme from the first-order one."""
    assert _l1_n(_sod(400, limiter="first")) > 4.5e-3


def test_sod_convergence_order():
    e2, e4 = _l1_n(_sod(200)), _l1_n(_sod(400))
    assert np.log2(e2 / e4) >= 0.6


# ---- primitive recovery ------------------------------------------------------------------------
def _random_states(m, seed=3):
    rng = np.random.default_rng(seed)
    n = 10 ** rng.uniform(-3, 3, m)
    T = 10 ** rng.uniform(-4, 2, m)  # P/n
    W = 10 ** rng.uniform(0, 2, m)  # γ up to 100
    v = np.sqrt(1 - 1 / W**2) * rng.choice([-1.0, 1.0], m)
    return n, v, n * T, W, T


def test_recovery_round_trip():
    """(n, v, P) → (D, S, τ) → (n, v, P).  The double-precision conserved variables determine P/n
    only to ~ε γ² (1 + n/P): D² + S² and (τ + D)² differ by ~(P/n) D² while each carries a
    rounding error ~ε γ² D².  The recovery must stay at that level (bound 64 ε γ² (1 + n/P)),
    and at 1e-12 for hot (P/n ≥ 0.1), moderately fast (γ ≤ 10) gas."""
    h = SRHydro(GAMMA)
    n, v, p, W, T = _random_states(20000)
    n2, v2, p2, code = h.cons_to_prim(h.prim_to_cons(n, v, p), np.ones_like(n))
    assert np.all(code == 0)
    W2 = h.lorentz(v2)
    bound = 64 * np.finfo(float).eps * W**2 * (1 + 1 / T)
    for got, want in ((n2, n), (p2, p), (W2, W)):
        err = np.abs(got / want - 1)
        assert np.all(err <= bound)
        easy = (T >= 0.1) & (W <= 10)
        assert np.max(err[easy]) < 1e-12


def test_recovery_reports_causes():
    h = SRHydro(GAMMA)
    good = h.prim_to_cons(np.array([1.0]), np.array([0.5]), np.array([1.0]))[:, 0]
    D, S, tau = good
    cases = {1: [np.nan, S, tau], 2: [-D, S, tau], 3: [D, 10 * (tau + D), tau],
             4: [D, S, np.sqrt(D * D + S * S) - D - 1e-3], 0: [D, S, tau]}
    U = np.array(list(cases.values())).T
    *_, code = h.cons_to_prim(U, np.ones(U.shape[1]))
    assert list(code) == list(cases)
    assert "negative pressure" in h.causes[4] and "superluminal" in h.causes[3]
    *_, code_n = NewtonHydro(1.4).cons_to_prim(np.array([[1.0, 1.0], [1.0, 1.0], [1.0, 0.1]]))
    assert list(code_n) == [0, 4]


# ---- floors and failures -----------------------------------------------------------------------
def _receding(x):
    """Two streams moving apart at ±0.95 (SR): the centre empties towards vacuum."""
    return 1.0 + 0 * x, np.where(x < 0.5, -0.95, 0.95), 0.05 + 0 * x


def test_floor_rules():
    n = np.array([1.0, 1e-7, 1e-7, 1.0])
    v = np.array([0.5, 0.8, 0.8, 0.5])
    p = np.array([1.0, 1e-3, 1e-12, 1e-12])
    for mode, v_low in (("rest", 0.0), ("keep_velocity", 0.8)):
        n2, v2, p2, reset = fv1d.apply_floors(n, v, p, 1e-6, 1e-9, mode)
        assert list(reset) == [False, True, True, True]
        assert list(n2) == [1.0, 1e-6, 1e-6, 1.0] and list(v2) == [0.5, v_low, v_low, 0.5]
        # rest: the floor state; keep_velocity: P raised to at least the floor
        assert list(p2) == ([1.0, 1e-9, 1e-9, 1e-9] if mode == "rest" else [1.0, 1e-3, 1e-9, 1e-9])


@pytest.mark.parametrize("mode", fv1d.FLOOR_MODES)
def test_floors_in_a_run(mode):
    """Periodic receding streams (±0.95): the floors act, hold n ≥ n_floor and P ≥ P_floor, and
    Σ U Δx changes by exactly what they added."""
    nf, pf = 1e-2, 1e-4
    kw = dict(n_floor=nf, p_floor=pf, floor_mode=mode, bc=("periodic", "periodic"))
    r0 = run(SRHydro(GAMMA), (0.0, 1.0), 100, _receding, 1e-12, **kw)
    r = run(SRHydro(GAMMA), (0.0, 1.0), 100, _receding, 0.3, **kw)
    assert r.floored > 0 and r.failure is None
    assert np.all(r.n >= nf) and np.all(r.p >= pf)
    change = (r.U.sum(axis=1) - r0.U.sum(axis=1)) / 100
    assert np.all(np.abs(change - r.floor_added) <= 1e-13 * np.abs(r0.U).sum(axis=1) / 100)
    assert np.max(np.abs(r.floor_added)) > 1e-5  # the ledger is not trivially zero


def test_failure_is_reported_with_step_cell_and_cause():
    """CFL = 1.5 is unstable: the run stops with a cause instead of producing NaN."""
    init = _riemann_init(SOD_L, SOD_R)
    with pytest.raises(SolverFailure) as err:
        run(NewtonHydro(1.4), (-0.5, 0.5), 100, init, 0.35, cfl=1.5)
    e = err.value
    assert e.cause.startswith("negative pressure") and e.step >= 1 and 0 <= e.cell < 100
    assert f"step {e.step}" in str(e) and f"cell {e.cell}" in str(e)
    r = run(NewtonHydro(1.4), (-0.5, 0.5), 100, init, 0.35, cfl=1.5, on_failure="return")
    assert r.failure is not None and r.failure.cause == e.cause and r.steps == e.step - 1
    assert np.all(np.isfinite(r.n)) and r.t == pytest.approx(e.time)
    with pytest.raises(SolverFailure, match="superluminal|density"):
        run(SRHydro(GAMMA), (-0.5, 0.5), 100, init, 0.35, cfl=1.5)


def test_repair_resets_unphysical_cells():
    """repair='floor' turns the failure into counted resets to the floor state (here CFL = 1.2,
    an unstable run whose result is not meaningful: only the bookkeeping is tested)."""
    init = _riemann_init(SOD_L, SOD_R)
    kw = dict(cfl=1.2, n_floor=1e-6, p_floor=1e-8)
    with pytest.raises(SolverFailure):
        run(SRHydro(GAMMA), (-0.5, 0.5), 100, init, 0.35, **kw)
    r = run(SRHydro(GAMMA), (-0.5, 0.5), 100, init, 0.35, repair="floor", **kw)
    assert r.failure is None and r.repaired > 0 and r.t == 0.35
    assert np.all(r.n >= 1e-6) and np.all(r.p >= 1e-8) and np.all(np.abs(r.v) < 1)


def test_bad_input():
    with pytest.raises(ValueError, match="flux"):
        run(SRHydro(GAMMA), (0, 1), 10, lambda x: (1.0, 0.0, 1.0), 0.1, flux="roe")
    with pytest.raises(ValueError, match="unphysical"):
        run(SRHydro(GAMMA), (0, 1), 10, lambda x: (1.0, 1.0, 1.0), 0.1)


# ---- Newtonian -------------------------------------------------------------------------------------
def test_newton_exact_solver_against_toro():
    """Star states of Toro (2009) Table 4.2, tests 1–5 (Γ = 1.4), states (ρ, P, v)."""
    # tolerance: half a unit of the last printed digit; test 5 starts from states printed to six
    # digits, which moves its star state by up to ~3e-6 relative
    cases = [((1, 1, 0), (0.125, 0.1, 0), "0.30313", "0.92745"), ((1, 0.4, -2), (1, 0.4, 2), "0.00189", "0.0"),
             ((1, 1000, 0), (1, 0.01, 0), "460.894", "19.5975"), ((1, 0.01, 0), (1, 100, 0), "46.0950", "-6.19633"),
             ((5.99924, 460.894, 19.5975), (5.99242, 46.0950, -6.19633), "1691.64", "8.68975")]

    def half_ulp(text):
        return 0.5 * 10.0 ** -len(text.split(".")[1])

    for k, (left, right, p_star, u_star) in enumerate(cases):
        p, u = fv1d_newton.star_state(left, right, 1.4)
        extra = 3e-6 if k == 4 else 0.0
        assert abs(p - float(p_star)) <= half_ulp(p_star) + extra * abs(p)
        assert abs(u - float(u_star)) <= half_ulp(u_star) + extra * abs(u)


@pytest.mark.parametrize("flux", fv1d.FLUXES)
def test_newton_sod(flux):
    """Toro test 1 at 400 cells against the exact solution: L1(ρ) 2.4e-3 (HLLC) / 2.5e-3 (HLLE)
    measured, first order 8.4e-3 / 8.8e-3; P and v of the plateau between rarefaction and
    contact within 2e-5 measured (first order 1.2e-4 / 2.4e-4), bound 1e-4."""
    left, right = (1.0, 1.0, 0.0), (0.125, 0.1, 0.0)
    init = _riemann_init(left, right, 0.5)
    r = run(NewtonHydro(1.4), (0.0, 1.0), 400, init, 0.2, flux=flux)
    rho, p, v = fv1d_newton.sample(left, right, 1.4, (r.x - 0.5) / 0.2)
    assert np.mean(np.abs(r.n - rho)) < 3.5e-3
    p_star, u_star = fv1d_newton.star_state(left, right, 1.4)
    sel = (r.x > 0.5 + 0.2 * 0.3) & (r.x < 0.5 + 0.2 * 0.85)  # inside (tail, contact) = (−0.07, 0.93)·t
    assert abs(np.median(r.p[sel]) / p_star - 1) < 1e-4
    assert abs(np.median(r.v[sel]) / u_star - 1) < 1e-4
