"""Cost per particle-step against particle count (2D, CPU), printed and saved as JSON.

    python tools/scaling.py [--scene jet2d] [--sizes 10000,100000,1000000] [--precisions f32,f64]
                            [--plan 5x3,3x3,3x1] [--out docs/results/scaling.json]

Each (size, precision) runs in its own child process through ``tools/bench.py``'s ``bench_case``:
build, warm-up step(s) (compilation excluded), then ``steps`` × ``repeat`` timed steps
(``--plan`` gives ``STEPSxREPEAT`` per size; the last entry serves the rest; the warm-up is one
step at sizes ≥ 10⁶ and two below).  The JSON holds every timing, the median particle-steps/s, the
nanoseconds per particle-step (wall clock and process CPU time), their ratios to the smallest size
of the same precision (1.0 = perfect linear scaling) and the peak RSS of the child.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time

from taichi_srsph.study import child_args, emit, proc_status, run_function_child

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def child(scene, n, precision, steps, repeat, warmup):
    import bench  # tools/bench.py: this script's directory is first on sys.path

    t0 = time.perf_counter()
    row = bench.bench_case(f"{scene}:{n}", precision, "cpu", steps, repeat, warmup=warmup)
    row["child_seconds"] = time.perf_counter() - t0
    row["peak_rss_bytes"] = proc_status()["VmHWM"]
    return row


def summarise(rows):
    """Add, per precision, the cost per particle-step relative to the smallest size: from the
    wall-clock median and from the process CPU time (all threads; less sensitive to other load)."""
    import statistics

    for r in rows:
        if "error" not in r:
            r["cpu_ns_per_particle_step"] = 1e9 * statistics.median(r["cpu_seconds"]) / (r["particles"] * r["steps"])
    for prec in {r.get("precision") for r in rows}:
        ok = [r for r in rows if r.get("precision") == prec and "error" not in r]
        if ok:
            ref = min(ok, key=lambda r: r["particles"])
            for r in ok:
                r["cost_relative_to_smallest"] = r["ns_per_particle_step"] / ref["ns_per_particle_step"]
                r["cpu_cost_relative_to_smallest"] = r["cpu_ns_per_particle_step"] / ref["cpu_ns_per_particle_step"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="jet2d")
    ap.add_argument("--sizes", default="10000,100000,1000000")
    ap.add_argument("--precisions", default="f32,f64")
    ap.add_argument("--plan", default="5x3,3x3,3x1", help="STEPSxREPEAT per size")
    ap.add_argument("--timeout", type=float, default=1800.0)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs/results/scaling.json"))
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        emit(child(*child_args(args.child)))
        return
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    plan = [tuple(int(v) for v in p.split("x")) for p in args.plan.split(",")]
    rows = []
    for prec in args.precisions.split(","):
        for k, n in enumerate(sizes):
            steps, repeat = plan[min(k, len(plan) - 1)]
            warmup = 1 if n >= 10 ** 6 else 2
            t0 = time.perf_counter()
            row = run_function_child(__file__, [args.scene, n, prec, steps, repeat, warmup], args.timeout,
                                     requested=n, precision=prec)
            row["process_seconds"] = time.perf_counter() - t0
            rows.append(row)
            if "error" in row:
                print(f"{prec} {n}: ERROR {row['error']}", flush=True)
                continue
            print(f"{prec} {row['particles']:8d} fluid  {row['particle_steps_per_second']:10.4g} particle-steps/s  "
                  f"{row['ns_per_particle_step']:8.0f} ns/particle-step  walls "
                  f"{', '.join(f'{w:.2f}' for w in row['wall_seconds'])} s  setup {row['setup_seconds']:.0f} s  "
                  f"peak RSS {row['peak_rss_bytes'] / 2**20:.0f} MiB", flush=True)
    summarise(rows)
    print("\nprecision  particles  particle-steps/s  ns/particle-step  cost vs smallest  (CPU-time based)")
    for r in rows:
        if "error" not in r:
            print(f"{r['precision']:9s}  {r['particles']:9d}  {r['particle_steps_per_second']:16.4g}  "
                  f"{r['ns_per_particle_step']:16.0f}  {r['cost_relative_to_smallest']:16.2f}  "
                  f"{r['cpu_cost_relative_to_smallest']:16.2f}")
    import taichi as ti
    meta = {"machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
            "taichi": ".".join(map(str, ti.__version__)), "date": time.strftime("%Y-%m-%d %H:%M"),
            "note": "2 CPU cores shared with other processes; median of the repeats within each child"}
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"meta": meta, "rows": rows}, fh, indent=1)
    print(f"saved {args.out}")


if __name__ == "__main__":
    main()
