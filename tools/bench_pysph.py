"""Side-by-side speed of taichi_srsph and PySPH's GSPH on the same 2D Sod set-up, saved as JSON.

    python tools/bench_pysph.py [--sizes 20000,100000] [--threads 1,2] [--solvers auto]
                                [--precisions f64] [--steps 5,2] [--repeat 3]
                                [--out docs/results/bench_pysph.json]

What is compared
----------------
*Ours*: the ``sod2d`` scene (relativistic Sod, KIS25 test 6) with ``particles=N`` and the default
numerics (linear V² interpolation, MUSCL with the Hancock half-step predictor, C_CFL = 0.3) with
each pair solver of ``--solvers`` (``auto``: every solver in ``taichi_srsph.riemann.SOLVERS``,
the default one first).  It has
periodic images in y and frozen buffer columns beyond both x ends (not counted as particles).

*PySPH*: ``pysph.sph.scheme.GSPHScheme`` (Newtonian Godunov SPH, Inutsuka 2002, as in PySPH's
``examples/gas_dynamics/riemann_2d.py``): iterative exact Riemann solver (``rsolver=2``,
``niter=40``, ``tol=1e-6``), linear V² interpolation (``interpolation=1``), I02 monotonicity
(``monotonicity=1``), Gaussian kernel, h from the volume with ``kernel_factor=1.5``, forward Euler
(``EulerIntegrator`` + ``GSPHStep``), ghosts from a ``DomainManager`` (periodic in y, mirror in x).
The fluid particles sit on *exactly the same* triangular lattices as ours (ρ = 1 | 0.125,
p = 1 | 0.1, Γ = 5/3, equal masses: spacing ratio √8, domain [-0.5, 0.5] × [0, 0.1]); the time step
is fixed at 0.3 · dx_l / c_l (0.58× the CFL step our code takes from h; the step size does not
change the cost of a step).  Neighbours: PySPH ≈ 60 per particle (ordered, radius 3 · 1.5 dx), ours
≈ 54 (27 unordered pairs, radius 3√2 h).

Both sides evaluate the same chain per step: neighbour search, h from the volume, kernel-sum
density, EOS / primitives, gradients, one Riemann problem per pair and the pair forces, update.
Differences worth knowing: PySPH solves each pair twice (once from each side, as every SPH "dest
loop" does), we solve each unordered pair once; ours does SR primitive recovery (a Newton
iteration per particle) where PySPH has a Newtonian EOS.

Timing: every configuration runs in its own child process; after set-up (PySPH: code generation and
gcc; ours: Taichi JIT) and a warm-up step, ``steps`` steps are timed ``repeat`` times and the median
is taken.  PySPH is driven through ``solver.integrator.step`` directly (as ``Solver.solve`` does,
without output).  Particle-steps/s = real fluid particles × steps / seconds.  Threads: PySPH serial
(no ``--openmp``) and ``--openmp`` with ``OMP_NUM_THREADS``; ours with ``TI_CPU_MAX_NUM_THREADS``.

Install recipe (what worked on this project's machine: Python 3.11, gcc 12, no system Cython)
-------------------------------------------------------------------------------------------
    python3 -m venv /tmp/venv_bench
    /tmp/venv_bench/bin/pip install --upgrade pip
    /tmp/venv_bench/bin/pip install taichi==1.7.4 h5py matplotlib imageio imageio-ffmpeg tqdm pytest pysph
    # or, from the repository: pip install ".[bench]"
    cd /work/main && PYTHONPATH=. TI_SKIP_VERSION_CHECK=ON /tmp/venv_bench/bin/python tools/bench_pysph.py

pip builds the ``pysph-1.0b2`` wheel from source (about 3.5 min on 2 cores; it pulls Cython 3.x,
compyle 0.9.1, cyarray, mako, pytools); no pin was needed.  At run time PySPH generates Cython for
the equations and compiles it with gcc (about 20 s the first time, cached in ~/.pysph afterwards).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import tempfile
import time

from taichi_srsph.study import child_args, emit, run_function_child

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GAMMA = 5.0 / 3.0
LY, X_MIN, X_MAX, X0 = 0.1, -0.5, 0.5, 0.0
RHO_L, P_L, RHO_R, P_R = 1.0, 1.0, 0.125, 0.1


def sod_lattice(n):
    """The fluid lattices of our ``sod2d`` scene (buffers excluded): equal mass, spacing ratio √8."""
    from taichi_srsph import lattice

    len_l, len_r = X0 - X_MIN, X_MAX - X0
    n_left = n * RHO_L * len_l / (RHO_L * len_l + RHO_R * len_r)
    dx_l = lattice.spacing_for_count(len_l * LY, int(round(n_left)))
    dx_r = dx_l * math.sqrt(RHO_L / RHO_R)
    left, dxl, dyl = lattice.triangular_box(X_MIN, X0, 0.0, LY, dx_l, periodic_y=True)
    right, dxr, dyr = lattice.triangular_box(X0, X_MAX, 0.0, LY, dx_r, periodic_y=True)
    return left, right, dxl, dyl, dxr, dyr


# ---- child: PySPH ------------------------------------------------------------------------------
def child_pysph(n, threads, steps, repeat, warmup):
    import numpy as np
    from pysph.base.nnps import DomainManager
    from pysph.base.utils import get_particle_array as gpa
    from pysph.solver.application import Application
    from pysph.sph.scheme import GSPHScheme

    left, right, dxl, dyl, dxr, dyr = sod_lattice(n)
    dt = 0.3 * dxl / math.sqrt(GAMMA * P_L / RHO_L)
    scheme_kw = dict(fluids=["fluid"], solids=[], dim=2, gamma=GAMMA, kernel_factor=1.5, g1=0.0, g2=0.0,
                     rsolver=2, interpolation=1, monotonicity=1, interface_zero=True, hybrid=False,
                     niter=40, tol=1e-6, has_ghosts=True)

    class Sod2D(Application):
        def create_particles(self):
            pts = np.concatenate([left, right])
            is_l = np.arange(len(pts)) < len(left)
            rho = np.where(is_l, RHO_L, RHO_R)
            p = np.where(is_l, P_L, P_R)
            m = rho * np.where(is_l, dxl * dyl, dxr * dyr)
            h = 1.5 * np.sqrt(m / rho)
            z = np.zeros(len(pts))
            pa = gpa(name="fluid", x=pts[:, 0], y=pts[:, 1], m=m, rho=rho, h=h, u=z, v=z.copy(), p=p,
                     e=p / ((GAMMA - 1.0) * rho), h0=h.copy())
            self.scheme.setup_properties([pa])
            return [pa]

        def create_domain(self):
            return DomainManager(xmin=X_MIN, xmax=X_MAX, ymin=0.0, ymax=LY, mirror_in_x=True, periodic_in_y=True)

        def create_scheme(self):
            return GSPHScheme(**scheme_kw)

        def configure_scheme(self):
            self.scheme.configure_solver(dt=dt, tf=1e9, adaptive_timestep=False, pfreq=10 ** 9)

    out_dir = tempfile.mkdtemp(prefix="bench_pysph_")
    app = Sod2D(fname="sod2d_bench", output_dir=out_dir)
    argv = ["--disable-output", "-q"] + (["--openmp"] if threads > 1 else [])
    t0 = time.perf_counter()
    app.setup(argv)
    setup_s = time.perf_counter() - t0
    solver, integ = app.solver, app.solver.integrator
    pa = app.particles[0]
    n_real = pa.get_number_of_particles(real=True)
    t0 = time.perf_counter()
    integ.initial_acceleration(solver.t, solver.dt)
    for _ in range(warmup):
        integ.step(solver.t, solver.dt)
        solver.t += solver.dt
    warm_s = time.perf_counter() - t0
    walls, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(steps):
            integ.step(solver.t, solver.dt)
            solver.t += solver.dt
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    # neighbours per particle (ordered, self included) at the last NNPS update, on a sample
    from cyarray.carray import UIntArray
    nbrs = UIntArray()
    sample = np.linspace(0, n_real - 1, min(n_real, 400)).astype(int)
    counts = []
    for i in sample:
        app.nnps.get_nearest_particles(0, 0, int(i), nbrs)
        counts.append(nbrs.length)
    from compyle.config import get_config
    import pysph
    med = statistics.median(walls)
    finite = bool(np.all(np.isfinite(pa.rho[:n_real])) and np.all(pa.p[:n_real] > 0))
    return {"code": "pysph", "scheme": "GSPHScheme", "scheme_args": scheme_kw, "kernel": "Gaussian (radius 3h)",
            "integrator": "EulerIntegrator + GSPHStep", "dt": dt, "particles": n_real,
            "ghosts": pa.get_number_of_particles() - n_real, "threads": threads,
            "use_openmp": bool(get_config().use_openmp), "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
            "steps": steps, "repeat": repeat, "warmup_steps": warmup, "wall_seconds": walls, "cpu_seconds": cpus,
            "setup_seconds": setup_s, "warmup_seconds": warm_s,
            "particle_steps_per_second": n_real * steps / med, "ns_per_particle_step": 1e9 * med / (n_real * steps),
            "cpu_particle_steps_per_second": n_real * steps / statistics.median(cpus),
            "neighbours_per_particle": float(np.mean(counts)), "state_finite": finite,
            "pysph_version": pysph.__version__}


# ---- child: ours -------------------------------------------------------------------------------
def child_ours(n, precision, solver, threads, steps, repeat, warmup):
    import bench  # tools/bench.py: this script's directory is first on sys.path
    import taichi as ti
    from taichi.lang import impl

    t0 = time.perf_counter()
    row = bench.bench_case(f"sod2d:{n}", precision, "cpu", steps, repeat, warmup=warmup,
                           extra={"riemann": solver})
    row["cpu_particle_steps_per_second"] = row["particles"] * steps / statistics.median(row["cpu_seconds"])
    row.update({"code": "taichi_srsph", "riemann": solver, "threads": threads,
                "cpu_max_num_threads": int(impl.current_cfg().cpu_max_num_threads),
                "taichi_version": ".".join(map(str, ti.__version__)), "child_seconds": time.perf_counter() - t0})
    return row


# ---- parent ------------------------------------------------------------------------------------
def run_child(args: list, env: dict, timeout: float) -> dict:
    """One configuration in a child process (this script with ``--child``); ``env``: its thread
    settings.  A successful row gets the child's wall time and the requested particle count."""
    t0 = time.perf_counter()
    row = run_function_child(__file__, args, timeout, env=env, args=args)
    if "error" not in row:
        row["process_seconds"] = time.perf_counter() - t0
        row["requested_particles"] = args[1]
    return row


def versions() -> dict:
    def ver(mod):
        try:
            m = __import__(mod)
            v = getattr(m, "__version__", "?")
            return ".".join(map(str, v)) if isinstance(v, (list, tuple)) else str(v)
        except Exception as exc:  # noqa: BLE001 - a missing package is recorded, not fatal
            return f"unavailable ({type(exc).__name__})"
    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[:1]
    head = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.split("\n")
    return {"python": platform.python_version(), "pysph": ver("pysph"), "compyle": ver("compyle"),
            "cython": ver("Cython"), "taichi": ver("taichi"), "numpy": ver("numpy"),
            "gcc": gcc[0] if gcc else "?", "git_head": head,
            "modified_tracked_files": [ln[3:] for ln in dirty if ln.strip()]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="20000,100000")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--solvers", default="auto", help="comma list of our Riemann solvers, or auto (all registered)")
    ap.add_argument("--precisions", default="f64", help="our precisions (PySPH is always double)")
    ap.add_argument("--steps", default="5,2", help="timed steps per repeat, one per size (last one repeats)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--warmup", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=1800.0)
    ap.add_argument("--skip-pysph", action="store_true")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs/results/bench_pysph.json"))
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.child:
        spec = child_args(args.child)
        fn = child_pysph if spec[0] == "pysph" else child_ours
        emit(fn(*spec[1:]))
        return

    from taichi_srsph import riemann
    from taichi_srsph.config import NUMERICS
    solvers = list(riemann.SOLVERS) if args.solvers == "auto" else args.solvers.split(",")
    default = NUMERICS["riemann"].default
    if default in solvers:  # default numerics first
        solvers.remove(default)
        solvers.insert(0, default)
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    steps_list = [int(s) for s in args.steps.split(",")]
    threads_list = [int(t) for t in args.threads.split(",")]
    precisions = args.precisions.split(",")
    rows = []

    def record(row):
        rows.append(row)
        if "error" in row:
            print(f"  ERROR {row['args']}: {row['error']}", flush=True)
            return
        label = "pysph GSPH" if row["code"] == "pysph" else f"ours {row['riemann']} {row['precision']}"
        print(f"  {label:26s} N={row['particles']:7d} threads={row['threads']}  "
              f"{row['particle_steps_per_second']:10.4g} particle-steps/s  (walls "
              f"{', '.join(f'{w:.2f}' for w in row['wall_seconds'])} s)", flush=True)

    for k, n in enumerate(sizes):
        steps = steps_list[min(k, len(steps_list) - 1)]
        print(f"N = {n}: {steps} timed steps x {args.repeat}", flush=True)
        # interleave the two codes so that load from other processes hits both alike
        for threads in threads_list:
            if not args.skip_pysph:
                record(run_child(["pysph", n, threads, steps, args.repeat, args.warmup],
                                 {"OMP_NUM_THREADS": str(threads)}, args.timeout))
            for prec in precisions:
                for solver in solvers:
                    record(run_child(["ours", n, prec, solver, threads, steps, args.repeat, args.warmup + 1],
                                     {"TI_CPU_MAX_NUM_THREADS": str(threads), "OMP_NUM_THREADS": str(threads)},
                                     args.timeout))

    # ratios: ours / PySPH at the same size and thread count, and best against best
    ok = [r for r in rows if "error" not in r]
    ratios = []
    for n in sizes:
        py = {r["threads"]: r for r in ok if r["code"] == "pysph" and r["requested_particles"] == n}
        ours = [r for r in ok if r["code"] == "taichi_srsph" and r["requested_particles"] == n]
        if not py:
            continue
        best_py = max(py.values(), key=lambda r: r["particle_steps_per_second"])
        for r in ours:
            entry = {"particles": r["particles"], "riemann": r["riemann"], "precision": r["precision"],
                     "threads": r["threads"], "ours_particle_steps_per_second": r["particle_steps_per_second"]}
            if r["threads"] in py:
                same = py[r["threads"]]
                entry["pysph_same_threads_particle_steps_per_second"] = same["particle_steps_per_second"]
                entry["ratio_same_threads"] = r["particle_steps_per_second"] / same["particle_steps_per_second"]
                if "cpu_particle_steps_per_second" in r and "cpu_particle_steps_per_second" in same:
                    # per CPU-second of the process (all its threads): robust to load from other
                    # processes; meaningful as a work ratio at 1 thread
                    entry["ratio_same_threads_cpu_time"] = (r["cpu_particle_steps_per_second"]
                                                            / same["cpu_particle_steps_per_second"])
            entry["pysph_best_threads"] = best_py["threads"]
            entry["ratio_vs_pysph_best"] = r["particle_steps_per_second"] / best_py["particle_steps_per_second"]
            ratios.append(entry)

    print("\nparticles  code / solver        prec thr  particle-steps/s  per CPU-second   ours/PySPH same threads"
          " (wall, CPU)  ours/PySPH best")
    for r in ok:
        if r["code"] == "pysph":
            print(f"{r['particles']:9d}  {'PySPH GSPH exact':19s}  f64  {r['threads']:3d}  "
                  f"{r['particle_steps_per_second']:16.4g}  {r.get('cpu_particle_steps_per_second', float('nan')):14.4g}")
    for e in ratios:
        r = next(x for x in ok if x["code"] == "taichi_srsph" and x["particles"] == e["particles"]
                 and x["riemann"] == e["riemann"] and x["precision"] == e["precision"]
                 and x["threads"] == e["threads"])
        same = e.get("ratio_same_threads", float("nan"))
        same_cpu = e.get("ratio_same_threads_cpu_time", float("nan"))
        print(f"{e['particles']:9d}  {'ours ' + e['riemann']:19s}  {e['precision']}  {e['threads']:3d}  "
              f"{e['ours_particle_steps_per_second']:16.4g}  {r.get('cpu_particle_steps_per_second', float('nan')):14.4g}"
              f"   {same:12.2f} {same_cpu:10.2f}   {e['ratio_vs_pysph_best']:14.2f}")

    problem = {"domain": [[X_MIN, X_MAX], [0.0, LY]], "x0": X0, "gamma_ad": GAMMA,
               "ours": "scene sod2d (relativistic Sod: n 1|0.125, P 1|0.1, periodic in y, 12 frozen buffer "
                       "columns each end), default numerics except riemann",
               "pysph": "Newtonian Sod: rho 1|0.125, p 1|0.1 on the same fluid lattices; DomainManager periodic "
                        "in y, mirror in x; fixed dt = 0.3 dx_l / c_l",
               "particle_count": "real fluid particles only (ghosts, images and frozen buffers excluded)"}
    meta = {"machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
            "date": time.strftime("%Y-%m-%d %H:%M"), "versions": versions(),
            "note": "2 CPU cores shared with other processes; medians of repeats within each child process"}
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"meta": meta, "problem": problem, "rows": rows, "ratios": ratios}, fh, indent=1)
    print(f"saved {args.out}")


if __name__ == "__main__":
    main()
