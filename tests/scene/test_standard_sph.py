"""``scheme=standard``: standard SR SPH (pair means + signal-velocity artificial viscosity, optional
artificial conductivity) on the Godunov scheme's pair geometry: exact conservation, a Sod tube
against the exact solution, and the viscosity's signal speed."""
import numpy as np
import pytest
from test_sph import _blob  # the isolated gas column with free edges and a pressure bump

from taichi_srsph import runner
from taichi_srsph.config import Numerics
from taichi_srsph.simulation import Simulation

GAMMA = 5.0 / 3.0


@pytest.mark.parametrize("cond", [0.0, 1.0], ids=["viscosity", "viscosity+conductivity"])
def test_standard_scheme_conserves_energy_and_momentum(ti_f64, cond):
    sim = Simulation(_blob(), Numerics(scheme="standard", av_cond=cond), GAMMA)
    t0 = sim.totals()
    for _ in range(200):
        sim.step()
    t1 = sim.totals()
    a = sim.state.to_numpy(["vel", "p"])
    assert np.all(np.isfinite(a["vel"])) and np.ptp(a["vel"]) > 0.05  # the bump moved gas
    # every pair term is read by both members with opposite signs: round-off only
    assert abs(t1["energy"] - t0["energy"]) / abs(t0["energy"]) <= 1e-12
    assert abs(t1["momentum"][0] - t0["momentum"][0]) / abs(t0["momentum"][0]) <= 1e-12


def test_standard_scheme_sod_equal_spacing():
    """Sod with equal spacing on both sides (equal_nu=false), 200 | 200."""
    r = runner.run_scene("sod", {"scheme": "standard", "equal_nu": False, "n_left": 200, "n_right": 200,
                                 "frames": 2})
    s = r.summary
    assert s["status"] == "completed" and s["parameters"]["scheme"] == "standard"
    assert s["energy_drift_with_boundaries"] <= 1e-12
    for side in ("left", "right"):
        e = s["diagnostics"]["plateaus"][side]
        assert e["particles"] >= 15
        # measured p 0.14 %/0.28 %, v 0.04 %/0.005 % (39 | 80 particles in the windows); 2 % bounds
        # that resolution error (the Godunov scheme is within 1 % at 200 | 25)
        assert e["p_relerr"] <= 0.02, (side, e)
        assert e["vx_relerr"] <= 0.02, (side, e)


def test_signal_speed_is_the_relativistic_sum_along_the_line(ti_f64):
    """Without tangential motion λ± = (vⁿ ± c_s)/(1 ± vⁿc_s); with it, |λ±| < 1."""
    import taichi as ti

    from taichi_srsph.hydro.standard import signal_speed

    @ti.kernel
    def speeds(vn: ti.types.ndarray(), v2: ti.types.ndarray(), c: ti.types.ndarray(), out: ti.types.ndarray()):
        for k in range(vn.shape[0]):
            out[k] = signal_speed(vn[k], v2[k], c[k])

    rng = np.random.default_rng(1)
    vn = rng.uniform(-0.99, 0.99, 200)
    c = rng.uniform(0.01, 0.57, 200)
    out = np.zeros(200)
    speeds(vn, vn * vn, c, out)
    exact = np.maximum(np.abs((vn + c) / (1 + vn * c)), np.abs((vn - c) / (1 - vn * c)))
    assert np.max(np.abs(out - exact)) <= 1e-14
    vt = rng.uniform(0, 1, 200) * np.sqrt(1 - vn ** 2) * 0.999
    speeds(vn, vn * vn + vt * vt, c, out)
    assert np.all(out < 1.0) and np.all(out > 0.0)
