"""The pair solvers' accuracy against cost on the cases that decide the default solver.

    python tools/solver_trade.py --run [--only CASE,...] [--solvers exact,adaptive] [--set KEY=VALUE ...]
                                 [--root docs/studies]           # the tradeoff studies (hours on 2 cores)
    python tools/solver_trade.py [--root docs/studies] [--out docs/results/solver_trade.json]

``--run`` runs one ``tradeoff`` study per case into ``ROOT/solvers_CASE`` (``tradeoff.csv``,
``tradeoff.json``, ``tradeoff.png``: error against run time with the Pareto front); a study
already there keeps its finished rows.  ``--solvers`` runs a subset of each case's solvers and
``--set`` fixes a numerics key for every run of the study (``--set riemann_threshold=0.01
--solvers exact,adaptive --root docs/studies/theta_0.01``: the adaptive solver at another
threshold beside the exact one; the other solvers ignore the key).  Without ``--run`` the studies found are summarised: per
case and solver the status, the errors (1D tubes: volume-weighted L1 of n, P, vˣ, vᵗ against the
exact solution and the star-plateau errors of p*; the jet: its diagnostics against the steady
throat state), CPU seconds of the run, and each error relative to the ``exact`` row of the same
case.  The decision rule for the default solver: ``adaptive`` replaces ``exact`` only if on every
case none of its L1 errors exceeds ``exact``'s by more than 1 % and none of the jet's
diagnostics moves by more than 1 % (the star-plateau errors, medians over a few particles, are
reported beside them).  The Markdown table goes to
stdout, the numbers to ``--out``.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SOLVERS = "exact,adaptive,hllc,exact_novt,hlle"
#: case -> (scene, fixed settings, tradeoff metric, solvers)
CASES = {
    "sod": ("sod", [], "l1", SOLVERS),
    "blast": ("blast", [], "l1", SOLVERS),
    "strong_blast": ("strong_blast", [], "l1", SOLVERS),
    "tangential": ("tangential", [], "l1", SOLVERS),
    "tangential_6400": ("tangential", ["n_left=6400"], "l1", "exact,adaptive"),
    "ultra_shock": ("ultra_shock", ["vx_l=0.99999"], "l1", SOLVERS),
    "vacuum1d": ("vacuum1d", ["particles=800"], "l1", SOLVERS),
    "sod2d": ("sod2d", ["particles=12000"], "l1", SOLVERS),
    "jet2d_5000": ("jet2d", ["particles=5000"], "steady_sonic.lorentz_relerr", SOLVERS),
    "jet2d": ("jet2d", [], "steady_sonic.lorentz_relerr", "exact,adaptive"),
}
#: the jet's diagnostics compared between solvers (dotted paths in summary["diagnostics"])
JET_KEYS = ("steady_opening.mach", "steady_sonic.lorentz", "steady_sonic.n_ratio", "steady_sonic.p_ratio",
            "final.ejecta.lorentz_fastest_0.1", "final.ejecta.lorentz_fastest_0.01",
            "final.ejecta.lorentz_fastest_0.001", "final.ejecta.baryon_fraction_out")
TOLERANCE = 0.01


def _get(d, path):
    """d at a dotted path; a key may itself hold dots (``lorentz_fastest_0.1``)."""
    while path:
        if not isinstance(d, dict):
            return None
        key = next((k for k in sorted(d, key=len, reverse=True) if path == k or path.startswith(k + ".")), None)
        if key is None:
            return None
        d, path = d[key], path[len(key) + 1:]
    return d if isinstance(d, (int, float)) else None


def errors(row: dict, jet: bool) -> dict:
    """The error measures of one study row: name -> value (None where the run has none)."""
    diag = row.get("diagnostics") or {}
    if jet:
        return {k: _get(diag, k) for k in JET_KEYS}
    out = {f"L1 {k}": row.get(f"l1_{k}") for k in ("n", "p", "vx", "vt") if row.get(f"l1_{k}")}
    for side in ("left", "right"):
        out[f"p* {side}"] = _get(diag, f"plateaus.{side}.p_relerr")
    return out


def summarise(root: str) -> dict:
    cases = {}
    for case, (scene, _, _, _) in CASES.items():
        path = os.path.join(root, f"solvers_{case}", "tradeoff.json")
        if not os.path.exists(path):
            continue
        with open(path) as fh:
            rows = {r["key"].split("=", 1)[1]: r for r in json.load(fh)["rows"]}
        jet = scene == "jet2d"
        ref = errors(rows["exact"], jet) if "exact" in rows else {}
        out = {}
        for solver, r in rows.items():
            err = errors(r, jet)
            rel = {k: (v / ref[k] - 1.0 if ref.get(k) and v is not None else None) for k, v in err.items()}
            out[solver] = {"status": r["status"], "message": r.get("message"), "errors": err,
                           "relative_to_exact": rel, "cpu_seconds": r.get("run_cpu_seconds"),
                           "run_seconds": r.get("run_seconds"), "steps": r.get("steps"),
                           "particles": r.get("particles")}
        cases[case] = out
    decision = {}
    for case, out in cases.items():
        a = out.get("adaptive")
        if a is None or "exact" not in out:
            continue
        # the L1 errors and the jet's diagnostics decide; a star-plateau error (a median over a few
        # particles, 10⁻⁴-sized on resolved tubes) is reported beside them
        # (an error may fall: for the tubes only an increase counts; the jet's diagnostics are
        # values, whose change counts either way)
        rel = {k: v for k, v in a["relative_to_exact"].items() if v is not None and not k.startswith("p* ")}
        jet = CASES[case][0] == "jet2d"
        worst = max(rel.items(), key=lambda kv: abs(kv[1]) if jet else kv[1]) if rel else (None, None)
        bad = worst[1] is None or (abs(worst[1]) if jet else worst[1]) > TOLERANCE
        decision[case] = {"worst": worst[0], "relative": worst[1],
                          "within": a["status"] == "completed" and not bad}
    return {"cases": cases, "adaptive_within_1_percent": decision,
            "cases_missing": [c for c in CASES if c not in cases]}


def table(summary: dict) -> str:
    lines = ["| case | solver | status | errors | relative to exact | CPU s | CPU s vs exact |",
             "|---|---|---|---|---|---|---|"]
    for case, out in summary["cases"].items():
        t_ref = (out.get("exact") or {}).get("cpu_seconds")
        for solver, r in out.items():
            errs = ", ".join(f"{k} {v:.4g}" for k, v in r["errors"].items() if v is not None)
            rel = ", ".join(f"{k} {100 * v:+.2f} %" for k, v in r["relative_to_exact"].items()
                            if v is not None and solver != "exact")
            cpu = r["cpu_seconds"]
            ok = r["status"] == "completed"
            speed = f"{t_ref / cpu:.2f}×" if ok and cpu and t_ref and solver != "exact" else ""
            cpu = cpu if ok else None
            status = r["status"] if r["status"] == "completed" else f"{r['status']}: {r.get('message') or ''}"
            lines.append(f"| {case} | {solver} | {status} | {errs} | {rel or '–'} | "
                         f"{cpu:.0f} | {speed} |" if cpu else f"| {case} | {solver} | {status} | {errs} | "
                         f"{rel or '–'} | – | |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", action="store_true", help="run the tradeoff studies first")
    ap.add_argument("--only", default="", help="comma-separated cases")
    ap.add_argument("--solvers", default="", help="with --run: comma-separated subset of the solvers")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="with --run: a numerics key fixed for every run")
    ap.add_argument("--root", default=os.path.join(ROOT, "docs", "studies"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "solver_trade.json"))
    args = ap.parse_args()
    only = set(filter(None, args.only.split(",")))
    if args.run:
        for case, (scene, sets, metric, solvers) in CASES.items():
            if only and case not in only:
                continue
            if args.solvers:
                solvers = ",".join(s for s in solvers.split(",") if s in args.solvers.split(","))
            cmd = [sys.executable, "-m", "taichi_srsph", "tradeoff", scene, "--vary", f"riemann={solvers}",
                   "--metric", metric, "--out", os.path.join(args.root, f"solvers_{case}"), "--quiet"]
            for s in sets + args.set:
                cmd += ["--set", s]
            print(" ".join(cmd[1:]), file=sys.stderr, flush=True)
            subprocess.run(cmd, check=False)
    summary = summarise(args.root)
    with open(args.out, "w") as fh:
        json.dump(summary, fh, indent=1)
    print(table(summary))
    for case, d in summary["adaptive_within_1_percent"].items():
        print(f"{case}: adaptive's largest change against exact {d['worst']} "
              f"{100 * d['relative']:+.3f} % -> {'within' if d['within'] else 'NOT within'} 1 %")
    if summary["cases_missing"]:
        print("not measured:", ", ".join(summary["cases_missing"]))


if __name__ == "__main__":
    main()
