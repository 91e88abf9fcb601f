"""SPH runs with riemann=adaptive against riemann=exact: errors and the wall time of the pair pass.

    python tools/adaptive_sph.py [--only sod,tangential,sod2d] [--thresholds 0.01,0.03,0.1]
                                 [--noise 1e-7,1e-6] [--rows NAME,...] [--set key=value ...]
                                 [--out docs/results/adaptive_sph.json]

Cases (``--only`` picks): ``sod`` at n_left = 800, ``tangential`` (v^t_L = v^t_R = 0.9) at
400 | 400, ``sod2d`` at 3000 particles, ``strong_blast`` at its default 900 | 900, ``ultra_shock`` with
v_l = 0.99999 at its default 1000 | 1000, each with
``riemann=exact`` and ``riemann=adaptive`` at every threshold.  Per run:
the scene's L1 errors (volume-weighted, against the exact solution), the star-plateau median errors,
and from :meth:`Simulation.profile` the median and total wall and process CPU time (all threads)
of the pair-force pass ("forces": pair count, solve, gather) and of the whole step, over all
steps after the first two (compilation).  Timings on a shared 2-core machine: compare within one
invocation only; the CPU times are the steadier.  Rows ``exact_noise_<ε>``: the exact solver
with a pair-to-pair p* perturbation of relative size ε (:func:`perturbed_exact`), to show how
much a run moves under p* errors of the size the linearisation makes; rows ``exact_tol1e-12_two_rarefaction``
and ``exact_tol1e-08_two_rarefaction``: the exact solver with its other compile-time options (the
registered ``exact`` starts weak pairs from the linearised state, tol 1e-8).
"""
import argparse
import json
import os
import statistics
import sys
import time

from taichi_srsph import runner
from taichi_srsph.config import parse_set_args
from taichi_srsph.simulation import Simulation

VARIANTS = ((1e-12, "two_rarefaction"), (1e-8, "two_rarefaction"))  # exact-solver options, rows exact_tol..._...
CASES = {"sod": {"n_left": 800}, "tangential": {"n_left": 400, "n_right": 400},
         "sod2d": {"particles": 3000}, "strong_blast": {}, "ultra_shock": {"vx_l": 0.99999}}


class _Profiled(Simulation):
    """A Simulation that records the wall time of each pass (the last one built is kept)."""

    last = None

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.profile(True)
        _Profiled.last = self


def run(scene, over):
    runner.Simulation = _Profiled  # the runner builds its Simulation through this name
    try:
        res = runner.run_scene(scene, over)
    finally:
        runner.Simulation = Simulation
    s, d = res.summary, res.summary["diagnostics"]
    timings = {k: v[2:] for k, v in _Profiled.last.timings.items()}
    cpu = {k: v[2:] for k, v in _Profiled.last.cpu_timings.items()}
    steps = [sum(x) for x in zip(*timings.values())]
    cpu_steps = [sum(x) for x in zip(*cpu.values())]
    return {"status": s["status"], "steps": s["steps"], "wall_seconds": s["wall_seconds"], "l1": d.get("l1"),
            "plateaus": {side: {k: e.get(k + "_relerr") for k in ("p", "vx", "n")}
                         for side, e in d.get("plateaus", {}).items()},
            "forces_median_ms": 1e3 * statistics.median(timings["forces"]),
            "forces_total_s": sum(timings["forces"]), "step_median_ms": 1e3 * statistics.median(steps),
            "step_total_s": sum(steps), "forces_cpu_median_ms": 1e3 * statistics.median(cpu["forces"]),
            "forces_cpu_total_s": sum(cpu["forces"]), "step_cpu_median_ms": 1e3 * statistics.median(cpu_steps),
            "step_cpu_total_s": sum(cpu_steps)}


def perturbed_exact(eps):
    """The exact solver with p* × (1 + ε sin(10³ (n_L + n_R + P_L + P_R))): a pair-to-pair
    perturbation of relative size ε, symmetric under L ↔ R (pair antisymmetry kept), registered
    for this process as ``exact_noise_<ε>`` (how a run responds to p* errors of that size)."""
    import taichi as ti

    from taichi_srsph import riemann
    from taichi_srsph.riemann import exact

    name = f"exact_noise_{eps:g}"
    if name not in riemann.SOLVERS:
        @ti.func
        def solver(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
            p, v = exact.solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad)
            return p * (1.0 + eps * ti.sin(1e3 * (n_l + n_r + p_l + p_r))), v

        riemann.register(name)(solver)
    return name


def exact_variant(tol, guess):
    """The exact solver built with another tolerance or starting point (exact.make_solver),
    registered for this process as ``exact_tol<tol>_<guess>``."""
    from taichi_srsph import riemann
    from taichi_srsph.riemann import exact

    name = f"exact_tol{tol:g}_{guess}" if tol is not None else f"exact_{guess}"
    if name not in riemann.SOLVERS:
        riemann.register(name)(exact.make_solver(tol, guess))
    return name


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", default="")
    ap.add_argument("--thresholds", default="0.01,0.03,0.1")
    ap.add_argument("--noise", default="1e-7,1e-6", help="relative p* perturbations of the exact solver")
    ap.add_argument("--rows", default="", help="run only these rows (e.g. exact,adaptive_0.03); keep the others")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="numerics for every run")
    ap.add_argument("--out", default="docs/results/adaptive_sph.json")
    args = ap.parse_args()
    common = parse_set_args(args.set)
    only = set(filter(None, args.only.split(",")))
    wanted = set(filter(None, args.rows.split(",")))
    data = {"commands": [], "runs": {}}
    if os.path.exists(args.out):
        with open(args.out) as fh:
            data = {"commands": [], "runs": {}, **json.load(fh)}
    data["commands"].append("python tools/adaptive_sph.py " + " ".join(sys.argv[1:]))
    solvers = [("exact", {"riemann": "exact"})] + [
        (f"adaptive_{t}", {"riemann": "adaptive", "riemann_threshold": float(t)}) for t in args.thresholds.split(",")]
    solvers += [(perturbed_exact(float(e)), {"riemann": perturbed_exact(float(e))})
                for e in filter(None, args.noise.split(","))]
    solvers += [(exact_variant(t, g), {"riemann": exact_variant(t, g)}) for t, g in VARIANTS]
    for scene, over in CASES.items():
        if only and scene not in only:
            continue
        rows = data["runs"].setdefault(scene, {"overrides": over})
        for name, extra in solvers:
            if wanted and name not in wanted:
                continue
            t0 = time.time()
            rows[name] = run(scene, {**over, **common, **extra})
            r = rows[name]
            print(f"{scene} {name}: {r['status']} {r['steps']} steps in {time.time() - t0:.0f} s; L1 {r['l1']}; "
                  f"plateaus {r['plateaus']}; forces {r['forces_cpu_median_ms']:.2f} ms CPU/step "
                  f"(step {r['step_cpu_median_ms']:.2f}; wall {r['forces_median_ms']:.2f} / {r['step_median_ms']:.2f})", file=sys.stderr, flush=True)
            with open(args.out, "w") as fh:
                json.dump(data, fh, indent=1)


if __name__ == "__main__":
    main()
