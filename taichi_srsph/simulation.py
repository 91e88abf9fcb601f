"""Wiring of one SRGSPH run: state + grid + hydro passes + boundary hooks.

One step: grid binning and reordering → boundary ghosts → h from V*_p (previous h) → V_p, N →
primitive recovery → Δt → gradients → pair Riemann problems and forces → update (forward Euler
for S and e, positions by the ``drift`` rule) → boundary post-step hooks.  ``step()`` advances
once; ``run()`` advances to an end time with output handlers (:mod:`taichi_srsph.outputs`).
"""
from __future__ import annotations

import contextlib
import math
import time

import numpy as np

from . import backend, eos, riemann
from .config import Numerics
from .hydro import Hydro
from .kernel import CUTOFF
from .neighbours import Grid
from .scene import Setup  # noqa: F401  (the initial particles a scene builds)
from .state import FLUID, FROZEN, ParticleState


class PhysicsError(RuntimeError):
    """A particle reached a non-finite or unphysical state; carries the particle's description."""


class Simulation:
    def __init__(self, setup: Setup, numerics: Numerics, gamma_ad: float, capacity: int | None = None):
        self.numerics, self.gamma_ad = numerics, float(gamma_ad)
        self.dim, self.vdim = setup.dim, setup.vdim
        self.box = setup.box
        kind = np.asarray(setup.kind)
        self.n_fluid = int(np.sum(kind == FLUID))
        self.has_buffers = bool(np.any(kind != FLUID))
        m = len(setup.x)
        extra = sum(b.ghost_capacity(setup, numerics) for b in setup.boundaries)
        slots = capacity or (m + extra)
        self.boundaries = list(setup.boundaries)
        bits = 0
        for b in self.boundaries:
            if b.marks_images:
                b.bit0 = bits
                bits += b.nbits
        if bits > 63:
            raise ValueError(f"{bits} wall images exceed the 63 bits of the image mask (imask)")
        self.state = ParticleState(setup.dim, setup.vdim, slots, mask_bits=bits)
        self.grid = Grid(setup.dim, self.state.capacity, max_cells=max(64, 2 * slots))
        self.hydro = Hydro(self.state, self.grid, numerics, gamma_ad, riemann.get(numerics.riemann, numerics))
        self.time, self.step_count, self.dt = 0.0, 0, 0.0
        self._good = None  # (time, step, dt) of the state in the device backup
        self._load(setup)

    # ---- initial state ----------------------------------------------------------------------
    def _load(self, setup: Setup):
        m, vdim = len(setup.x), setup.vdim
        z = np.zeros(m)
        arrays = {"x": setup.x.reshape(m, -1), "vel": setup.vel.reshape(m, vdim), "S": np.zeros((m, vdim)),
                  "e": z, "nu": setup.nu, "h": setup.h0, "kind": setup.kind,
                  "pid": np.arange(m), "n": z + 1.0, "p": setup.p, "lorentz": z + 1.0, "V": z, "N": z,
                  "H": z + 1.0, "cs": z}
        self.state.load(arrays)
        self._bin()
                # iterate h = η V*^{1/d} to convergence at t = 0 (KIS25 §2.3); frozen particles too
        kinds = self.state.kind.to_numpy()
        self.state.kind.from_numpy(np.where(kinds == FROZEN, FLUID, kinds).astype(np.int32))
        for _ in range(self.numerics.h_iterations):
            change = self.hydro.smoothing_length(self.state.n_total)
            self._bin()
            if change < (1e-12 if backend.current().precision == "f64" else 1e-6):
                break
        self.hydro.density(self.state.n_total)
        h_max0 = self.hydro.h_range(self.state.n_real)[1]
        self.hydro.h_max_abs[None] = self.numerics.h_limit(h_max0)
        # conserved variables from (n = N/γ, v, P): S = γHv, e = γH − P/N (KIS25 §1)
        host = self.state.to_numpy(["pid", "vel", "p", "N"])  # rows sorted by pid = setup rows
        v2 = np.sum(host["vel"] ** 2, axis=1)
        lorentz = 1.0 / np.sqrt(1.0 - v2)
        n = host["N"] / lorentz
        H = eos.enthalpy_np(n, host["p"], self.gamma_ad)
        S = (lorentz * H)[:, None] * host["vel"]
        e = lorentz * H - host["p"] / host["N"]
        cs = eos.sound_speed_np(H, self.gamma_ad)
        self._set_by_pid(host["pid"], {"S": S, "e": e, "n": n, "lorentz": lorentz, "H": H, "cs": cs,
                                       "kind": np.asarray(setup.kind)})
        self._check(self.hydro.primitives(self.state.n_total))

    def _set_by_pid(self, pid_sorted, values: dict):
        """Write host arrays (rows sorted by pid) into the device slots holding those pids."""
        slot_pid = self.state.pid.to_numpy()[: self.state.n_real]
        rows = np.searchsorted(pid_sorted, slot_pid)
        for name, arr in values.items():
            field = getattr(self.state, name)
            full = field.to_numpy()
            full[: self.state.n_real] = np.asarray(arr)[rows].astype(full.dtype).reshape(
                full[: self.state.n_real].shape)
            field.from_numpy(full)

    # ---- one step -----------------------------------------------------------------------------
    def _bin(self):
        """Sort real particles by cell, add boundary ghosts, bin everything.

        Cells are 1.5 h_min wide (at least h_max/8), so each particle's stencil covers its own
        kernel; ``grid.hnear`` then holds, per cell, the largest h within reach — the widest
        kernel that can touch a particle there (used by the force pass and by the ghosts)."""
        s, hy, g = self.state, self.hydro, self.grid
        reach = max(CUTOFF["density"] * self.numerics.c_smooth, CUTOFF["force"])
        h_min, h_max = hy.h_range(s.n_real)
        g.build(s.x, s.n_real, max(1.5 * h_min, h_max / 8.0))
        g.sort_particles(s, s.n_real)
        s.n_total = s.n_real
        if self.boundaries:
            g.dilate_h(s.h, reach, h_max)
            s.fill_int(s.imask, 0, s.n_real)
            for b in self.boundaries:
                b.make_ghosts(self)
            if s.n_total > s.n_real:
                h_min, h_max = hy.h_range(s.n_total)
                g.build(s.x, s.n_total, max(1.5 * h_min, h_max / 8.0))
        g.dilate_h(s.h, reach, h_max)
        return h_max

    def _redilate(self):
        reach = max(CUTOFF["density"] * self.numerics.c_smooth, CUTOFF["force"])
        self.grid.dilate_h(self.state.h, reach, self.hydro.h_range(self.state.n_total)[1])

    def _refresh_ghosts(self):
        for b in self.boundaries:
            b.refresh_ghosts(self)

    def _check(self, bad_slot: int):
        if bad_slot < 0:
            return
        s = self.state
        fields = {k: getattr(s, k).to_numpy()[bad_slot] for k in ("pid", "x", "vel", "n", "p", "lorentz",
                                                                     "S", "e", "N", "h")}
        desc = ", ".join(f"{k}={np.array2string(np.asarray(v), precision=6)}" for k, v in fields.items())
        raise PhysicsError(f"unphysical state at step {self.step_count}, t={self.time:.6g}: "
                           f"particle {int(fields['pid'])}: {desc}")

    def step(self, dt_max: float | None = None) -> float:
        s, hy, t = self.state, self.hydro, self._timer
        with t("bin"):
            self._bin()
        with t("smoothing_length"):
            hy.smoothing_length(s.n_total)
            self._refresh_ghosts()
            self._redilate()  # h changed: the widest kernel per cell must follow
        with t("density"):
            hy.density(s.n_total)
        with t("primitives"):
            self._check(hy.primitives(s.n_total))
            s.backup()  # a verified state: what a fault in a later step is reported from
            self._good = (self.time, self.step_count, self.dt)
            self._refresh_ghosts()
        with t("timestep"):
            dt = hy.timestep(s.n_total)
        if not math.isfinite(dt) or dt <= 0.0:
            raise PhysicsError(f"time step {dt} at step {self.step_count}, t={self.time:.6g}")
        if dt_max is not None:
            dt = min(dt, dt_max)
        with t("gradients"):
            hy.gradients(s.n_real)
            for b in self.boundaries:
                b.refresh_gradients(self)
        with t("forces"):
            hy.forces(s.n_total, dt)
        with t("update"):
            hy.update(s.n_total, dt)
            for b in self.boundaries:
                b.after_step(self, dt)
        self.time += dt
        self.step_count += 1
        self.dt = dt
        return dt

    def run(self, t_end: float, handlers=(), max_steps: int | None = None, max_wall: float | None = None,
            stop=None, started: float | None = None) -> str:
        """Advance to ``t_end``, calling the output ``handlers`` (:mod:`taichi_srsph.outputs`)
        around every step; returns "completed", or "stopped" once ``step_count`` reaches
        ``max_steps`` or ``max_wall`` wall seconds (0 or None: no limit) have passed since
        ``started`` (default: now).  Each step is shortened to end on the next time a handler
        asks for, and the clock then lands on it exactly.  ``stop()`` returning true raises
        KeyboardInterrupt between two steps, never inside one; a PhysicsError propagates."""
        started = time.perf_counter() if started is None else started
        while self.time < t_end * (1 - 1e-12):
            if stop is not None and stop():
                raise KeyboardInterrupt
            if (max_steps is not None and self.step_count >= max_steps) or \
                    (max_wall and time.perf_counter() - started > max_wall):
                return "stopped"
            target = t_end
            for h in handlers:
                nt = h.next_time(self.time)
                if nt is not None:
                    target = min(target, nt)
            for h in handlers:
                h.before_step(self)
            self.step(dt_max=target - self.time)
            if abs(self.time - target) <= 1e-12 * t_end:
                self.time = target  # land on output times exactly
            for h in handlers:
                h.after_step(self)
            for h in handlers:
                h.due(self)
        return "completed"

    # ---- profiling ------------------------------------------------------------------------------
    timings: dict | None = None  # pass name -> list of seconds, when profiling
    cpu_timings: dict | None = None  # the same in process CPU seconds

    def profile(self, on: bool = True):
        """Record the wall time of every pass of :meth:`step` into ``self.timings`` and the process
        CPU time (all threads) into ``self.cpu_timings`` (each pass is synchronised with the device,
        so this slows a GPU run a little; on a shared CPU the CPU time is the steadier measure)."""
        self.timings = {} if on else None
        self.cpu_timings = {} if on else None

    @contextlib.contextmanager
    def _timed(self, name):
        import taichi as ti

        ti.sync()
        t0, c0 = time.perf_counter(), time.process_time()
        yield
        ti.sync()
        self.timings.setdefault(name, []).append(time.perf_counter() - t0)
        self.cpu_timings.setdefault(name, []).append(time.process_time() - c0)

    def _timer(self, name):
        return self._timed(name) if self.timings is not None else contextlib.nullcontext()

    def finish_primitives(self):
        """Recompute h, V, N and primitives at the current positions (for output)."""
        s, hy = self.state, self.hydro
        self._bin()
        hy.density(s.n_total)
        self._check(hy.primitives(s.n_total))

    # ---- faults and restarts -------------------------------------------------------------------
    def restore_last_good(self) -> bool:
        """After a PhysicsError: return to the last state whose primitives passed the check (the
        start of the previous step, h already updated).  False if there is none yet."""
        if self._good is None:
            return False
        self.state.restore_backup()
        self._check(self.hydro.primitives(self.state.n_real))  # the fluid primitives of the backup
        self.time, self.step_count, self.dt = self._good
        return True

    def checkpoint(self) -> dict:
        """The complete restart state: carried fields in slot order plus the clock.  Restoring
        it (:meth:`restore`) into a freshly built Simulation of the same scene and numerics
        continues the run bitwise (the grid and all work fields are rebuilt from it each step)."""
        attrs = {"time": float(self.time), "step": int(self.step_count), "dt": float(self.dt),
                 "h_max_abs": float(self.hydro.h_max_abs[None]), "n_real": int(self.state.n_real),
                 "precision": backend.current().precision}
        for k, b in enumerate(self.boundaries):
            if hasattr(b, "crossings"):
                attrs[f"boundary{k}.crossings"] = int(b.crossings)
        return {"fields": self.state.raw(), "attrs": attrs}

    def restore(self, ck: dict):
        """Continue from :meth:`checkpoint` output (raises ValueError if it does not fit)."""
        a, fields = ck["attrs"], ck["fields"]
        if int(a["n_real"]) != self.state.n_real:
            raise ValueError(f"restart state has {a['n_real']} particles, the scene builds {self.state.n_real}")
        if a["precision"] != backend.current().precision:
            raise ValueError(f"restart state is {a['precision']}, the run is {backend.current().precision}")
        self.state.load(fields)
        self.hydro.h_max_abs[None] = float(a["h_max_abs"])
        self.time, self.step_count, self.dt = float(a["time"]), int(a["step"]), float(a["dt"])
        for k, b in enumerate(self.boundaries):
            if f"boundary{k}.crossings" in a:
                b.crossings = int(a[f"boundary{k}.crossings"])

    # ---- diagnostics helpers ------------------------------------------------------------------
    def totals(self) -> dict:
        """Σν e and Σν S over fluid particles, summed on the host in f64 (math.fsum)."""
        a = self.state.to_numpy(["nu", "e", "S", "kind"])
        f = a["kind"] == FLUID
        nu = a["nu"][f].astype(np.float64)
        energy = math.fsum(nu * a["e"][f].astype(np.float64))
        mom = [math.fsum(nu * a["S"][f, d].astype(np.float64)) for d in range(self.vdim)]
        return {"energy": energy, "momentum": mom, "baryons": math.fsum(nu)}
