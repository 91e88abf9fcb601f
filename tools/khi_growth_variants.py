"""What limits the khi2d growth rate: one run per numerics variant, τ fitted as in the scene.

    python tools/khi_growth_variants.py [--particles 5000] [--t-end 1.0]
                                        [--variants default,halfstep=false,...]
                                        [--out docs/results/khi_growth_variants.json]

Each variant is a comma-free list of ``key=value`` numerics overrides joined by ``+`` (e.g.
``halfstep=false+interp=cubic``); ``default`` is the scheme as shipped.  ``riemann=central`` is a
diagnostic registered only here: the pair pressure and velocity are the plain means of the two
states (no upwinding, so no Riemann-solver dissipation; not a usable scheme — it has no shock
capturing).  Rows already in the output file are kept (the study resumes).
"""
import argparse
import sys
import time

import taichi as ti

from taichi_srsph import riemann, runner
from taichi_srsph.study import Rows

DEFAULT_VARIANTS = ("default,predictor=shift,halfstep=false,recon=first,c_shock=0,interp=cubic,"
                    "riemann=central+halfstep=false")


@riemann.register("central")
@ti.func
def _central(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
    """Diagnostic pair 'solver': the means of the two states (no upwind dissipation)."""
    return 0.5 * (p_l + p_r), 0.5 * (vn_l + vn_r)


def _overrides(variant: str) -> dict:
    if variant == "default":
        return {}
    return dict(kv.split("=", 1) for kv in variant.split("+"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=5000)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--variants", default=DEFAULT_VARIANTS)
    ap.add_argument("--out", default="docs/results/khi_growth_variants.json")
    args = ap.parse_args()
    rows = Rows.load(args.out)
    for variant in args.variants.split(","):
        key = f"khi2d particles={args.particles} t_end={args.t_end} {variant}"
        if key in rows:
            continue
        t0 = time.time()
        over = {"particles": args.particles, "t_end": args.t_end, **_overrides(variant)}
        s = runner.run_scene("khi2d", over, quiet=True).summary
        d = s["diagnostics"]
        rows.put({"key": key, "variant": variant, "particles": s["particles"], "status": s["status"],
                  "steps": s["steps"], "wall_seconds": s["wall_seconds"], "tau_theory": d.get("tau_theory"),
                  "tau_measured": d.get("tau_measured"), "fit_window": d.get("fit_window"),
                  "amplitude": [[r["t"], r["amplitude"]] for r in d.get("series", [])]})
        print(f"{key}: τ = {d.get('tau_measured')} (theory {d.get('tau_theory'):.3f}) in {time.time() - t0:.0f} s",
              file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
