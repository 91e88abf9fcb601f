"""The position update: the trapezoid drift x += ½(vⁿ + vⁿ⁺¹)Δt keeps a long sound wave from
growing where the Euler drift x += vⁿΔt amplifies it (forces centred at tⁿ⁺½ by the half-step
states; per step √(1 + (ωΔt)²/2)).  Scene sound1d."""
import numpy as np
import pytest

from taichi_srsph import runner

#: 80 particles, two wavelengths (40 spacings), ~600 steps in the left star state of Mignone &
#: Bodo 2005 problem 1 at the full Courant number (ωΔt = 0.039)
WAVE = {"particles": 80, "modes": 2, "t_end": 4.1, "frames": 11}


def _amplitude(drift):
    r = runner.run_scene("sound1d", {**WAVE, "drift": drift})
    assert r.summary["status"] == "completed"
    return r.summary


@pytest.mark.slow
def test_euler_drift_amplifies_a_long_sound_wave_and_trapezoid_does_not(ti_f64):
    """Measured: Euler 1.51, trapezoid 0.83 after 610 steps (the Euler drift alone, without the
    scheme's dissipation, would give 1.47 per 1000 steps).  Positions do not enter the pair terms'
    antisymmetry: under either drift Σνe and ΣνS stay at round-off."""
    runs = {drift: _amplitude(drift) for drift in ("euler", "trapezoid")}
    euler, trap = runs["euler"]["diagnostics"], runs["trapezoid"]["diagnostics"]
    assert euler["amplitude_final"] > 1.2
    assert trap["amplitude_final"] < 1.0
    assert np.isclose(euler["z"], trap["z"], rtol=1e-3) and 0.03 < euler["z"] < 0.05
    for s in runs.values():
        assert s["energy_drift"] <= 1e-13 and s["momentum_drift"] <= 1e-13
