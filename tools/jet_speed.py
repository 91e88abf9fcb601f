"""Wall time of the default ``jet2d`` run for code versions and settings side by side, as JSON.

    python tools/jet_speed.py --run LABEL=TREE[:KEY=VALUE,...] [--run ...] [--repeat 3]
                              [--scene jet2d] [--out docs/results/jet2d_speed.json]
    python tools/jet_speed.py --from LABEL=RUN_DIR [--from ...] [--out ...]

``--run``: ``python -m taichi_srsph scene SCENE`` (its defaults plus the given settings) with the
package imported from TREE (a checkout: ``git worktree add /tmp/old <rev>``), the labels taking
turns for ``--repeat`` rounds, one run at a time, so that each label sees the same machine.
``--from``: summarise runs already made that way.  Per label: wall seconds of each run and their
median, steps, and the diagnostics that matter for the jet (flux-weighted channel Mach number, the
state at the sonic plane, the ejecta's Lorentz-factor quantiles, Σνe drift) with their change
against the first label.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from solver_trade import JET_KEYS, _get  # noqa: E402

from taichi_srsph.study import child_env  # noqa: E402


def _run(tree: str, scene: str, sets: list[str], out: str) -> dict:
    env = child_env(tree)  # that tree's package first on PYTHONPATH
    cmd = [sys.executable, "-m", "taichi_srsph", "scene", scene, "--out", out, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, cwd=tree, env=env, check=True)
    with open(os.path.join(out, "summary.json")) as fh:
        return json.load(fh)


def summarise(runs: dict[str, list[dict]]) -> dict:
    labels = list(runs)
    out = {}
    for label in labels:
        walls = [s["wall_seconds"] for s in runs[label]]
        last = runs[label][-1]
        out[label] = {"wall_seconds": walls, "median_wall_seconds": statistics.median(walls),
                      "steps": last["steps"], "particles": last["particles"], "status": last["status"],
                      "energy_drift": last.get("energy_drift_with_boundaries", last.get("energy_drift")),
                      "riemann": last["parameters"].get("riemann"),
                      "diagnostics": {k: _get(last["diagnostics"], k) for k in JET_KEYS}}
    ref = out[labels[0]]
    for label in labels:
        o = out[label]
        o["speedup_vs_first"] = ref["median_wall_seconds"] / o["median_wall_seconds"]
        o["diagnostics_change_vs_first"] = {k: (v / ref["diagnostics"][k] - 1.0 if v and ref["diagnostics"][k] else None)
                                            for k, v in o["diagnostics"].items()}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", action="append", default=[], metavar="LABEL=TREE[:KEY=VALUE,...]")
    ap.add_argument("--from", dest="dirs", action="append", default=[], metavar="LABEL=RUN_DIR")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scene", default="jet2d")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "jet2d_speed.json"))
    args = ap.parse_args()
    runs: dict[str, list[dict]] = {}
    if args.run:
        specs = []
        for item in args.run:
            label, rest = item.split("=", 1)
            tree, _, sets = rest.partition(":")
            specs.append((label, os.path.abspath(tree), [s for s in sets.split(",") if s]))
        with tempfile.TemporaryDirectory() as tmp:
            for k in range(args.repeat):
                for label, tree, sets in specs:
                    s = _run(tree, args.scene, sets, os.path.join(tmp, f"{label}_{k}"))
                    runs.setdefault(label, []).append(s)
                    print(f"{label} round {k + 1}: {s['steps']} steps in {s['wall_seconds']:.1f} s", file=sys.stderr)
    for item in args.dirs:
        label, path = item.split("=", 1)
        with open(os.path.join(path, "summary.json")) as fh:
            runs.setdefault(label, []).append(json.load(fh))
    result = {"scene": args.scene, "command": "python tools/jet_speed.py " + " ".join(sys.argv[1:]),
              "labels": summarise(runs)}
    with open(args.out, "w") as fh:
        json.dump(result, fh, indent=1)
    for label, o in result["labels"].items():
        change = max((abs(v) for v in o["diagnostics_change_vs_first"].values() if v is not None), default=0.0)
        print(f"{label:12s} riemann={o['riemann']:9s} {o['steps']} steps, median {o['median_wall_seconds']:.1f} s "
              f"({len(o['wall_seconds'])} runs), {o['speedup_vs_first']:.2f}x the first; largest diagnostic change "
              f"{100 * change:.3f} %; energy drift {o['energy_drift']}")


if __name__ == "__main__":
    main()
