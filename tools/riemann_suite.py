"""Run the literature Riemann problems at several resolutions and check that errors do not grow.

    python tools/riemann_suite.py [--only mb05_p1,...] [--resolutions 400,800,1600]
                                  [--set key=value ...] [--out docs/results/riemann_suite.json]
                                  [--table]

The cases and their sources are in :mod:`taichi_srsph.riemann.literature`; each runs as the
``riemann1d`` scene (equal ν, [-0.5, 0.5]) with ``n_left`` particles left of x = 0 at every
resolution given (per case by default, ``--resolutions`` for all).  Each row holds the exact
star state, the plateau medians and scatter (definitions in :mod:`taichi_srsph.diagnostics`), the
medians of the shocked gas found by identity (``shocked``, for the thin shells), L1 errors, steps
and wall time.  Rows already in the output file are kept and skipped (a stopped study resumes).

The rule checked per case, across its resolutions in increasing order
(:func:`taichi_srsph.diagnostics.resolution_breaches`):

* L1(n), L1(P), L1(vˣ) must not grow: each value at most the previous one;
* the plateau scatter of n, P, vˣ on each star plateau must not grow: a value above 1.1 × the
  previous one counts only where it exceeds 10⁻³ (below a 0.1 % scatter the plateau is quiet and
  the sampling noise of the MAD dominates).

The same rule is checked a second time with the scatter about a quadratic trend across the window
(``*_detrended``), which leaves out a smooth profile that the plateau has not yet shed; both lists
of breaches are printed and stored.

The markdown table and the list of cases that break the rule are printed and stored in the JSON.
"""
import argparse
import os
import sys
import time

from taichi_srsph import diagnostics, runner
from taichi_srsph.config import parse_set_args
from taichi_srsph.riemann import literature
from taichi_srsph.study import Rows

#: n_left per case: the counts where a run takes minutes at most on two cores (mm03_p2: its shell,
#: compressed 37× in the lab frame, sets Δt: 57 000 steps at 800)
RESOLUTIONS = {"mb05_p1": (400, 800, 1600), "mb05_p2": (100, 200, 400), "mm03_p1": (400, 800, 1600),
               "mm03_p2": (200, 400, 800), "wall_0.9": (200, 400, 800), "sod_vt0.9": (400, 800, 1600),
               "kis25_t5_vt0.9": (200, 400, 800)}
QUANTITIES = ("n", "p", "vx")


def key(case, n_left, numerics):
    return f"{case} n_left={n_left}" + "".join(f" {k}={v}" for k, v in sorted(numerics.items()))


def run_row(case: literature.Case, n_left: int, numerics: dict) -> dict:
    t0 = time.perf_counter()
    r = runner.run_scene("riemann1d", {**case.overrides(n_left), **numerics})
    s, d = r.summary, r.summary["diagnostics"]
    star = case.star()
    plateaus = {}
    for side, e in (d.get("plateaus") or {}).items():
        plateaus[side] = {"particles": e["particles"], "scatter_particles": e.get("scatter_particles")}
        for q in QUANTITIES:
            plateaus[side][q] = e.get(q)
            plateaus[side][q + "_exact"] = e.get(q + "_exact")
            plateaus[side][q + "_relerr"] = e.get(q + "_relerr")
            plateaus[side][q + "_scatter"] = e.get(q + "_scatter")
            plateaus[side][q + "_detrended"] = e.get(q + "_detrended")
        plateaus[side]["vx_scatter_abs"] = e.get("vx_scatter_abs")
        plateaus[side]["vx_abserr"] = e.get("vx_abserr")
    return {"key": key(case.name, n_left, numerics), "case": case.name, "source": case.source,
            "waves": case.waves, "n_left": n_left, "numerics": numerics, "status": s["status"],
            "message": s["message"], "particles": s["particles"], "steps": s["steps"],
            "wall_seconds": time.perf_counter() - t0, "t_end": case.end_time(),
            "exact_star": {"p_star": star.p_star, "v_star": star.v_star, "n_l_star": star.n_l_star,
                           "n_r_star": star.n_r_star, "vt_l_star": star.vt_l_star, "vt_r_star": star.vt_r_star,
                           "wave_l": star.wave_l, "wave_r": star.wave_r},
            "l1": d.get("l1"), "plateaus": plateaus, "shocked": d.get("shocked"),
            "max_lorentz": d.get("max_lorentz")}


def check_rule(rows: list, measure: str = "scatter") -> list:
    """The rule's breaches for one case's completed rows (:func:`diagnostics.resolution_breaches`),
    with the plateau ``measure`` ``scatter`` or ``detrended``."""
    return diagnostics.resolution_breaches([r for r in rows if r["status"] == "completed"], measure=measure)


def _pct(v):
    return "–" if v is None else f"{100 * v:.3g}"


def _cell(e, q, suffix, absolute, fmt):
    """A relative error in %, or for vˣ where v* = 0 the absolute one (units of c)."""
    if e.get(q + suffix) is None and q == "vx" and e.get(absolute) is not None:
        return fmt.format(e[absolute])
    return _pct(e.get(q + suffix))


def table(rows: Rows) -> str:
    lines = ["| case | n_left | particles | steps | side | p*, v*, n* median err % | scatter n / P / vˣ % (detrended) | "
             "L1 n / P / vˣ |", "|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows.values(), key=lambda r: (r["case"], r["n_left"])):
        if r["status"] != "completed":
            lines.append(f"| {r['case']} | {r['n_left']} | {r['particles']} | {r['steps']} | – | {r['status']} | | |")
            continue
        l1 = r["l1"]
        l1s = " / ".join(f"{l1[q]:.3g}" for q in QUANTITIES)
        for k, side in enumerate(sorted(r["plateaus"])):
            e = r["plateaus"][side]
            med = ", ".join(_cell(e, q, "_relerr", "vx_abserr", "|Δv| {:.2g}") for q in ("p", "vx", "n"))
            sc = " / ".join(_cell(e, q, "_scatter", "vx_scatter_abs", "{:.2g} c") for q in QUANTITIES)
            sc += " (" + " / ".join(_pct(e.get(q + "_detrended")) for q in QUANTITIES) + ")"
            head = f"| {r['case']} | {r['n_left']} | {r['particles']} | {r['steps']}" if k == 0 else "| | | |"
            lines.append(f"{head} | {side} | {med} | {sc} | {l1s if k == 0 else ''} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default="")
    ap.add_argument("--resolutions", default="")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="numerics for every run")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "docs", "results",
                                                  "riemann_suite.json"))
    ap.add_argument("--table", action="store_true", help="print the table of the saved rows and exit")
    args = ap.parse_args(argv)
    numerics = parse_set_args(args.set)
    names = [n for n in args.only.split(",") if n] or [c.name for c in literature.CASES]
    unknown = [n for n in names if n not in literature.BY_NAME]
    if unknown:
        sys.exit(f"unknown case(s) {', '.join(unknown)}; known: {', '.join(literature.BY_NAME)}")
    path = args.out
    rows = Rows.load(path, indent=1)
    rows.pop("rule")  # written anew below, after the case rows
    if not args.table:
        for name in names:
            case = literature.BY_NAME[name]
            res = [int(s) for s in args.resolutions.split(",") if s] or RESOLUTIONS[name]
            for n_left in res:
                k = key(name, n_left, numerics)
                if k in rows:
                    continue
                r = rows.put(run_row(case, n_left, numerics))
                print(f"{k}: {r['status']} {r['steps']} steps {r['wall_seconds']:.0f} s", flush=True)
    print(table(rows))
    breaches = {"scatter": {}, "detrended": {}}
    for name in sorted({r["case"] for r in rows.values()}):
        for num in {tuple(sorted(r["numerics"].items())) for r in rows.values() if r["case"] == name}:
            sel = [r for r in rows.values() if r["case"] == name and tuple(sorted(r["numerics"].items())) == num]
            label = name + "".join(f" {k}={v}" for k, v in num)
            for measure in breaches:
                breaches[measure][label] = check_rule(sel, measure)
    for measure, what in (("scatter", "plateau scatter"), ("detrended", "scatter about the quadratic trend")):
        print(f"\nrule (L1 and the {what} must not grow with resolution):")
        for label, b in breaches[measure].items():
            print(f"  {label}: " + ("holds" if not b else "BROKEN: " + "; ".join(b)))
    rows.put({"key": "rule", "breaches": breaches["scatter"], "breaches_detrended": breaches["detrended"],
              "scatter_floor": diagnostics.RULE_SCATTER_FLOOR, "scatter_growth": diagnostics.RULE_SCATTER_GROWTH})


if __name__ == "__main__":
    sys.exit(main())
