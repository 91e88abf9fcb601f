"""Long jet2d runs: memory must stay flat while the gas spreads into vacuum.

    python tools/long_run.py [--particles 5000,20000] [--t-end 3.0] [--samples 30]
                             [--out docs/results/long_run.json]

Each particle count runs in its own subprocess (so peak RSS is that run's own).  The run samples,
``--samples`` times up to ``--t-end``: simulated time, steps, resident memory (VmRSS) and its peak
(VmHWM) from /proc/self/status, the extent of the particle cloud, the neighbour grid's cell size
and cell count (its fields are allocated once for 2 × capacity cells: when the cloud grows the
cells grow, never the memory) and the number of pairs.  The JSON holds every sample, the RSS
growth from the first sample after the first step to the end, and the peak RSS per particle.
"""
import argparse
import json
import os
import time

from taichi_srsph.study import child_args, emit, proc_status, run_function_child


def child(n, t_end, samples):
    """One run of ``n`` particles to ``t_end``, sampled ``samples`` times (module docstring)."""
    import math

    from taichi_srsph import runner

    base = proc_status()
    plan = runner.prepare("jet2d", {"particles": n, "t_end": t_end})
    sim = runner.build(plan)
    rows, t0 = [], time.perf_counter()
    for target in [t_end * (k + 1) / samples for k in range(samples)]:
        while sim.time < target * (1 - 1e-12):
            sim.step(dt_max=target - sim.time)
        x = sim.state.x.to_numpy()[: sim.state.n_real]
        g = sim.grid
        rows.append({"time": sim.time, "steps": sim.step_count, "wall": time.perf_counter() - t0, **proc_status(),
                     "extent": (x.max(axis=0) - x.min(axis=0)).tolist(), "cell_size": g.cell_size,
                     "cells": int(math.prod(g.shape)), "max_cells": g.max_cells, "pairs": int(sim.hydro.n_pairs),
                     "ghosts": int(sim.state.n_total - sim.state.n_real)})
    return {"particles": sim.n_fluid, "capacity": sim.state.capacity, "baseline": base, "samples": rows}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--particles", default="5000,20000")
    ap.add_argument("--t-end", type=float, default=3.0)
    ap.add_argument("--samples", type=int, default=30)
    ap.add_argument("--out", default="docs/results/long_run.json")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        emit(child(*child_args(args.child)))
        return
    runs = []
    for n in [int(v) for v in args.particles.split(",")]:
        t0 = time.perf_counter()
        r = run_function_child(__file__, [n, args.t_end, args.samples], None, particles=n)
        if "error" in r:
            raise SystemExit(f"run with {n} particles failed: {r['error']}")
        s = r["samples"]
        first, last = s[0], s[-1]
        r["rss_growth_bytes"] = last["VmRSS"] - first["VmRSS"]
        r["rss_growth_fraction"] = (last["VmRSS"] - first["VmRSS"]) / first["VmRSS"]
        r["peak_rss_bytes"] = max(x["VmHWM"] for x in s)
        r["peak_rss_per_particle"] = (r["peak_rss_bytes"] - r["baseline"]["VmRSS"]) / r["particles"]
        r["extent_growth"] = [b / a for a, b in zip(first["extent"], last["extent"])]
        r["wall_seconds"] = time.perf_counter() - t0
        runs.append(r)
        print(f"jet2d {r['particles']:7d} particles to t = {last['time']:.3g} ({last['steps']} steps): "
              f"RSS {first['VmRSS'] / 2**20:.0f} → {last['VmRSS'] / 2**20:.0f} MiB "
              f"({100 * r['rss_growth_fraction']:+.1f} %), peak {r['peak_rss_bytes'] / 2**20:.0f} MiB, "
              f"cloud extent ×{r['extent_growth'][0]:.2f}, ×{r['extent_growth'][1]:.2f}; cells "
              f"{first['cells']} → {last['cells']} of {last['max_cells']} (cell size "
              f"{first['cell_size']:.3g} → {last['cell_size']:.3g})", flush=True)
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"t_end": args.t_end, "runs": runs, "date": time.strftime("%Y-%m-%d %H:%M")}, fh, indent=1)


if __name__ == "__main__":
    main()
