"""How the smoothing-length cap limits a vacuum front: vacuum1d's max γ against particle count
for caps relative to the initial spacing (h_cap) and as a length (h_max).

    python tools/vacuum_hcap.py [--particles 200,400,800,1600,3200] [--caps 4,16,64]
                               [--out docs/results/vacuum_hcap.json]

One row per (particles, cap): max γ, the half-particle prediction (docs/method.md §8.4), γ of the
fastest 10⁻² / 10⁻³ of the fan's baryons against the exact fan, steps, wall time.  ``h_cap=C``
rows set h_max = 0 (relative cap only, the former default); the ``h_max=0.05`` row is the
scene's default.  Rows already in the output file are kept (the study resumes).
"""
import argparse

from taichi_srsph import runner
from taichi_srsph.study import Rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", default="200,400,800,1600,3200")
    ap.add_argument("--caps", default="4,16,64", help="relative caps h_cap (each run with h_max = 0)")
    ap.add_argument("--out", default="docs/results/vacuum_hcap.json")
    args = ap.parse_args()
    rows = Rows.load(args.out, indent=1)
    variants = [({"h_cap": float(c), "h_max": 0.0}, f"h_cap={c}") for c in args.caps.split(",")]
    variants.append(({}, "h_max=0.05 (scene default)"))
    for n in map(int, args.particles.split(",")):
        for over, label in variants:
            key = f"vacuum1d particles={n} {label}"
            if key in rows:
                continue
            s = runner.run_scene("vacuum1d", {"particles": n, **over}, quiet=True).summary
            d = s["diagnostics"]
            r = rows.put({"key": key, "particles": n, "cap": label, "status": s["status"], "steps": s["steps"],
                          "wall_seconds": s["wall_seconds"],
                          **{k: d.get(k) for k in ("max_lorentz", "max_lorentz_prediction_half_particle",
                                                   "lorentz_at_fraction_0.01", "lorentz_at_fraction_0.01_exact",
                                                   "lorentz_at_fraction_0.001", "lorentz_at_fraction_0.001_exact",
                                                   "lorentz_front_exact")}})
            print(f"{key}: max γ {r['max_lorentz']:.4f} (prediction {r['max_lorentz_prediction_half_particle']:.4f})",
                  flush=True)


if __name__ == "__main__":
    main()
