"""Hot gas escaping from a reservoir through an opening into vacuum (docs/method.md §7, §8).

Geometry (2D, lengths in units where the reservoir width is ``width``):

    reservoir  x ∈ [−length, 0], |y| ≤ width/2, gas at rest with n₀ = 1 and H₀ (P₀ = n₀(H₀−1)/X);
    nozzle     a channel x ∈ [0, wall], |y| < aperture/2 through a wall of thickness ``wall``;
    outside    the half-plane x > wall: empty (vacuum), bounded only by the wall's outer face.

All walls are reflecting mirror-ghost walls (boundaries.Walls); beyond the outer face nothing is
modelled — no particles, no outer boundary.  Pairs are not tested for line of sight: the wall
must be thicker than the force cut-off 3√2 h, or gas lying along the outer face can act on the
reservoir gas through it.  The default 0.08 is 5.7 h of the reservoir gas at 2×10⁴ particles
(2.2 h at 3000); the expanded gas outside has larger h.

Why a big reservoir and no inflow boundary: the reservoir is 10× wider than the aperture, so the
rarefaction that drains it spreads in 2D and the flow at the opening turns quasi-steady after a
few aperture sound-crossing times; it stays so until the rarefaction returns from the side walls
(t ≈ 2·(width/2)/c_s0 ≈ 2.9).  It needs no model of the stagnation state and keeps Σνe exactly
conserved (static walls do no work).  Its cost: while the 2D rarefaction drains the reservoir
the stagnation state feeding the opening sags (unsteady Bernoulli, d(γH)/dt = ∂ₜP/N < 0) and
recovers slowly — measured γH/H₀ near the opening 0.92 at t = 0.5, 0.98 at 1, 0.99 at 1.5 —
which is why the default run lasts to t = 2 and the steady phase is its second half.

The opening is the nozzle channel (width ``aperture``, length ``wall``): the state "at the
opening" is flux-weighted over the whole channel; the entrance and exit planes and the sonic
plane (where the flux-weighted Mach number crosses 1) are reported beside it.

Analytic targets (docs/method.md §8): the first gas out approaches the 1D vacuum limit
γ_max = cosh y_max (3.779 for H₀ = 11/6, Γ = 5/3; 26.5 for H₀ = 3, Γ = 4/3); the steady outflow
is sonic at the opening with γ* from the cubic H*³ − (2−Γ)H₀²H* − (Γ−1)H₀² = 0 (1.1528), and
accelerates along the axis towards the Bernoulli limit γH = H₀.
"""
from __future__ import annotations

import numpy as np

from taichi_srsph import analytic, diagnostics, lattice, reports
from taichi_srsph.boundaries import Walls
from taichi_srsph.config import ConfigError, Param
from taichi_srsph.scene import Scene, Setup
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
    res, dxr, dyr = lattice.triangular_box(-L, 0.0, -0.5 * W, 0.5 * W, dx)
    nx = max(1, int(round(T / dx)))
    chan, dxc, dyc = lattice.triangular_box(0.0, T, -0.5 * a, 0.5 * a, T / nx)
    x = np.concatenate([res, chan])
    m = len(x)
    p0 = p["n0"] * (p["H0"] - 1.0) / X(p)
    # ν = n₀ × each lattice's own cell area: the channel's lattice is fitted to the channel
    # (spacing wall/nx, rows rounded to the aperture), so its cells differ from the reservoir's
    # by up to ≈ 10 %; with one ν for all the channel gas started at n = 0.907 n₀ and
    # H = 1.919 instead of 11/6 at 2×10⁴ particles (hotter gas first out of the opening)
    nu = np.concatenate([np.full(len(res), p["n0"] * dxr * dyr), np.full(len(chan), p["n0"] * dxc * dyc)])
    segs, corners = geometry(p)
    walls = Walls(2, segs, corners)
    return Setup(dim=2, vdim=2, x=x, vel=np.zeros((m, 2)), p=np.full(m, p0), nu=nu,
                 kind=np.full(m, FLUID, np.int32), h0=np.full(m, dx), boundaries=[walls],
                 box=((-L, T + p["view"]), (-0.5 * W, 0.5 * W)))


def _flux_average(a, p, sel):
    """Baryon-flux-weighted averages (weights νᵢ max(vˣᵢ, 0)/hᵢ: each particle's share of the flux
    through a plane it straddles) of Mach γv/(γ_s c_s), γ, n/n₀, P/P₀ and γH/H₀ over ``sel``."""
    vx = a["vel"][sel, 0]
    w = a["nu"][sel] * np.maximum(vx, 0.0) / a["h"][sel]
    if not sel.any() or w.sum() <= 0:
        return None
    lorentz, n, pr, cs = a["lorentz"][sel], a["n"][sel], a["p"][sel], a["cs"][sel]
    v = np.sqrt(np.sum(a["vel"][sel] ** 2, axis=1))
    mach = lorentz * v / (cs / np.sqrt(1.0 - cs ** 2))
    p0 = p["n0"] * (p["H0"] - 1.0) / X(p)
    avg = lambda q: float(np.sum(w * q) / np.sum(w))  # noqa: E731
    return {"mach": avg(mach), "lorentz": avg(lorentz), "n_ratio": avg(n / p["n0"]), "p_ratio": avg(pr / p0),
            "bernoulli": avg(lorentz * a["H"][sel] / p["H0"]), "particles": int(sel.sum())}


def _in_aperture(a, p):
    """Inside the opening's cross-section: |y| < aperture/2 (and |z| < aperture/2 in 3D: the
    square opening of jet3d)."""
    return np.all(np.abs(a["x"][:, 1:]) < 0.5 * p["aperture"], axis=1)


def _plane(a, p, plane):
    """Flux-weighted state of the particles straddling the plane x = ``plane`` (|x − plane| < h)
    within the aperture; x = 0 is the inner end of the nozzle channel, x = wall its outer end."""
    return _flux_average(a, p, (np.abs(a["x"][:, 0] - plane) < a["h"]) & _in_aperture(a, p))


def _channel(a, p):
    """The opening: the flux-weighted state over the whole nozzle channel 0 ≤ x ≤ wall (the
    aperture through a wall of finite thickness; in steady flow every cross-section carries
    the same flux, so this is the mean of the plane averages along the channel)."""
    x = a["x"][:, 0]
    return _flux_average(a, p, (x >= 0.0) & (x <= p["wall"]) & _in_aperture(a, p))


#: equally spaced planes x = 0 … wall across the nozzle channel (entrance first, exit last)
CHANNEL_PLANES = 9


def _planes(a, p):
    """(x, flux-weighted state) on the CHANNEL_PLANES planes across the channel."""
    xs = np.linspace(0.0, p["wall"], CHANNEL_PLANES)
    return xs, [_plane(a, p, x) for x in xs]


def _sonic(planes, p):
    """Where along the channel the flux-weighted Mach number crosses 1 (linear interpolation
    between the plane averages of :func:`_planes`), and the state there; None if it does not."""
    xs, rows = planes
    if any(r is None for r in rows):
        return None
    m = np.array([r["mach"] for r in rows])
    k = np.where((m[:-1] < 1.0) & (m[1:] >= 1.0))[0]
    if len(k) == 0:
        return None
    k = int(k[0])
    f = (1.0 - m[k]) / (m[k + 1] - m[k])
    out = {key: float((1 - f) * rows[k][key] + f * rows[k + 1][key])
           for key in ("mach", "lorentz", "n_ratio", "p_ratio", "bernoulli")}
    out["x_over_wall"] = float((xs[k] + f * (xs[k + 1] - xs[k])) / p["wall"])
    return out


def _stagnation(a, p):
    """Median γH/H₀ of the reservoir gas a ≤ r ≤ 2a from the opening (a = aperture): the
    stagnation state that feeds the nozzle, which sags while the 2D rarefaction drains the
    reservoir (unsteady Bernoulli: d(γH)/dt = ∂ₜP/N < 0 there)."""
    x = a["x"][:, 0]
    r = np.hypot(x, np.linalg.norm(a["x"][:, 1:], axis=1))
    sel = (x < 0.0) & (r >= p["aperture"]) & (r <= 2.0 * p["aperture"])
    if not sel.any():
        return None
    return float(np.median(a["lorentz"][sel] * a["H"][sel] / p["H0"]))


def _axis(a, p):
    """Particles on the jet axis (|y| < aperture/4, and |z| in 3D) beyond the opening."""
    return np.all(np.abs(a["x"][:, 1:]) < 0.25 * p["aperture"], axis=1) & (a["x"][:, 0] > p["wall"])


def _axis_profile(a, p, bins=12, sel=None):
    x = a["x"][:, 0]
    sel = _axis(a, p) if sel is None else sel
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


#: "cooled" gas on the axis: thermal part of the enthalpy below this (H − 1 < 0.1; H₀ − 1 = 0.83)
COOLED_H = 1.1


def _axis_steady(a, p, t, t_start):
    """Axis gas that left the opening during the steady window: its exit time estimated as
    t − (x − wall)/vˣ is ≥ t_start (the gas accelerates, so the true exit time is earlier and
    the selection errs towards older gas).  Medians of γH/H₀, and γ where the gas has cooled."""
    x, vx = a["x"][:, 0], a["vel"][:, 0]
    sel = _axis(a, p) & (vx > 0)
    sel &= t - (x - p["wall"]) / np.where(vx > 0, vx, 1.0) >= t_start
    if sel.sum() < 3:
        return None
    bern = a["lorentz"] * a["H"] / p["H0"]
    cooled = sel & (a["H"] < COOLED_H)
    out = {"bernoulli": float(np.median(bern[sel])), "bernoulli_min": float(np.min(bern[sel])),
           "particles": int(sel.sum()), "x_max": float(x[sel].max()), "profile": _axis_profile(a, p, 8, sel)}
    if cooled.sum() >= 2:
        out.update({"cooled_lorentz": float(np.median(a["lorentz"][cooled])), "cooled_particles": int(cooled.sum()),
                    "cooled_H": float(np.median(a["H"][cooled]))})
    return out


def _ejecta(a, p):
    out_sel = a["x"][:, 0] > p["wall"]
    if not out_sel.any():
        return {"baryon_fraction_out": 0.0}
    lor, nu = a["lorentz"][out_sel], a["nu"][out_sel]
    res = {"baryon_fraction_out": float(nu.sum() / a["nu"].sum()), "max_lorentz": float(lor.max()),
           "particles_out": int(out_sel.sum()),
           # the share of the conserved energy Σνe that has left through the opening
           "energy_fraction_out": float(np.sum(nu * a["e"][out_sel]) / np.sum(a["nu"] * a["e"]))}
    for f in (1e-1, 1e-2, 1e-3):
        res[f"lorentz_fastest_{f:g}"] = diagnostics.lorentz_at_fraction(lor, nu, f)
    return res


#: time-series keys of the nozzle state averaged over the steady window
NOZZLE_KEYS = ("opening", "entrance", "exit", "sonic")


def sample(sim, p, a):
    """One time-series row (called at every movie frame / diagnostics sample)."""
    planes = _planes(a, p)
    return {"t": sim.time, "opening": _channel(a, p), "entrance": planes[1][0], "exit": planes[1][-1],
            "sonic": _sonic(planes, p), "stagnation_bernoulli": _stagnation(a, p),
            "ejecta": _ejecta(a, p)}


def diagnose(sim, p, a, series=None):
    """Steady phase = the second half of the run (t ≥ t_end/2): by then the outflow at the
    opening has settled (after a few aperture sound-crossing times) and the stagnation state
    feeding it has recovered to within ~2 % of H₀ (it sags while the 2D rarefaction drains the
    reservoir; measured γH/H₀ 0.92 at t = 0.5, 0.98 at 1, 0.99 at 1.5); the rarefaction returns
    from the side walls only at t ≈ 2·(width/2)/c_s0 ≈ 2.9."""
    throat = analytic.throat_state(p["H0"], p["gamma_ad"])
    t_start = 0.5 * sim.time
    out = {
        "exact": {"throat": throat, "lorentz_1d_vacuum_limit": analytic.vacuum_front_lorentz(p["H0"], p["gamma_ad"]),
                  "bernoulli_limit": p["H0"]},
        "final": sample(sim, p, a),
        "axis_profile": _axis_profile(a, p),
        "axis_steady": _axis_steady(a, p, sim.time, t_start),
        "opening_definition": ("flux-weighted over the nozzle channel 0 ≤ x ≤ wall, |y| < aperture/2 "
                               "(weights ν max(vˣ, 0)/h); entrance/exit: particles within h of x = 0 / wall"),
    }
    if series:
        late = [r for r in series if r["t"] >= t_start]
        for name in NOZZLE_KEYS:
            rows = [r[name] for r in late if r.get(name)]
            if rows:
                keys = [k for k in ("mach", "lorentz", "n_ratio", "p_ratio", "bernoulli", "x_over_wall") if k in rows[0]]
                st = {k: float(np.mean([r[k] for r in rows])) for k in keys}
                st.update({"window": [t_start, late[-1]["t"]], "samples": len(rows),
                           "lorentz_relerr": abs(st["lorentz"] / throat["lorentz"] - 1),
                           "mach_relerr": abs(st["mach"] - 1.0)})
                out["steady_" + name] = st
        stag = [r["stagnation_bernoulli"] for r in late if r.get("stagnation_bernoulli")]
        if stag:
            out["steady_stagnation_bernoulli"] = float(np.mean(stag))
        out["series"] = series
    return out


def _scene(name, description, H0, gamma_ad, t_end):
    vmax = 1.0 + 1.2 * (analytic.vacuum_front_lorentz(H0, gamma_ad) - 1.0) ** 0.5
    return Scene(name=name, description=description, dim=2, params=_params(H0, gamma_ad, t_end),
                 build=build, diagnostics=diagnose, reference="docs/method.md §7–§8", validate=_validate,
                 sample=sample, report=reports.jet_report,
                 # h of the expanded gas may grow to the length 0.05 (≈ aperture/3: the cap the
                 # default 2×10⁴ run has from h_cap = 4 initial h); a cap relative to the initial
                 # spacing alone shrinks with resolution and stops the front's acceleration at a
                 # fixed density ratio (max γ of jet2d_hot: 3.871 / 3.873 at 5×10⁴ / 10⁵)
                 numerics={"h_max": 0.05},
                 movie={"field": "lorentz", "log": True, "vmin": 1.0, "vmax": max(H0 * 1.3, vmax),
                        "cmap": "plasma"})


SCENES = [
    _scene("jet2d", "hot gas (H0 = 11/6, Γ = 5/3) escaping through an opening into vacuum", 11.0 / 6.0,
           5.0 / 3.0, 2.0),
    _scene("jet2d_hot", "the same with H0 = 3, Γ = 4/3 (1D vacuum limit γ = 26.5, Bernoulli 3)", 3.0,
           4.0 / 3.0, 2.0),
]
