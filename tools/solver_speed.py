"""Nanoseconds per pair of every registered pair solver and of the exact solver's options.

    python tools/solver_speed.py [--repeats 5] [--random 300000] [--sod2d-particles 2000]
                                 [--jet-particles 5000] [--jet-t-end 0.5] [--precision f64]
                                 [--out docs/results/solver_speed.json] [--cache runs/pair_states]

Pair states.  ``sod2d`` (``--sod2d-particles``, to its t_end) and ``jet2d`` (``--jet-particles``,
to ``--jet-t-end``) are run with the exact solver wrapped in a recorder that stores the eight
inputs of every solver call of the step's pair pass (after MUSCL reconstruction and the Hancock
predictor: exactly what the solver sees); the last step's pairs are kept, saved under
``--cache`` and reused when present.  Plus three uniform random samples (tools/solvers.py
``riemann.batch.pair_samples``: large jumps without and with v^t, 1 % neighbour-like jumps with v^t).

Timing.  ``solve_batch`` (all CPU threads) per sample and solver after a compile call, solvers
interleaved round robin, ``--repeats`` times; the medians of the process CPU time (summed over the
threads: the cost of a pair on one core, stable when other jobs share the machine) and of the wall
time are stored, in ns per pair.  Solvers: the
registry, ``adaptive`` at several thresholds, and the exact solver with a looser Newton tolerance
and/or the linearised initial guess (:func:`taichi_srsph.riemann.exact.make_solver`), with the
mean number of wave-curve evaluations per pair (``solve_iter_batch_with``) and the largest
deviation from the default exact solver: max |Δp*|/p* and max |Δv*| (v* lab-frame).
Statistics of each sample: fractions of pairs below linearised wave strengths
(:func:`taichi_srsph.riemann.adaptive.strength_batch`), of first-order jumps
max(|Δ ln P|, |Δv^n|/c_s) and of pairs with max v^t > 0.01.
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

from taichi_srsph import backend, riemann, runner
from taichi_srsph.config import parse_set_args
from taichi_srsph.riemann import adaptive, batch, exact
from taichi_srsph.riemann.batch import pair_samples

THRESHOLDS = (0.003, 0.01, 0.03, 0.1)
TOLERANCES = (1e-8, 1e-6, 1e-4)
STRENGTHS = (0.001, 0.003, 0.01, 0.03, 0.1)


def record_pairs(scene, sets, cap_per_particle=120):
    """Run ``scene`` with the exact solver and return the 8 input arrays of its last pair pass."""
    import taichi as ti

    from taichi_srsph.simulation import Simulation

    plan = runner.prepare(scene, parse_set_args(sets), out=None, movie=False)
    backend.init(plan.numerics.arch, plan.numerics.precision)
    setup = plan.scene.build(plan.params)
    sim = Simulation(setup, plan.numerics, plan.scene.gamma_ad(plan.params))
    cap = cap_per_particle * sim.state.capacity
    buf = ti.field(backend.real(), shape=(cap, 8))
    count = ti.field(ti.i32, shape=())

    @ti.func
    def recorder(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad):
        m = ti.atomic_add(count[None], 1)
        if m < cap:
            for k, a in ti.static(enumerate((n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r))):
                buf[m, k] = a
        return exact.solve(n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r, gamma_ad)

    sim.hydro.solver = recorder  # before the pair kernel is first compiled
    t_end = float(plan.scene.t_end(plan.params))
    while sim.time < t_end * (1 - 1e-12):
        count[None] = 0
        sim.step(dt_max=t_end - sim.time)
    m = int(count[None])
    if m > cap:
        raise RuntimeError(f"{m} pairs exceed the recorder's capacity {cap}")
    rows = buf.to_numpy()[:m]
    print(f"{scene}: {m} pairs at t = {sim.time:.4g} after {sim.step_count} steps", file=sys.stderr)
    return tuple(np.ascontiguousarray(rows[:, k]) for k in range(8)), plan.scene.gamma_ad(plan.params)


def scene_samples(args):
    os.makedirs(args.cache, exist_ok=True)
    runs = {"sod2d": ["particles=%d" % args.sod2d_particles],
            "jet2d": ["particles=%d" % args.jet_particles, "t_end=%g" % args.jet_t_end]}
    out = {}
    for scene, sets in runs.items():
        sets = sets + [f"precision={args.precision}"]
        path = os.path.join(args.cache, f"{scene}_{'_'.join(s.replace('=', '') for s in sets)}.npz")
        if os.path.exists(path):
            z = np.load(path)
            arrays, gamma = tuple(z[f"a{k}"] for k in range(8)), float(z["gamma_ad"])
        else:
            arrays, gamma = record_pairs(scene, sets)
            np.savez(path, gamma_ad=gamma, **{f"a{k}": a for k, a in enumerate(arrays)})
        out[scene] = {"arrays": arrays, "gamma_ad": gamma, "overrides": sets}
    return out


def stats(arrays, gamma):
    """Jump statistics of a sample (module docstring)."""
    n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r = arrays
    s = np.zeros(len(n_l), dtype=n_l.dtype)
    adaptive.strength_batch(*arrays, gamma, s)
    X = gamma / (gamma - 1.0)
    cs = np.sqrt(gamma * np.minimum(p_l / (n_l + X * p_l), p_r / (n_r + X * p_r)))
    first = np.maximum(np.abs(np.log(p_r / p_l)), np.abs(vn_r - vn_l) / cs)
    return {"pairs": int(len(n_l)),
            "strength_below": {f"{t:g}": float(np.mean(s < t)) for t in STRENGTHS},
            "first_order_jump_below": {f"{t:g}": float(np.mean(first < t)) for t in STRENGTHS},
            "vt_above_0.01": float(np.mean(np.maximum(vt_l, vt_r) > 0.01)),
            "strength_median": float(np.median(s))}


def variants():
    """name -> (pair solver, root finder or None)."""
    out = {name: (riemann.get(name), exact.solve_iter if name == "exact" else None) for name in sorted(riemann.SOLVERS)}
    for t in THRESHOLDS:
        out[f"adaptive_{t:g}"] = (adaptive.make(t), None)
    for guess in exact.GUESSES:
        for tol in (1e-12,) + TOLERANCES:
            if tol == exact.TOL_F64 and guess == "linear":
                continue  # = exact
            name = f"exact_tol{tol:g}_{guess}"
            out[name] = (exact.make_solver(tol, guess), exact.make_solve_iter(tol, guess))
    return out


def time_sample(arrays, gamma, solvers, repeats):
    dtype = backend.np_real()
    flat = [np.ascontiguousarray(a, dtype=dtype) for a in arrays]
    size = len(flat[0])
    p = np.zeros(size, dtype=dtype)
    v = np.zeros(size, dtype=dtype)
    results = {}
    for name, (func, _) in solvers.items():  # compile
        batch.solve_batch(func, *[a[:64].copy() for a in flat], gamma, p[:64].copy(), v[:64].copy())
    times = {name: [] for name in solvers}
    cpu = {name: [] for name in solvers}
    for _ in range(repeats):
        for name, (func, _) in solvers.items():
            t0, c0 = time.perf_counter(), time.process_time()
            batch.solve_batch(func, *flat, gamma, p, v)
            times[name].append(time.perf_counter() - t0)
            cpu[name].append(time.process_time() - c0)
    p_ref, v_ref = np.zeros_like(p), np.zeros_like(v)
    batch.solve_batch(exact.solve, *flat, gamma, p_ref, v_ref)
    for name, (func, iterate) in solvers.items():
        batch.solve_batch(func, *flat, gamma, p, v)
        pos = p_ref > 0
        row = {"cpu_ns_per_pair": 1e9 * statistics.median(cpu[name]) / size,
               "wall_ns_per_pair": 1e9 * statistics.median(times[name]) / size,
               "cpu_ns_per_pair_all": [1e9 * t / size for t in cpu[name]],
               "max_rel_dp": float(np.max(np.abs(p[pos] / p_ref[pos] - 1.0))) if pos.any() else 0.0,
               "max_dv": float(np.max(np.abs(v - v_ref)))}
        if iterate is not None:
            evals = np.zeros(size, dtype=np.int32)
            exact.solve_iter_batch_with(iterate, *flat, gamma, p.copy(), v.copy(), evals)
            row["evals_mean"] = float(evals.mean())
            row["evals_max"] = int(evals.max())
        results[name] = row
        print(f"  {name:30s} {row['cpu_ns_per_pair']:7.1f} ns/pair (wall {row['wall_ns_per_pair']:7.1f})  dp/p {row['max_rel_dp']:.2e}  dv {row['max_dv']:.2e}"
              + (f"  evals {row['evals_mean']:.2f}" if iterate is not None else ""), file=sys.stderr, flush=True)
    return results


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--random", type=int, default=300_000, help="pairs per uniform random sample")
    ap.add_argument("--sod2d-particles", type=int, default=2000)
    ap.add_argument("--jet-particles", type=int, default=5000)
    ap.add_argument("--jet-t-end", type=float, default=0.5)
    ap.add_argument("--precision", default="f64", choices=("f32", "f64"))
    ap.add_argument("--cache", default="runs/pair_states")
    ap.add_argument("--out", default="docs/results/solver_speed.json")
    args = ap.parse_args()
    backend.init("cpu", args.precision)
    samples = scene_samples(args)
    for name, arrays in pair_samples(np.random.default_rng(1), args.random).items():
        samples[name] = {"arrays": arrays, "gamma_ad": 5.0 / 3.0, "overrides": []}
    solvers = variants()
    out = {"precision": args.precision, "repeats": args.repeats, "threads": os.cpu_count(),
           "command": "python tools/solver_speed.py " + " ".join(sys.argv[1:]), "samples": {}}
    for name, sample in samples.items():
        print(f"{name}:", file=sys.stderr, flush=True)
        row = {"overrides": sample["overrides"], "gamma_ad": sample["gamma_ad"],
               **stats(sample["arrays"], sample["gamma_ad"])}
        row["solvers"] = time_sample(sample["arrays"], sample["gamma_ad"], solvers, args.repeats)
        out["samples"][name] = row
        with open(args.out, "w") as fh:
            json.dump(out, fh, indent=1)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
