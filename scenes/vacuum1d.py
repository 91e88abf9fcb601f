"""1D expansion of hot gas at rest into vacuum (docs/method.md §7, §8.1, §8.4).

Gas with enthalpy per baryon H₀ (default 11/6, Γ = 5/3: P₀/n₀ = 1/3) fills [x_min, 0] on a uniform
lattice of ``particles`` equal-ν particles, with a frozen buffer beyond x_min; x > 0 is empty — no
particles, nothing special (SPH needs no vacuum state).  The exact solution is the simple-wave
rarefaction of §8.1 whose front moves at γ_max = cosh y_max (3.779 for the default gas).  Because
few baryons move near the front, the fastest particle only reaches the γ above which about half a
particle's worth of baryons lies (§8.4); the diagnostics report that prediction beside max γ.

The smoothing length of the front particles grows without bound as they thin out; it is capped
at the length ``h_max = 0.05`` (numerics), not at a multiple of the initial spacing: a relative
cap lets the front decouple at a density that does not depend on resolution, and max γ then
stops rising with the particle count (docs/decisions.md).
"""
from __future__ import annotations

import numpy as np

from taichi_srsph import analytic, diagnostics
from taichi_srsph.config import ConfigError, Param
from taichi_srsph.scene import Scene, Setup
from taichi_srsph.state import FLUID, FROZEN

PARAMS = {
    "H0": Param(11.0 / 6.0, float, "enthalpy per baryon of the gas at rest", lo=1.0, open_lo=True),
    "gamma_ad": Param(5.0 / 3.0, float, "adiabatic index Γ", lo=1.0, hi=2.0, open_lo=True),
    "n0": Param(1.0, float, "rest-frame density of the gas", lo=0.0, open_lo=True),
    "particles": Param(400, int, "particles in the gas column", lo=16, hi=10**8),
    "x_min": Param(-0.5, float, "left end of the gas column (the gas ends at x = 0)", hi=0.0, open_hi=True),
    "buffer": Param(24, int, "frozen particles beyond x_min", lo=12, hi=1000),
    "t_end": Param(0.3, float, "end time", lo=0.0, open_lo=True),
}


def _p0(p):
    X = p["gamma_ad"] / (p["gamma_ad"] - 1.0)
    return p["n0"] * (p["H0"] - 1.0) / X


def _validate(p):
    head = np.sqrt((p["gamma_ad"] - 1.0) * (p["H0"] - 1.0) / p["H0"])
    if head * p["t_end"] > -p["x_min"]:
        raise ConfigError(f"t_end={p['t_end']} lets the rarefaction head (speed {head:.4f}) reach x_min="
                          f"{p['x_min']}: lower t_end or x_min")


def build(p) -> Setup:
    npart, nb = p["particles"], p["buffer"]
    dx = -p["x_min"] / npart
    k = np.arange(npart + nb)[::-1]  # lattice index counted leftwards from the edge x = 0
    x = -(k + 0.5) * dx
    kind = np.full(len(x), FLUID, np.int32)
    kind[:nb] = FROZEN
    m = len(x)
    return Setup(dim=1, vdim=1, x=x[:, None], vel=np.zeros((m, 1)), p=np.full(m, _p0(p)),
                 nu=np.full(m, p["n0"] * dx), kind=kind, h0=np.full(m, dx), box=((p["x_min"], 1.0),))


def exact(p, x, t):
    return analytic.vacuum_fan(np.asarray(x) / max(t, 1e-300), p["n0"], _p0(p), p["gamma_ad"])


def diagnose(sim, p, a):
    t = sim.time
    x = a["x"][:, 0]
    fields = {"n": a["n"], "p": a["p"], "vx": a["vel"][:, 0]}
    ex = exact(p, x, t)
    out = {"l1": diagnostics.l1_errors(a["V"], fields, {k: ex[k] for k in ("n", "p", "vx")})}
    lorentz, frac, fan_per_t = analytic.fan_fraction_above(p["n0"], _p0(p), p["gamma_ad"])
    fan_baryons = fan_per_t * t
    nu = a["nu"]
    in_fan = x > ex["head"] * t
    predicted = float(np.interp(0.5 * nu[0] / fan_baryons, frac[::-1], lorentz[::-1]))
    out.update({
        "max_lorentz": float(np.max(a["lorentz"])),
        "max_lorentz_prediction_half_particle": predicted,
        "lorentz_front_exact": analytic.vacuum_front_lorentz(p["H0"], p["gamma_ad"]),
        "bernoulli_limit": p["H0"],
        "fan_baryons": fan_baryons,
    })
    for f in (1e-2, 1e-3):
        out[f"lorentz_at_fraction_{f:g}"] = diagnostics.lorentz_at_fraction(
            a["lorentz"][in_fan], nu[in_fan], f, total=fan_baryons)
        out[f"lorentz_at_fraction_{f:g}_exact"] = float(np.interp(f, frac[::-1], lorentz[::-1]))
    # the particle nearest the initial edge x = 0 (exact: sonic, v = c_s; docs/method.md §8.1)
    k = int(np.argmin(np.abs(x)))
    out["v_at_origin"] = float(a["vel"][k, 0])
    out["v_at_origin_exact"] = float(ex["vx"][k])
    return out


SCENES = [Scene(name="vacuum1d", description="hot gas at rest (H0 = 11/6, Γ = 5/3) expanding into vacuum",
                dim=1, params=PARAMS, build=build, diagnostics=diagnose, exact=exact,
                reference="docs/method.md §8.1, §8.4", validate=_validate,
                # h of the front particles may grow to 0.05 (a tenth of the column; 80 initial
                # spacings at 800 particles): with only the relative cap (4 initial h) the front
                # decoupled at a fixed density and max γ stopped at 2.244 for 800–3200 particles
                numerics={"h_max": 0.05})]
