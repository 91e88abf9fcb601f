"""The jet scene in 3D: hot gas escaping from a box through a square opening into vacuum
(docs/method.md §7, §8; the 2D scene and its reasoning: ``jet2d``).

Geometry (3D; x along the jet, y and z across it):

    reservoir  x ∈ [−length, 0], |y|, |z| ≤ width/2, gas at rest with n₀ = 1 and H₀;
    nozzle     a channel x ∈ [0, wall], |y|, |z| < aperture/2 through a wall of thickness ``wall``;
    outside    the half-space x > wall: empty (vacuum), bounded only by the wall's outer face.

Why a square opening: the walls are mirror-ghost walls (boundaries.Walls3D), and their exact
energy conservation rests on planar mirror images that come with mirror partners (each wall
pair (i, image of j) has (j, image of i): :func:`boundaries.sees`).  A circular channel would
need curved or faceted faces, whose images are not each other's partners across facets, so
Σνe would no longer be exact; planar faces keep it at round-off.  The square's side is
``aperture`` (the full width, as in 2D).  Its 17 faces, 16 concave edges and 8 concave corners
make 41 wall images; the rectangles that tile the inner and the outer face around the opening
share one image-mask bit per face (35 bits: the mask is 64-bit).

Resolution and cost: a 3D particle has ≈ 6× the pairs of a 2D one, and the reservoir's volume
grows as width², so the defaults (preset ``cpu``) are a smaller reservoir than jet2d's (width 4
apertures, length 2.5) at 1.6×10⁴ particles on a rectangular lattice (mirror-symmetric at every
wall: a uniform reservoir is exactly at rest up to its edges and corners); the opening is then
7.3 lattice spacings wide.  The rarefaction that drains the reservoir spreads in 3D, so the
stagnation state recovers sooner than in 2D, and it returns from the side walls at
t ≈ 2·(width/2)/c_s0 ≈ 1.2; the default run lasts to t = 1 and its second half is the steady
phase (``diagnose``).  The scheme defaults (:data:`NUMERICS`) are the adaptive pair solver and
h ≤ 2 initial h (docs/jet3d.md gives the measurements behind both).  The wall must stay thicker
than the force reach 3√2 h of the reservoir gas: ``summary.json`` reports the ratio
(``wall_over_force_reach``); as in 2D, the expanded gas beyond the opening has wider kernels
that reach through the wall (no line-of-sight test).

Diagnostics are jet2d's, taken over the square cross-section: the flux-weighted state over the
channel and on planes across it, the sonic plane, γH/H₀ along the axis (|y|, |z| < aperture/4),
the ejecta's Lorentz-factor quantiles against the 1D vacuum limit, and the energy drift.

GPU-scale presets (``preset``) keep the reservoir and raise the count: ``gpu1m`` (10⁶
particles: 29 spacings across the opening) and ``gpu6m`` (6×10⁶: 53).  jet2d's reservoir
(``width=1.6 length=1 t_end=2``, the rarefaction returning at t ≈ 2.9) at 6×10⁶ particles has
21 spacings across the opening.
"""
from __future__ import annotations

import numpy as np

from taichi_srsph import analytic, lattice, reports
from taichi_srsph.boundaries import Walls3D
from taichi_srsph.config import Param
from taichi_srsph.scene import Scene, Setup
from taichi_srsph.state import FLUID

from . import jet2d

BIG = jet2d.BIG

#: named resolutions: particles, reservoir width and length, end time (``preset``)
PRESETS = {
    "cpu": {"particles": 16000, "width": 0.64, "length": 0.4, "t_end": 1.0},
    "gpu1m": {"particles": 1_000_000, "width": 0.64, "length": 0.4, "t_end": 1.0},
    "gpu6m": {"particles": 6_000_000, "width": 0.64, "length": 0.4, "t_end": 1.0},
}


def _params(H0, gamma_ad):
    base = jet2d._params(H0, gamma_ad, None)
    cpu = PRESETS["cpu"]
    base.update({
        "preset": Param("cpu", str, "resolution preset: cpu (2 cores, minutes), gpu1m (10⁶), gpu6m (6×10⁶);"
                        " particles, width, length and t_end given explicitly win", choices=tuple(PRESETS)),
        "particles": Param(None, int, f"total number of particles (preset cpu: {cpu['particles']})",
                           lo=500, hi=10**9),
        "width": Param(None, float, f"reservoir width (y and z; preset cpu: {cpu['width']})", lo=0.0,
                       open_lo=True),
        "length": Param(None, float, f"reservoir length (x; preset cpu: {cpu['length']})", lo=0.0, open_lo=True),
        "t_end": Param(None, float, f"end time (preset cpu: {cpu['t_end']})", lo=0.0, open_lo=True),
        "aperture": Param(0.16, float, "side of the square opening", lo=0.0, open_lo=True),
        "wall": Param(0.1, float, "wall thickness = nozzle channel length", lo=0.0, open_lo=True),
        "view": Param(1.0, float, "movie: distance shown beyond the opening", lo=0.1),
        "slice_z": Param(0.0, float, "movie: z of the slice shown beside the projection"),
    })
    return base


def _derive(p):
    """Fill particles, width, length and t_end from the preset where not given."""
    for key, value in PRESETS[p["preset"]].items():
        if p.get(key) is None:
            p[key] = value


def geometry(p):
    """Faces (p0, normal into the fluid, (u1, L1), (u2, L2), depth[, group]), concave edges
    (point, n1, n2, direction, length[, depth]) and concave corners (point, n1, n2, n3[, depth]).
    The back wall, and the edges and corners of the reservoir, image gas only up to ``length``
    in front of them: the reservoir, not the outflow beyond the wall (whose wide kernels would
    otherwise set their image radius)."""
    L, W, a, T = p["length"], p["width"], p["aperture"], p["wall"]
    hw, ha = 0.5 * W, 0.5 * a
    side = hw - ha
    ex, ey, ez = np.eye(3)
    faces = [
        ((-L, -hw, -hw), ex, (ey, W), (ez, W), L),  # back wall (in front of it: the reservoir only)
        ((-L, hw, -hw), -ey, (ex, L), (ez, W), BIG),  # side walls
        ((-L, -hw, -hw), ey, (ex, L), (ez, W), BIG),
        ((-L, -hw, hw), -ez, (ex, L), (ey, W), BIG),
        ((-L, -hw, -hw), ez, (ex, L), (ey, W), BIG),
        # inner face x = 0 around the opening: four rectangles
        ((0, ha, -hw), -ex, (ey, side), (ez, W), T, "inner"),
        ((0, -hw, -hw), -ex, (ey, side), (ez, W), T, "inner"),
        ((0, -ha, ha), -ex, (ey, a), (ez, side), T, "inner"),
        ((0, -ha, -hw), -ex, (ey, a), (ez, side), T, "inner"),
        # the channel
        ((0, ha, -ha), -ey, (ex, T), (ez, a), side),
        ((0, -ha, -ha), ey, (ex, T), (ez, a), side),
        ((0, -ha, ha), -ez, (ex, T), (ey, a), side),
        ((0, -ha, -ha), ez, (ex, T), (ey, a), side),
        # outer face x = wall around the opening, out to BIG
        ((T, ha, -BIG), ex, (ey, BIG - ha), (ez, 2 * BIG), T, "outer"),
        ((T, -BIG, -BIG), ex, (ey, BIG - ha), (ez, 2 * BIG), T, "outer"),
        ((T, -ha, ha), ex, (ey, a), (ez, BIG - ha), T, "outer"),
        ((T, -ha, -BIG), ex, (ey, a), (ez, BIG - ha), T, "outer"),
    ]
    edges = []
    for sy in (1, -1):  # back wall with the y sides, and the inner face with them (along z)
        edges.append(((-L, sy * hw, -hw), ex, -sy * ey, ez, W, L))
        edges.append(((0, sy * hw, -hw), -ex, -sy * ey, ez, W, L))
    for sz in (1, -1):  # ... with the z sides (along y)
        edges.append(((-L, -hw, sz * hw), ex, -sz * ez, ey, W, L))
        edges.append(((0, -hw, sz * hw), -ex, -sz * ez, ey, W, L))
    for sy in (1, -1):  # side-side edges of the reservoir and of the channel (along x)
        for sz in (1, -1):
            edges.append(((-L, sy * hw, sz * hw), -sy * ey, -sz * ez, ex, L))
            edges.append(((0, sy * ha, sz * ha), -sy * ey, -sz * ez, ex, T))
    corners = [((x0, sy * hw, sz * hw), nx, -sy * ey, -sz * ez, L)
               for x0, nx in ((-L, ex), (0.0, -ex)) for sy in (1, -1) for sz in (1, -1)]
    return faces, edges, corners


def outline(p):
    """The walls' cross-section in the plane z = 0 (jet2d's segments)."""
    segs, _ = jet2d.geometry(p)
    return [np.array([p0, p1], float) for p0, p1, _, _ in segs]


def spacing(p) -> float:
    """The lattice spacing asked for: ``particles`` in the reservoir and channel volume."""
    L, W, a, T = p["length"], p["width"], p["aperture"], p["wall"]
    return lattice.cubic_spacing_for_count(L * W * W + T * a * a, p["particles"])


def build(p) -> Setup:
    L, W, a, T = p["length"], p["width"], p["aperture"], p["wall"]
    hw, ha = 0.5 * W, 0.5 * a
    dx = spacing(p)
    res, sr = lattice.cubic_box((-L, -hw, -hw), (0.0, hw, hw), dx)
    chan, sc = lattice.cubic_box((0.0, -ha, -ha), (T, ha, ha), dx)
    x = np.concatenate([res, chan])
    m = len(x)
    p0 = p["n0"] * (p["H0"] - 1.0) / jet2d.X(p)
    # ν = n₀ × each lattice's own cell volume (the channel's lattice is fitted to the channel)
    nu = np.concatenate([np.full(len(res), p["n0"] * np.prod(sr)), np.full(len(chan), p["n0"] * np.prod(sc))])
    faces, edges, corners = geometry(p)
    walls = Walls3D(faces, edges, corners, outline=outline(p))
    return Setup(dim=3, vdim=3, x=x, vel=np.zeros((m, 3)), p=np.full(m, p0), nu=nu,
                 kind=np.full(m, FLUID, np.int32), h0=np.full(m, dx), boundaries=[walls],
                 box=((-L, T + p["view"]), (-hw, hw), (-hw, hw)))


def diagnose(sim, p, a, series=None):
    """jet2d's diagnostics (steady phase: the second half of the run), plus the wall's
    thickness in units of the force reach 3√2 h of the reservoir gas at the end."""
    out = jet2d.diagnose(sim, p, a, series)
    res = a["x"][:, 0] < 0.0
    if res.any():
        h_res = float(np.median(a["h"][res]))
        out["wall_over_force_reach"] = float(p["wall"] / (3.0 * np.sqrt(2.0) * h_res))
    out["spacings_across_opening"] = float(p["aperture"] / spacing(p))
    return out


#: the scheme defaults of the 3D jet (docs/jet3d.md): the adaptive pair solver, as the exact
#: solver's cost per pair (tangential velocity on every oblique 3D pair) would dominate; and h
#: at most 2 initial h, because the widest kernels (beyond the opening, reaching 6 h in the C_smooth
#: sum) set how far every search and wall image must reach, and through the wall
NUMERICS = {"riemann": "adaptive", "h_cap": 2.0, "h_max": 0.0}


def _scene(name, description, H0, gamma_ad):
    vmax = 1.0 + 1.2 * (analytic.vacuum_front_lorentz(H0, gamma_ad) - 1.0) ** 0.5
    return Scene(name=name, description=description, dim=3, params=_params(H0, gamma_ad),
                 build=build, diagnostics=diagnose, reference="docs/method.md §7–§8", validate=jet2d._validate,
                 derive=_derive, sample=jet2d.sample, report=reports.jet_report,
                 numerics=NUMERICS,
                 movie={"field": "lorentz", "log": True, "vmin": 1.0, "vmax": max(H0 * 1.3, vmax),
                        "cmap": "plasma"})


SCENES = [
    _scene("jet3d", "hot gas (H0 = 11/6, Γ = 5/3) escaping through a square opening into vacuum, in 3D",
           11.0 / 6.0, 5.0 / 3.0),
    _scene("jet3d_hot", "the same with H0 = 3, Γ = 4/3 (1D vacuum limit γ = 26.5, Bernoulli 3), in 3D",
           3.0, 4.0 / 3.0),
]
