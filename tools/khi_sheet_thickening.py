"""How fast the khi2d vortex sheet thickens: the unseeded sheet (``amplitude=0``), one run per
resolution, the tanh half-thickness of the layer at a few times.

    python tools/khi_sheet_thickening.py [--particles 2000,5000,20000] [--times 0.1,0.25,0.5]
                                         [--set dissipation=balsara]
                                         [--out docs/results/khi_sheet_thickening.json]

The profile ⟨vˣ⟩(y) is binned over |y| < 0.3 (bins of 0.0025); its momentum thickness
θ = ¼∫(1 − (vˣ/U)²) dy equals a/2 for vˣ = U tanh(y/a), so a = 2θ is reported with k a
(k = 2π/λ).  At t = 0 a is the bin and lattice resolution only.  Rows already in the output
file are kept (the study resumes).
"""
import argparse
import math
import sys

import numpy as np

from taichi_srsph import runner
from taichi_srsph.config import parse_set_args
from taichi_srsph.study import Rows, row_key


def half_thickness(y, vx, U, y_max=0.3, bins=240):
    """tanh half-thickness a = 2θ of the binned profile ⟨vˣ⟩(y) (momentum thickness θ)."""
    edges = np.linspace(-y_max, y_max, bins + 1)
    sel = np.abs(y) < y_max
    idx = np.digitize(y[sel], edges)
    prof = np.array([vx[sel][idx == k].mean() if np.any(idx == k) else np.nan for k in range(1, bins + 1)])
    yc = 0.5 * (edges[1:] + edges[:-1])
    ok = ~np.isnan(prof)
    return 2.0 * np.trapezoid(1.0 - (prof[ok] / U) ** 2, yc[ok]) / 4.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", default="2000,5000,20000")
    ap.add_argument("--times", default="0.1,0.25,0.5")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="numerics/scene override")
    ap.add_argument("--out", default="docs/results/khi_sheet_thickening.json")
    args = ap.parse_args()
    rows = Rows.load(args.out, indent=1)
    extra = parse_set_args(args.sets)
    times = [float(t) for t in args.times.split(",")]
    for n in (int(v) for v in args.particles.split(",")):
        over = {"particles": n, "amplitude": 0.0, **extra}
        key = row_key("khi2d", over)
        if key in rows:
            continue
        plan = runner.prepare("khi2d", over)

        p = plan.params
        sim = runner.build(plan)
        U, k = 0.5 * p["shear"], 2.0 * math.pi / p["wavelength"]
        samples = []
        for t in times:
            while sim.time < t * (1 - 1e-12):
                sim.step(dt_max=t - sim.time)
            a = sim.state.to_numpy(["x", "vel"])
            h = half_thickness(a["x"][:, 1], a["vel"][:, 0], U)
            samples.append({"t": sim.time, "half_thickness": float(h), "ka": float(k * h)})
            print(key, samples[-1], file=sys.stderr, flush=True)
        rows.put({"key": key, "overrides": over, "particles": int(sim.state.n_real),
                  "dissipation": plan.numerics.dissipation, "samples": samples})


if __name__ == "__main__":
    main()
