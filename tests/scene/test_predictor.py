"""The half-step predictors: the Hancock rates satisfy SR hydrodynamics, and each time-centred
variant beats plain Euler states on a shock tube."""
import numpy as np
import pytest

from taichi_srsph import runner
from taichi_srsph.hydro import lagrangian_rates


def _rates_full(n, p, v, gp, D, gamma_ad):
    """ṅ, Ṗ and the whole vector dv/dt (one unit vector per component)."""
    H = 1.0 + gamma_ad / (gamma_ad - 1.0) * p / n
    w = n * H
    c2 = gamma_ad * p / w
    a = np.zeros(3)
    for k in range(3):
        ndot, pdot, a[k] = lagrangian_rates(n, w, c2, D, gp, v, np.eye(3)[k])
    return ndot, pdot, a, w, c2


@pytest.mark.parametrize("gamma_ad", [4.0 / 3.0, 5.0 / 3.0])
def test_hancock_rates_obey_sr_euler(gamma_ad):
    """Random states up to γ ≈ 70: the rates satisfy baryon conservation d(γn)/dt = −γn∇·v,
    adiabaticity dP/dt = Γ(P/n) dn/dt and the SR momentum equation
    wγ² dv/dt = −∇P − v(∂P/∂t), ∂P/∂t = dP/dt − v·∇P, to round-off."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        n = 10 ** rng.uniform(-3, 3)
        p = n * 10 ** rng.uniform(-4, 3)
        v = rng.normal(size=3)
        v *= (1 - 10 ** rng.uniform(-4, 0)) / np.linalg.norm(v)
        gp = rng.normal(size=3) * p
        D = rng.normal()
        ndot, pdot, a, w, c2 = _rates_full(n, p, v, gp, D, gamma_ad)
        lor = 1.0 / np.sqrt(1.0 - v @ v)
        baryon = lor * ndot + n * lor ** 3 * (v @ a)
        assert baryon == pytest.approx(-lor * n * D, rel=1e-9, abs=1e-9 * lor * n * (abs(D) + 1e-30))
        assert pdot == pytest.approx(gamma_ad * p / n * ndot, rel=1e-9)
        lhs = w * lor ** 2 * a + v * (pdot - v @ gp)
        np.testing.assert_allclose(lhs, -gp, rtol=1e-8, atol=1e-8 * np.linalg.norm(gp))


def test_hancock_rates_limits():
    """At rest: Ṗ = −ΓP∇·v, dv/dt = −∇P/w (the acoustic equations); a steady shear (∇·v = 0,
    ∇P = 0) has no rates at all, at any speed."""
    n, p, g = 0.5, 1.0, 5.0 / 3.0
    gp = np.array([0.3, -0.2, 0.0])
    ndot, pdot, a, w, _ = _rates_full(n, p, np.zeros(3), gp, 0.7, g)
    assert pdot == pytest.approx(-g * p * 0.7, rel=1e-14)
    assert ndot == pytest.approx(-n * 0.7, rel=1e-14)
    np.testing.assert_allclose(a, -gp / w, rtol=1e-14)
    ndot, pdot, a, _, _ = _rates_full(n, p, np.array([0.15, 0.0, 0.0]), np.zeros(3), 0.0, g)
    assert ndot == 0.0 and pdot == 0.0 and not a.any()


@pytest.mark.slow
@pytest.mark.parametrize("drift, bound", [("euler", 0.8), ("trapezoid", 0.9)])
def test_time_centred_states_beat_euler_on_sod(drift, bound):
    """sod at 200 | 25: both half-step predictors lower L1(P) against plain Euler states.
    Measured L1(P) with the Euler drift (KIS25): shift 0.0102, hancock 0.0102, off 0.0136 (ratios
    0.75); the trapezoid drift already time-centres the positions, so the states' half step gains
    less: shift 0.00955, hancock 0.00957, off 0.0114 (ratios 0.84)."""
    l1 = {}
    for name, over in {"off": {"halfstep": False}, "shift": {"predictor": "shift"},
                       "hancock": {"predictor": "hancock"}}.items():
        s = runner.run_scene("sod", {"n_left": 200, "frames": 2, "drift": drift, **over}, quiet=True).summary
        assert s["status"] == "completed"
        l1[name] = s["diagnostics"]["l1"]["p"]
    assert l1["shift"] < bound * l1["off"], l1
    assert l1["hancock"] < bound * l1["off"], l1
