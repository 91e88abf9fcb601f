"""Output handlers of a run: what :meth:`Simulation.run` calls around its steps.

A handler has up to four hooks, all optional (:class:`Handler` gives no-op defaults):

* ``next_time(t)`` — the next simulated time after ``t`` at which it wants the state, or None;
  the run shortens the step that would pass it, so outputs land exactly on their times;
* ``before_step(sim)`` / ``after_step(sim)`` — around each step (timing);
* ``due(sim)`` — after every step, once the clock has landed: write what is due now.

``due`` hooks run in the order the handlers are given; the runner gives
[clock, time series and movie, snapshots, progress], the order in which a run has always
written its outputs (several of them recompute the primitives at the current positions first).
"""
from __future__ import annotations

import json
import sys
import time as _time

import numpy as np

from . import io
from .boundaries import Periodic
from .state import FLUID


class Handler:
    def next_time(self, t: float):
        return None

    def before_step(self, sim):
        pass

    def after_step(self, sim):
        pass

    def due(self, sim):
        pass


class Schedule:
    """Output times in increasing order; those within 10⁻⁹ t_end of the clock are due."""

    def __init__(self, times, t_end: float):
        self.times, self.eps = list(times), 1e-9 * t_end

    def next_time(self, t: float):
        later = [x for x in self.times if x > t * (1 + 1e-12) + 1e-300]
        return later[0] if later else None

    def pop_due(self, t: float) -> int:
        n = 0
        while self.times and self.times[0] <= t + self.eps:
            self.times.pop(0)
            n += 1
        return n

    def drop_until(self, t: float):
        self.times = [x for x in self.times if x > t + self.eps]


class StepClock(Handler):
    """Wall and CPU seconds spent in steps; the first step (which compiles the kernels) apart."""

    def __init__(self, steps0: int):
        self.steps0 = steps0
        self.wall = self.cpu = self.first_wall = self.first_cpu = 0.0
        self._t = self._c = 0.0

    def before_step(self, sim):
        self._t, self._c = _time.perf_counter(), _time.process_time()

    def after_step(self, sim):
        self.wall += _time.perf_counter() - self._t
        self.cpu += _time.process_time() - self._c
        if sim.step_count == self.steps0 + 1:
            self.first_wall, self.first_cpu = self.wall, self.cpu

    def summary(self, sim) -> dict:
        n = sim.step_count - self.steps0
        return {"step_seconds": self.wall, "first_step_seconds": self.first_wall,
                # time per step after the first (which compiles the kernels): the speed a long run sees
                "steady_step_seconds": (self.wall - self.first_wall) / (n - 1) if n > 1 else None,
                # the same in CPU seconds of this process (all threads): steadier on a shared machine
                "steady_step_cpu_seconds": (self.cpu - self.first_cpu) / (n - 1) if n > 1 else None}


class Progress(Handler):
    """A tqdm bar on stderr (t/t_end, steps/s, particle-steps/s, max γ), and the largest γ seen,
    sampled every ``every`` steps by a device reduction (no host copy of the field)."""

    def __init__(self, t_end: float, particles: int, quiet: bool, every: int = 20):
        self.t_end, self.particles, self.every = t_end, particles, every
        self.max_lorentz = 1.0
        self.bar = None
        if not quiet:
            from tqdm import tqdm

            self.bar = tqdm(total=t_end, file=sys.stderr, unit="t", dynamic_ncols=True,
                            bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} [{elapsed}<{remaining}{postfix}]")
        self.t0 = _time.perf_counter()

    def due(self, sim):
        if sim.step_count % self.every:
            return
        now = sim.hydro.lorentz_max(sim.state.n_real)
        self.max_lorentz = max(self.max_lorentz, now)
        if self.bar is None:
            return
        dt_wall = max(_time.perf_counter() - self.t0, 1e-9)
        self.bar.n = min(sim.time, self.t_end)
        self.bar.set_postfix_str(f"{sim.step_count / dt_wall:.1f} steps/s, "
                                 f"{sim.step_count * self.particles / dt_wall:.3g} particle-steps/s, "
                                 f"max γ {now:.4g}", refresh=False)
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.close()


def snapshot_particles(sim, gamma_ad: float) -> dict:
    """The fluid particles' state that :func:`taichi_srsph.io.write_snapshot` turns into datasets
    (one array per name of ``io.SOURCES``), sorted by id."""
    a = sim.state.to_numpy()
    sel = a["kind"] == FLUID
    a["u"] = (a["H"] - 1.0) / gamma_ad  # specific internal energy ε, H = 1 + Γε (ideal gas)
    return {k: a[k][sel] for k in io.SOURCES}


def periodic_axes(sim) -> tuple:
    """Per axis: does a periodic boundary wrap it (the snapshot's Header/PeriodicBoundariesOn)."""
    return tuple(any(isinstance(b, Periodic) and ax in b.axes for b in sim.boundaries) for ax in range(sim.dim))


def flat_parameters(plan) -> dict:
    return {**{k: v for k, v in plan.params.items()}, **plan.numerics.as_dict()}


class TimeSeries(Handler):
    """The scene's time series (one ``scene.sample`` row per movie frame time) and, when a movie
    is written, its frames (2D: splatted on the device; 3D: a slice and a projection side by
    side; 1D: profile panels against the exact solution)."""

    def __init__(self, plan, sim, t_end: float):
        self.plan, self.sim, self.t_end = plan, sim, t_end
        frames = plan.params["frames"]
        # frames are also the cadence of the scene's time series (diagnostics), movie or not
        self.schedule = Schedule([t_end * k / (frames - 1) for k in range(frames)], t_end)
        self.series = []
        self.movie = None
        self.movie_name = "movie.mp4"
        self.render_seconds = 0.0
        self._frames2d = self._renderer = self._field = None

    def next_time(self, t):
        return self.schedule.next_time(t)

    def open(self, out):
        if self.plan.movie and out is not None:
            from .render import MovieWriter

            self.movie = MovieWriter(out / self.movie_name, fps=self.plan.params["fps"])
            self.movie.__enter__()

    def due(self, sim):
        for _ in range(self.schedule.pop_due(sim.time)):
            self.sample()
            if self.movie is not None:
                self._frame(sim.time)

    def sample(self):
        """Append one row of the scene's time series (if it has one)."""
        if self.plan.scene.sample is None:
            return
        self.sim.finish_primitives()
        a = self.sim.state.to_numpy()
        fluid = {k: v[a["kind"] == FLUID] for k, v in a.items()}
        self.series.append(self.plan.scene.sample(self.sim, self.plan.params, fluid))

    def _frame(self, t):
        t0 = _time.perf_counter()
        from . import render

        plan, sim = self.plan, self.sim
        if plan.scene.sample is None:  # else sample() has just refreshed the primitives
            sim.finish_primitives()
        w, h = plan.params["movie_width"], plan.params["movie_height"]
        if sim.dim >= 2:
            if self._renderer is None:
                spec = render.frame_spec(plan.scene.movie, plan.params["movie_field"])
                self._frames2d = render.SimulationFrames(sim, sim.box, w, h, slice_z=plan.params.get("slice_z", 0.0))
                self._renderer, self._field = self._frames2d.renderer(spec), spec["field"]
            img = self._frames2d.frame(self._renderer, self._field, t)
        else:
            x, fields = render.profile_fields(sim)
            ex = plan.scene.exact(plan.params, np.sort(x), t) if plan.scene.exact and t > 0 else None
            if ex is not None:
                ex = {"x": np.sort(x), **{k: ex[k] for k in fields if k in ex}}
            img = render.profile_frame(x, fields, ex, t, (w, h))
        self.movie.write(img)
        self.render_seconds += _time.perf_counter() - t0

    def close(self):
        if self.movie is not None:
            self.movie.__exit__(None, None, None)
            self.movie = None


class Snapshots(Handler):
    """HDF5 snapshots at ``snapshots`` equal intervals of t_end (plus the initial one), each
    with the restart state, the run's parameters and its time series so far."""

    def __init__(self, plan, sim, t_end: float, series: TimeSeries, out):
        self.plan, self.sim, self.out, self.series = plan, sim, out, series
        n = plan.params["snapshots"]
        self.schedule = Schedule([t_end * k / n for k in range(1, n + 1)] if n > 0 else [], t_end)
        self.n_snap = 0
        self.last = None
        self.totals0 = None

    def next_time(self, t):
        return self.schedule.next_time(t)

    def due(self, sim):
        if self.out is None:
            self.schedule.pop_due(sim.time)
            return
        for _ in range(self.schedule.pop_due(sim.time)):
            self.write()

    def write(self, extra_header=None):
        sim, plan = self.sim, self.plan
        sim.finish_primitives()  # primitives at the current positions (does not alter the run)
        path = self.out / io.snapshot_name(self.n_snap)
        ck = sim.checkpoint()
        ck["attrs"].update(run_parameters=json.dumps(io.to_jsonable(flat_parameters(plan))),
                           series=json.dumps(io.to_jsonable(self.series.series)),
                           totals_initial=json.dumps(self.totals0))
        io.write_snapshot(path, time=sim.time, step=sim.step_count, dimension=sim.dim, box=sim.box,
                          periodic=periodic_axes(sim), scene=plan.scene.name, parameters=flat_parameters(plan),
                          particles=snapshot_particles(sim, sim.gamma_ad), extra_header=extra_header, restart=ck)
        self.n_snap += 1
        self.last = path


def resume(ck: dict, index: int, series: TimeSeries, snapshots: Snapshots, out):
    """Continue the output schedule of a run restarted from snapshot number ``index``."""
    t = float(ck["attrs"]["time"])
    snapshots.schedule.drop_until(t)
    series.schedule.drop_until(t)
    series.series = json.loads(ck["attrs"]["series"])
    snapshots.n_snap = index + 1
    if out is not None and (out / io.snapshot_name(index)).exists():
        series.movie_name = f"movie_from_{index:04d}.mp4"  # keep the first part's movie


def profiles(plan, sim, out):
    """``profiles.png`` of a 1D run: the particles against the exact solution."""
    if out is None or sim.dim != 1:
        return
    from . import render

    x, fields = render.profile_fields(sim)
    xs = np.linspace(x.min(), x.max(), 4000)
    ex = None
    if plan.scene.exact:
        e = plan.scene.exact(plan.params, xs, sim.time)
        ex = {"x": xs, **{k: e[k] for k in fields if k in e}}
    render.save_profiles(out / "profiles.png", x, fields, ex, sim.time, f"{plan.scene.name}  t = {sim.time:.4g}")
