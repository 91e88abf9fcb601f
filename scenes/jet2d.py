"""Hot gas escaping from a reservoir through an opening into vacuum (method spec §7, §8).

Geometry (2D, lengths in units where the reservoir width is ``width``):

    reservoir  x ∈ [−length, 0], |y| ≤ width/2, gas at rest with n₀ = 1 and H₀ (P₀ = n₀(H₀−1)/X);
    nozzle     a channel x ∈ [0, wall], |y| < aperture/2 through a wall of thickness ``wall``;
    outside    the half-plane x > wall: empty (vacuum), bounded only by the wall's outer face.

All walls are reflecting mirror-ghost walls (boundaries.Walls); beyond the outer face nothing is
modelled — no particles, no outer boundary.  The reservoir is much larger than the aperture
(default 10×), so the rarefaction that drains it spreads in 2D and the flow at the opening turns
quasi-steady after a few aperture sound-crossing times and stays so until the rarefaction returns
from the back wall (≈ 2·length/c_s0).  That is the measuring window: we chose a big reservoir over
an inflow boundary because it needs no model of the stagnation state and keeps Σνe exactly
conserved (static walls do no work).

Analytic targets (method spec §8): the first gas out approaches the 1D vacuum limit
γ_max = cosh y_max (3.779 for H₀ = 11/6, Γ = 5/3; 26.5 for H₀ = 3, Γ = 4/3); the steady outflow
is sonic at the opening with γ* from the cubic H*³ − (2−Γ)H₀²H* − (Γ−1)H₀² = 0 (1.1528), and
accelerates along the axis towards the Bernoulli limit γH = H₀.
"""
from __future__ import annotations

import math

import numpy as np

from taichi_srsph import diagnostics, lattice
from taichi_srsph.boundaries import Walls
from taichi_srsph.config import ConfigError, Param
from taichi_srsph.scene import Scene
from taichi_srsph.simulation import Setup
from taichi_srsph.state import FLUID

BIG = 1.0e3


def _params(H0, gamma_ad, t_end):
    return {
        "H0": Param(H0, float, "enthalpy per baryon of the reservoir gas", lo=1.0, open_lo=True),
        "gamma_ad": Param(gamma_ad, float, "adiabatic index Γ", lo=1.0, hi=2.0, open_lo=True),
        "n0": Param(1.0, float, "reservoir rest-frame density", lo=0.0, open_lo=True),
        "aperture": Param(0.16, float, "width of the opening", lo=0.0, open_lo=True),
        "length": Param(1.0, float, "reservoir length (x)", lo=0.0, open_lo=True),
        "width": Param(1.6, float, "reservoir width (y)", lo=0.0, open_lo=True),
        "wall": Param(0.08, float, "wall thickness = nozzle channel length", lo=0.0, open_lo=True),
        "particles": Param(20000, int, "total number of particles", lo=500, hi=10**8),
        "t_end": Param(t_end, float, "end time", lo=0.0, open_lo=True),
        "view": Param(1.2, float, "movie: distance shown beyond the opening", lo=0.1),
    }


def X(p):
    return p["gamma_ad"] / (p["gamma_ad"] - 1.0)


def throat_state(H0, gamma_ad):
    """Steady sonic throat (method spec §8.3): real root of H³ − (2−Γ)H₀²H − (Γ−1)H₀² = 0."""
    roots = np.roots([1.0, 0.0, -(2.0 - gamma_ad) * H0 ** 2, -(gamma_ad - 1.0) * H0 ** 2])
    H = float(max(r.real for r in roots if abs(r.imag) < 1e-9))
    lorentz = H0 / H
    v = math.sqrt(1.0 - 1.0 / lorentz ** 2)
    n_ratio = ((H - 1.0) / (H0 - 1.0)) ** (1.0 / (gamma_ad - 1.0))  # isentrope
    p_ratio = n_ratio * (H - 1.0) / (H0 - 1.0)
    return {"H": H, "lorentz": lorentz, "v": v, "n_ratio": n_ratio, "p_ratio": p_ratio,
            "mach": 1.0, "flux_ratio": lorentz * n_ratio * v}


def geometry(p):
    """Wall segments (p0, p1, normal into the fluid, depth) and concave corners."""
    L, W, a, T = p["length"], p["width"], p["aperture"], p["wall"]
    hw, ha = 0.5 * W, 0.5 * a
    side = hw - ha
    segs = [
        ((-L, -hw), (-L, hw), (1, 0), BIG),  # back wall
        ((-L, hw), (0, hw), (0, -1), BIG),  # top
        ((-L, -hw), (0, -hw), (0, 1), BIG),  # bottom
        ((0, ha), (0, hw), (-1, 0), T),  # inner face, top part
        ((0, -hw), (0, -ha), (-1, 0), T),  # inner face, bottom part
        ((0, ha), (T, ha), (0, -1), side),  # nozzle channel, top
        ((0, -ha), (T, -ha), (0, 1), side),  # nozzle channel, bottom
        ((T, ha), (T, BIG), (1, 0), T),  # outer face, top
        ((T, -BIG), (T, -ha), (1, 0), T),  # outer face, bottom
    ]
    corners = [((-L, hw), (1, 0), (0, -1)), ((-L, -hw), (1, 0), (0, 1)),
               ((0, hw), (0, -1), (-1, 0)), ((0, -hw), (0, 1), (-1, 0))]
    return segs, corners


def _validate(p):
    if p["aperture"] >= p["width"]:
        raise ConfigError(f"aperture={p['aperture']} must be smaller than width={p['width']}")


def build(p) -> Setup:
    L, W, a, T = p["length"], p["width"], p["aperture"], p["wall"]
    area = L * W + T * a
    dx = lattice.spacing_for_count(area, p["particles"])
    res, _, dy = lattice.triangular_box(-L, 0.0, -0.5 * W, 0.5 * W, dx)
    nx = max(1, int(round(T / dx)))
    chan, _, _ = lattice.triangular_box(0.0, T, -0.5 * a, 0.5 * a, T / nx)
    x = np.concatenate([res, chan])
    m = len(x)
    p0 = p["n0"] * (p["H0"] - 1.0) / X(p)
    nu = p["n0"] * area / m
    segs, corners = geometry(p)
    walls = Walls(2, segs, corners)
    return Setup(dim=2, vdim=2, x=x, vel=np.zeros((m, 2)), p=np.full(m, p0), nu=np.full(m, nu),
                 kind=np.full(m, FLUID, np.int32), h0=np.full(m, dx), boundaries=[walls],
                 box=((-L, T + p["view"]), (-0.5 * W, 0.5 * W)))


def _opening(a, p, plane=None):
    """Flux-weighted averages over particles crossing the plane x = ``plane`` (default: the
    outer end of the nozzle, x = wall; x = 0 is its inner end) within the aperture."""
    x, y = a["x"][:, 0], a["x"][:, 1]
    h = a["h"]
    plane = p["wall"] if plane is None else plane
    sel = (np.abs(x - plane) < h) & (np.abs(y) < 0.5 * p["aperture"])
    vx = a["vel"][sel, 0]
    w = a["nu"][sel] * np.maximum(vx, 0.0) / h[sel]
    if w.sum() <= 0:
        return None
    lorentz, n, pr, cs = a["lorentz"][sel], a["n"][sel], a["p"][sel], a["cs"][sel]
    v = np.sqrt(np.sum(a["vel"][sel] ** 2, axis=1))
    mach = lorentz * v / (cs / np.sqrt(1.0 - cs ** 2))
    p0 = p["n0"] * (p["H0"] - 1.0) / X(p)
    avg = lambda q: float(np.sum(w * q) / np.sum(w))  # noqa: E731
    return {"mach": avg(mach), "lorentz": avg(lorentz), "n_ratio": avg(n / p["n0"]),
            "p_ratio": avg(pr / p0), "particles": int(sel.sum())}


def _axis_profile(a, p, bins=12):
    x, y = a["x"][:, 0], a["x"][:, 1]
    sel = (np.abs(y) < 0.25 * p["aperture"]) & (x > p["wall"])
    if sel.sum() < 3:
        return []
    edges = np.linspace(p["wall"], x[sel].max(), bins + 1)
    out = []
    bern = a["lorentz"] * a["H"] / p["H0"]
    for lo, hi in zip(edges[:-1], edges[1:]):
        s = sel & (x >= lo) & (x < hi)
        if s.sum() >= 2:
            out.append({"x": float(0.5 * (lo + hi)), "bernoulli": float(np.median(bern[s])),
                        "lorentz": float(np.median(a["lorentz"][s])),
                        "H": float(np.median(a["H"][s])), "particles": int(s.sum())})
    return out


def _ejecta(a, p):
    out_sel = a["x"][:, 0] > p["wall"]
    if not out_sel.any():
        return {"baryon_fraction_out": 0.0}
    lor, nu = a["lorentz"][out_sel], a["nu"][out_sel]
    res = {"baryon_fraction_out": float(nu.sum() / a["nu"].sum()), "max_lorentz": float(lor.max())}
    for f in (1e-1, 1e-2, 1e-3):
        res[f"lorentz_fastest_{f:g}"] = diagnostics.lorentz_at_fraction(lor, nu, f)
    return res


def sample(sim, p, a):
    """One time-series row (called at every movie frame / diagnostics sample)."""
    return {"t": sim.time, "opening": _opening(a, p), "opening_inner": _opening(a, p, 0.0),
            "ejecta": _ejecta(a, p)}


def diagnose(sim, p, a, series=None):
    throat = throat_state(p["H0"], p["gamma_ad"])
    out = {
        "exact": {"throat": throat, "lorentz_1d_vacuum_limit": diagnostics.vacuum_front_lorentz(p["H0"], p["gamma_ad"]),
                  "bernoulli_limit": p["H0"]},
        "final": sample(sim, p, a),
        "axis_profile": _axis_profile(a, p),
    }
    if series:
        # steady phase: the second half of the run (the outflow is quasi-steady after a few
        # aperture sound-crossing times, ≈ 0.1–0.3)
        for name in ("opening", "opening_inner"):
            late = [r for r in series if r["t"] >= 0.5 * sim.time and r.get(name)]
            if late:
                st = {k: float(np.mean([r[name][k] for r in late])) for k in ("mach", "lorentz", "n_ratio", "p_ratio")}
                st.update({"window": [late[0]["t"], late[-1]["t"]], "samples": len(late),
                           "lorentz_relerr": abs(st["lorentz"] / throat["lorentz"] - 1),
                           "mach_relerr": abs(st["mach"] - 1.0)})
                out["steady_" + name] = st
        out["series"] = series
    prof = out["axis_profile"]
    if prof:
        far = prof[len(prof) // 2:]
        out["axis_far"] = {"bernoulli": float(np.median([r["bernoulli"] for r in far])),
                           "lorentz": float(np.median([r["lorentz"] for r in far]))}
    return out


def _scene(name, description, H0, gamma_ad, t_end):
    vmax = 1.0 + 1.2 * (diagnostics.vacuum_front_lorentz(H0, gamma_ad) - 1.0) ** 0.5
    return Scene(name=name, description=description, dim=2, params=_params(H0, gamma_ad, t_end),
                 build=build, diagnostics=diagnose, reference="method spec §7–§8", validate=_validate,
                 sample=sample, report=report,
                 movie={"field": "lorentz", "log": True, "vmin": 1.0, "vmax": max(H0 * 1.3, vmax),
                        "cmap": "plasma"})


def report(out, p, diag):
    """jet_diagnostics.png: opening state, ejecta Lorentz factors and axis profile; series JSON."""
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = diag.get("series", [])
    with open(out / "timeseries.json", "w") as fh:
        json.dump(series, fh)
    throat = diag["exact"]["throat"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    t = [r["t"] for r in series if r["opening"]]
    ax = axes[0]
    for key, ref, lab in (("mach", 1.0, "Mach γv/(γ_s c_s)"), ("lorentz", throat["lorentz"], "γ"),
                          ("n_ratio", throat["n_ratio"], "n/n₀"), ("p_ratio", throat["p_ratio"], "P/P₀")):
        line, = ax.plot(t, [r["opening"][key] for r in series if r["opening"]], label=lab)
        ax.axhline(ref, color=line.get_color(), ls=":", lw=1)
    ax.set_xlabel("t"); ax.set_title("flux-weighted state at the opening (dotted: steady throat)")
    ax.legend(fontsize=8)
    ax = axes[1]
    te = [r["t"] for r in series if "max_lorentz" in r["ejecta"]]
    for key, lab in (("max_lorentz", "max"), ("lorentz_fastest_0.001", "fastest 10⁻³"),
                     ("lorentz_fastest_0.01", "fastest 10⁻²"), ("lorentz_fastest_0.1", "fastest 10⁻¹")):
        ax.plot(te, [r["ejecta"][key] for r in series if "max_lorentz" in r["ejecta"]], label=lab)
    ax.axhline(diag["exact"]["lorentz_1d_vacuum_limit"], color="k", ls="--", lw=1, label="1D vacuum limit")
    ax.axhline(diag["exact"]["bernoulli_limit"], color="k", ls=":", lw=1, label="Bernoulli limit H₀")
    ax.set_xlabel("t"); ax.set_ylabel("γ"); ax.set_title("ejecta Lorentz factor by baryon fraction")
    ax.legend(fontsize=8)
    ax = axes[2]
    prof = diag.get("axis_profile", [])
    ax.plot([r["x"] for r in prof], [r["bernoulli"] for r in prof], "o-", label="γH/H₀")
    ax.plot([r["x"] for r in prof], [r["lorentz"] for r in prof], "s-", label="γ")
    ax.axhline(1.0, color="k", ls=":", lw=1)
    ax.axhline(diag["exact"]["bernoulli_limit"], color="k", ls="--", lw=1)
    ax.set_xlabel("x (axis, beyond the opening)"); ax.set_title(f"axis at t = {diag['final']['t']:.3g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "jet_diagnostics.png", dpi=90)
    plt.close(fig)


SCENES = [
    _scene("jet2d", "hot gas (H0 = 11/6, Γ = 5/3) escaping through an opening into vacuum", 11.0 / 6.0,
           5.0 / 3.0, 1.0),
    _scene("jet2d_hot", "the same with H0 = 3, Γ = 4/3 (1D vacuum limit γ = 26.5, Bernoulli 3)", 3.0,
           4.0 / 3.0, 1.0),
]
