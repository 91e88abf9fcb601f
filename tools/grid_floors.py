"""Hot gas expanding into vacuum on the finite-volume grid with density floors, beside SPH.

    python tools/grid_floors.py [--particles 400,800,1600] [--floors 1e-3,1e-6,1e-9,1e-12,1e-15]
                                [--sph-dir /tmp/grid_floors_sph] [--out docs/results/grid_floors.json]
                                [--figure docs/figures/grid_floors.png] [--table]

Set-up (scene vacuum1d): gas at rest, n₀ = 1, H₀ = 11/6, Γ = 5/3 (P₀ = 1/3) on [−0.5, 0], vacuum
beyond, t = 0.3.  The grid spans [−0.5, 1.0] with Δx = 0.5/N, the initial particle spacing of
vacuum1d with N particles (3N cells); left wall reflecting (vacuum1d has a frozen buffer there;
the rarefaction head, at −c_s0 t = −0.165, does not reach it), right side outflow.  The
"vacuum" cells start at the floor state: n = n_floor at rest, P = P_floor with
P_floor = P₀ (n_floor/n₀)^Γ (the floor state lies on the reservoir's isentrope, the one the exact
fan follows; ``temperature`` rows use P_floor = n_floor P₀/n₀ instead, floor gas as hot as the
reservoir).  The same floors hold during the run (fv1d.run).

Measured as in vacuum1d's diagnostics (scenes/vacuum1d.py): baryons ν = D Δx of the cells with
x > −c_s0 t (in the fan), γ exceeded by the fastest 10⁻² and 10⁻³ of the exact fan's baryons
(diagnostics.lorentz_at_fraction with total = the exact fan's baryon number); floor material is
excluded in two ways: ``cut`` counts only cells with n > 10 n_floor, ``tracer`` weights each
cell by its passive-tracer mass fraction of reservoir gas.  max γ: the largest γ of the cells
with n > 10 n_floor; x_front: the right edge of the last such cell (light: x = t = 0.3); γ at half
an SPH particle's worth of baryons (0.5 n₀ Δx), the baryon resolution of SPH's max γ.  Also: the
fraction of the fan's baryons moving faster than the exact front (γ > 3.779), the exact contact γ
of the Riemann problem reservoir | floor gas (reference.star_state: the front speed the floor
medium allows), and γ at 10⁻⁴, 10⁻⁵.

SPH rows: ``python -m taichi_srsph scene vacuum1d --set particles=N`` (run into --sph-dir unless
its summary.json is there), its summary diagnostics.

Newtonian variant: ρ₀ = 1, P₀ = 1/3 on [−0.5, 0], t = 0.3, the grid on [−0.5, 2.5] (6N cells, the
same Δx; the leading edge runs past 1.0), Newtonian grid code (fv1d_newton, HLLC, minmod; at the
first N also first order), the same floors; exact fan v = 2/(Γ+1)(c₀ + x/t), front 2c₀/(Γ−1) = 3c₀.
Measured: max v/c₀ and the leading edge x/(c₀t) (cells with ρ > 10 ρ_floor), the fraction of
the fan's mass ρ₀c₀t beyond the exact front, the exact contact speed of the Riemann problem
reservoir | floor gas, the sound speed (min, median, max) of that gas ahead of the exact front,
v/c₀ exceeded by the fastest 10⁻², 10⁻³ of the fan's mass, L1 of v/c₀ over the exact fan's
extent (volume-weighted as diagnostics.l1_errors, and mass-weighted: SPH's few front particles
have large volumes), v/c₀ at x = 0.  And the SPH engine's
Newtonian limit: vacuum1d with H₀ = 1 + 10⁻⁴ (c_s0 = 8.16×10⁻³) and t_end = 0.3 × c_s0(11/6)/c_s0,
so that c_s0 t (= 0.165) and the fan's extent match the default run; same measures from its final
snapshot, against the Newtonian fan.
"""
import argparse
import json
import math
import os
import time

import numpy as np

from taichi_srsph import analytic, diagnostics, io
from taichi_srsph.baselines import fv1d_newton
from taichi_srsph.baselines.fv1d import SRHydro, run
from taichi_srsph.baselines.fv1d_newton import NewtonHydro
from taichi_srsph.riemann import reference
from taichi_srsph.study import run_scene_child

GAMMA = 5.0 / 3.0
N0, H0, T_END = 1.0, 11.0 / 6.0, 0.3
X = GAMMA / (GAMMA - 1.0)
P0 = N0 * (H0 - 1.0) / X
X_RANGE = (-0.5, 1.0)
NEWTON_X_RANGE = (-0.5, 2.5)  # the Newtonian grid's leading edge runs past 1.0 (measured: up to 5.3 c₀t)
H0_NEWTON = 1.0 + 1e-4
FRACTIONS = (1e-2, 1e-3, 1e-4, 1e-5)
SR_VARIANTS = [("hllc", "minmod", "rest", "isentrope"), ("hlle", "minmod", "rest", "isentrope"),
               ("hllc", "mc", "rest", "isentrope"), ("hllc", "minmod", "keep_velocity", "isentrope"),
               ("hllc", "minmod", "rest", "temperature"), ("hllc", "first", "rest", "isentrope")]


def sound_speed(H):
    return math.sqrt((GAMMA - 1.0) * (H - 1.0) / H)


def p_floor_of(nf, scaling):
    return P0 * (nf / N0) ** GAMMA if scaling == "isentrope" else nf * P0 / N0


def exact_sr():
    lorentz, frac, fan_per_t = analytic.fan_fraction_above(N0, P0, GAMMA)
    out = {"front_lorentz": analytic.vacuum_front_lorentz(H0, GAMMA), "fan_baryons": fan_per_t * T_END}
    for f in FRACTIONS:
        out[f"lorentz_at_fraction_{f:g}"] = float(np.interp(f, frac[::-1], lorentz[::-1]))
    return out, lorentz, frac


def sr_row(cells_per_column, nf, flux, limiter, mode, scaling, ex):
    pf = p_floor_of(nf, scaling)
    init = lambda x: (np.where(x < 0, N0, nf), 0.0 * x, np.where(x < 0, P0, pf))  # noqa: E731
    t0 = time.perf_counter()
    r = run(SRHydro(GAMMA), X_RANGE, 3 * cells_per_column, init, T_END, flux=flux, limiter=limiter,
            bc=("reflect", "outflow"), n_floor=nf, p_floor=pf, floor_mode=mode, on_failure="return")
    wall = time.perf_counter() - t0
    dx = r.x[1] - r.x[0]
    W = r.lorentz
    in_fan = r.x > -sound_speed(H0) * r.t
    above = r.n > 10.0 * nf
    fan_baryons = ex["fan_baryons"] * r.t / T_END
    nu = {"cut": r.U[0] * dx * above, "tracer": r.U[0] * dx * r.tracer}
    row = {"cells_per_column": cells_per_column, "cells": r.x.size, "dx": dx, "flux": flux, "limiter": limiter,
           "floor_mode": mode, "p_floor_scaling": scaling, "n_floor": nf, "p_floor": pf,
           "status": "failed" if r.failure else "completed", "failure": r.failure.as_dict() if r.failure else None,
           "t": r.t, "steps": r.steps, "floored": r.floored, "floor_added": r.floor_added.tolist(),
           "wall_seconds": wall, "max_lorentz": float(W[above].max()),
           "x_max_lorentz": float(r.x[above][np.argmax(W[above])]), "x_front": float(r.x[above].max() + 0.5 * dx)}
    for how, w in nu.items():
        for f in FRACTIONS:
            row[f"lorentz_at_fraction_{f:g}_{how}"] = diagnostics.lorentz_at_fraction(W[in_fan], w[in_fan], f,
                                                                                        total=fan_baryons)
        row[f"fraction_above_exact_front_{how}"] = float(np.sum(w[in_fan & (W > ex["front_lorentz"])]) / fan_baryons)
        # half an SPH particle's baryons (ν = n₀ × spacing), vacuum1d's max_lorentz_prediction_half_particle
        row[f"lorentz_at_half_particle_{how}"] = diagnostics.lorentz_at_fraction(
            W[in_fan], w[in_fan], 0.5 * N0 * dx / fan_baryons, total=fan_baryons)
    try:
        st = reference.star_state((N0, P0, 0.0, 0.0), (nf, pf, 0.0, 0.0), GAMMA)
        row["contact_lorentz_floor_medium"] = 1.0 / math.sqrt(1.0 - st.v_star ** 2)
    except ValueError:  # the exact solver's shock formulas run out of precision
        row["contact_lorentz_floor_medium"] = None
    k = np.searchsorted(r.x, 0.0)  # x = 0 is a cell edge: mean of the two cells beside it
    row["v_at_origin"] = float(0.5 * (r.v[k - 1] + r.v[k]))
    return row, r


def sph_summary(particles, sph_dir, extra=()):
    name = f"vacuum1d_{particles}" + "".join(f"_{k}{v}" for k, v in extra)
    out = os.path.join(sph_dir, name)
    if not os.path.exists(os.path.join(out, "summary.json")):
        # the scene's own snapshot and frame times: the run of the command in the module docstring
        summary, reason, _ = run_scene_child("vacuum1d", out, [f"particles={particles}",
                                                             *(f"{k}={v}" for k, v in extra)], final_only=False)
        if summary is None:
            raise SystemExit(f"SPH run {out} failed: {reason}")
    with open(os.path.join(out, "summary.json")) as fh:
        summary = json.load(fh)
    snap = io.read_snapshot(io.list_snapshots(out)[-1])
    return summary, snap


# ---- Newtonian -----------------------------------------------------------------------------------
def newton_measures(x, v, mass, volume, t, c0, fluid):
    """max v/c₀, v/c₀ at mass fractions, L1(v/c₀) over the exact fan, v/c₀ at x = 0."""
    ex = fv1d_newton.vacuum_fan(x / t, N0, c0 * c0 * N0 / GAMMA, GAMMA)
    in_fan = fluid & (x > -c0 * t)
    span = fluid & (x > -c0 * t) & (x < ex["front"] * t)
    out = {"max_v_over_c0": float(np.max(v[fluid]) / c0), "front_over_c0t": float(np.max(x[fluid]) / (c0 * t)),
           "l1_v_over_c0": float(np.sum(volume[span] * np.abs(v[span] - ex["vx"][span])) / np.sum(volume[span]) / c0),
           "l1_v_over_c0_mass": float(np.sum(mass[span] * np.abs(v[span] - ex["vx"][span])) / np.sum(mass[span]) / c0),
           "mass_fraction_beyond_exact_front": float(np.sum(mass[fluid & (x > ex["front"] * t)]) / (N0 * c0 * t))}
    for f in (1e-2, 1e-3):
        out[f"v_at_fraction_{f:g}_over_c0"] = diagnostics.lorentz_at_fraction(v[in_fan], mass[in_fan], f,
                                                                             total=N0 * c0 * t) / c0
    return out


def newton_grid_row(cells_per_column, nf, limiter="minmod"):
    c0 = math.sqrt(GAMMA * P0 / N0)
    pf = P0 * (nf / N0) ** GAMMA
    init = lambda x: (np.where(x < 0, N0, nf), 0.0 * x, np.where(x < 0, P0, pf))  # noqa: E731
    t0 = time.perf_counter()
    r = run(NewtonHydro(GAMMA), NEWTON_X_RANGE, 6 * cells_per_column, init, T_END, bc=("reflect", "outflow"),
            limiter=limiter, n_floor=nf, p_floor=pf, on_failure="return")
    dx = r.x[1] - r.x[0]
    above = r.n > 10.0 * nf
    row = {"cells_per_column": cells_per_column, "limiter": limiter, "n_floor": nf, "p_floor": pf,
           "status": "failed" if r.failure else "completed", "failure": r.failure.as_dict() if r.failure else None,
           "t": r.t, "steps": r.steps, "floored": r.floored, "wall_seconds": time.perf_counter() - t0,
           **newton_measures(r.x, r.v, r.n * dx * above, np.full(r.x.size, dx), r.t, c0, above)}
    k = np.searchsorted(r.x, 0.0)
    row["v_at_origin_over_c0"] = float(0.5 * (r.v[k - 1] + r.v[k]) / c0)
    row["contact_v_floor_medium_over_c0"] = fv1d_newton.star_state((N0, P0, 0.0), (nf, pf, 0.0), GAMMA)[1] / c0
    # sound speed of the gas ahead of the exact front (the exact fan has c → 0 at its front)
    ahead = above & (r.x > 2.0 / (GAMMA - 1.0) * c0 * r.t)
    cs = np.sqrt(GAMMA * r.p[ahead] / r.n[ahead]) / c0
    row["cs_ahead_of_front_over_c0"] = [float(np.min(cs)), float(np.median(cs)), float(np.max(cs))] if cs.size else None
    return row, r, c0


def newton_sph_row(particles, sph_dir):
    c0 = sound_speed(H0_NEWTON)
    t_end = T_END * sound_speed(H0) / c0
    summary, snap = sph_summary(particles, sph_dir, (("H0", H0_NEWTON), ("t_end", round(t_end, 6))))
    a = snap.particles
    x, v = snap.positions[:, 0], a["Velocities"][:, 0]
    nu = a["BaryonNumbers"]
    t = snap.time
    fluid = x > -0.5  # the frozen buffer lies beyond x_min
    volume = nu / a["LabDensities"]
    row = {"particles": particles, "H0": H0_NEWTON, "c_s0": c0, "t_end": t, "status": summary["status"],
           "steps": summary["steps"], **newton_measures(x, v, nu, volume, t, c0, fluid)}
    k = int(np.argmin(np.abs(x)))
    row["v_at_origin_over_c0"] = float(v[k] / c0)
    row["x_at_origin"] = float(x[k])
    # the relativistic fan for the same H₀ differs from the Newtonian one by O(c_s0²)
    sr = analytic.vacuum_fan(x[fluid] / t, N0, N0 * (H0_NEWTON - 1.0) / X, GAMMA)
    nw = fv1d_newton.vacuum_fan(x[fluid] / t, N0, c0 * c0 * N0 / GAMMA, GAMMA)
    row["max_sr_minus_newton_fan_over_c0"] = float(np.max(np.abs(sr["vx"] - nw["vx"])) / c0)
    return row, x[fluid], v[fluid], c0, t


# ---- figure ------------------------------------------------------------------------------------------
def figure(path, ex_curve, grid_runs, sph_snaps, newton_runs, newton_sph):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lorentz, frac = ex_curve
    fig, ax = plt.subplots(2, 2, figsize=(11, 8.5))
    xs = np.linspace(-0.5, 1.0, 3001)
    fan = analytic.vacuum_fan(xs / T_END, N0, P0, GAMMA)
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(grid_runs)))
    ax[0, 0].plot(xs, fan["lorentz"] * (fan["n"] > 0) + (fan["n"] == 0), "k-", lw=2, label="exact fan")
    ax[0, 1].semilogy(xs, np.maximum(fan["n"], 1e-30), "k-", lw=2, label="exact fan")
    ax[1, 0].loglog(frac[1:], lorentz[1:], "k-", lw=2, label="exact fan")
    for (nf, r), c in zip(grid_runs, colours):
        lab = f"grid, floor {nf:g}"
        ax[0, 0].plot(r.x, r.lorentz, "-", color=c, lw=1, label=lab)
        ax[0, 1].semilogy(r.x, r.n, "-", color=c, lw=1, label=lab)
        in_fan = (r.x > -sound_speed(H0) * r.t) & (r.n > 10 * nf)
        order = np.argsort(r.lorentz[in_fan])[::-1]
        nu = (r.U[0] * (r.x[1] - r.x[0]))[in_fan][order]
        ax[1, 0].loglog(np.cumsum(nu) / (analytic.fan_fraction_above(N0, P0, GAMMA)[2] * r.t),
                        r.lorentz[in_fan][order], "-", color=c, lw=1, label=lab)
    for (n, snap), mk in zip(sph_snaps, ("o", "s", "^")):
        a = snap.particles
        x, W = snap.positions[:, 0], a["LorentzFactors"]
        ax[0, 0].plot(x, W, mk, ms=2.5, mfc="none", color="C3", label=f"SPH {n}")
        ax[0, 1].semilogy(x, a["RestFrameDensities"], mk, ms=2.5, mfc="none", color="C3", label=f"SPH {n}")
        in_fan = x > -sound_speed(H0) * snap.time
        order = np.argsort(W[in_fan])[::-1]
        fanb = analytic.fan_fraction_above(N0, P0, GAMMA)[2] * snap.time
        ax[1, 0].loglog(np.cumsum(a["BaryonNumbers"][in_fan][order]) / fanb, W[in_fan][order], mk, ms=3,
                        mfc="none", color="C3", label=f"SPH {n}")
    ax[0, 0].set(xlabel="x", ylabel="γ", title=f"SR, t = {T_END} (grid Δx = SPH spacing at 400)", xlim=(-0.3, 0.4))
    ax[0, 1].set(xlabel="x", ylabel="n", ylim=(1e-17, 3), xlim=(-0.3, 0.4), title="rest-frame density")
    ax[1, 0].set(xlabel="fraction of the fan's baryons faster than γ", ylabel="γ", xlim=(1e-7, 1), ylim=(1, 8),
                 title="baryons above γ (floor material excluded: n > 10 floor)")
    ax[1, 0].set_yscale("linear")
    c0 = newton_runs[0][2]
    xi = np.linspace(-2, 9, 1101)
    nf_fan = fv1d_newton.vacuum_fan(xi * c0, N0, P0, GAMMA)
    ax[1, 1].plot(xi, nf_fan["vx"] / c0 * (nf_fan["n"] > 0), "k-", lw=2, label="exact Newtonian fan")
    for (nf, r, c0), c in zip(newton_runs, colours):
        ax[1, 1].plot(r.x / (c0 * r.t), r.v / c0, "-", color=c, lw=1, label=f"Newtonian grid, floor {nf:g}")
    for (n, x, v, c0s, t), mk in zip(newton_sph, ("o", "s", "^")):
        ax[1, 1].plot(x / (c0s * t), v / c0s, mk, ms=2.5, mfc="none", color="C3",
                      label=f"SPH {n}, H₀ = 1 + 10⁻⁴")
    ax[1, 1].set(xlabel="x / (c_s0 t)", ylabel="v / c_s0", xlim=(-1.5, 9), ylim=(-0.1, 8.5),
                 title="Newtonian limit")
    for a_ in ax.flat:
        a_.legend(fontsize=6.5, loc="best")
        a_.grid(alpha=0.3)
    fig.tight_layout()
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=130)


def _f(v, fmt="{:.3f}"):
    return "–" if v is None else fmt.format(v)


def tables(path):
    """Markdown tables of a result file (docs/comparisons_grid.md)."""
    with open(path) as fh:
        d = json.load(fh)
    ex = d["exact"]
    print("| run | floor | status | max γ | γ(½ particle) | γ(10⁻²) | γ(10⁻³) | γ(10⁻⁴) | γ(10⁻⁵) "
          "| baryons above γ_front | x_front | contact γ, floor medium |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    print(f"| exact fan | – | – | {ex['front_lorentz']:.3f} | – | {ex['lorentz_at_fraction_0.01']:.3f} "
          f"| {ex['lorentz_at_fraction_0.001']:.3f} | {ex['lorentz_at_fraction_0.0001']:.3f} "
          f"| {ex['lorentz_at_fraction_1e-05']:.3f} | 0 | {T_END:g} (v_front t = "
          f"{math.sqrt(1 - ex['front_lorentz'] ** -2) * T_END:.3f}) | – |")
    for s in d["sph"]:
        print(f"| SPH {s['particles']} | none | {s['status']} | {s['max_lorentz']:.3f} | "
              f"{s['max_lorentz_prediction_half_particle']:.3f} (exact) | {s['lorentz_at_fraction_0.01']:.3f} "
              f"| {s['lorentz_at_fraction_0.001']:.3f} | – | – | – | – | – |")
    for r in d["grid"]:
        label = f"grid {r['cells_per_column']} {r['flux']}/{r['limiter']}"
        if r["floor_mode"] != "rest":
            label += f"/{r['floor_mode']}"
        if r["p_floor_scaling"] != "isentrope":
            label += f"/P_floor {r['p_floor_scaling']}"
        status = r["status"] if not r["failure"] else f"failed: {r['failure']['cause']} (step {r['failure']['step']})"
        print(f"| {label} | {r['n_floor']:.0e} | {status} ({r['floored']} resets) | {r['max_lorentz']:.3f} "
              f"| {r['lorentz_at_half_particle_cut']:.3f} | {r['lorentz_at_fraction_0.01_cut']:.3f} "
              f"| {r['lorentz_at_fraction_0.001_cut']:.3f} | {r['lorentz_at_fraction_0.0001_cut']:.3f} "
              f"| {r['lorentz_at_fraction_1e-05_cut']:.3f} | {r['fraction_above_exact_front_cut']:.1e} "
              f"| {r['x_front']:.3f} | {_f(r['contact_lorentz_floor_medium'])} |")
    nw = d["newtonian"]
    e = nw["exact"]
    print()
    print("| run | floor | status | max v/c₀ | leading edge x/(c₀t) | mass beyond front | v/c₀(10⁻²) "
          "| v/c₀(10⁻³) | L1(v/c₀) vol. / mass | v/c₀ at x = 0 | contact v/c₀, floor medium "
          "| c_s/c₀ ahead of the front |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    print(f"| exact Newtonian fan | – | – | {e['front_over_c0']:.3f} | {e['front_over_c0']:.3f} | 0 "
          f"| {e['v_at_fraction_0.01_over_c0']:.3f} | {e['v_at_fraction_0.001_over_c0']:.3f} | 0 "
          f"| {e['v_at_origin_over_c0']:.3f} | – | – |")
    for r in nw["grid"]:
        label = f"Newtonian grid {r['cells_per_column']}" + (" first order" if r["limiter"] == "first" else "")
        c = r["cs_ahead_of_front_over_c0"]
        cs = "–" if c is None else f"{c[1]:.2f} ({c[0]:.2f}–{c[2]:.2f})"
        print(f"| {label} | {r['n_floor']:.0e} | {r['status']} | {r['max_v_over_c0']:.3f} "
              f"| {r['front_over_c0t']:.3f} | {r['mass_fraction_beyond_exact_front']:.1e} "
              f"| {r['v_at_fraction_0.01_over_c0']:.3f} | {r['v_at_fraction_0.001_over_c0']:.3f} "
              f"| {r['l1_v_over_c0']:.4f} / {r['l1_v_over_c0_mass']:.4f} | {r['v_at_origin_over_c0']:.3f} "
              f"| {r['contact_v_floor_medium_over_c0']:.3f} | {cs} |")
    for r in nw["sph_newtonian_limit"]:
        print(f"| SPH {r['particles']}, H₀ = 1 + 10⁻⁴, t = {r['t_end']:.2f} | none | {r['status']} "
              f"| {r['max_v_over_c0']:.3f} | {r['front_over_c0t']:.3f} | {r['mass_fraction_beyond_exact_front']:.1e} "
              f"| {r['v_at_fraction_0.01_over_c0']:.3f} | {r['v_at_fraction_0.001_over_c0']:.3f} "
              f"| {r['l1_v_over_c0']:.4f} / {r['l1_v_over_c0_mass']:.4f} | {r['v_at_origin_over_c0']:.3f} "
              "| – | – |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", default="400,800,1600", help="particle counts N (grid Δx = 0.5/N)")
    ap.add_argument("--floors", default="1e-3,1e-6,1e-9,1e-12,1e-15")
    ap.add_argument("--sph-dir", default="/tmp/grid_floors_sph", help="SPH run directories (reused)")
    ap.add_argument("--out", default="docs/results/grid_floors.json")
    ap.add_argument("--figure", default="docs/figures/grid_floors.png")
    ap.add_argument("--table", action="store_true", help="print the markdown tables of --out and stop")
    args = ap.parse_args()
    if args.table:
        tables(args.out)
        return
    counts = [int(s) for s in args.particles.split(",")]
    floors = [float(s) for s in args.floors.split(",")]
    ex, lorentz, frac = exact_sr()
    rows, fig_grid, fig_newton = [], [], []
    for N in counts:
        for variant in SR_VARIANTS if N == counts[0] else SR_VARIANTS[:1]:
            for nf in floors:
                row, r = sr_row(N, nf, *variant, ex)
                rows.append(row)
                if N == counts[0] and variant == SR_VARIANTS[0]:
                    fig_grid.append((nf, r))
                print(f"grid N={N} {'/'.join(variant)} floor {nf:g}: {row['status']} max γ {row['max_lorentz']:.3f}"
                      f" γ(1e-2) {row['lorentz_at_fraction_0.01_cut']:.3f}"
                      f" γ(1e-3) {row['lorentz_at_fraction_0.001_cut']:.3f} [{row['wall_seconds']:.0f} s]", flush=True)
    sph, sph_snaps = [], []
    for N in counts:
        s, snap = sph_summary(N, args.sph_dir)
        d = s["diagnostics"]
        sph.append({"particles": N, "status": s["status"], "steps": s["steps"],
                    **{k: d[k] for k in ("max_lorentz", "max_lorentz_prediction_half_particle",
                                         "lorentz_at_fraction_0.01", "lorentz_at_fraction_0.001",
                                         "lorentz_at_fraction_0.01_exact", "lorentz_at_fraction_0.001_exact",
                                         "lorentz_front_exact", "fan_baryons", "v_at_origin", "v_at_origin_exact")}})
        sph_snaps.append((N, snap))
        print(f"SPH N={N}: max γ {d['max_lorentz']:.3f} γ(1e-2) {d['lorentz_at_fraction_0.01']:.3f}"
              f" γ(1e-3) {d['lorentz_at_fraction_0.001']:.3f}", flush=True)
    newton_grid, newton_sph = [], []
    for N in counts:
        for limiter in ("minmod", "first") if N == counts[0] else ("minmod",):
            for nf in floors:
                row, r, c0 = newton_grid_row(N, nf, limiter)
                newton_grid.append(row)
                if N == counts[0] and limiter == "minmod":
                    fig_newton.append((nf, r, c0))
                print(f"Newtonian grid N={N} {limiter} floor {nf:g}: {row['status']}"
                      f" max v/c0 {row['max_v_over_c0']:.3f} L1(v/c0) {row['l1_v_over_c0']:.4f}", flush=True)
    fig_newton_sph = []
    for N in counts:
        row, x, v, c0, t = newton_sph_row(N, args.sph_dir)
        newton_sph.append(row)
        fig_newton_sph.append((N, x, v, c0, t))
        print(f"SPH Newtonian limit N={N}: max v/c0 {row['max_v_over_c0']:.3f} L1(v/c0) {row['l1_v_over_c0']:.4f}",
              flush=True)
    c0n = math.sqrt(GAMMA * P0 / N0)
    result = {
        "setup": {"n0": N0, "H0": H0, "p0": P0, "gamma_ad": GAMMA, "t_end": T_END, "x_range": X_RANGE,
                  "grid": "3N cells, dx = 0.5/N; left reflecting, right outflow; CFL 0.5; SSP-RK2",
                  "p_floor": "isentrope: P0 (n_floor/n0)^Gamma; temperature: n_floor P0/n0",
                  "floor_exclusion": "cut: cells with n > 10 n_floor; tracer: weighted by the reservoir mass fraction"},
        "exact": ex, "grid": rows, "sph": sph,
        "newtonian": {"exact": {"c0": c0n, "front_over_c0": 2.0 / (GAMMA - 1.0),
                                **{f"v_at_fraction_{f:g}_over_c0": float(
                                    fv1d_newton.vacuum_fan_velocity_at_fraction(f, 1.0, GAMMA)) for f in (1e-2, 1e-3)},
                                "v_at_origin_over_c0": 2.0 / (GAMMA + 1.0)},
                      "grid": newton_grid, "sph_newtonian_limit": newton_sph}}
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump(io.to_jsonable(result), fh, indent=1)
    figure(args.figure, (lorentz, frac), fig_grid, sph_snaps, fig_newton, fig_newton_sph)
    print(f"wrote {args.out} and {args.figure}")


if __name__ == "__main__":
    main()
