"""Profiles of the right star plateau (the shocked shell) of literature Riemann problems, per resolution.

    python tools/shell_profiles.py [--cases kis25_t5_vt0.9:400,800,1600 mm03_p2:200,400,800,1600]
                                   [--out docs/results/shell_profiles.json]
                                   [--figure docs/figures/shell_profiles.png]

Each case of :mod:`taichi_srsph.riemann.literature` runs as in ``tools/riemann_suite.py`` (the
``riemann1d`` scene, equal ν, default numerics) at each ``n_left`` given.  Over the scatter window
of the right plateau (its central 60 % in ξ = x/t, :data:`taichi_srsph.diagnostics.SCATTER_TRIM`)
it stores ξ and n, P, vˣ of every particle divided by the exact star values, with the plateau
scatter and the scatter about the quadratic trend that the run's summary reports for it
(:func:`taichi_srsph.diagnostics.detrended_scatter`),
and draws the profiles one above the other: a plateau whose scatter grows with resolution shows
there whether it carries particle-scale noise or a smooth profile.  Cases already in the output
file are kept and skipped.
"""
import argparse
import os
import sys

import numpy as np

from taichi_srsph import runner
from taichi_srsph.riemann import literature
from taichi_srsph.study import Rows

HERE = os.path.dirname(__file__)
DEFAULT_CASES = ("kis25_t5_vt0.9:400,800,1600", "mm03_p2:200,400,800,1600")
QUANTITIES = (("n", "n_r_star"), ("p", "p_star"), ("vx", "v_star"))


def key(case: literature.Case, n_left: int) -> str:
    return f"{case.name} n_left={n_left}"


def profile(case: literature.Case, n_left: int) -> dict:
    """The right-plateau window of one run: ξ and the fields over the exact star values, with
    the window's scatter and detrended scatter as the run's summary reports them."""
    r = runner.run_scene("riemann1d", case.overrides(n_left))
    s = r.summary
    plateau = s["diagnostics"]["plateaus"]["right"]
    lo, hi = plateau["scatter_xi_range"]
    xi = (r.state["x"][:, 0] - s["parameters"]["x0"]) / s["time"]
    sel = np.flatnonzero((xi >= lo) & (xi <= hi))
    sel = sel[np.argsort(xi[sel])]
    fields = {"n": r.state["n"], "p": r.state["p"], "vx": r.state["vel"][:, 0]}
    row = {"key": key(case, n_left), "case": case.name, "source": case.source, "n_left": n_left,
           "status": s["status"], "steps": s["steps"], "time": s["time"], "xi_window": [lo, hi],
           "xi": xi[sel].tolist()}
    star = case.star()
    for q, attr in QUANTITIES:
        row[q] = (fields[q][sel] / getattr(star, attr)).tolist()
        row[q + "_scatter"] = plateau[q + "_scatter"]
        row[q + "_detrended"] = plateau[q + "_detrended"]
    return row


def figure(rows: Rows, path: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = sorted({r["case"] for r in rows.values()})
    fig, axes = plt.subplots(len(cases), 2, figsize=(10, 3.4 * len(cases)), squeeze=False)
    for i, name in enumerate(cases):
        for r in sorted((r for r in rows.values() if r["case"] == name), key=lambda r: r["n_left"]):
            lo, hi = r["xi_window"]
            u = (np.asarray(r["xi"]) - lo) / (hi - lo)
            for ax, q in zip(axes[i], ("n", "p")):
                ax.plot(u, r[q], lw=1, label=f"n_left {r['n_left']}: scatter {100 * r[q + '_scatter']:.2g} %, "
                        f"detrended {100 * r[q + '_detrended']:.2g} %")
        for ax, q, label in zip(axes[i], ("n", "p"), ("n / n*", "P / P*")):
            ax.axhline(1.0, color="k", lw=0.5)
            ax.set_title(f"{name}: right plateau, {label}", fontsize=10)
            ax.set_xlabel("position in the scatter window (ξ, 0 = contact side)")
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", nargs="*", default=list(DEFAULT_CASES), metavar="CASE:N,N,...")
    ap.add_argument("--out", default=os.path.join(HERE, "..", "docs", "results", "shell_profiles.json"))
    ap.add_argument("--figure", default=os.path.join(HERE, "..", "docs", "figures", "shell_profiles.png"))
    args = ap.parse_args(argv)
    plan = []
    for spec in args.cases:
        name, _, counts = spec.partition(":")
        if name not in literature.BY_NAME or not all(n.isdigit() for n in counts.split(",")):
            sys.exit(f"--cases wants CASE:N,N,... with CASE one of {', '.join(literature.BY_NAME)}; got {spec!r}")
        plan += [(literature.BY_NAME[name], int(n)) for n in counts.split(",")]
    rows = Rows.load(args.out, indent=None)
    for case, n_left in plan:
        if key(case, n_left) in rows:
            continue
        r = rows.put(profile(case, n_left))
        print(f"{r['key']}: {r['status']} {r['steps']} steps; right-plateau scatter n {100 * r['n_scatter']:.3g} %, "
              f"detrended {100 * r['n_detrended']:.3g} %", flush=True)
    figure(rows, args.figure)


if __name__ == "__main__":
    sys.exit(main())
