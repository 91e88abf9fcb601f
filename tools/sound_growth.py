"""Growth or decay of a sound wave (scene ``sound1d``) per time-integration variant.

    python tools/sound_growth.py [--particles 240] [--modes 24,12,6,3] [--steps 1500]
                                 [--variants drift=euler,drift=trapezoid,...] [--set key=value ...]
                                 [--out docs/results/sound_growth.json]

Each variant runs ``sound1d`` (default: the left star state of Mignone & Bodo 2005 problem 1, at
the full Courant number) for about ``--steps`` steps per wavelength setting and reports the final
amplitude √(E/E₀) of the acoustic energy, the growth per 1000 steps fitted over the second half,
ωΔt (z) and the growth √(1 + z²/2)¹⁰⁰⁰ that the Euler drift alone would give without dissipation.
"""
import argparse
import json
import math
import os
import sys

from taichi_srsph import runner
from taichi_srsph.config import parse_set_args


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--particles", type=int, default=240)
    ap.add_argument("--modes", default="24,12,6,3", help="wavelengths in the box (λ = particles/modes spacings)")
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--variants", default="drift=euler,drift=trapezoid,drift=euler+predictor=shift,"
                    "drift=trapezoid+predictor=shift,drift=euler+halfstep=false,drift=trapezoid+halfstep=false")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scene keys for every run")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "docs", "results",
                                                  "sound_growth.json"))
    args = ap.parse_args(argv)
    base = parse_set_args(args.set)
    rows = []
    for variant in args.variants.split(","):
        numerics = parse_set_args(variant.split("+"))
        # t_end for about --steps steps: Δt is set by the uniform state (the wave changes it by
        # ~the amplitude), so one probe step fixes it
        probe = runner.run_scene("sound1d", {"particles": args.particles, **base, **numerics, "max_steps": 1})
        dt = probe.summary["time"]
        for modes in (int(s) for s in args.modes.split(",")):
            over = {"particles": args.particles, "modes": modes, "frames": 31, **base, **numerics}
            r = runner.run_scene("sound1d", {**over, "t_end": args.steps * dt})
            d = r.summary["diagnostics"]
            row = {"variant": variant, "numerics": numerics, "particles": args.particles, "modes": modes,
                   "wavelength_spacings": d["wavelength_spacings"], "steps": r.summary["steps"], "dt": dt,
                   "z": d.get("z"), "amplitude_final": d.get("amplitude_final"),
                   "growth_per_1000_steps": d.get("growth_per_1000_steps"),
                   "euler_drift_growth_per_1000_steps": d.get("euler_drift_growth_per_1000_steps"),
                   "amplitude_series": [[s["step"], math.sqrt(s["energy"] / d["series"][0]["energy"])]
                                        for s in d["series"]]}
            rows.append(row)
            print(f"{variant:34s} λ = {row['wavelength_spacings']:5.1f} spacings  z = {row['z']:.3f}  amplitude after "
                  f"{row['steps']} steps {row['amplitude_final']:.3g}  growth/1000 steps "
                  f"{row['growth_per_1000_steps']:.3g} (Euler drift alone {row['euler_drift_growth_per_1000_steps']:.3g})",
                  flush=True)
    with open(args.out, "w") as fh:
        json.dump({"scene": "sound1d", "scene_overrides": base, "rows": rows}, fh, indent=1)
    print("wrote", os.path.relpath(args.out))


if __name__ == "__main__":
    sys.exit(main())
