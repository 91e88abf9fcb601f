"""Run a scene to its end: outputs (snapshots, summary.json, movie, profiles) and progress.

:func:`prepare` validates everything (scene name, parameters, numerics, combinations) before any
file is written or any kernel compiled; :func:`run_scene` then initialises the backend, runs, and
writes the outputs of docs/design.md §2 into ``out`` (default ``runs/NAME``).
"""
from __future__ import annotations

import dataclasses
import json
import sys
import time as _time
from pathlib import Path

import numpy as np

from . import __version__, backend, io, outputs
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


#: parameters a restarted run may change (everything else is fixed by the snapshot)
# A stop request (the CLI's SIGINT/SIGTERM handler sets it): the run ends between two steps, never
# inside a step or a snapshot write, and finishes its outputs with status "interrupted"
_STOP = {"requested": False}


def _stop_requested() -> bool:
    """Whether a stop was requested (and honour it: a later run in this process starts clean)."""
    if _STOP["requested"]:
        _STOP["requested"] = False
        return True
    return False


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


def _refuse_unworkable(setup, precision):
    """Refuse, before any step, a run the chosen precision cannot represent (ConfigError)."""
    v2 = np.sum(np.asarray(setup.vel, dtype=np.float64).reshape(len(setup.x), -1) ** 2, axis=1)
    if v2.size and np.max(v2) >= 1.0:
        raise ConfigError("the initial state has |v| >= 1")
    lorentz = float(1.0 / np.sqrt(1.0 - np.max(v2))) if v2.size else 1.0
    if precision == "f32" and lorentz > F32_MAX_LORENTZ:
        raise ConfigError(f"f32 cannot represent the initial Lorentz factor {lorentz:.4g} "
                          f"(limit {F32_MAX_LORENTZ:g}); use --precision f64")


def build(plan: Plan):
    """Initialise the backend, build the scene's particles and the Simulation (the one place a
    run is wired: the runner, the viewer, the tools and the tests use it).  Refuses a run the
    chosen precision cannot represent (ConfigError)."""
    num = plan.numerics
    info = backend.init(num.arch, num.precision)
    setup = plan.scene.build(plan.params)
    _refuse_unworkable(setup, info.precision)
    return Simulation(setup, num, plan.scene.gamma_ad(plan.params))


def execute(plan: Plan) -> Result:
    scene, params = plan.scene, plan.params
    info = backend.init(plan.numerics.arch, plan.numerics.precision, fresh=True)
    wall0 = _time.perf_counter()
    sim = build(plan)
    t_end = float(scene.t_end(params))
    if not plan.quiet and backend.banner:
        print(backend.banner, file=sys.stderr)
    series = outputs.TimeSeries(plan, sim, t_end)
    snaps = outputs.Snapshots(plan, sim, t_end, series, plan.out)
    status, message, fault_snapshot = "completed", None, None
    totals0 = sim.totals()
    if plan.restart is not None:
        try:
            sim.restore(plan.restart)
        except ValueError as err:
            raise ConfigError(f"cannot restart from this snapshot: {err}") from None
        totals0 = json.loads(plan.restart["attrs"]["totals_initial"])
        outputs.resume(plan.restart, plan.restart_index, series, snaps, plan.out)
    snaps.totals0 = totals0
    clock = outputs.StepClock(sim.step_count)
    progress = outputs.Progress(t_end, sim.n_fluid, plan.quiet)
    steps0 = sim.step_count
    try:
        if plan.out is not None:
            plan.out.mkdir(parents=True, exist_ok=True)
        series.open(plan.out)
        if plan.out is not None and plan.restart is None:
            snaps.write()
            series.due(sim)
            snaps.due(sim)
        max_steps, max_wall = params["max_steps"], params["max_wall"]
        status = sim.run(t_end, [clock, series, snaps, progress], max_steps=max_steps, max_wall=max_wall,
                         stop=_stop_requested, started=wall0)
        if status == "stopped":
            message = (f"stopped at t = {sim.time:.6g} < t_end = {t_end:.6g} after {sim.step_count} steps "
                       f"(max_steps={max_steps}, max_wall={max_wall})")
        sim.finish_primitives()
    except PhysicsError as err:
        status, message = "failed", str(err)
        if sim.restore_last_good() and plan.out is not None:
            # the last verified state, one step before the fault, for inspection (and restart)
            try:
                snaps.write(extra_header={"Status": "last good state before a fault"})
                fault_snapshot = str(snaps.last)
            except PhysicsError:
                pass
    except KeyboardInterrupt:
        status, message = "interrupted", "interrupted by the user"
    finally:
        progress.close()
        series.close()
    wall = _time.perf_counter() - wall0
    a = sim.state.to_numpy()
    fluid = {k: v[a["kind"] == FLUID] for k, v in a.items()}
    totals1 = sim.totals()
    max_lorentz = progress.max_lorentz
    if len(fluid["lorentz"]):
        max_lorentz = max(max_lorentz, float(np.max(fluid["lorentz"])))
    from .diagnostics import drift

    e_drift, m_drift = drift(totals0, totals1)
    energy_ok = not sim.has_buffers and all(b.conserves_energy for b in sim.boundaries)
    momentum_ok = not sim.has_buffers and all(b.conserves_momentum for b in sim.boundaries)
    diag = {}
    if scene.diagnostics is not None and status in ("completed", "stopped"):
        if scene.sample is not None:
            diag = scene.diagnostics(sim, params, fluid, series.series)
        else:
            diag = scene.diagnostics(sim, params, fluid)
    timing = clock.summary(sim)
    step_wall = timing["step_seconds"]
    summary = {
        "scene": scene.name, "parameters": outputs.flat_parameters(plan), "arch": info.arch,
        "device": info.device, "device_kind": info.device_kind, "precision": info.precision,
        "particles": sim.n_fluid, "particles_total": int(sim.state.n_real),
        "steps": sim.step_count, "time": sim.time, "t_end": t_end, "wall_seconds": wall,
        **timing,
        "particle_steps_per_second": (sim.n_fluid * (sim.step_count - steps0) / step_wall
                                      if step_wall > 0 else None),
        "energy_drift": e_drift if energy_ok else None,
        "momentum_drift": m_drift if momentum_ok else None,
        "energy_drift_with_boundaries": e_drift, "momentum_drift_with_boundaries": m_drift,
        "totals_initial": totals0, "totals_final": totals1,
        "status": status, "message": message, "render_seconds": series.render_seconds,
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
            if snaps.schedule.times or snaps.last is None:
                snaps.write()
            outputs.profiles(plan, sim, plan.out)
            if scene.report is not None:
                scene.report(plan.out, params, diag)
        elif status in ("interrupted", "stopped"):
            snaps.write()
        io.write_summary(plan.out / "summary.json", summary)
    return Result(summary, fluid, plan.out)
