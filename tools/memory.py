"""Bytes per particle: Taichi fields owned by a Simulation, and the measured peak RSS, as JSON.

    python tools/memory.py [--scene jet2d] [--sizes 10000,100000,1000000] [--precisions f32,f64]
                           [--out docs/results/memory.json]

For each size and precision a child process (one per row, so that peaks do not mix) initialises
Taichi on the CPU, builds the scene's Simulation and takes one step (the pair list is allocated in
the first force pass), then reports

* ``pairs``, ``pairs_solved``, ``pairs_window`` and ``pair_capacity``: the pairs of the step, the
  pairs its force pass solved (the block windows overlap, so some are solved twice), the pairs of
  its largest window (what the pair list must hold) and the pair list's length;
* ``fields``: every Taichi field reachable from ``sim.state`` (ParticleState), ``sim.grid`` (Grid),
  ``sim.hydro`` (Hydro: per-particle pair counts/offsets and the pair list ``pj, pc, pv``) and the
  boundary hooks, with shape, dtype and bytes; totals per owner, per real particle and per slot
  (capacity = real particles + ghost slots);
* ``rss``: VmHWM (peak resident set) and VmRSS from /proc/self/status after ``ti.init`` + imports,
  after building the Simulation, and after the first step; the increase over the post-init value is
  what the run costs beyond the interpreter, Taichi runtime and LLVM.

The marginal cost per particle is the slope of the peak RSS between sizes, which removes the
size-independent part (JIT-compiled kernels, LLVM, Python objects).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time

from taichi_srsph.study import child_args, emit, proc_status, run_function_child

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


#: objects every pass refers to, counted under their own owner
SHARED = ("ParticleState", "Grid")


def field_bytes(owner) -> list[dict]:
    """Taichi fields among ``owner``'s attributes: name, shape, dtype, element count, bytes."""
    import numpy as np
    from taichi.lang.field import ScalarField
    from taichi.lang.matrix import MatrixField
    from taichi.lang.util import to_numpy_type

    kinds = (ScalarField, MatrixField)
    found, seen = [], set()

    def visit(name, val, depth=0):
        if isinstance(val, kinds):
            if id(val) not in seen:
                seen.add(id(val))
                found.append((name, val))
        elif isinstance(val, dict) and depth < 3:
            for k, v in val.items():
                visit(f"{name}[{k}]", v, depth + 1)
        elif isinstance(val, (list, tuple)) and depth < 3:
            for k, v in enumerate(val):
                visit(f"{name}[{k}]", v, depth + 1)
        elif (type(val).__module__.startswith("taichi_srsph") and hasattr(val, "__dict__") and depth < 3
              and type(val).__name__ not in SHARED):  # a pass object of the owner (Hydro's passes)
            for k, v in sorted(vars(val).items()):
                visit(f"{name}.{k}", v, depth + 1)

    attrs = sorted(vars(owner).items())
    for name, val in attrs:  # direct attributes first, so shared fields get their own names
        if isinstance(val, kinds):
            visit(name, val)
    for name, val in attrs:  # then named containers (reorder and backup buffers)
        if isinstance(val, dict):
            visit(name, val)
    for name, val in attrs:  # lists, tuples and pass objects last (shared fields deduplicated)
        visit(name, val)
    rows = []
    for name, val in found:
        shape = tuple(val.shape)
        comps = 1
        if isinstance(val, MatrixField):
            comps = val.n * (val.m if val.ndim == 2 else 1)
        item = np.dtype(to_numpy_type(val.dtype)).itemsize
        count = int(np.prod(shape)) if shape else 1
        rows.append({"name": name, "shape": list(shape), "components": comps, "dtype": str(val.dtype),
                     "bytes": count * comps * item})
    return rows


def child(scene, n, precision):
    import bench  # tools/bench.py: this script's directory is first on sys.path
    import taichi as ti

    from taichi_srsph import backend, runner
    from taichi_srsph.simulation import Simulation
    from taichi_srsph.state import FLUID

    name, over = bench.overrides_for(f"{scene}:{n}")
    plan = runner.prepare(name, {**over, "precision": precision, "arch": "cpu"})
    backend.init("cpu", precision)
    rss = {"after_init": proc_status()}
    t0 = time.perf_counter()
    setup = plan.scene.build(plan.params)
    rss["after_setup_arrays"] = proc_status()
    sim = Simulation(setup, plan.numerics, plan.scene.gamma_ad(plan.params))
    ti.sync()
    build_s = time.perf_counter() - t0
    rss["after_build"] = proc_status()
    t0 = time.perf_counter()
    sim.step()
    ti.sync()
    step_s = time.perf_counter() - t0
    rss["after_first_step"] = proc_status()
    n_fluid = int((setup.kind == FLUID).sum())
    n_real = sim.state.n_real
    owners = {"ParticleState": sim.state, "Grid": sim.grid, "Hydro": sim.hydro}
    for k, b in enumerate(sim.boundaries):
        owners[f"boundary{k}:{type(b).__name__}"] = b
    fields = {k: field_bytes(v) for k, v in owners.items()}
    totals = {k: sum(r["bytes"] for r in v) for k, v in fields.items()}
    total = sum(totals.values())
    base = rss["after_init"]["VmHWM"]
    return {"scene": scene, "requested": n, "precision": precision, "fluid_particles": n_fluid,
            "real_particles": n_real, "capacity": sim.state.capacity, "total_slots_last_step": sim.state.n_total,
            "max_cells": sim.grid.max_cells, "pairs": sim.hydro.n_pairs, "pairs_solved": sim.hydro.pairs.n_solved,
            "pairs_window": sim.hydro.pairs.n_window,
            "pair_block": plan.numerics.pair_block, "pair_capacity": sim.hydro.pair_capacity,
            "fields": fields, "field_bytes_by_owner": totals, "field_bytes_total": total,
            "field_bytes_per_real_particle": total / n_real,
            "field_bytes_per_real_particle_by_owner": {k: v / n_real for k, v in totals.items()},
            "rss": rss, "peak_rss_increase_bytes": rss["after_first_step"]["VmHWM"] - base,
            "peak_rss_increase_build_bytes": rss["after_build"]["VmHWM"] - base,
            "peak_rss_increase_per_real_particle": (rss["after_first_step"]["VmHWM"] - base) / n_real,
            "build_seconds": build_s, "first_step_seconds": step_s}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="jet2d")
    ap.add_argument("--sizes", default="10000,100000,1000000")
    ap.add_argument("--precisions", default="f32,f64")
    ap.add_argument("--timeout", type=float, default=1800.0)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs/results/memory.json"))
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        emit(child(*child_args(args.child)))
        return
    rows = []
    for prec in args.precisions.split(","):
        for n in [int(float(s)) for s in args.sizes.split(",")]:
            row = run_function_child(__file__, [args.scene, n, prec], args.timeout, requested=n, precision=prec)
            rows.append(row)
            if "error" in row:
                print(f"{prec} {n}: ERROR {row['error']}", flush=True)
                continue
            o = row["field_bytes_per_real_particle_by_owner"]
            print(f"{prec} {row['real_particles']:8d} real ({row['capacity']} slots): fields "
                  f"{row['field_bytes_per_real_particle']:6.0f} B/particle (state {o['ParticleState']:.0f}, "
                  f"grid {o['Grid']:.0f}, hydro {o['Hydro']:.0f}); peak RSS +"
                  f"{row['peak_rss_increase_bytes'] / 2**20:7.1f} MiB = "
                  f"{row['peak_rss_increase_per_real_particle']:6.0f} B/particle", flush=True)
    # marginal peak-RSS cost per particle between consecutive sizes
    marginal = []
    for prec in args.precisions.split(","):
        ok = sorted((r for r in rows if r.get("precision") == prec and "error" not in r),
                    key=lambda r: r["real_particles"])
        for a, b in zip(ok, ok[1:]):
            d = (b["rss"]["after_first_step"]["VmHWM"] - a["rss"]["after_first_step"]["VmHWM"]) / (
                b["real_particles"] - a["real_particles"])
            marginal.append({"precision": prec, "from": a["real_particles"], "to": b["real_particles"],
                             "peak_rss_bytes_per_particle": d,
                             "field_bytes_per_particle": (b["field_bytes_total"] - a["field_bytes_total"]) / (
                                 b["real_particles"] - a["real_particles"])})
            print(f"{prec} marginal {a['real_particles']} -> {b['real_particles']}: peak RSS {d:6.0f} B/particle, "
                  f"fields {marginal[-1]['field_bytes_per_particle']:6.0f} B/particle")
    meta = {"machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
            "date": time.strftime("%Y-%m-%d %H:%M"), "python": platform.python_version()}
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"meta": meta, "rows": rows, "marginal": marginal}, fh, indent=1)
    print(f"saved {args.out}")


if __name__ == "__main__":
    main()
