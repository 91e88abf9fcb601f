"""2D test problems of KIS25: relativistic Sod on a triangular lattice (test 6) and the
relativistic Kelvin–Helmholtz instability (test 7).

``sod2d``: the 1D Sod states either side of x = 0 on equilateral triangular lattices (equal ν, so
the spacing ratio is √(N_L/N_R) = √8), periodic in y, frozen buffers beyond both x ends; compared
with the 1D exact solution as a function of x.  Paper resolution: ``particles=61554``.
Scene default η = 1.2 (the paper: 1; ``--set eta=1`` restores it): the shock compresses the
lattice by 1.93 in x only, and at η = 1 the Gaussian sum over a lattice then coarser in y than h
aliases, raising the right plateau's P by 1.9 % at 61 554 particles; η = 1.2 brings every plateau
within 0.2 % (README, sod2d).

``khi2d``: P = 1, n = 0.5, Γ = 5/3; v_x = ±shear/2 above/below y = 0, seed
v_y = A₀ sin(2πx/λ) for |y| < 0.05 (A₀ = 1/40, λ = 1/3); periodic in x over [0, 1) (three
wavelengths; the domain is not stated in KIS25), reflecting walls at y = ±0.5.  The growth time of
the v_y mode is fitted in the linear phase and compared with the relativistic vortex-sheet theory
(docs/method.md §6: τ = 0.360 for shear 0.3, 0.189 for shear 0.6).  ``--set dissipation=balsara``
drops the pair solver's upwind dissipation in shear (README, khi2d: it keeps the sheet sharp,
but then the sheet's grid-scale modes grow fastest).
"""
from __future__ import annotations

import math

import numpy as np

from taichi_srsph import eos, lattice
from taichi_srsph.boundaries import Periodic, Walls
from taichi_srsph.config import ConfigError, Param
from taichi_srsph.scene import Scene, Setup
from taichi_srsph.state import FLUID, FROZEN

from . import riemann1d

# ---- sod2d ---------------------------------------------------------------------------------------
SOD_PARAMS = {k: v for k, v in riemann1d._params().items()
              if k in ("n_l", "p_l", "vx_l", "n_r", "p_r", "vx_r", "gamma_ad", "x_min", "x_max", "x0", "t_end")}
SOD_PARAMS.update({
    "particles": Param(12000, int, "fluid particles (paper: 61554)", lo=200, hi=10**8),
    "ly": Param(0.1, float, "periodic length in y", lo=0.0, open_lo=True),
    "buffer_layers": Param(12, int, "frozen lattice columns beyond each x end (in spacings; the outer"
                           " ~4 have edge-starved kernel sums, the fluid reaches 4.2 in)", lo=10, hi=100),
})


def _sod_build(p) -> Setup:
    N_l = riemann1d.lab_density(p["n_l"], p["vx_l"], 0.0)
    N_r = riemann1d.lab_density(p["n_r"], p["vx_r"], 0.0)
    len_l, len_r = p["x0"] - p["x_min"], p["x_max"] - p["x0"]
    # equal ν: particles per side ∝ N·length (same ly)
    n_left = p["particles"] * N_l * len_l / (N_l * len_l + N_r * len_r)
    dx_l = lattice.spacing_for_count(len_l * p["ly"], int(round(n_left)))
    dx_r = dx_l * math.sqrt(N_l / N_r)
    b = p["buffer_layers"]
    left, dxl, dyl = lattice.triangular_box(p["x_min"] - b * dx_l, p["x0"], 0.0, p["ly"], dx_l, periodic_y=True)
    right, dxr, dyr = lattice.triangular_box(p["x0"], p["x_max"] + b * dx_r, 0.0, p["ly"], dx_r, periodic_y=True)
    x = np.concatenate([left, right])
    is_left = np.arange(len(x)) < len(left)
    kind = np.where((x[:, 0] < p["x_min"]) | (x[:, 0] > p["x_max"]), FROZEN, FLUID).astype(np.int32)
    nu = np.where(is_left, N_l * dxl * dyl, N_r * dxr * dyr)
    vel = np.zeros((len(x), 2))
    vel[:, 0] = np.where(is_left, p["vx_l"], p["vx_r"])
    return Setup(dim=2, vdim=2, x=x, vel=vel, p=np.where(is_left, p["p_l"], p["p_r"]), nu=nu, kind=kind,
                 h0=np.where(is_left, dxl, dxr),
                 boundaries=[Periodic(2, ((p["x_min"], p["x_max"]), (0.0, p["ly"])), axes=(1,))],
                 box=((p["x_min"], p["x_max"]), (0.0, p["ly"])))


def _sod_params_1d(p):
    q = {k: v for k, v in p.items()}
    q.update({"vt_l": 0.0, "vt_r": 0.0})
    return q


def _sod_diagnose(sim, p, a):
    return riemann1d.diagnose(sim, _sod_params_1d(p), a)


# ---- khi2d ---------------------------------------------------------------------------------------
KHI_PARAMS = {
    "n": Param(0.5, float, "rest-frame density of both layers", lo=0.0, open_lo=True),
    "p": Param(1.0, float, "pressure", lo=0.0, open_lo=True),
    "shear": Param(0.3, float, "relative velocity of the layers (each moves at ±shear/2)", lo=0.0, hi=1.98),
    "amplitude": Param(1.0 / 40.0, float, "seed amplitude A₀ of v_y", lo=0.0),
    "wavelength": Param(1.0 / 3.0, float, "seed wavelength λ (must divide the x-length lx)", lo=0.0, open_lo=True),
    "lx": Param(1.0, float, "periodic x-length of the box (a whole number of wavelengths; the paper's is not"
                " given, 1 = three wavelengths is a guess)", lo=0.0, open_lo=True),
    "gamma_ad": Param(5.0 / 3.0, float, "adiabatic index Γ", lo=1.0, hi=2.0, open_lo=True),
    "particles": Param(20000, int, "particles in the box lx × 1 (paper: ≈250 000, box not given)", lo=500,
                       hi=10**8),
    "t_end": Param(2.0, float, "end time", lo=0.0, open_lo=True),
}


def _khi_validate(p):
    k = p["lx"] / p["wavelength"]
    if abs(k - round(k)) > 1e-9 or round(k) < 1:
        raise ConfigError(f"wavelength={p['wavelength']} must divide the periodic length lx={p['lx']}")
    v = 0.5 * p["shear"]
    if v >= 1:
        raise ConfigError("shear/2 must be < 1")


def _khi_build(p) -> Setup:
    lx, hh = p["lx"], KHI_HALF_HEIGHT
    dx = lattice.spacing_for_count(lx * 2.0 * hh, p["particles"])
    x, dxx, dyy = lattice.triangular_box(0.0, lx, -hh, hh, dx, periodic_y=True)
    m = len(x)
    v = 0.5 * p["shear"]
    vel = np.zeros((m, 2))
    vel[:, 0] = np.where(x[:, 1] > 0, v, -v)
    seed = np.abs(x[:, 1]) < KHI_SEED_HALF_WIDTH
    vel[:, 1] = np.where(seed, p["amplitude"] * np.sin(2 * np.pi * x[:, 0] / p["wavelength"]), 0.0)
    lorentz = 1.0 / np.sqrt(1.0 - np.sum(vel ** 2, axis=1))
    nu = p["n"] * lorentz * dxx * dyy
    walls = Walls(2, [((-10.0, -hh), (lx + 10.0, -hh), (0, 1)), ((-10.0, hh), (lx + 10.0, hh), (0, -1))],
                  infinite=(0, 1))
    return Setup(dim=2, vdim=2, x=x, vel=vel, p=np.full(m, p["p"]), nu=nu, kind=np.full(m, FLUID, np.int32),
                 h0=np.full(m, dxx), boundaries=[Periodic(2, ((0.0, lx), (-hh, hh)), axes=(0,)), walls],
                 box=((0.0, lx), (-hh, hh)))


def _khi_sound_speed(p) -> float:
    """c_s of the layers (both have the same n and P)."""
    return float(eos.sound_speed_np(eos.enthalpy_np(p["n"], p["p"], p["gamma_ad"]), p["gamma_ad"]))


def khi_growth_theory(p) -> float:
    """e-folding time τ = 1/(k Im w) of the relativistic vortex sheet (docs/method.md §6).

    Layers with the same n, P move at u = ±v.  In each layer the pressure perturbation decays
    as e^{−q|y|}, q = kγ√((1 − u w)² − (w − u)²/c_s²) (the rest-frame wave equation, boosted;
    w = ω/k), and the transverse momentum equation nHγ²(∂t + u∂x)v_y = −∂y p with continuity
    of pressure and interface displacement gives

        (w − v)²/Q(+v) + (w + v)²/Q(−v) = 0,   Q(u) = √((1 − u w)² − (w − u)²/c_s²).

    The growing mode is w = i s (s > 0); the relation is then real and is solved by bisection.
    Reproduces τ = 0.360 (v = 0.15) and 0.189 (v = 0.3) for P = 1, n = 0.5, Γ = 5/3, k = 6π."""
    v = 0.5 * p["shear"]
    cs = _khi_sound_speed(p)
    k = 2.0 * math.pi / p["wavelength"]

    def relation(s):
        w = 1j * s
        total = 0.0
        for u in (v, -v):
            q = np.sqrt((1 - u * w) ** 2 - (w - u) ** 2 / cs ** 2 + 0j)
            q = q if q.real >= 0 else -q
            total = total + (w - u) ** 2 / q
        return total.real

    grid = np.linspace(1e-9, 2.0 * v, 4001)
    vals = np.array([relation(s) for s in grid])
    cross = np.where(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]
    if len(cross) == 0 or v == 0:
        return float("inf")  # no growing mode (supersonic shear is stable)
    a, b = grid[cross[-1]], grid[cross[-1] + 1]
    for _ in range(80):
        m = 0.5 * (a + b)
        if np.sign(relation(m)) == np.sign(relation(a)):
            a = m
        else:
            b = m
    return float(1.0 / (k * 0.5 * (a + b)))


def _mode_amplitude(a, p):
    """|Σ ν v_y e^{2πix/λ}| / Σ ν · 2 over the band |y| < 0.1 (the seeded mode)."""
    x, y = a["x"][:, 0], a["x"][:, 1]
    band = np.abs(y) < 0.1
    w = a["nu"][band]
    phase = np.exp(2j * np.pi * x[band] / p["wavelength"])
    return float(2.0 * abs(np.sum(w * a["vel"][band, 1] * phase)) / np.sum(w))


def _khi_sample(sim, p, a):
    return {"t": sim.time, "amplitude": _mode_amplitude(a, p), "max_vy": float(np.max(np.abs(a["vel"][:, 1])))}


#: half-height of the khi2d box (walls at y = ±KHI_HALF_HEIGHT) and half-width of the seeded band
KHI_HALF_HEIGHT, KHI_SEED_HALF_WIDTH = 0.5, 0.05


def khi_fit_window(p) -> tuple:
    """(t_start, t_stop) of the linear-phase fit.

    Start at 1.5 τ_theory: the top-hat seed is not the eigenmode, and its decaying partner
    (e^{−t/τ}) and the sound it launches dominate the mode until then (the measured amplitude
    dips and stalls for t ≲ 0.5).  Stop when that sound, reflected by the walls, returns to the
    sheet: t_echo = 2 (y_wall − seed half-width) / c_s = 1.21 for the defaults."""
    cs = _khi_sound_speed(p)
    return 1.5 * khi_growth_theory(p), 2.0 * (KHI_HALF_HEIGHT - KHI_SEED_HALF_WIDTH) / cs


def _khi_diagnose(sim, p, a, series=None):
    tau_theory = khi_growth_theory(p)
    out = {"tau_theory": tau_theory, "series": series or []}
    if series and len(series) > 4:
        t = np.array([r["t"] for r in series])
        A = np.array([r["amplitude"] for r in series])
        t_start, t_stop = khi_fit_window(p)
        # linear phase: past the seed's transient, before the wall echo, and while the amplitude
        # is below an eighth of the relative shear (nonlinear roll-up begins)
        sat = 0.25 * 0.5 * p["shear"]
        sel = (t >= t_start) & (t <= t_stop) & (A < sat) & (A > 0)
        if sel.sum() >= 3:
            slope, icpt = np.polyfit(t[sel], np.log(A[sel]), 1)
            out["tau_measured"] = float(1.0 / slope) if slope > 0 else None
            out["fit_window"] = [float(t[sel][0]), float(t[sel][-1])]
            out["fit_points"] = int(sel.sum())
            if out["tau_measured"]:
                out["tau_relerr"] = abs(out["tau_measured"] / tau_theory - 1.0)
        out["method"] = ("least-squares fit of ln|v̂_y(k)| (Fourier mode of v_y at k = 2π/λ over |y| < 0.1, "
                         f"baryon-weighted) against t, for 1.5 τ_theory ≤ t ≤ 2({KHI_HALF_HEIGHT:g} − "
                         f"{KHI_SEED_HALF_WIDTH:g})/c_s (after the seed's transient, before its sound returns "
                         "from the walls) and amplitude < shear/8")
    return out


SCENES = [
    Scene(name="sod2d", description="relativistic Sod tube on a 2D triangular lattice, KIS25 test 6", dim=2,
          params=SOD_PARAMS, build=_sod_build, diagnostics=_sod_diagnose, exact=None, reference="KIS25 §4.6",
          validate=riemann1d._validate_xrange, movie={"field": "n", "log": False, "cmap": "viridis"},
          numerics={"eta": 1.2}),
    Scene(name="khi2d", description="relativistic Kelvin-Helmholtz instability, KIS25 test 7", dim=2,
          params=KHI_PARAMS, build=_khi_build, diagnostics=_khi_diagnose, reference="KIS25 §4.7",
          validate=_khi_validate, sample=_khi_sample,
          movie={"field": "n", "log": False, "cmap": "viridis"}),
]
