"""jet2d diagnostics: the flux-weighted nozzle measurements on synthetic states, and a small run
whose sonic point lies inside the nozzle channel."""
import importlib

import numpy as np
import pytest

from taichi_srsph import runner
from taichi_srsph.scene import get as get_scene

jet = importlib.import_module(get_scene("jet2d").build.__module__)  # scenes/jet2d.py, as installed
P = {"H0": 11.0 / 6.0, "gamma_ad": 5.0 / 3.0, "n0": 1.0, "aperture": 0.16, "wall": 0.08}


def _state(x, vx, cs=0.5, h=0.01):
    """Particles at x (y = 0) moving with vˣ, sound speed cs, n = 1, P = P₀."""
    m = len(x)
    vel = np.zeros((m, 2))
    vel[:, 0] = vx
    lor = 1.0 / np.sqrt(1.0 - vel[:, 0] ** 2)
    p0 = (P["H0"] - 1.0) / jet.X(P)
    return {"x": np.stack([x, np.zeros(m)], axis=1), "vel": vel, "nu": np.ones(m), "h": np.full(m, h),
            "lorentz": lor, "n": np.ones(m), "p": np.full(m, p0), "cs": np.full(m, cs), "H": np.full(m, P["H0"])}


def test_mach_definition_and_flux_weights():
    # relativistic Mach γv/(γ_s c_s) = 1 exactly where v = c_s; a particle at rest carries no flux
    a = _state(np.array([0.04, 0.041]), np.array([0.5, 0.0]))
    r = jet._flux_average(a, P, np.ones(2, bool))
    assert r["mach"] == pytest.approx(1.0, rel=1e-12)
    assert r["lorentz"] == pytest.approx(1.0 / np.sqrt(0.75), rel=1e-12)
    assert r["bernoulli"] == pytest.approx(1.0 / np.sqrt(0.75), rel=1e-12)


def test_sonic_plane_is_interpolated_along_the_channel():
    # a linear Mach ramp 0.5 → 1.5 along the channel: M = 1 at x = wall/2
    x = np.linspace(-0.02, 0.10, 241)
    mach = 0.5 + x / P["wall"]
    cs = 0.5
    u = mach * cs / np.sqrt(1.0 - cs ** 2)  # γv = M γ_s c_s
    v = u / np.sqrt(1.0 + u ** 2)
    a = _state(x, v, cs=cs, h=0.002)
    s = jet._sonic(jet._planes(a, P), P)
    assert s["x_over_wall"] == pytest.approx(0.5, abs=0.02)
    assert s["mach"] == pytest.approx(1.0, abs=1e-12)
    # no crossing (all subsonic): None, not a made-up position
    slow = _state(x, 0.5 * v, cs=cs, h=0.002)
    assert jet._sonic(jet._planes(slow, P), P) is None


@pytest.mark.slow
def test_small_jet_is_sonic_inside_the_nozzle():
    """3000 particles to t = 0.8 (118 steps, ~30 s).  Measured: Mach 0.54 at the channel entrance,
    1.20 at its exit, 1 at 0.72 of its length, where γ = 1.133 (throat 1.1528, −1.7 %); channel
    average Mach 0.81; reservoir γH/H₀ 0.985; Σνe drift 0.0."""
    r = runner.run_scene("jet2d", {"particles": 3000, "t_end": 0.8}, quiet=True)
    s = r.summary
    assert s["status"] == "completed"
    d = s["diagnostics"]
    assert d["steady_entrance"]["mach"] < 1.0 < d["steady_exit"]["mach"]
    assert 0.3 < d["steady_sonic"]["x_over_wall"] < 1.0
    assert d["steady_sonic"]["lorentz"] == pytest.approx(d["exact"]["throat"]["lorentz"], rel=0.03)
    assert 0.7 < d["steady_opening"]["mach"] < 1.1
    assert d["steady_stagnation_bernoulli"] == pytest.approx(1.0, abs=0.03)
    assert s["energy_drift"] <= 1e-12
