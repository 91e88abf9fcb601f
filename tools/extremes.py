"""Stability at the extremes: the full table (issue "Stability at the extremes").

    python tools/extremes.py [--out docs/results/extremes.json] [--budget 150] [--only GROUP,...]
                             [--set key=value ...] [--table]

Groups (each row runs a scene in this process, f64 unless stated, with a wall-clock budget per
run; a run that hits it is "stopped", which says it was still stable when the budget ran out):

* ``ultra``    — ``ultra_shock`` at γ = 10 … 10⁵ (v_l = 1 − 5×10⁻¹¹), 100 | 100 particles;
* ``pressure`` — Riemann problems p_l/p_r = 10² … 10¹⁰ (n_l = n_r = 1), 400 | 400;
* ``density``  — n_l/n_r = 10² … 10⁶ (p_l/p_r = 10), and the combined p 10¹⁰ & n 10⁶ case;
* ``tangential`` — v_t = 0.999 on both sides (p_l/p_r = 10⁵), 400 | 400;
* ``vacuum``   — ``vacuum1d`` with H₀ = 3, 10, 100 (Γ = 4/3) against the analytic fan;
* ``con2prim`` — primitive recovery round trips for γ = 1 … 10⁶, hot and cold, f64 and f32;
* ``f32``      — the same shock and pressure-ratio problems in f32 (the f32 refusal is lifted
  here, to find where f32 stops working: the limit that ``runner.F32_MAX_LORENTZ`` enforces),
  and one row with the guard on, as a user runs it (refused).

Each row: status (completed / stopped at the budget / failed with the fault message / refused),
the largest Lorentz factor reached, the energy drift (Σνe; the 1D tubes' frozen end buffers
exchange a little energy with the fluid, so this is a stability indicator, not a conservation
test), the volume-weighted L1 errors (absolute, in the units of each field) and the relative
errors of the star-plateau medians against the exact solution.  Rows already in the
output file are kept (resumable).  ``--table`` prints the Markdown table for the README.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

from taichi_srsph import backend, runner
from taichi_srsph.config import ConfigError, parse_set_args


def v_of_gamma(g: float) -> float:
    """v = sqrt(1 − 1/γ²), written without cancellation: 1 − v = 1/(γ²(1 + v))."""
    return math.sqrt(1.0 - 1.0 / (g * g))


def cases():
    for g in (10.0, 1e2, 1e3, 1e4, 1e5):
        yield "ultra", f"ultra_shock γ={g:g}", "ultra_shock", {"vx_l": v_of_gamma(g), "n_left": 100, "n_right": 100}
    tube = {"n_left": 400, "n_right": 400, "equal_nu": False, "t_end": 0.2}
    for k in (2, 4, 6, 8, 10):
        yield "pressure", f"p_l/p_r = 1e{k}", "riemann1d", {**tube, "n_l": 1.0, "n_r": 1.0, "p_l": 1e3, "p_r": 10.0 ** (3 - k)}
    for k in (2, 4, 6):
        yield "density", f"n_l/n_r = 1e{k}", "riemann1d", {**tube, "n_l": 1.0, "n_r": 10.0 ** -k, "p_l": 1.0, "p_r": 0.1}
    yield "density", "p 1e10 & n 1e6", "riemann1d", {**tube, "n_l": 1.0, "n_r": 1e-6, "p_l": 1e3, "p_r": 1e-7}
    yield "tangential", "v_t = 0.999 both sides", "tangential", {"vt_l": 0.999, "vt_r": 0.999, "n_left": 400, "n_right": 400,
                                                                 "t_end": 1.0}
    for h0 in (3.0, 10.0, 100.0):
        yield "vacuum", f"vacuum1d H0={h0:g}", "vacuum1d", {"H0": h0, "gamma_ad": 4.0 / 3.0, "particles": 400}
    for g in (10.0, 30.0, 100.0, 300.0, 1e3):
        yield "f32", f"f32 ultra_shock γ={g:g}", "ultra_shock", {"vx_l": v_of_gamma(g), "n_left": 100, "n_right": 100,
                                                              "precision": "f32"}
    # as a user would run it: the f32 guard stays on
    yield "f32", "f32 ultra_shock γ=1e5 (guard on)", "ultra_shock", {"vx_l": v_of_gamma(1e5), "n_left": 100,
                                                                     "n_right": 100, "precision": "f32", "guard": True}
    for k in (2, 4, 6, 8, 10):
        yield "f32", f"f32 p_l/p_r = 1e{k}", "riemann1d", {**tube, "n_l": 1.0, "n_r": 1.0, "p_l": 1e3,
                                                          "p_r": 10.0 ** (3 - k), "precision": "f32"}


def run_case(scene, over, budget):
    t0 = time.perf_counter()
    over = dict(over)
    guard = over.pop("guard", False)
    saved = runner.F32_MAX_LORENTZ
    if not guard:
        runner.F32_MAX_LORENTZ = math.inf  # the suite looks for the f32 limit itself
    try:
        r = runner.run_scene(scene, {**over, "max_wall": budget, "snapshots": 0, "frames": 2})
    except ConfigError as err:
        return {"status": "refused", "message": str(err)}
    finally:
        runner.F32_MAX_LORENTZ = saved
    s = r.summary
    d = s.get("diagnostics") or {}
    row = {"status": s["status"], "message": s["message"], "time": s["time"], "t_end": s["t_end"],
           "steps": s["steps"], "wall_seconds": time.perf_counter() - t0, "max_lorentz": s["max_lorentz"],
           "energy_drift": s["energy_drift_with_boundaries"], "l1": d.get("l1")}
    pl = d.get("plateaus") or {}
    row["plateau_errors"] = {side: {k: pl[side].get(f"{k}_relerr") for k in ("p", "vx", "n")}
                             for side in pl if isinstance(pl[side], dict)}
    row["plateau_particles"] = {side: pl[side].get("particles") for side in pl if isinstance(pl[side], dict)}
    for key in ("max_lorentz_predicted", "front", "lorentz_1d_limit", "predictions"):
        if key in d:
            row[key] = d[key]
    row["diagnostics"] = d
    return row


def con2prim_table():
    """Round-trip errors of primitive recovery, γ = 1 … 1e6, hot (P/n = 1e3) and cold (1e-6)."""
    from taichi_srsph import con2prim

    rows = []
    for prec in ("f64", "f32"):
        backend.init("cpu", prec)
        dt = backend.np_real()
        for kind, pn in (("hot", 1e3), ("cold", 1e-6)):
            for g in (1.0, 10.0, 1e2, 1e3, 1e4, 1e5, 1e6):
                v = v_of_gamma(g) if g > 1 else 0.0
                n, p, gad = 1.0, pn, 5.0 / 3.0
                # conserved variables from γ itself (1 − v² would lose γ²·ulp before the test starts)
                H = 1.0 + gad / (gad - 1.0) * p / n
                S, e, N = np.array([[g * H * v]]), np.array([g * H - p / (g * n)]), np.array([g * n])
                out = con2prim.recover(np.asarray(S, dt), np.asarray(e, dt), np.asarray(N, dt), gad)
                n_rec, _, p_rec, lorentz = (float(np.asarray(a, np.float64).ravel()[0]) for a in out)
                finite = all(math.isfinite(x) for x in (lorentz, p_rec, n_rec))
                rows.append({"precision": prec, "kind": kind, "lorentz": g, "finite": finite,
                             "err_lorentz": abs(lorentz - g) / g, "err_p": abs(p_rec - p) / p,
                             "err_n": abs(n_rec - n) / n})
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="docs/results/extremes.json")
    ap.add_argument("--budget", type=float, default=600.0, help="wall seconds per run")
    ap.add_argument("--only", default="", help="comma-separated groups")
    ap.add_argument("--table", action="store_true", help="print the README table from --out and exit")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="numerics for every run (e.g. riemann=adaptive)")
    args = ap.parse_args()
    common = parse_set_args(args.sets)
    data = {"rows": {}, "con2prim": None}
    if os.path.exists(args.out):
        with open(args.out) as fh:
            data = json.load(fh)
    if args.table:
        print(table(data))
        return
    only = set(filter(None, args.only.split(",")))

    def save():
        tmp = args.out + ".tmp"
        from taichi_srsph.io import to_jsonable

        with open(tmp, "w") as fh:
            json.dump(to_jsonable(data), fh, indent=1)
        os.replace(tmp, args.out)

    if (not only or "con2prim" in only) and not data.get("con2prim"):
        data["con2prim"] = con2prim_table()
        save()
    for group, label, scene, over in cases():
        if (only and group not in only) or label in data["rows"]:
            continue
        print(f"{label} ...", file=sys.stderr, flush=True)
        over = {**over, **common}
        row = {"group": group, "scene": scene, "overrides": over, **run_case(scene, over, args.budget)}
        data["rows"][label] = row
        save()
        print(f"{label}: {row['status']} t={row.get('time', 0):.4g} max γ {row.get('max_lorentz', 0):.4g} "
              f"L1 {row.get('l1')} ({row.get('wall_seconds', 0):.0f} s)", file=sys.stderr, flush=True)
    print(table(data))


def _fmt(x, spec=".2g"):
    return "–" if x is None else format(x, spec)


def table(data) -> str:
    lines = ["| case | status | t reached / t_end | max γ | energy drift | L1 n / P / vˣ | star P error (L / R) |",
             "|---|---|---|---|---|---|---|"]
    for label, r in data["rows"].items():
        l1 = r.get("l1") or {}
        pe = r.get("plateau_errors") or {}
        star = " / ".join(_fmt((pe.get(s) or {}).get("p")) for s in ("left", "right")) if pe else "–"
        status = r["status"] if r["status"] not in ("failed", "refused") else \
            f"{r['status']}: " + (r.get("message") or "")[:72]
        tr = f"{_fmt(r.get('time'), '.3g')} / {_fmt(r.get('t_end'), '.3g')}" if r["status"] != "refused" else "–"
        lines.append(f"| {label} | {status} | {tr} | {_fmt(r.get('max_lorentz'), '.4g')} | "
                     f"{_fmt(r.get('energy_drift'))} | {_fmt(l1.get('n'))} / {_fmt(l1.get('p'))} / "
                     f"{_fmt(l1.get('vx'))} | {star} |")
    c = data.get("con2prim") or []
    if c:
        lines += ["", "| recovery | γ | 1 | 10 | 10² | 10³ | 10⁴ | 10⁵ | 10⁶ |", "|---|---|" + "---|" * 7]
        for prec in ("f64", "f32"):
            for kind in ("hot", "cold"):
                rs = [r for r in c if r["precision"] == prec and r["kind"] == kind]
                cells = [(_fmt(max(r["err_lorentz"], r["err_p"], r["err_n"]), ".1e") if r["finite"] else "NaN")
                         for r in rs]
                lines.append(f"| {prec} {kind} | max rel. error of γ, P, n | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
