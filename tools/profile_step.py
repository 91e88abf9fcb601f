"""Time each pass of a step for a scene (median over steps), printed and saved as JSON.

    python tools/profile_step.py sod [--steps 50] [--set key=value ...] [--out profile.json]
"""
import argparse
import json
import statistics
import time

import taichi as ti

from taichi_srsph import backend, runner
from taichi_srsph.config import parse_set_args
from taichi_srsph.simulation import Simulation


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    plan = runner.prepare(args.scene, parse_set_args(args.sets), out=None, movie=False)
    backend.init(plan.numerics.arch, plan.numerics.precision)
    setup = plan.scene.build(plan.params)
    sim = Simulation(setup, plan.numerics, plan.scene.gamma_ad(plan.params))
    s, hy = sim.state, sim.hydro
    passes = {
        "bin": lambda: sim._bin(),
        "smoothing_length": lambda: hy.smoothing_length(s.n_total),
        "density": lambda: hy.density(s.n_total),
        "primitives": lambda: hy.primitives(s.n_total),
        "timestep": lambda: hy.timestep(s.n_total),
        "gradients": lambda: hy.gradients(s.n_total),
        "forces": lambda: hy.forces(s.n_total, sim.dt or 1e-6),
    }
    times = {k: [] for k in passes}
    for k in range(args.steps + 2):
        for name, fn in passes.items():
            ti.sync()
            t0 = time.perf_counter()
            fn()
            ti.sync()
            if k >= 2:  # skip compilation
                times[name].append(time.perf_counter() - t0)
        sim.step()
    med = {k: statistics.median(v) for k, v in times.items()}
    total = sum(med.values())
    n = s.n_real
    out = {"scene": args.scene, "particles": n, "median_seconds": med, "total_seconds": total,
           "share": {k: v / total for k, v in med.items()},
           "ns_per_particle": {k: 1e9 * v / n for k, v in med.items()}}
    for k in passes:
        print(f"{k:18s} {1e3 * med[k]:9.3f} ms  {100 * med[k] / total:5.1f} %  {1e9 * med[k] / n:9.1f} ns/particle")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
