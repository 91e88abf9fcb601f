"""Run the 1D acceptance cases of KIS25 at the paper's resolutions and save one JSON row each.

    python tools/validate1d.py [--only sod,blast,...] [--match TEXT] [--skip TEXT]
                               [--out docs/results/validate1d.json] [--quick] [--series] [--table]

Each row: scene, overrides, status, steps, wall time, particle-steps/s, energy drift, L1 errors,
plateau medians against the exact star state, and the scene's own diagnostics (shell peak, max γ,
vacuum-front predictions).  ``--quick`` divides particle counts by 4 (a smoke run, written to
``runs/validate1d_quick.json`` unless ``--out`` is given).  Rows already in the output file are
kept and skipped, so an interrupted study resumes.
"""
import argparse
import sys
import time

from taichi_srsph import runner
from taichi_srsph.study import Rows, row_key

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
    for n in (200, 400, 800, 1600, 3200):
        yield "vacuum1d", {"particles": n}
    for v in V_LS:
        yield "ultra_shock", {"vx_l": v}


def series_cases():
    """KIS25's resolution study of test 5: v_t,L = v_t,R = 0.9, the rarefaction (left) side refined
    from 1600 (the paper went to 51 200) with the right side kept at 1600 particles."""
    for n in (1600, 3200, 6400, 12800):
        yield "tangential", {"vt_l": 0.9, "vt_r": 0.9, "n_left": n}


def _pct(entry, q):
    v = (entry or {}).get(q + "_relerr")
    return "–" if v is None else f"{100 * v:.3g} %"


def _pair(d, q, source="plateaus"):
    return " / ".join(_pct(d.get(source, {}).get(side), q) for side in ("left", "right"))


def print_tables(rows: Rows):
    """The README's validation tables from the saved rows (plateau or shocked-gas medians)."""
    if any(r["scene"] != "tangential" for r in rows.values()):
        print("| case | p* (L / R) | v* (L / R) | n* (L / R) | L1(n) | L1(p) | steps | wall |")
        print("|---|---|---|---|---|---|---|---|")
    for r in rows.values():
        d, l1 = r["diagnostics"], r["diagnostics"].get("l1", {})
        if r["scene"] == "tangential":
            continue
        if r["scene"] == "vacuum1d":
            pred = d["max_lorentz_prediction_half_particle"]
            cols = [f"max γ {d['max_lorentz']:.4g} (prediction {pred:.4g}, {100 * (d['max_lorentz'] / pred - 1):+.1f} %)",
                    f"v(x=0) {d['v_at_origin']:.4g} (exact {d['v_at_origin_exact']:.4g})",
                    f"γ(10⁻³) {d['lorentz_at_fraction_0.001']:.4g} (exact {d['lorentz_at_fraction_0.001_exact']:.4g})"]
        else:
            src = "shocked" if r["scene"] == "ultra_shock" else "plateaus"
            n = _pair(d, "n", src)
            if d.get("shell_peak_n") and r["scene"] in ("blast", "strong_blast"):
                n += f"; shell peak n {d['shell_peak_n']:.3g}"
            cols = [_pair(d, "p", src), _pair(d, "vx", src), n]
        status = "" if r["status"] == "completed" else f" ({r['status']})"
        print(f"| `{r['key'].strip()}`{status} | " + " | ".join(cols)
              + f" | {l1.get('n', float('nan')):.3g} | {l1.get('p', float('nan')):.3g} | {r['steps']} "
              f"| {r['wall_seconds']:.0f} s |")
    tang = [r for r in rows.values() if r["scene"] == "tangential"]
    if tang:
        print()
        print("| v_t,L | v_t,R | left particles | status | steps | wall | p* (L / R) | v* (L / R) | n* (L / R) "
              "| L1(n) | L1(p) | L1(v_x) | L1(v_t) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in tang:
            d, l1, o = r["diagnostics"], r["diagnostics"].get("l1", {}), r["overrides"]
            print(f"| {o['vt_l']} | {o['vt_r']} | {o.get('n_left', 1600)} | {r['status']} | {r['steps']} "
                  f"| {r['wall_seconds']:.0f} s | {_pair(d, 'p')} | {_pair(d, 'vx')} | {_pair(d, 'n')} "
                  f"| {l1['n']:.3g} | {l1['p']:.3g} | {l1['vx']:.3g} | {l1['vt']:.3g} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", default="")
    ap.add_argument("--out", default=None,
                    help="result file (default docs/results/validate1d.json; with --quick runs/validate1d_quick.json)")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="extra override for all")
    ap.add_argument("--match", default="", help="only cases whose key contains this text")
    ap.add_argument("--skip", default="", help="leave out cases whose key contains this text")
    ap.add_argument("--series", action="store_true",
                    help="run the left-refined test-5 resolution series instead of the acceptance cases")
    ap.add_argument("--table", action="store_true", help="print the rows of --out as Markdown tables and exit")
    args = ap.parse_args()
    args.out = args.out or ("runs/validate1d_quick.json" if args.quick else "docs/results/validate1d.json")
    if args.table:
        print_tables(Rows.load(args.out))
        return
    only = set(filter(None, args.only.split(",")))
    rows = Rows.load(args.out, indent=1)
    extra = dict(s.split("=", 1) for s in args.sets)
    for scene, over in (series_cases() if args.series else cases()):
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
        k = row_key(scene, over)
        if k in rows or args.match not in k or (args.skip and args.skip in k):
            continue
        t0 = time.time()
        res = runner.run_scene(scene, over, quiet=True)
        s = res.summary
        rows.put({"key": k, "scene": scene, "overrides": over, "status": s["status"], "message": s["message"],
                  "steps": s["steps"], "wall_seconds": s["wall_seconds"],
                  "particle_steps_per_second": s["particle_steps_per_second"],
                  "energy_drift": s["energy_drift_with_boundaries"], "particles": s["particles"],
                  "diagnostics": s["diagnostics"]})
        print(f"{k}: {s['status']} in {time.time() - t0:.0f} s", file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
