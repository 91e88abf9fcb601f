"""Measure the choices the paper leaves open (docs/decisions.md) on 1D tubes.

    python tools/decisions.py [--out docs/results/decisions.json]

Runs sod (n_left=800), blast (n_left=1000) and tangential (vt 0.9/0.9, 400|400) with one numerics
option changed at a time from the defaults, and records L1 errors, star-plateau errors, steps and
wall time.  Options: switch sign (compression/expansion/both), MUSCL interface (midpoint/sstar),
V² interpolation (linear/cubic/mean), time order (halfstep on = I02 shift, or the Hancock
predictor; off = plain Euler), the position update (drift euler/trapezoid), the Balsara-limited
dissipation, first-order reconstruction as the baseline.  Rows already in the
output file are kept (the study resumes).
"""
import argparse
import sys

from taichi_srsph import runner
from taichi_srsph.study import Rows

SCENES = {"sod": {"n_left": 800}, "blast": {"n_left": 1000},
          "tangential": {"n_left": 400, "n_right": 400, "vt_l": 0.9, "vt_r": 0.9}}
VARIANTS = [{}, {"switch": "expansion"}, {"switch": "both"}, {"interface": "sstar"}, {"interp": "cubic"},
            {"interp": "mean"}, {"halfstep": False}, {"predictor": "hancock"}, {"predictor": "shift"},
            {"drift": "euler"}, {"drift": "trapezoid"}, {"dissipation": "balsara"}, {"recon": "first"}]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/results/decisions.json")
    args = ap.parse_args()
    rows = Rows.load(args.out, indent=1)
    for scene, base in SCENES.items():
        for var in VARIANTS:
            key = scene + " " + (" ".join(f"{k}={v}" for k, v in var.items()) or "default")
            if key in rows:
                continue
            s = runner.run_scene(scene, {**base, **var}, quiet=True).summary
            d = s["diagnostics"]
            pl = d.get("plateaus", {})
            rows.put({"key": key, "scene": scene, "variant": var, "status": s["status"], "steps": s["steps"],
                      "wall_seconds": s["wall_seconds"], "l1": d.get("l1"),
                      "plateau_relerr": {side: {q: pl[side].get(q + "_relerr") for q in ("p", "vx", "n")}
                                         for side in pl}})
            print(key, s["status"], d.get("l1"), file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
