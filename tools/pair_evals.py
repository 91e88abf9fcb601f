"""How much work the exact pair solver does in a run: wave-curve evaluations per pair, by wave strength.

    python tools/pair_evals.py sod2d --steps 30 [--set key=value ...] [--out docs/results/pair_evals_sod2d.json]

Runs the scene with ``riemann=exact_counted``: the registered exact solver's root finder
(:func:`taichi_srsph.riemann.exact.solve_iter`, in the exact solver's canonical orientation, so
every p* and v* is the exact solver's bit for bit) plus a count, per pair solved, of its
wave-curve evaluations, binned by the linearised wave strength s = max|x* − x_s| of the pair
(:func:`taichi_srsph.riemann.adaptive.strength`; ln P units, the adaptive solver's switch variable).
Prints and saves the share of pairs per strength bin and the distribution of evaluations in each,
and the mean number of evaluations per pair.
"""
import argparse
import json

import numpy as np
import taichi as ti

from taichi_srsph import riemann, runner
from taichi_srsph.config import parse_set_args
from taichi_srsph.riemann import adaptive, exact
from taichi_srsph.riemann._pair import mirror_symmetric

EDGES = (0.0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1, float("inf"))
MAX_EVALS = 8  # evaluations counted in bins 0 … MAX_EVALS − 1 (the last holds that many or more)
_hist = {}


def _counted():
    @ti.func
    def core(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
        p, v, m = exact.solve_iter(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad)
        s = adaptive.strength(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad)
        b = 0
        for k in ti.static(range(1, len(EDGES) - 1)):
            if s >= EDGES[k]:
                b = k
        ti.atomic_add(_hist["field"][b, ti.min(m, MAX_EVALS - 1)], 1)
        return p, v

    return mirror_symmetric(core, "The exact solver, counting its wave-curve evaluations per pair.")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    if "exact_counted" not in riemann.SOLVERS:
        riemann.register("exact_counted")(_counted())
    sets = {**parse_set_args(args.sets), "riemann": "exact_counted"}
    sim = runner.build(runner.prepare(args.scene, sets, out=None, movie=False))
    _hist["field"] = ti.field(ti.i64, shape=(len(EDGES) - 1, MAX_EVALS))  # after ti.init, before the first kernel
    for _ in range(args.steps):
        sim.step()
    h = _hist["field"].to_numpy()
    total = int(h.sum())
    bins = []
    for b in range(len(EDGES) - 1):
        row = h[b]
        bins.append({"strength": [EDGES[b], EDGES[b + 1]], "share": float(row.sum() / total),
                     "evaluations": {k: float(row[k] / row.sum()) for k in range(MAX_EVALS) if row[k]}})
        if row.sum():
            print(f"s in [{EDGES[b]:.0e}, {EDGES[b + 1]:.0e}): {100 * bins[-1]['share']:5.1f} % of pairs; evaluations "
                  + ", ".join(f"{k}: {100 * v:.0f} %" for k, v in bins[-1]["evaluations"].items()))
    mean = float((h.sum(axis=0) * np.arange(MAX_EVALS)).sum() / total)
    print(f"{args.scene}: {total} pairs solved in {args.steps} steps, {mean:.3f} evaluations per pair")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump({"scene": args.scene, "sets": args.sets, "steps": args.steps, "time": sim.time,
                       "pairs_solved": total, "mean_evaluations": mean, "bins": bins}, fh, indent=1)


if __name__ == "__main__":
    main()
