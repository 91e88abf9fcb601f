"""Compare the pair Riemann solvers (exact, exact_novt, hllc, hlle) in 1D SPH runs and bare.

    python tools/solvers.py [--only sod,blast,tangential] [--solvers exact,hllc] [--tangential-n 1600]
                            [--out docs/results/solvers.json] [--pairs 1000000] [--no-runs] [--no-pairs]
                            [--set key=value ...]

SPH rows (one per scene and solver, scene defaults = paper resolution unless stated): status, steps,
wall and step time, particle-steps/s, the L1 errors of the scene diagnostics (absolute,
volume-weighted, as tools/validate1d.py stores them), the same divided by the volume-weighted mean
|f_exact| ("l1_rel"), and the star-plateau medians' relative errors.  ``tangential`` is the KIS25
§4.5 case with vt_l = vt_r = 0.9 at n_left = n_right = ``--tangential-n``.

Pair timing: each solver on ``--pairs`` random pairs in f64 and f32 (wall time of the batch kernel on
all CPU threads after a compile warm-up, best of 5 with the solvers interleaved), for three samples: large random jumps without
v^t, with v^t, and neighbour-like 1 % jumps with v^t.

Rows already in the output file are kept and skipped (an interrupted study resumes); pair timings
are replaced on every run that measures them.  Run one study at a time: it uses every core.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

from taichi_srsph import backend, riemann, runner
from taichi_srsph.riemann.batch import pair_samples, solve_batch
from taichi_srsph.study import Rows, row_key  # same row keys as tools/validate1d.py

SOLVERS = ("exact", "exact_novt", "hllc", "hlle")
REPEATS = 5  # pair timing: best of REPEATS, solvers interleaved
GAMMA = 5.0 / 3.0


def cases(tangential_n):
    yield "sod", {}
    yield "blast", {}
    yield "tangential", {"vt_l": 0.9, "vt_r": 0.9, "n_left": tangential_n, "n_right": tangential_n}


def run_row(scene, over, solver):
    """One SPH run with its errors against the exact solution (module docstring)."""
    plan = runner.prepare(scene, {**over, "riemann": solver}, out=None, movie=False, quiet=True)
    res = runner.execute(plan)
    s, a = res.summary, res.state
    d = s["diagnostics"]
    row = {"scene": scene, "solver": solver, "overrides": over, "status": s["status"], "message": s["message"],
           "particles": s["particles"], "steps": s["steps"], "time": s["time"], "wall_seconds": s["wall_seconds"],
           "step_seconds": s["step_seconds"], "particle_steps_per_second": s["particle_steps_per_second"],
           "energy_drift": s["energy_drift_with_boundaries"]}
    if s["status"] not in ("completed", "stopped"):
        return row
    row["l1"] = d["l1"]
    x = a["x"][:, 0]
    ex = plan.scene.exact(plan.params, x, s["time"])
    w = np.asarray(a["V"], dtype=float)
    row["l1_rel"] = {k: d["l1"][k] / (float(np.sum(w * np.abs(ex[k]))) / float(np.sum(w)))
                     for k in ("n", "p", "vx")}
    row["plateaus"] = {side: {k: e.get(k + "_relerr") for k in ("p", "vx", "n")} | {"particles": e["particles"]}
                       for side, e in d["plateaus"].items()}
    row["exact_star"] = d["exact_star"]
    return row


def time_pairs(size, precision):
    backend.init("cpu", precision)
    dtype = backend.np_real()
    samples = pair_samples(np.random.default_rng(1), size)
    out = {}
    for name, arrays in samples.items():
        flat = [np.ascontiguousarray(a, dtype=dtype) for a in arrays]
        assert np.all(flat[2] ** 2 + flat[3] ** 2 < 1) and np.all(flat[6] ** 2 + flat[7] ** 2 < 1)
        p = np.zeros(size, dtype=dtype)
        v = np.zeros(size, dtype=dtype)
        out[name] = {}
        for solver in SOLVERS:  # compile every solver first
            small = [a[:1000].copy() for a in flat]
            solve_batch(riemann.get(solver), *small, GAMMA, p[:1000].copy(), v[:1000].copy())
        best = {solver: float("inf") for solver in SOLVERS}
        for _ in range(REPEATS):  # round robin: a load change on a shared machine hits all alike
            for solver in SOLVERS:
                t0 = time.perf_counter()
                solve_batch(riemann.get(solver), *flat, GAMMA, p, v)
                best[solver] = min(best[solver], time.perf_counter() - t0)
                out[name][solver] = {"vacuum_fraction": float(np.mean(p == 0))}
        for solver in SOLVERS:
            out[name][solver]["us_per_pair"] = best[solver] / size * 1e6
            print(f"pairs {precision} {name:15s} {solver:10s} {best[solver] / size * 1e6:.3f} us/pair",
                  file=sys.stderr, flush=True)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", default="")
    ap.add_argument("--solvers", default=",".join(SOLVERS))
    ap.add_argument("--tangential-n", type=int, default=1600)
    ap.add_argument("--out", default="docs/results/solvers.json")
    ap.add_argument("--pairs", type=float, default=1e6)
    ap.add_argument("--no-runs", action="store_true")
    ap.add_argument("--no-pairs", action="store_true")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="extra override for all runs")
    ap.add_argument("--source", default="", help="what code ran (e.g. a git commit), stored with each result")
    args = ap.parse_args()
    only = set(filter(None, args.only.split(",")))
    solvers = [s for s in args.solvers.split(",") if s]
    data = {"runs": [], "pairs": {}}
    if os.path.exists(args.out):
        with open(args.out) as fh:
            data = json.load(fh)

    def document(runs):  # the SPH rows under "runs", beside the pair timings
        data["runs"] = runs
        data["cpu_threads"] = os.cpu_count()
        return data

    rows = Rows.load(args.out, field="runs", document=document, indent=1)

    if not args.no_runs:
        extra = dict(x.split("=", 1) for x in args.sets)
        for scene, over in cases(args.tangential_n):
            if only and scene not in only:
                continue
            over = {**over, **extra}
            for solver in solvers:
                k = row_key(scene, {**over, "riemann": solver})
                if k in rows:
                    continue
                t0 = time.time()
                row = run_row(scene, over, solver)
                rows.put({"key": k, **row, "source": args.source})
                print(f"{k}: {row['status']} in {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
    if not args.no_pairs:
        size = int(args.pairs)
        data["pairs"] = {"size": size, "source": args.source,
                         **{prec: time_pairs(size, prec) for prec in ("f64", "f32")}}
        rows.save()


if __name__ == "__main__":
    main()
