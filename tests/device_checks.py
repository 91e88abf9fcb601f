"""Work for tests/device/test_gpu.py, run in child processes:
``python tests/device_checks.py ARCH PRECISION OUT_DIR [CHECK,...]`` (all checks by default), with the
repository first on ``PYTHONPATH`` (tests/device/test_gpu.py starts it so).

The parent runs it once on the GPU arch and once on cpu, at the same time, in the same precision;
each initialises Taichi once (the kernels compile once per process) and writes its results under
its OUT_DIR (``results.json`` and ``.npz`` arrays); the parent compares the two.  Every input is
deterministic (fixed seeds, host-made states), so both processes start from the same numbers.
"""
import json
import sys
import time
from pathlib import Path

import numpy as np
import taichi as ti

from taichi_srsph import fmath

#: scenes run for STEPS steps on both sides (small counts: the compile dominates on lavapipe).
#: Sod's pressure ratio 10 lies exactly on the default C_cd threshold 10^C_cd, so whether its
#: interface pairs are reconstructed is decided by the last bit of the recovered pressures, on
#: any two machines; c_cd = 0.95 puts it clearly past the threshold, so the comparison measures
#: the devices' arithmetic and not that coin.
SCENES = {
    "sod": {"n_left": 200, "c_cd": 0.95},
    "sod2d": {"particles": 1500, "c_cd": 0.95},
    "khi2d": {"particles": 1500},
    "jet2d": {"particles": 2000},
}
#: which scenes each precision runs: every 2D scene compiles its own kernels (a minute on
#: lavapipe in f64), so the two periodic ones share the work: sod2d in f32, khi2d in f64
RUN = {"f32": ("sod", "sod2d", "jet2d"), "f64": ("khi2d", "jet2d")}  # each scene at least once
STEPS = 10
SOLVER_PAIRS = 4000


def pair_states(m: int = SOLVER_PAIRS, seed: int = 3):
    """Random pair states (n, P, vⁿ, vᵗ of left and right), strong and weak, vᵗ included."""
    rng = np.random.default_rng(seed)
    n = 10 ** rng.uniform(-2, 2, (2, m))
    p = 10 ** rng.uniform(-4, 4, (2, m))
    vn = rng.uniform(-0.95, 0.95, (2, m))
    vt = rng.uniform(0.0, 1.0, (2, m)) * np.sqrt(1.0 - vn ** 2) * 0.95
    vt[:, : m // 4] = 0.0
    weak = slice(m // 2, 3 * m // 4)
    n[1, weak] = n[0, weak] * (1 + rng.normal(0, 0.01, m // 4))
    p[1, weak] = p[0, weak] * (1 + rng.normal(0, 0.01, m // 4))
    vn[1, weak] = vn[0, weak] + rng.normal(0, 0.002, m // 4)
    vt[1, weak] = vt[0, weak]
    return n[0], p[0], vn[0], vt[0], n[1], p[1], vn[1], vt[1]


def conserved_states(m: int = 4000, seed: int = 5):
    """Random (S, e, N) from primitives with γ up to ~100 and P/n over 10⁻⁶ … 10³."""
    from taichi_srsph import con2prim

    rng = np.random.default_rng(seed)
    n = 10 ** rng.uniform(-2, 2, m)
    p = n * 10 ** rng.uniform(-6, 3, m)
    speed = 1.0 - 10 ** rng.uniform(-4, -0.3, m)
    d = rng.normal(size=(m, 2))
    v = (speed / np.linalg.norm(d, axis=1))[:, None] * d
    return con2prim.to_conserved_np(n, v, p, 5.0 / 3.0)


@ti.kernel
def apply_fmath(x: ti.types.ndarray(), y: ti.types.ndarray(), which: ti.template()):
    """y = the project's ``which`` (exp, log, tanh, expm1; else the cube root) of x, elementwise."""
    for i in range(x.shape[0]):
        if ti.static(which == "exp"):
            y[i] = fmath.exp(x[i])
        elif ti.static(which == "log"):
            y[i] = fmath.log(x[i])
        elif ti.static(which == "tanh"):
            y[i] = fmath.tanh(x[i])
        elif ti.static(which == "expm1"):
            y[i] = fmath.expm1(x[i])
        else:
            y[i] = fmath.root(x[i], 3)


def fmath_points(n: int = 1_000_000, seed: int = 9):
    """Arguments for the f64 special functions: the whole range each is used on, plus the
    extremes (results in the normal range: subnormal handling differs between devices)."""
    rng = np.random.default_rng(seed)
    return {
        "exp": np.concatenate([rng.uniform(-708.0, 709.7, n), rng.uniform(-1e-8, 1e-8, n // 10),
                               [0.0, -0.0, 1e-300, 709.78, -708.3]]),
        "log": np.concatenate([10 ** rng.uniform(-307.5, 308.2, n), 1 + rng.uniform(-1e-9, 1e-9, n // 10),
                               rng.uniform(0.5, 2.0, n // 10), [1.0, 2.2250738585072014e-308, 1.7e308]]),
        "tanh": np.concatenate([rng.uniform(-25.0, 25.0, n), rng.uniform(-1e-7, 1e-7, n // 10), [0.0, 30.0, -30.0]]),
        "expm1": np.concatenate([rng.uniform(-40.0, 40.0, n), rng.uniform(-1e-7, 1e-7, n // 10), [0.0]]),
        "cbrt": np.concatenate([10 ** rng.uniform(-300, 300, n), [1.0, 8.0, 27.0, 1e-300, 1e300]]),
    }


def build(scene_name: str, arch: str, precision: str):
    """(Simulation, plan, setup) of a scene with the test's parameters (frames=2: no output
    times).  The caller has initialised the backend."""
    from taichi_srsph import runner

    plan = runner.prepare(scene_name, {**SCENES[scene_name], "frames": 2, "snapshots": 0, "arch": arch,
                                       "precision": precision})
    return runner.build(plan), plan, plan.scene.build(plan.params)


def host_state(setup, h_scale: float = 1.05) -> dict:
    """A particle state made on the host from the scene's set-up, the same on every device:
    positions jittered by a fixed pattern (so that no pair sits on a lattice symmetry) and
    h = 1.05 × the set-up's guess.  The grid, ghost and pair lists depend only on x, h and kind,
    so two devices must build the same lists from it."""
    from taichi_srsph.state import CARRIED

    m = len(setup.x)
    x = np.asarray(setup.x, np.float64).reshape(m, -1)
    h = np.asarray(setup.h0, np.float64) * h_scale
    k = np.arange(m)
    jitter = 0.05 * h[:, None] * np.stack([np.sin(1.7 * k + d) for d in range(x.shape[1])], axis=1)
    vdim = setup.vdim
    out = {"x": x + jitter, "h": h, "kind": np.asarray(setup.kind), "pid": k, "nu": np.asarray(setup.nu),
           "vel": np.asarray(setup.vel).reshape(m, vdim), "p": np.asarray(setup.p)}
    for name, kind in CARRIED.items():
        if name not in out:
            out[name] = np.zeros((m, vdim)) if kind == "vel" else np.ones(m)
    return out


def lists(sim) -> dict:
    """Build the grid, the ghosts and the pair list of the state in ``sim`` (no step) and
    return them: cell order and starts, the ghosts' sources and images, the pair offsets and
    partners."""
    s, g, hy = sim.state, sim.grid, sim.hydro.pairs
    sim._bin()
    ncells = int(np.prod(g.shape))
    hy._count_pairs(s.n_total)
    total = hy.pair_scan.exclusive(hy.npair, hy.poff, s.n_total, total=True)
    out = {"order": g.order.to_numpy()[: s.n_total], "start": g.start.to_numpy()[: ncells + 1],
           "src": s.src.to_numpy()[s.n_real: s.n_total], "tr": s.tr.to_numpy()[s.n_real: s.n_total],
           "imask": s.imask.to_numpy()[: s.n_real], "npair": hy.npair.to_numpy()[: s.n_total],
           "poff": hy.poff.to_numpy()[: s.n_total + 1].astype(np.int64)}
    hy.forces(s.n_total, 1e-9)  # writes the partners
    out["pj"] = hy.pj.to_numpy()[:total]
    return out


def run_scene_steps(sim, steps: int = STEPS) -> dict:
    t0 = sim.totals()
    for _ in range(steps):
        sim.step()
    state = sim.state.to_numpy()
    return {"state": state, "totals0": t0, "totals1": sim.totals()}


def main(arch: str, precision: str, out: Path, only=None) -> int:
    from taichi_srsph import backend, con2prim, fmath, riemann

    out.mkdir(parents=True, exist_ok=True)
    info = backend.init(arch, precision)
    res = {"arch": info.arch, "precision": info.precision, "device": info.device, "seconds": {}}

    def timed(name, fn):
        if only and name not in only:
            return
        t = time.perf_counter()
        fn()
        res["seconds"][name] = time.perf_counter() - t

    def solvers():
        args = [a.astype(backend.np_real()) for a in pair_states()]
        arrays = {}
        for name in sorted(riemann.SOLVERS):
            arrays[f"{name}_p"], arrays[f"{name}_v"] = riemann.solve(*args, 5.0 / 3.0, solver=name)
        np.savez(out / "solvers.npz", **arrays)

    def primitives():
        S, e, N = conserved_states()
        r = con2prim.recover_all(S, e, N, 5.0 / 3.0)
        np.savez(out / "con2prim.npz", n=r.n, v=r.v, p=r.p, lorentz=r.lorentz)

    def special_functions():
        ulp = {}
        for name, x in fmath_points().items():
            y = np.zeros_like(x)
            apply_fmath(x, y, name)
            ref = {"exp": np.exp, "log": np.log, "tanh": np.tanh, "expm1": np.expm1, "cbrt": np.cbrt}[name](x)
            # in units of the relative spacing 2⁻⁵² (np.spacing itself flushes to zero for tiny
            # values once Taichi has set flush-to-zero on this thread)
            with np.errstate(all="ignore"):
                err = np.where(y == ref, 0.0, np.abs(y / ref - 1.0) / 2.0 ** -52)
            ulp[name] = float(np.max(np.where(np.isfinite(ref), err, np.where(y == ref, 0.0, np.inf))))
        res["fmath_max_ulp"] = ulp
        res["fmath_own"] = fmath.own()

    def scenes():
        from taichi_srsph import render

        res["scenes"] = list(RUN[precision])
        for name in RUN[precision]:
            sim, plan, setup = build(name, arch, precision)
            raw0 = sim.state.raw()
            sim.state.load(host_state(setup))
            np.savez(out / f"{name}_lists.npz", **lists(sim))
            sim.state.load(raw0)  # back to the scene's own initial state
            r = run_scene_steps(sim)
            np.savez(out / f"{name}_state.npz", **r["state"])
            res[f"{name}_totals"] = [r["totals0"], r["totals1"]]
            res[f"{name}_steps"] = sim.step_count
            if name == "jet2d":  # the movie renderer on the final state
                frames = render.SimulationFrames(sim, setup.box, 320, 180)
                spec = render.frame_spec(plan.scene.movie, "lorentz")
                sim.finish_primitives()
                rnd = frames.renderer({**spec, "vmin": 1.0, "vmax": 1.2})
                np.save(out / "frame.npy", frames.frame(rnd, "lorentz", sim.time))

    timed("solvers", solvers)
    timed("con2prim", primitives)
    if precision == "f64":
        timed("fmath", special_functions)
    timed("scenes", scenes)
    old = json.loads((out / "results.json").read_text()) if only and (out / "results.json").exists() else {}
    (out / "results.json").write_text(json.dumps({**old, **res, "seconds": {**old.get("seconds", {}), **res["seconds"]}},
                                                 indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2], Path(sys.argv[3]), sys.argv[4].split(",") if len(sys.argv) > 4 else None))
