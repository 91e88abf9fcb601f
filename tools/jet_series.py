"""Resolution series of the jet scenes: ejecta Lorentz factors, opening state, axis Bernoulli.

    python tools/jet_series.py [--scenes jet2d,jet2d_hot] [--particles 20000,50000,100000]
                               [--t-end 1.0] [--set key=value ...] [--out docs/results/jet_series.json]

One row per (scene, particles) with the fastest-10⁻¹/10⁻²/10⁻³ and max γ of the outflow at
t_end, the steady-phase flux-weighted state at the opening (channel, entrance, exit, sonic plane),
the reservoir and axis Bernoulli ratios, energy drift and cost; rows already in the output file are kept (the study resumes).
"""
import argparse
import sys
import time

from taichi_srsph import runner
from taichi_srsph.config import parse_set_args
from taichi_srsph.study import Rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", default="jet2d,jet2d_hot")
    ap.add_argument("--particles", default="20000,50000,100000")
    ap.add_argument("--t-end", type=float, default=None)
    ap.add_argument("--precision", default="f64")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="scene or numerics key=value")
    ap.add_argument("--out", default="docs/results/jet_series.json")
    args = ap.parse_args()
    sets = parse_set_args(args.sets)
    rows = Rows.load(args.out)
    for scene in args.scenes.split(","):
        for n in map(int, args.particles.split(",")):
            key = f"{scene} particles={n} t_end={args.t_end} {args.precision}" + "".join(
                f" {k}={v}" for k, v in sorted(sets.items()))
            if key in rows:
                continue
            over = {"particles": n, "precision": args.precision, **sets}
            if args.t_end:
                over["t_end"] = args.t_end
            t0 = time.time()
            s = runner.run_scene(scene, over, quiet=True).summary
            d = s["diagnostics"]
            rows.put({"key": key, "scene": scene, "particles": n, "status": s["status"], "steps": s["steps"],
                      "wall_seconds": s["wall_seconds"], "particle_steps_per_second": s["particle_steps_per_second"],
                      "energy_drift": s["energy_drift"], "final": d.get("final"), "exact": d.get("exact"),
                      **{k: d.get(k) for k in ("steady_opening", "steady_entrance", "steady_exit", "steady_sonic",
                                               "steady_stagnation_bernoulli", "axis_steady", "axis_profile",
                                               "series")}})
            print(f"{key}: {s['status']} in {time.time() - t0:.0f} s", file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
