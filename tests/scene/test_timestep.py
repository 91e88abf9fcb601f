"""The comoving Courant speed (dt_frame=comoving) and the ultra_shock set-up that uses it."""
import numpy as np
import pytest

from taichi_srsph import runner
from taichi_srsph.config import ConfigError
from taichi_srsph.hydro import comoving_sound_speed
from taichi_srsph.riemann.reference import _char_speed


def test_comoving_sound_speed_matches_characteristics():
    """max± |λ± − vˣ| from the Pons+00 characteristic speeds (the reference solver's own formula),
    for random (vˣ, vᵗ, c_s) up to γ ≈ 10⁴; c_s itself at rest."""
    rng = np.random.default_rng(7)
    for _ in range(500):
        speed = 1.0 - 10 ** rng.uniform(-8, 0)
        ang = rng.uniform(0, 2 * np.pi)
        vx, vt = speed * np.cos(ang), speed * np.sin(ang)
        cs = rng.uniform(0.01, 0.8)
        ref = max(abs(_char_speed(vx, vt, cs, s) - vx) for s in (-1, 1))
        got = comoving_sound_speed(vx, vt * vt, (1 - speed) * (1 + speed), cs)
        assert got == pytest.approx(ref, rel=1e-6, abs=1e-15), (vx, vt, cs)
    assert comoving_sound_speed(0.0, 0.0, 1.0, 0.5) == 0.5


def test_comoving_step_is_refused_in_2d():
    with pytest.raises(ConfigError, match="1D"):
        runner.prepare("sod2d", {"dt_frame": "comoving"})


def test_ultra_shock_domain_follows_the_left_shock():
    """The left end holds 3× the gas the left shock sweeps (0.157 for v_l = 0.999), but at least
    10 right-side spacings (5e-3 at 1000 particles on [0, 0.5]; the swept rule alone would give
    2.0e-4 for 1 − 10⁻⁹); an explicit x_min is kept."""
    assert runner.prepare("ultra_shock", {"vx_l": 0.999}).params["x_min"] == pytest.approx(-0.15677, rel=1e-4)
    assert runner.prepare("ultra_shock", {}).params["x_min"] == pytest.approx(-5e-3, rel=1e-12)
    assert runner.prepare("ultra_shock", {"n_right": 200}).params["x_min"] == pytest.approx(-2.5e-2, rel=1e-12)
    assert runner.prepare("ultra_shock", {"x_min": -0.3}).params["x_min"] == -0.3
    assert runner.prepare("ultra_shock", {}).numerics.dt_frame == "comoving"


def _left_lorentz_after(steps, overrides):
    from taichi_srsph.state import FLUID

    plan = runner.prepare("ultra_shock", {"n_left": 200, "n_right": 200, **overrides})
    p = plan.params
    sim = runner.build(plan)
    a0 = sim.state.to_numpy(["x", "lorentz", "kind"])  # sorted by particle id
    rear = (a0["kind"] == FLUID) & (a0["x"][:, 0] < p["x0"] - 0.5 * (p["x0"] - p["x_min"]))
    for _ in range(steps):
        sim.step()
    return sim.state.to_numpy(["lorentz"])["lorentz"][rear] / a0["lorentz"][rear]


def test_ultra_shock_inflow_keeps_its_lorentz_factor(ti_f64):
    """γ = 22 360: the rear half of the inflow is causally cut off from the shock for the whole
    run.  With a left block shorter than the right smoothing length (x_min = −2e-4 at 200 | 200)
    the first right particles' pair forces reach all of it (measured: every left particle below
    0.17 of its γ after two steps); with the derived domain the rear half keeps γ to the
    round-off of its recovery."""
    ratio = _left_lorentz_after(5, {})
    # 1e-6: γ is recovered from e − S ≈ 3.4e-5 of e ≈ 7.8e4 per baryon, whose f64 round-off
    # alone is 2e-7 relative (measured drift 1.2e-7)
    assert np.all(np.abs(ratio - 1.0) < 1e-6), ratio.min()
    ratio_short = _left_lorentz_after(2, {"x_min": -2e-4})
    assert ratio_short.max() < 0.25


def test_ultra_shock_comoving_step():
    """v_l = 0.999 at 100 | 100 with the scene's defaults: both shocked shells within 3 % in n
    (measured 0.28 % / 1.15 %; the lab criterion: 0.28 % / 1.27 % in 4113 steps) in under half
    the lab criterion's steps (measured 1535)."""
    s = runner.run_scene("ultra_shock", {"vx_l": 0.999, "n_left": 100, "n_right": 100, "frames": 2},
                         quiet=True).summary
    assert s["status"] == "completed"
    assert s["steps"] < 2000
    for side in ("left", "right"):
        sh = s["diagnostics"]["shocked"][side]
        assert sh["particles"] >= 20
        assert sh["n_relerr"] < 0.03, (side, sh)
        assert sh["p_relerr"] < 0.03, (side, sh)
