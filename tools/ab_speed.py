"""Before/after speed of two git revisions, measured side by side (interleaved) in one run.

    python tools/ab_speed.py --before REV --after REV [--only PATH ...] [--scene jet2d]
                             [--set particles=5000] [--steps 10] [--repeat 5] [--out FILE]

Both revisions are exported with ``git archive`` into temporary trees; the profile of one step
(tools/profile_step.py of the *after* tree, run against each tree's package) is taken
alternately, ``--repeat`` times each, so that load on a shared machine hits both alike.  The
JSON holds every run and the median time per pass; the ratio before/after is the speed-up.
With ``--only PATH`` (repeatable) the *before* tree is the *after* tree with just those files
taken from ``--before``: one change measured in isolation.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from taichi_srsph.study import child_env


def export(rev: str, dest: str):
    arch = subprocess.run(["git", "archive", rev], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", dest], input=arch, check=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", default="HEAD")
    ap.add_argument("--scene", default="jet2d")
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default="docs/results/ab_speed.json")
    ap.add_argument("--only", action="append", default=[], help="files the before tree takes from --before")
    args = ap.parse_args()
    sets = args.sets or ["particles=5000"]
    root = tempfile.mkdtemp(prefix="ab_speed_")
    trees = {}
    for label, rev in (("before", args.before if not args.only else args.after), ("after", args.after)):
        trees[label] = os.path.join(root, label)
        os.makedirs(trees[label])
        export(rev, trees[label])
    for path in args.only:
        blob = subprocess.run(["git", "show", f"{args.before}:{path}"], check=True, capture_output=True).stdout
        with open(os.path.join(trees["before"], path), "wb") as fh:
            fh.write(blob)
    profiler = os.path.join(trees["after"], "tools", "profile_step.py")
    runs = {"before": [], "after": []}
    for k in range(args.repeat):
        for label in ("before", "after"):
            out = os.path.join(root, f"{label}_{k}.json")
            cmd = [sys.executable, profiler, args.scene, "--steps", str(args.steps), "--out", out]
            for s in sets:
                cmd += ["--set", s]
            subprocess.run(cmd, check=True, capture_output=True, env=child_env(root=trees[label]), cwd=trees[label])
            with open(out) as fh:
                runs[label].append(json.load(fh))
            r = runs[label][-1]
            print(f"[{k + 1}/{args.repeat}] {label:6s} {1e3 * r['total_seconds']:8.1f} ms/step "
                  f"(forces {1e3 * r['median_seconds']['forces']:8.1f} ms)", flush=True)
    med = {label: {"total": statistics.median(r["total_seconds"] for r in rs),
                   "forces": statistics.median(r["median_seconds"]["forces"] for r in rs)}
           for label, rs in runs.items()}
    result = {"before": args.before, "after": args.after, "only": args.only, "scene": args.scene, "set": sets, "steps": args.steps,
              "repeat": args.repeat, "median_seconds_per_step": med,
              "speedup_total": med["before"]["total"] / med["after"]["total"],
              "speedup_forces": med["before"]["forces"] / med["after"]["forces"],
              "runs": runs, "date": time.strftime("%Y-%m-%d %H:%M")}
    print(f"median step: before {1e3 * med['before']['total']:.1f} ms, after {1e3 * med['after']['total']:.1f} ms "
          f"→ ×{result['speedup_total']:.2f} (forces ×{result['speedup_forces']:.2f})")
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump(result, fh, indent=1)


if __name__ == "__main__":
    main()
