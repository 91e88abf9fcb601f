"""Run a scene to its end: outputs (snapshots, summary.json, movie, profiles) and progress.

:func:`prepare` validates everything (scene name, parameters, numerics, combinations) before any
file is written or any kernel compiled; :func:`run_scene` then initialises the backend, runs, and
writes the outputs of design.md §2 into ``out`` (default ``runs/NAME``).
"""
from __future__ import annotations

import dataclasses
import json
import sys
import time as _time
from pathlib import Path

import numpy as np

from . import __version__, backend, io
from .boundaries import Periodic
from .config import ConfigError, numerics_from, split_overrides
from .scene import get as get_scene
from .simulation import PhysicsError, Simulation
from .state import FLUID


@dataclasses.dataclass
class Plan:
    scene: object
    params: dict
    numerics: object
    out: Path | None
    movie: bool
    quiet: bool
    restart: dict | None = None  # io.read_restart() of the snapshot a run continues from
    restart_index: int = -1
    scene_box: tuple | None = None  # the built scene's box, one (lo, hi) per axis
    periodic: tuple | None = None  # per axis: does a Periodic boundary wrap it


#: parameters a restarted run may change (everything else is fixed by the snapshot)
# A stop request (the CLI's SIGINT/SIGTERM handler sets it): the run ends between two steps, never
# inside a step or a snapshot write, and finishes its outputs with status "interrupted"
_STOP = {"requested": False}


def request_stop() -> bool:
    """Ask the running :func:`execute` to stop after its current step; returns whether a stop had
    already been requested (a second Ctrl-C then aborts at once)."""
    already = _STOP["requested"]
    _STOP["requested"] = True
    return already


RESTART_MUTABLE = ("t_end", "max_steps", "max_wall", "arch", "movie_field", "fps", "movie_width",
                   "movie_height")


@dataclasses.dataclass
class Result:
    summary: dict
    state: dict  # final fluid-particle arrays, sorted by particle id
    out: Path | None


def prepare(name: str, overrides: dict | None = None, out=None, movie: bool = True,
            quiet: bool = True, restart=None) -> Plan:
    """Validate a run; raises ConfigError with a one-line message on any bad input.

    ``restart``: path of a snapshot to continue from; the run then takes every parameter from
    the snapshot, and ``overrides`` may only change those in :data:`RESTART_MUTABLE`."""
    scene = get_scene(name)
    ck, index = None, -1
    overrides = dict(overrides or {})
    if restart is not None:
        ck, index, overrides = _restart_overrides(scene, Path(restart), overrides)
    scene_over, num_over = split_overrides(overrides, scene.all_params())
    params = scene.resolve(scene_over)
    numerics = numerics_from({**scene.numerics, **num_over})
    if numerics.dt_frame == "comoving" and scene.dim != 1:
        raise ConfigError(f"dt_frame=comoving is derived for 1D flows; scene {name} is {scene.dim}D")
    if scene.t_end(params) is None:
        raise ConfigError(f"scene {name} needs t_end")
    if ck is not None and float(scene.t_end(params)) <= float(ck["attrs"]["time"]):
        raise ConfigError(f"t_end={scene.t_end(params):.6g} is not after the snapshot time "
                          f"{ck['attrs']['time']:.6g}; pass a later --t-end to continue")
    return Plan(scene, params, numerics, Path(out) if out is not None else None, movie, quiet, ck, index)


def _restart_overrides(scene, path: Path, overrides: dict):
    """Read the restart state and merge the user's overrides into the snapshot's parameters."""
    try:
        ck = io.read_restart(path)
    except io.SnapshotError as err:
        raise ConfigError(str(err)) from None
    m = io.SNAPSHOT_PATTERN.match(path.name)
    if m is None:
        raise ConfigError(f"--restart expects a file named snapshot_NNNN.h5, got {path.name}")
    if ck["header"].get("Scene") != scene.name:
        raise ConfigError(f"{path} is a snapshot of scene {ck['header'].get('Scene')!r}, not {scene.name!r}")
    saved = json.loads(ck["attrs"]["run_parameters"])
    from .config import NUMERICS

    table = {**scene.all_params(), **NUMERICS}
    merged = {k: v for k, v in saved.items() if k in table and v != table[k].default}
    for key, value in overrides.items():
        if key not in table:
            continue  # split_overrides names the unknown key
        if key in RESTART_MUTABLE:
            merged[key] = value
            continue
        if table[key].check(key, value) != saved.get(key, table[key].default):
            raise ConfigError(f"{key} cannot change on restart (the snapshot has {key}={saved.get(key)!r}); "
                              f"allowed: {', '.join(RESTART_MUTABLE)}")
    return ck, int(m.group(1)), merged


class _Progress:
    """A tqdm bar on stderr: t/t_end, steps/s, particle-steps/s, max γ."""

    def __init__(self, t_end: float, particles: int, quiet: bool):
        self.quiet, self.t_end, self.particles = quiet, t_end, particles
        self.bar = None
        if not quiet:
            from tqdm import tqdm

            self.bar = tqdm(total=t_end, file=sys.stderr, unit="t", dynamic_ncols=True,
                            bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} [{elapsed}<{remaining}{postfix}]")
        self.t0 = _time.perf_counter()

    def update(self, t: float, steps: int, max_lorentz: float):
        if self.bar is None:
            return
        dt_wall = max(_time.perf_counter() - self.t0, 1e-9)
        self.bar.n = min(t, self.t_end)
        self.bar.set_postfix_str(f"{steps / dt_wall:.1f} steps/s, {steps * self.particles / dt_wall:.3g} "
                                 f"particle-steps/s, max γ {max_lorentz:.4g}", refresh=False)
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _snapshot_particles(sim, gamma_ad: float, fluid: bool) -> dict:
    """The particle state io.write_snapshot turns into datasets (io.SOURCES), fluid or frozen."""
    a = sim.state.to_numpy()
    sel = (a["kind"] == FLUID) if fluid else (a["kind"] != FLUID)
    a["u"] = (a["H"] - 1.0) / gamma_ad  # specific internal energy ε, H = 1 + Γε (ideal gas)
    return {k: a[k][sel] for k in io.SOURCES}


def _periodic_axes(setup) -> tuple:
    return tuple(any(isinstance(b, Periodic) and ax in b.axes for b in setup.boundaries)
                 for ax in range(setup.dim))


def _flat_parameters(plan) -> dict:
    return {**{k: v for k, v in plan.params.items()}, **plan.numerics.as_dict()}


class _Outputs:
    """Snapshots, movie frames and profiles of one run."""

    def __init__(self, plan, sim, t_end):
        self.plan, self.sim, self.t_end = plan, sim, t_end
        self.out = plan.out
        p = plan.params
        self.snap_times = [t_end * k / p["snapshots"] for k in range(1, p["snapshots"] + 1)] \
            if p["snapshots"] > 0 else []
        # frames are also the cadence of the scene's time series (diagnostics), movie or not
        self.frame_times = [t_end * k / (p["frames"] - 1) for k in range(p["frames"])]
        self.series = []
        self.renderer = self.frames2d = self.field2d = None
        self.n_snap = 0
        self.movie = None
        self.render_seconds = 0.0
        self.last_snapshot = None
        self.totals0 = None
        self.movie_name = "movie.mp4"

    def resume(self, ck: dict, index: int):
        """Continue the output schedule of a restarted run after snapshot number ``index``."""
        t = float(ck["attrs"]["time"])
        eps = 1e-9 * self.t_end
        self.snap_times = [x for x in self.snap_times if x > t + eps]
        self.frame_times = [x for x in self.frame_times if x > t + eps]
        self.series = json.loads(ck["attrs"]["series"])
        self.n_snap = index + 1
        if self.out is not None and (self.out / io.snapshot_name(index)).exists():
            self.movie_name = f"movie_from_{index:04d}.mp4"  # keep the first part's movie

    def open(self):
        if self.out is None:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        if self.plan.movie:
            from .render import MovieWriter

            self.movie = MovieWriter(self.out / self.movie_name, fps=self.plan.params["fps"])
            self.movie.__enter__()

    def next_time(self, t):
        cands = [x for x in self.snap_times + self.frame_times if x > t * (1 + 1e-12) + 1e-300]
        return min(cands) if cands else None

    def due(self, t):
        """Write what is due at time t (snapshots and frames)."""
        eps = 1e-9 * self.t_end
        if self.out is None:
            while self.frame_times and self.frame_times[0] <= t + eps:
                self.frame_times.pop(0)
                self.sample()
            return
        while self.frame_times and self.frame_times[0] <= t + eps:
            self.frame_times.pop(0)
            self.frame(t)
        while self.snap_times and self.snap_times[0] <= t + eps:
            self.snap_times.pop(0)
            self.snapshot()

    def snapshot(self, extra_header=None):
        sim, plan = self.sim, self.plan
        sim.finish_primitives()  # primitives at the current positions (does not alter the run)
        path = self.out / io.snapshot_name(self.n_snap)
        ck = sim.checkpoint()
        ck["attrs"].update(run_parameters=json.dumps(io.to_jsonable(_flat_parameters(plan))),
                           series=json.dumps(io.to_jsonable(self.series)),
                           totals_initial=json.dumps(self.totals0))
        io.write_snapshot(path, time=sim.time, step=sim.step_count, dimension=sim.dim, box=plan.scene_box,
                          periodic=plan.periodic, scene=plan.scene.name, parameters=_flat_parameters(plan),
                          particles=_snapshot_particles(sim, sim.gamma_ad, True),
                          extra_header=extra_header, restart=ck)
        self.n_snap += 1
        self.last_snapshot = path

    def sample(self):
        """Append one row of the scene's time series (if it has one)."""
        if self.plan.scene.sample is None:
            return
        self.sim.finish_primitives()
        a = self.sim.state.to_numpy()
        fluid = {k: v[a["kind"] == FLUID] for k, v in a.items()}
        self.series.append(self.plan.scene.sample(self.sim, self.plan.params, fluid))

    def frame(self, t):
        self.sample()
        if self.movie is None:
            return
        t0 = _time.perf_counter()
        from . import render

        plan, sim = self.plan, self.sim
        if plan.scene.sample is None:  # else sample() has just refreshed the primitives
            sim.finish_primitives()
        w, h = plan.params["movie_width"], plan.params["movie_height"]
        if sim.dim == 2:
            img = self._frame2d(t, w, h)
        else:
            x, fields = render.profile_fields(sim)
            ex = plan.scene.exact(plan.params, np.sort(x), t) if plan.scene.exact and t > 0 else None
            if ex is not None:
                ex = {"x": np.sort(x), **{k: ex[k] for k in fields if k in ex}}
            img = render.profile_frame(x, fields, ex, t, (w, h))
        self.movie.write(img)
        self.render_seconds += _time.perf_counter() - t0

    def _frame2d(self, t, w, h):
        """Splat the particles on the device (render.SimulationFrames) and decorate the frame."""
        from . import render

        if self.renderer is None:
            spec = render.frame_spec(self.plan.scene.movie, self.plan.params["movie_field"])
            self.frames2d = render.SimulationFrames(self.sim, self.plan.scene_box, w, h)
            self.renderer, self.field2d = self.frames2d.renderer(spec), spec["field"]
        return self.frames2d.frame(self.renderer, self.field2d, t)

    def profiles(self):
        if self.out is None or self.sim.dim != 1:
            return
        from . import render

        plan, sim = self.plan, self.sim
        x, fields = render.profile_fields(sim)
        xs = np.linspace(x.min(), x.max(), 4000)
        ex = None
        if plan.scene.exact:
            e = plan.scene.exact(plan.params, xs, sim.time)
            ex = {"x": xs, **{k: e[k] for k in fields if k in e}}
        render.save_profiles(self.out / "profiles.png", x, fields, ex, sim.time,
                             f"{plan.scene.name}  t = {sim.time:.4g}")

    def close(self):
        if self.movie is not None:
            self.movie.__exit__(None, None, None)
            self.movie = None


def run_scene(name: str, overrides: dict | None = None, *, out=None, arch: str | None = None,
              precision: str | None = None, t_end: float | None = None, movie: bool = False,
              quiet: bool = True, **kw) -> Result:
    """Run scene ``name``.  ``overrides`` / ``**kw`` are ``--set`` keys (scene or numerics).

    With ``out=None`` nothing is written (library use); the CLI passes ``runs/NAME``."""
    overrides = {**(overrides or {}), **kw}
    if arch is not None:
        overrides["arch"] = arch
    if precision is not None:
        overrides["precision"] = precision
    if t_end is not None:
        overrides["t_end"] = t_end
    plan = prepare(name, overrides, out=out, movie=movie, quiet=quiet)
    return execute(plan)


#: the largest Lorentz factor an f32 run may start with (tools/extremes.py: primitive recovery
#: in f32 loses v to round-off beyond it: 1 − v ~ 1/(2γ²) falls below the f32 epsilon)
F32_MAX_LORENTZ = 100.0


def _refuse_unworkable(plan, setup, precision):
    """Refuse, before any step, a run the chosen precision cannot represent (ConfigError)."""
    v2 = np.sum(np.asarray(setup.vel, dtype=np.float64).reshape(len(setup.x), -1) ** 2, axis=1)
    if v2.size and np.max(v2) >= 1.0:
        raise ConfigError("the initial state has |v| >= 1")
    lorentz = float(1.0 / np.sqrt(1.0 - np.max(v2))) if v2.size else 1.0
    if precision == "f32" and lorentz > F32_MAX_LORENTZ:
        raise ConfigError(f"f32 cannot represent the initial Lorentz factor {lorentz:.4g} "
                          f"(limit {F32_MAX_LORENTZ:g}); use --precision f64")


def execute(plan: Plan) -> Result:
    scene, params, num = plan.scene, plan.params, plan.numerics
    info = backend.init(num.arch, num.precision)
    wall0 = _time.perf_counter()
    setup = scene.build(params)
    plan.scene_box, plan.periodic = setup.box, _periodic_axes(setup)
    gamma_ad = scene.gamma_ad(params)
    t_end = float(scene.t_end(params))
    _refuse_unworkable(plan, setup, info.precision)
    if not plan.quiet and backend.banner:
        print(backend.banner, file=sys.stderr)
    sim = Simulation(setup, num, gamma_ad)
    outputs = _Outputs(plan, sim, t_end)
    status, message, fault_snapshot = "completed", None, None
    totals0 = sim.totals()
    if plan.restart is not None:
        try:
            sim.restore(plan.restart)
        except ValueError as err:
            raise ConfigError(f"cannot restart from this snapshot: {err}") from None
        totals0 = json.loads(plan.restart["attrs"]["totals_initial"])
        outputs.resume(plan.restart, plan.restart_index)
    outputs.totals0 = totals0
    steps0 = sim.step_count
    first_step = first_cpu = step_cpu = 0.0
    max_lorentz = 1.0  # largest γ seen (every 20 steps and at the end)
    n_fluid = int(np.sum(np.asarray(setup.kind) == FLUID))
    progress = _Progress(t_end, n_fluid, plan.quiet)
    step_wall = 0.0
    try:
        outputs.open()
        if plan.out is not None and plan.restart is None:
            outputs.snapshot()
            outputs.due(0.0)
        max_steps, max_wall = params["max_steps"], params["max_wall"]
        while sim.time < t_end * (1 - 1e-12):
            if _STOP["requested"]:
                _STOP["requested"] = False  # honoured: a later run in this process starts clean
                raise KeyboardInterrupt
            if sim.step_count >= max_steps or (max_wall > 0 and _time.perf_counter() - wall0 > max_wall):
                status = "stopped"
                message = (f"stopped at t = {sim.time:.6g} < t_end = {t_end:.6g} after {sim.step_count} "
                           f"steps (max_steps={max_steps}, max_wall={max_wall})")
                break
            target = outputs.next_time(sim.time)
            target = t_end if target is None else min(target, t_end)
            ts, tc = _time.perf_counter(), _time.process_time()
            sim.step(dt_max=target - sim.time)
            step_wall += _time.perf_counter() - ts
            step_cpu += _time.process_time() - tc
            if sim.step_count == steps0 + 1:
                first_step, first_cpu = step_wall, step_cpu  # includes compiling the kernels
            if abs(sim.time - target) <= 1e-12 * t_end:
                sim.time = target  # land on output times exactly
            outputs.due(sim.time)
            if sim.step_count % 20 == 0:
                lorentz_now = sim.hydro.lorentz_max(sim.state.n_real)  # no host copy of the field
                max_lorentz = max(max_lorentz, lorentz_now)
                progress.update(sim.time, sim.step_count, lorentz_now)
        sim.finish_primitives()
    except PhysicsError as err:
        status, message = "failed", str(err)
        if sim.restore_last_good() and plan.out is not None:
            # the last verified state, one step before the fault, for inspection (and restart)
            try:
                outputs.snapshot(extra_header={"Status": "last good state before a fault"})
                fault_snapshot = str(outputs.last_snapshot)
            except PhysicsError:
                pass
    except KeyboardInterrupt:
        status, message = "interrupted", "interrupted by the user"
    finally:
        progress.close()
        outputs.close()
    wall = _time.perf_counter() - wall0
    a = sim.state.to_numpy()
    fluid = {k: v[a["kind"] == FLUID] for k, v in a.items()}
    totals1 = sim.totals()
    if len(fluid["lorentz"]):
        max_lorentz = max(max_lorentz, float(np.max(fluid["lorentz"])))
    from .diagnostics import drift

    e_drift, m_drift = drift(totals0, totals1)
    no_buffers = not any(np.asarray(setup.kind) != FLUID)
    energy_ok = no_buffers and all(b.conserves_energy for b in setup.boundaries)
    momentum_ok = no_buffers and all(b.conserves_momentum for b in setup.boundaries)
    diag = {}
    if scene.diagnostics is not None and status in ("completed", "stopped"):
        if scene.sample is not None:
            diag = scene.diagnostics(sim, params, fluid, outputs.series)
        else:
            diag = scene.diagnostics(sim, params, fluid)
    summary = {
        "scene": scene.name, "parameters": _flat_parameters(plan), "arch": info.arch,
        "precision": info.precision, "particles": n_fluid, "particles_total": int(sim.state.n_real),
        "steps": sim.step_count, "time": sim.time, "t_end": t_end, "wall_seconds": wall,
        "step_seconds": step_wall, "first_step_seconds": first_step,
        # time per step after the first (which compiles the kernels): the speed a long run sees
        "steady_step_seconds": ((step_wall - first_step) / (sim.step_count - steps0 - 1)
                                if sim.step_count - steps0 > 1 else None),
        # the same in CPU seconds of this process (all threads): steadier on a shared machine
        "steady_step_cpu_seconds": ((step_cpu - first_cpu) / (sim.step_count - steps0 - 1)
                                    if sim.step_count - steps0 > 1 else None),
        "particle_steps_per_second": n_fluid * (sim.step_count - steps0) / step_wall if step_wall > 0 else None,
        "energy_drift": e_drift if energy_ok else None,
        "momentum_drift": m_drift if momentum_ok else None,
        "energy_drift_with_boundaries": e_drift, "momentum_drift_with_boundaries": m_drift,
        "totals_initial": totals0, "totals_final": totals1,
        "status": status, "message": message, "render_seconds": outputs.render_seconds,
        "max_lorentz": max_lorentz,
        "code_version": __version__, "diagnostics": diag,
    }
    if fault_snapshot is not None:
        summary["last_good_snapshot"] = fault_snapshot
    if plan.restart is not None:
        summary["restarted_from"] = {"index": plan.restart_index, "time": plan.restart["attrs"]["time"],
                                     "step": plan.restart["attrs"]["step"]}
    if plan.out is not None:
        if status == "completed":
            if outputs.snap_times or outputs.last_snapshot is None:
                outputs.snapshot()
            outputs.profiles()
            if scene.report is not None:
                scene.report(plan.out, params, diag)
        elif status in ("interrupted", "stopped"):
            outputs.snapshot()
        io.write_summary(plan.out / "summary.json", summary)
    return Result(summary, fluid, plan.out)
