"""1D Riemann problems (KIS25 §4.1–4.5): a general ``riemann1d`` scene and the paper's presets.

Particles sit on a uniform lattice on each side of x0 (cell-centred); ``equal_nu=true`` gives all
particles the same baryon number ν and derives the right-hand spacing from the lab-density ratio
(3200 | 400 for Sod), ``equal_nu=false`` keeps the given counts on equal-length sides and sets ν
per side.  ``buffer`` frozen particles continue the lattice beyond each end (docs/method.md §7: they
keep their initial state and drift with it).  The domain is [-0.5, 0.5] with x0 = 0 unless set
(the paper does not state it; docs/method.md §6).  The exact solution comes from the host-side
reference solver (Pons, Martí & Müller 2000).
"""
from __future__ import annotations

import math

import numpy as np

from taichi_srsph import diagnostics
from taichi_srsph.config import ConfigError, Param
from taichi_srsph.riemann import reference
from taichi_srsph.scene import Scene, Setup
from taichi_srsph.state import FLUID, FROZEN

def _params(**defaults):
    """The riemann1d parameter table with preset defaults."""
    d = dict(n_l=1.0, p_l=1.0, vx_l=0.0, vt_l=0.0, n_r=0.125, p_r=0.1, vx_r=0.0, vt_r=0.0,
             gamma_ad=5.0 / 3.0, n_left=3200, n_right=400, equal_nu=True, x_min=-0.5, x_max=0.5,
             x0=0.0, buffer=24, t_end=0.35)
    d.update(defaults)
    return {
        "n_l": Param(d["n_l"], float, "left rest-frame density", lo=0.0, open_lo=True),
        "p_l": Param(d["p_l"], float, "left pressure", lo=0.0, open_lo=True),
        "vx_l": Param(d["vx_l"], float, "left normal velocity", lo=-1.0, hi=1.0,
                          open_lo=True, open_hi=True),
        "vt_l": Param(d["vt_l"], float, "left tangential velocity", lo=-1.0,
                          hi=1.0, open_lo=True, open_hi=True),
        "n_r": Param(d["n_r"], float, "right rest-frame density", lo=0.0, open_lo=True),
        "p_r": Param(d["p_r"], float, "right pressure", lo=0.0, open_lo=True),
        "vx_r": Param(d["vx_r"], float, "right normal velocity", lo=-1.0, hi=1.0,
                          open_lo=True, open_hi=True),
        "vt_r": Param(d["vt_r"], float, "right tangential velocity", lo=-1.0,
                          hi=1.0, open_lo=True, open_hi=True),
        "gamma_ad": Param(d["gamma_ad"], float, "adiabatic index Γ", lo=1.0, hi=2.0, open_lo=True),
        "n_left": Param(d["n_left"], int, "particles left of x0", lo=8, hi=10**8),
        "n_right": Param(d["n_right"], int, "particles right of x0 (derived when equal_nu)", lo=8, hi=10**8),
        "equal_nu": Param(d["equal_nu"], bool, "equal baryon number per particle"),
        "x_min": Param(d["x_min"], float, "left end of the tube"),
        "x_max": Param(d["x_max"], float, "right end of the tube"),
        "x0": Param(d["x0"], float, "initial discontinuity"),
        "buffer": Param(d["buffer"], int, "frozen particles beyond each end", lo=0, hi=1000),
        "t_end": Param(d["t_end"], float, "end time", lo=0.0, open_lo=True),
    }


def _validate_xrange(p):
    if not p["x_min"] < p["x0"] < p["x_max"]:
        raise ConfigError(f"need x_min < x0 < x_max, got {p['x_min']}, {p['x0']}, {p['x_max']}")


def _validate(p):
    _validate_xrange(p)
    for side in ("l", "r"):
        v2 = p[f"vx_{side}"] ** 2 + p[f"vt_{side}"] ** 2
        if v2 >= 1.0:
            raise ConfigError(f"vx_{side}² + vt_{side}² = {v2:.17g} must be < 1")
    if p["buffer"] < 12:
        raise ConfigError(f"buffer={p['buffer']} is too thin: at least 12 frozen particles (6h) are needed")


def _states(p):
    return ((p["n_l"], p["p_l"], p["vx_l"], p["vt_l"]), (p["n_r"], p["p_r"], p["vx_r"], p["vt_r"]))


def lab_density(n, vx, vt):
    return n / math.sqrt(1.0 - vx * vx - vt * vt)


def build(p) -> Setup:
    (nl, pl, vxl, vtl), (nr, pr, vxr, vtr) = _states(p)
    len_l, len_r = p["x0"] - p["x_min"], p["x_max"] - p["x0"]
    dx_l = len_l / p["n_left"]
    N_l, N_r = lab_density(nl, vxl, vtl), lab_density(nr, vxr, vtr)
    if p["equal_nu"]:
        nu_l = nu_r = N_l * dx_l
        n_right = max(8, int(round(len_r * N_r / nu_r)))
    else:
        n_right = p["n_right"]
        nu_l = N_l * dx_l
        nu_r = N_r * len_r / n_right
    dx_r = len_r / n_right
    nb = p["buffer"]
    kl = np.arange(p["n_left"] + nb)[::-1]  # lattice index counted leftwards from x0
    kr = np.arange(n_right + nb)
    x = np.concatenate([p["x0"] - (kl + 0.5) * dx_l, p["x0"] + (kr + 0.5) * dx_r])
    left = np.concatenate([np.ones(len(kl), bool), np.zeros(len(kr), bool)])
    kind = np.full(len(x), FLUID, np.int32)
    kind[:nb] = FROZEN
    kind[len(x) - nb:] = FROZEN
    vdim = 2 if (vtl != 0.0 or vtr != 0.0) else 1
    vel = np.zeros((len(x), vdim))
    vel[:, 0] = np.where(left, vxl, vxr)
    if vdim == 2:
        vel[:, 1] = np.where(left, vtl, vtr)
    return Setup(dim=1, vdim=vdim, x=x[:, None], vel=vel, p=np.where(left, pl, pr),
                 nu=np.where(left, nu_l, nu_r), kind=kind, h0=np.where(left, dx_l, dx_r),
                 box=((p["x_min"], p["x_max"]),))


def exact(p, x, t):
    """Exact n, p, v_x, v_t, γ at positions x and time t (reference solver)."""
    left, right = _states(p)
    xi = (np.asarray(x) - p["x0"]) / max(t, 1e-300)
    n, pr, vx, vt = reference.sample(left, right, p["gamma_ad"], xi)
    return {"n": n, "p": pr, "vx": vx, "vt": np.abs(vt), "lorentz": 1.0 / np.sqrt(1.0 - vx ** 2 - vt ** 2)}


def diagnose(sim, p, a):
    """L1 errors, star-plateau medians and scatter against the exact solution at the final time
    (definitions in :mod:`taichi_srsph.diagnostics`)."""
    t = sim.time
    x = a["x"][:, 0]
    vt = np.abs(a["vel"][:, 1]) if a["vel"].shape[1] > 1 else np.zeros_like(x)
    fields = {"n": a["n"], "p": a["p"], "vx": a["vel"][:, 0], "vt": vt, "lorentz": a["lorentz"]}
    ex = exact(p, x, t)
    out = {"l1": diagnostics.l1_errors(a["V"], fields, {k: ex[k] for k in ("n", "p", "vx", "vt")})}
    left, right = _states(p)
    star = reference.star_state(left, right, p["gamma_ad"])
    out["exact_star"] = {"p_star": star.p_star, "v_star": star.v_star, "n_l_star": star.n_l_star,
                         "n_r_star": star.n_r_star}
    windows = diagnostics.plateau_windows(star)
    xi = (x - p["x0"]) / t

    def exact_at(xis):
        n, pr, vx, _ = reference.sample(left, right, p["gamma_ad"], xis)
        return {"n": n, "p": pr, "vx": vx}

    out["plateaus"] = diagnostics.plateau_medians(xi, fields, windows, exact_at,
                                                  diagnostics.plateau_windows(star, diagnostics.SCATTER_TRIM))
    out["shocked"] = _shocked_medians(p, a, fields, star)
    out["max_lorentz"] = float(np.max(a["lorentz"]))
    # the unshocked inflow must keep its Lorentz factor (measured failure: ultra_shock at
    # v_l = 1 − 10⁻⁹ with dt_frame=comoving ends at max γ 6074 < 22 360)
    lorentz0 = max(lab_density(1.0, p["vx_l"], p["vt_l"]), lab_density(1.0, p["vx_r"], p["vt_r"]))
    if out["max_lorentz"] < 0.99 * lorentz0:
        out["warning"] = (f"the inflow lost its Lorentz factor: max γ {out['max_lorentz']:.4g} < initial "
                          f"{lorentz0:.4g}; the result is not trustworthy")
    # shell (right star region) peak density, reported for the blast waves
    if "right" in out["plateaus"]:
        lo, hi = out["plateaus"]["right"]["xi_range"]
        w = hi - lo
        sel = (xi >= lo - w) & (xi <= hi + w)
        out["shell_peak_n"] = float(np.max(a["n"][sel])) if sel.any() else None
    return out


def _shocked_medians(p, a, fields, star, trim: float = 0.15) -> dict:
    """The shocked gas of each side whose wave is a shock, found by identity, not by position:
    that side's particles (left: the first n_left + buffer rows) with P above √(P_side P*) (past the
    middle of the jump), ordered in x with ``trim`` of them dropped at each end (the smeared
    contact and shock front).  Medians of n, P, vˣ against the exact star state.  Unlike the ξ
    windows of ``plateaus`` this does not depend on where the shell sits, so it measures the
    ultra-relativistic shells of test 4, whose lab-frame width (V_s − v*)t is far below the
    particle spacing of the unshocked gas they came from."""
    out = {}
    if "n_left" not in p or "buffer" not in p:  # not a 1D tube (sod2d): sides are not counted rows
        return out
    is_left = a["pid"] < p["n_left"] + p["buffer"]
    x = a["x"][:, 0]
    for side, mask, p_side, n_exact in (("left", is_left, p["p_l"], star.n_l_star),
                                        ("right", ~is_left, p["p_r"], star.n_r_star)):
        if not star.p_star > p_side:
            continue
        sel = np.flatnonzero(mask & (fields["p"] > math.sqrt(p_side * star.p_star)))
        sel = sel[np.argsort(x[sel])]
        k = int(trim * len(sel))
        sel = sel[k:len(sel) - k]
        entry = {"particles": int(len(sel))}
        for q, exact_value in (("n", n_exact), ("p", star.p_star), ("vx", star.v_star)):
            entry[q] = float(np.median(fields[q][sel])) if len(sel) else None
            entry[q + "_exact"] = float(exact_value)
            if entry[q] is not None and exact_value != 0:
                entry[q + "_relerr"] = abs(entry[q] / exact_value - 1.0)
        out[side] = entry
    return out


def _scene(name, description, reference_text="", numerics=None, derive=None, params=None, end_time=None,
           **defaults):
    """A 1D Riemann scene: ``defaults`` set the parameter table's defaults, ``params`` replaces
    whole entries of it, ``end_time(params)`` computes the end time (default: ``t_end``)."""
    table = {**_params(**defaults), **(params or {})}
    extra = {} if end_time is None else {"t_end": end_time}
    return Scene(name=name, description=description, dim=1, params=table, build=build,
                 diagnostics=diagnose, exact=exact, reference=reference_text, validate=_validate,
                 numerics=numerics or {}, derive=derive, **extra)


def _tangential_t_end(p):
    """'Until the shock reaches x = 0.2' (KIS25 §4.5): t = (0.2 − x0)/V_s of the right shock."""
    star = reference.star_state(*_states(p), p["gamma_ad"])
    return (0.2 - p["x0"]) / star.xi_r[0] if p["t_end"] is None else p["t_end"]


def _ultra_x_min(p):
    """Left end for test 4 unless given: 3× the length of left gas that the left shock sweeps by
    t_end, (v_l − V_s,L) t_end, but at least 10 initial right-side spacings, and at most 0.5
    from x0.  The left shock moves almost with the gas (V_s,L = 0.99978 for v_l = 1 − 10⁻⁹), so
    on a tube of length 0.5 only 0.13 of a particle spacing (at 1000 particles) would ever be
    shocked; the domain is not stated in KIS25.  The floor: a left block shorter than the right
    gas's smoothing length (2×10⁻⁴ against 5×10⁻⁴ at v_l = 1 − 10⁻⁹) lies inside the kernels of
    the first right particles, and their pair forces (P* = 6.5×10⁴) decelerate the whole inflow
    at once (measured: γ 22 360 → 3 265 for every left particle in the first step)."""
    if p["x_min"] is None:
        if max(p["vx_l"] ** 2 + p["vt_l"] ** 2, p["vx_r"] ** 2 + p["vt_r"] ** 2) >= 1.0:
            p["x_min"] = p["x0"] - 0.5  # _validate refuses the states
            return
        star = reference.star_state(*_states(p), p["gamma_ad"])
        swept = (p["vx_l"] - star.xi_l[0]) * p["t_end"] if star.p_star > p["p_l"] else 0.5
        dx_r = (p["x_max"] - p["x0"]) / p["n_right"]
        p["x_min"] = p["x0"] - min(0.5, max(3.0 * swept, 10.0 * dx_r))


SCENES = [
    _scene("riemann1d", "any 1D SR Riemann problem (set n_l p_l vx_l vt_l n_r p_r vx_r vt_r gamma_ad)"),
    _scene("sod", "relativistic Sod tube, KIS25 test 1 (3200 | 400 equal ν; equal_nu=false: 1800 | 1800)",
           "KIS25 §4.1"),
    _scene("blast", "standard blast wave, KIS25 test 2 (5000 | 500 equal ν; equal_nu=false: 2750 | 2750)",
           "KIS25 §4.2", n_l=10.0, p_l=40.0 / 3.0, n_r=1.0, p_r=1e-6, n_left=5000, n_right=500, t_end=0.4),
    _scene("strong_blast", "strong blast wave p_l/p_r = 1e5, KIS25 test 3 (900 | 900)", "KIS25 §4.3",
           n_l=1.0, p_l=1000.0, n_r=1.0, p_r=0.01, n_left=900, n_right=900, equal_nu=False, t_end=0.16),
    # ultra_shock steps with the comoving Courant speed: the right shell is compressed by γ*n*/n_R
    # (up to 2.8e4) in the lab frame and the lab criterion h/c_s would need ≈ 4e7 steps, while
    # its Lagrangian stability bound is γ*² larger (docs/decisions.md); --set dt_frame=lab for
    # the paper's criterion
    _scene("ultra_shock", "ultra-relativistic colliding flow, two shocks, KIS25 test 4 (1000 | 1000)",
           "KIS25 §4.4", numerics={"dt_frame": "comoving"}, derive=_ultra_x_min, n_l=1.0, p_l=1.0,
           vx_l=0.999999999, n_r=1.0, p_r=1.0, n_left=1000, n_right=1000, equal_nu=False, t_end=0.3,
           params={"x_min": Param(None, float, "left end of the tube (default: 3× the left gas the left shock "
                                  "sweeps by t_end, at least 10 right-side spacings, at most x0 − 0.5)")}),
    # tangential: t_end follows from the exact shock speed unless given
    _scene("tangential", "tangential-velocity blast (Pons+00 family), KIS25 test 5 (1600 | 1600)",
           "KIS25 §4.5", n_l=1.0, p_l=1000.0, n_r=1.0, p_r=0.01, vt_l=0.9, vt_r=0.9, n_left=1600,
           n_right=1600, equal_nu=False, end_time=_tangential_t_end,
           params={"t_end": Param(None, float, "end time (default: when the shock reaches x = 0.2)", lo=0.0,
                                  open_lo=True)}),
]
