"""``sound1d``: a linear sound wave on a uniform periodic 1D state (stability of the time step).

A right-moving simple wave of relative pressure amplitude A on the uniform state (n, P, v) with
``modes`` wavelengths in the periodic box [0, 1) of ``particles`` equally spaced particles:

    δP = A P sin(kx),   δv = (1 − v²) δP/(w c_s),   δn/n = δP/(w c_s²)   (w = n + ΓP/(Γ−1)),

the Riemann invariant of Pons, Martí & Müller (2000) at v_t = 0 and the isentrope; the density
perturbation is made by displacing the particles (the lab density γn follows from their spacing,
KIS25 §2.3).  The exact linear solution moves at λ₊ = (v + c_s)/(1 + v c_s).

The diagnostic is the linear acoustic energy of the lattice,

    E = ⟨(δP/(w c_s))² + (δv/(1 − v²))²⟩,   amplitude = √(E/E₀)

(δv about the mean velocity), which the limiter's exchange of energy between modes leaves
unchanged.  A stable scheme keeps it at or below 1; how fast it falls is the scheme's
dissipation at this wavelength (λ = particles/modes spacings).

The default state is the left star state of Mignone & Bodo (2005) problem 1 (Γ = 4/3): the gas
behind the shock that moves into the v = 0.9 inflow, where that problem's global Δt is set, so
it runs at the full Courant number.  There the Euler drift x += vⁿΔt amplifies long sound waves
(per step √(1 + (ωΔt)²/2) with forces centred at tⁿ⁺½), the trapezoid drift does not
(``drift``, :mod:`taichi_srsph.hydro.integrator`; tests/test_drift.py).
"""
from __future__ import annotations

import math

import numpy as np

from taichi_srsph.boundaries import Periodic
from taichi_srsph.config import ConfigError, Param
from taichi_srsph.scene import Scene, Setup
from taichi_srsph.state import FLUID

#: Mignone & Bodo (2005) problem 1, left star state (exact solver)
P1_LEFT_STAR = {"n": 6.5966074396104055, "p": 17.791647722301512, "vx": 0.2425385907011714}

PARAMS = {
    "n": Param(P1_LEFT_STAR["n"], float, "rest-frame density", lo=0.0, open_lo=True),
    "p": Param(P1_LEFT_STAR["p"], float, "pressure", lo=0.0, open_lo=True),
    "vx": Param(P1_LEFT_STAR["vx"], float, "flow velocity", lo=-1.0, hi=1.0, open_lo=True, open_hi=True),
    "gamma_ad": Param(4.0 / 3.0, float, "adiabatic index Γ", lo=1.0, hi=2.0, open_lo=True),
    "particles": Param(240, int, "particles in the periodic box [0, 1)", lo=16, hi=10**7),
    "modes": Param(6, int, "wavelengths in the box (λ = particles/modes spacings)", lo=1),
    "amplitude": Param(1e-4, float, "relative pressure amplitude A", lo=0.0, hi=0.1, open_lo=True),
    "t_end": Param(1.0, float, "end time", lo=0.0, open_lo=True),
}


def _validate(p):
    if 2 * p["modes"] > p["particles"]:
        raise ConfigError(f"modes={p['modes']} needs at least {2 * p['modes']} particles (2 per wavelength)")


def _thermo(p):
    w = p["n"] + p["gamma_ad"] / (p["gamma_ad"] - 1.0) * p["p"]
    return w, math.sqrt(p["gamma_ad"] * p["p"] / w)


def _wave(p, x, t):
    """δP/P, δv, δn/n of the exact linear wave at lab positions x and time t."""
    w, cs = _thermo(p)
    v = p["vx"]
    speed = (v + cs) / (1.0 + v * cs)
    s = p["amplitude"] * np.sin(2.0 * math.pi * p["modes"] * (np.asarray(x) - speed * t))
    return s, (1.0 - v * v) * s * p["p"] / (w * cs), s * p["p"] / (w * cs * cs)


def build(p) -> Setup:
    m = p["particles"]
    dx = 1.0 / m
    x = (np.arange(m) + 0.5) * dx
    w, cs = _thermo(p)
    v = p["vx"]
    dp, dv, dn = _wave(p, x, 0.0)
    # lab density γn: δN/N = δn/n + γ²v δv, made by displacing the lattice (δN/N = −∂ξ/∂x)
    k = 2.0 * math.pi * p["modes"]
    dN_amp = p["amplitude"] * p["p"] / (w * cs * cs) + v * (p["amplitude"] * p["p"] / (w * cs))
    x = x + dN_amp / k * np.cos(k * x)
    return Setup(dim=1, vdim=1, x=x[:, None], vel=(v + dv)[:, None], p=p["p"] * (1.0 + dp),
                 nu=np.full(m, p["n"] * dx / math.sqrt(1.0 - v * v)), kind=np.full(m, FLUID, np.int32),
                 h0=np.full(m, dx), boundaries=[Periodic(1, ((0.0, 1.0),), axes=(0,))], box=((0.0, 1.0),))


def exact(p, x, t):
    dp, dv, dn = _wave(p, x, t)
    v = p["vx"] + dv
    return {"n": p["n"] * (1.0 + dn), "p": p["p"] * (1.0 + dp), "vx": v, "vt": np.zeros_like(v),
            "lorentz": 1.0 / np.sqrt(1.0 - v * v)}


def acoustic_energy(p, a) -> float:
    """E = ⟨(δP/(w c_s))² + (δv/(1 − v²))²⟩ over the particles (arrays of one state dict)."""
    w, cs = _thermo(p)
    v = a["vel"][:, 0]
    dv = (v - np.mean(v)) / (1.0 - p["vx"] ** 2)
    dp = (a["p"] - p["p"]) / (w * cs)
    return float(np.mean(dp * dp + dv * dv))


def _sample(sim, p, a):
    return {"t": sim.time, "step": sim.step_count, "energy": acoustic_energy(p, a)}


def _diagnose(sim, p, a, series=None):
    series = series or []
    out = {"wavelength_spacings": p["particles"] / p["modes"], "series": series}
    if series and series[0]["energy"] > 0:
        e0 = series[0]["energy"]
        amp = np.sqrt(np.array([r["energy"] for r in series]) / e0)
        steps = np.array([r["step"] for r in series], float)
        out["amplitude"] = [float(a_) for a_ in amp]
        out["amplitude_final"] = float(np.sqrt(acoustic_energy(p, a) / e0))
        half = steps >= steps[-1] / 2
        if half.sum() >= 3 and steps[-1] > 0:
            out["growth_per_1000_steps"] = float(math.exp(1000.0 * np.polyfit(steps[half], np.log(amp[half]), 1)[0]))
    w, cs = _thermo(p)
    v = p["vx"]
    if sim.step_count > 0:
        # ωΔt seen by a particle (mean Δt): lab wavenumber × (λ₊ − v) = c_s(1 − v²)/(1 + v c_s)
        z = 2.0 * math.pi * p["modes"] * cs * (1.0 - v * v) / (1.0 + v * cs) * sim.time / sim.step_count
        out["z"] = z
        out["euler_drift_growth_per_1000_steps"] = math.exp(500.0 * math.log1p(0.5 * z * z))
    return out


SCENES = [
    Scene(name="sound1d", description="linear sound wave on a periodic uniform 1D state (time-step stability)",
          dim=1, params=PARAMS, build=build, diagnostics=_diagnose, exact=exact, validate=_validate,
          sample=_sample, reference="Mignone & Bodo 2005 problem 1 left star state (default)"),
]
