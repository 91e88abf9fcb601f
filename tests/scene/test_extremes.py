"""The extremes in minutes: huge Lorentz factors, pressure and density jumps of 10¹⁰ and 10⁶,
tangential velocities 0.999, hot vacuum expansion.  Each must either run with finite, physical
states or stop with a clear message; the full table is tools/extremes.py."""
import math

import numpy as np
import pytest

from taichi_srsph import runner

CASES = [
    # ultra_shock at γ = 1e5: v_l = 1 − 5e-11 (f64 keeps it: ulp(1) = 1.1e-16)
    ("ultra_shock", {"vx_l": math.sqrt(1 - 1e-10), "n_left": 40, "n_right": 40, "max_steps": 300}),
    ("riemann1d", {"n_l": 1.0, "n_r": 1e-6, "p_l": 1e3, "p_r": 1e-7, "n_left": 100, "n_right": 100,
                   "equal_nu": False, "t_end": 0.05}),
    ("tangential", {"vt_l": 0.999, "vt_r": 0.999, "n_left": 100, "n_right": 100, "t_end": 0.05}),
    ("vacuum1d", {"H0": 100.0, "gamma_ad": 4.0 / 3.0, "particles": 100, "t_end": 0.1}),
]


@pytest.mark.parametrize("scene,over", CASES, ids=["ultra_1e5", "p1e10_n1e6", "vt0.999", "vacuum_H100"])
def test_extreme_case_runs_with_physical_states(ti_f64, scene, over):
    r = runner.run_scene(scene, {**over, "frames": 2})
    s, st = r.summary, r.state
    assert s["status"] in ("completed", "stopped"), s["message"]
    for k in ("n", "p", "lorentz", "e"):
        assert np.all(np.isfinite(st[k])), k
    assert np.all(st["n"] > 0) and np.all(st["p"] > 0)
    assert np.all(np.sum(st["vel"] ** 2, axis=1) < 1.0)
    assert math.isfinite(s["energy_drift_with_boundaries"])


@pytest.mark.slow
def test_ultra_shock_keeps_its_lorentz_factor(ti_f64):
    r = runner.run_scene("ultra_shock", {"vx_l": math.sqrt(1 - 1e-10), "n_left": 40, "n_right": 40,
                                         "max_steps": 200, "frames": 2})
    # the inflow keeps γ = 1e5 to round-off of 1 − v (5e-11 held to ~1e-16 / 5e-11 ≈ 2e-6 relative)
    assert abs(r.summary["max_lorentz"] / 1e5 - 1.0) < 1e-4
