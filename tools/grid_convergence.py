"""Convergence of the finite-volume grid baseline against the exact SR Riemann solution.

    python tools/grid_convergence.py [--cells 200,400,800,1600,3200] [--out docs/results/grid_convergence.json]

Problems on [−0.5, 0.5], jump at x = 0, Γ = 5/3: relativistic Sod (n, P = 1, 1 | 0.125, 0.1;
t = 0.35) and the blast wave (10, 40/3 | 1, 10⁻⁶; t = 0.4).  Variants: HLLE and HLLC with the
minmod limiter, HLLC with the MC limiter, and the first-order scheme (HLLC) at 400 cells.  One
row per (problem, variant, cells): L1 = mean |f − f_exact| over the cells for n, P, v (the cells
are equal, so this is the volume-weighted L1 of diagnostics.l1_errors), the order
log₂(L1(N/2)/L1(N)) against the previous resolution of the series, the star-plateau medians
against the exact star state (diagnostics.plateau_medians), steps and wall time.  Rows already
in the output file are kept (the study resumes).
"""
import argparse
import time

import numpy as np

from taichi_srsph import diagnostics
from taichi_srsph.baselines.fv1d import SRHydro, run
from taichi_srsph.riemann import reference
from taichi_srsph.study import Rows

GAMMA = 5.0 / 3.0
PROBLEMS = {"sod": ((1.0, 1.0, 0.0, 0.0), (0.125, 0.1, 0.0, 0.0), 0.35),
            "blast": ((10.0, 40.0 / 3.0, 0.0, 0.0), (1.0, 1e-6, 0.0, 0.0), 0.4)}
VARIANTS = [("hlle", "minmod"), ("hllc", "minmod"), ("hllc", "mc")]


def measure(problem, flux, limiter, cells):
    left, right, t = PROBLEMS[problem]
    init = lambda x: (np.where(x < 0, left[0], right[0]), 0.0 * x, np.where(x < 0, left[1], right[1]))  # noqa: E731
    t0 = time.perf_counter()
    r = run(SRHydro(GAMMA), (-0.5, 0.5), cells, init, t, flux=flux, limiter=limiter)
    wall = time.perf_counter() - t0
    n, p, v, _ = reference.sample(left, right, GAMMA, r.x / t)
    l1 = {"n": float(np.mean(np.abs(r.n - n))), "p": float(np.mean(np.abs(r.p - p))),
          "vx": float(np.mean(np.abs(r.v - v)))}
    star = reference.star_state(left, right, GAMMA)

    def exact_at(xi):
        n_, p_, v_, _ = reference.sample(left, right, GAMMA, xi)
        return {"n": n_, "p": p_, "vx": v_}

    plateaus = diagnostics.plateau_medians(r.x / t, {"n": r.n, "p": r.p, "vx": r.v},
                                           diagnostics.plateau_windows(star), exact_at)
    return {"l1": l1, "plateaus": plateaus, "steps": r.steps, "wall_seconds": wall}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cells", default="200,400,800,1600,3200")
    ap.add_argument("--out", default="docs/results/grid_convergence.json")
    args = ap.parse_args()
    cells_list = [int(c) for c in args.cells.split(",")]
    rows = Rows.load(args.out, indent=1)
    series = [(pr, fl, lim, cells_list) for pr in PROBLEMS for fl, lim in VARIANTS]
    series += [(pr, "hllc", "first", [400]) for pr in PROBLEMS]
    for problem, flux, limiter, cl in series:
        prev = None
        for cells in cl:
            key = f"{problem} {flux} {limiter} cells={cells}"
            if key not in rows:
                rows.put({"key": key, "problem": problem, "flux": flux, "limiter": limiter, "cells": cells,
                          **measure(problem, flux, limiter, cells)})
            row = rows.get(key)
            if prev is not None and prev["cells"] * 2 == cells:
                row["order"] = {k: float(np.log2(prev["l1"][k] / row["l1"][k])) for k in row["l1"]}
            prev = row
    rows.save()
    print(f"{'problem':6s} {'flux':5s} {'limiter':7s} {'cells':>5s} {'L1(n)':>9s} {'L1(P)':>9s} {'L1(v)':>9s} "
          f"{'order n':>7s} {'order P':>7s} {'order v':>7s}  plateau |Δn|/n left/right")
    for r in rows.values():
        o = r.get("order", {})
        pl = r["plateaus"]
        plat = " / ".join(f"{100 * pl[s]['n_relerr']:.3f} %" for s in ("left", "right") if s in pl)
        print(f"{r['problem']:6s} {r['flux']:5s} {r['limiter']:7s} {r['cells']:5d} {r['l1']['n']:9.3e} "
              f"{r['l1']['p']:9.3e} {r['l1']['vx']:9.3e} "
              + " ".join(f"{o[k]:7.2f}" if k in o else f"{'':7s}" for k in ("n", "p", "vx")) + f"  {plat}")


if __name__ == "__main__":
    main()
