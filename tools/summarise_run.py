"""One paragraph of a run's summary.json: status, device, size, speed and the scene's headline
diagnostics (used by tools/gpu_check.sh to log each stage).

    python tools/summarise_run.py runs/jet2d/summary.json
"""
import argparse
import json
import sys

HEADLINE = ("tau_measured", "tau_theory", "fit_window", "steady_opening", "steady_sonic",
            "steady_stagnation_bernoulli", "max_lorentz", "l1")


def summarise(s: dict) -> str:
    sps = s.get("particle_steps_per_second")
    lines = [f"{s['scene']}: {s['status']} at t = {s['time']:.4g} after {s['steps']} steps on {s['arch']} "
             f"({s.get('device')}), {s['precision']}, {s['particles']} particles, {s['wall_seconds']:.1f} s wall, "
             f"{sps or 0:.3g} particle-steps/s, energy drift {s.get('energy_drift')}"]
    diag = s.get("diagnostics") or {}
    for key in HEADLINE:
        if key in diag:
            lines.append(f"  {key}: {diag[key]}")
    ejecta = (diag.get("final") or {}).get("ejecta")
    if ejecta:
        lines.append(f"  ejecta at t = {s['time']:.3g}: {ejecta}")
    if s.get("message"):
        lines.append(f"  message: {s['message']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("summary", help="a run's summary.json")
    args = ap.parse_args(argv)
    try:
        with open(args.summary) as fh:
            print(summarise(json.load(fh)))
    except (OSError, ValueError, KeyError) as err:
        print(f"no summary: {err}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
