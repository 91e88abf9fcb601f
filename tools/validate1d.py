"""Run the 1D acceptance cases of KIS25 at the paper's resolutions and save one JSON row each.

    python tools/validate1d.py [--only sod,blast,...] [--out results/validate1d.json] [--quick]

Each row: scene, overrides, status, steps, wall time, particle-steps/s, energy drift, L1 errors,
plateau medians against the exact star state, and the scene's own diagnostics (shell peak, max γ,
vacuum-front predictions).  ``--quick`` divides particle counts by 4 (a smoke run).  Rows already
in the output file are kept and skipped, so an interrupted study resumes.
"""
import argparse
import os
import sys
import time

from taichi_srsph import runner

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _rows import load_rows, save_rows  # noqa: E402

V_LS = [0.9, 0.99, 0.999, 0.9999, 0.99999, 0.999999, 0.999999999]
VTS = [0.0, 0.9, 0.99]


def cases():
    yield "sod", {}
    yield "sod", {"equal_nu": False, "n_left": 1800, "n_right": 1800}
    yield "sod", {"precision": "f32"}
    yield "blast", {}
    yield "blast", {"equal_nu": False, "n_left": 2750, "n_right": 2750}
    yield "blast", {"precision": "f32"}
    yield "strong_blast", {}
    for vl, vr in [(a, b) for a in VTS for b in VTS]:
        yield "tangential", {"vt_l": vl, "vt_r": vr}
    for n in (200, 400, 800):
        yield "vacuum1d", {"particles": n}
    for v in V_LS:
        yield "ultra_shock", {"vx_l": v}


def key(scene, over):
    return scene + " " + " ".join(f"{k}={v}" for k, v in sorted(over.items()))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", default="")
    ap.add_argument("--out", default="results/validate1d.json")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="extra override for all")
    ap.add_argument("--match", default="", help="only cases whose key contains this text")
    args = ap.parse_args()
    only = set(filter(None, args.only.split(",")))
    rows = load_rows(args.out)
    extra = dict(s.split("=", 1) for s in args.sets)
    for scene, over in cases():
        if only and scene not in only:
            continue
        over = {**over, **extra}
        if args.quick:
            for k in ("n_left", "n_right", "particles"):
                if k in over:
                    over[k] = max(50, int(over[k]) // 4)
            sc = runner.get_scene(scene)
            for k in ("n_left", "n_right"):
                if k not in over and k in sc.params:
                    over[k] = max(50, sc.params[k].default // 4)
        k = key(scene, over)
        if k in rows or args.match not in k:
            continue
        t0 = time.time()
        res = runner.run_scene(scene, over, quiet=True)
        s = res.summary
        row = {"key": k, "scene": scene, "overrides": over, "status": s["status"], "message": s["message"],
               "steps": s["steps"], "wall_seconds": s["wall_seconds"],
               "particle_steps_per_second": s["particle_steps_per_second"],
               "energy_drift": s["energy_drift_with_boundaries"], "particles": s["particles"],
               "diagnostics": s["diagnostics"]}
        rows[k] = row
        print(f"{k}: {s['status']} in {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
        save_rows(args.out, rows, indent=1)


if __name__ == "__main__":
    main()
