"""Particle state: Taichi fields as a struct of arrays.

Every particle carries its position x (``dim`` components), canonical momentum per baryon S and
velocity v (``vdim ≥ dim`` components: a 1D tube may carry a tangential velocity), canonical
energy per baryon e, baryon number ν, smoothing length h, and a ``kind``:

* ``FLUID``  — evolved;
* ``FROZEN`` — a buffer particle: enters every sum with its initial state, never moves;
* ``GHOST``  — a mirror image made by a wall boundary each step (slots past ``n_real``).

Fields in :data:`CARRIED` persist from step to step and travel together when the neighbour grid
reorders particles by cell; the rest are recomputed every step.  ``pid`` is the permanent
particle id, so host output (:meth:`to_numpy`) is always returned sorted by id.
"""

import numpy as np
import taichi as ti

from . import backend

FLUID, FROZEN, GHOST = 0, 1, 2
#: allocations up to this many slots are rounded up to a power of two (:func:`padded`)
SMALL = 1 << 14
#: the same bound for what grows with the slots of a run: the neighbour grid's cell fields (two
#: cells per slot) and the pair list (tens of pairs per slot), so that a run whose particle slots
#: are padded has padded cells and, up to 64 pairs per slot, a padded pair list as well
CELLS_SMALL = 2 * SMALL
PAIRS_SMALL = 64 * SMALL


def padded(n: int, limit: int = SMALL) -> int:
    """Slots to allocate for ``n``: the next power of two up to ``limit`` (:data:`SMALL` for
    particle slots: a few MB at most), ``n`` itself above it.  Small runs of nearby sizes then have
    fields of equal shapes, and Taichi's offline cache, whose key includes the shapes of the fields
    a kernel touches, serves them the same compiled kernels; a large run pays no padding (a rerun
    of the same size still finds its kernels)."""
    n = max(int(n), 1)
    return 1 << (n - 1).bit_length() if n <= limit else n

#: persistent per-particle fields (name → "scalar" | "pos" | "vel" | "int")
CARRIED = {
    "x": "pos", "S": "vel", "e": "scalar", "nu": "scalar", "h": "scalar", "kind": "int",
    "pid": "int", "vel": "vel", "n": "scalar", "p": "scalar", "lorentz": "scalar",
    "V": "scalar", "N": "scalar", "H": "scalar", "cs": "scalar",
}
#: carried fields a fault backup keeps: the rest (v, n, P, γ, H, c_s) follow from them by the
#: primitive recovery for fluid particles and never change for frozen ones
RESTORED = ("x", "S", "e", "nu", "h", "kind", "pid", "V", "N")
#: work fields that double as the reorder buffer of each carried field kind: the rates and
#: gradients are written in every step before they are read (fluid particles' rates by the force
#: pass, every real particle's gradients by the gradient pass; ``tr`` names the transform of
#: ghost slots only), so a reorder, which comes before them, may overwrite them
REORDER_BUFFERS = {"pos": "grad_n", "vel": "dS", "scalar": "de", "int": "tr"}
#: per-step work fields
WORK = {
    "dS": "vel", "de": "scalar", "grad_n": "pos", "grad_p": "pos",
    "grad_V": "pos", "grad_v": "velgrad", "src": "int", "tr": "int", "gtr": "int", "imask": "mask",
}


@ti.data_oriented
class ParticleState:
    """Owns the particle fields: real particles plus ghost slots, ``capacity`` = :func:`padded` of
    the slots asked for."""

    def __init__(self, dim: int, vdim: int, capacity: int, mask_bits: int = 31):
        if vdim < dim:
            raise ValueError("vdim must be >= dim")
        self.dim, self.vdim, self.capacity = dim, vdim, padded(capacity)
        #: the wall-image mask (``imask``) is 64-bit where more than 31 wall images are defined
        #: (a 3D box with a channel: faces, edges and corners)
        self.wide_mask = mask_bits > 31
        self.mask_type = ti.i64 if self.wide_mask else ti.i32
        self.real = backend.real()
        self.n_real = 0  # fluid + frozen particles, stored first
        self.n_total = 0  # n_real + ghosts
        shapes = {"scalar": (), "pos": (dim,), "vel": (vdim,), "velgrad": (vdim, dim), "int": (), "mask": ()}
        for name, kind in {**CARRIED, **WORK}.items():
            setattr(self, name, self._make(kind))
        # one reorder buffer per field kind, shared by the fields of that kind (permuted in turn):
        # work fields that hold nothing between steps (REORDER_BUFFERS)
        self._tmp = {kind: getattr(self, name) for kind, name in REORDER_BUFFERS.items()}
        self._pairs = [(getattr(self, name), self._tmp[kind]) for name, kind in CARRIED.items()]
        # last verified state, kept on the device so that a fault can be reported from it: the
        # fields a restore cannot recompute (RESTORED); see restore_backup
        self._bak = {name: self._make(CARRIED[name]) for name in RESTORED}
        self._bak_pairs = [(getattr(self, name), self._bak[name]) for name in RESTORED]
        self._bak_pid = self._bak["pid"]
        self._derived_pairs = [(getattr(self, name), self._tmp[CARRIED[name]]) for name in CARRIED
                               if name not in RESTORED]
        self._shapes = shapes

    def _make(self, kind):
        n = self.capacity
        if kind == "mask":
            return ti.field(self.mask_type, shape=n)
        if kind == "int":
            return ti.field(ti.i32, shape=n)
        if kind == "scalar":
            return ti.field(self.real, shape=n)
        if kind == "pos":
            return ti.Vector.field(self.dim, self.real, shape=n)
        if kind == "vel":
            return ti.Vector.field(self.vdim, self.real, shape=n)
        return ti.Matrix.field(self.vdim, self.dim, self.real, shape=n)

    # ---- reordering -------------------------------------------------------------------------
    @ti.kernel
    def _gather_all(self, order: ti.template(), count: ti.i32):
        for f, t in ti.static(self._pairs):  # one field at a time through its kind's buffer
            for k in range(count):
                t[k] = f[order[k]]
            for k in range(count):
                f[k] = t[k]

    @ti.kernel
    def _backup(self, count: ti.i32):
        for k in range(count):
            for f, b in ti.static(self._bak_pairs):
                b[k] = f[k]

    @ti.kernel
    def _restore(self, count: ti.i32):
        # slot of each particle id in the live order (pid ∈ [0, n_real); src's real slots are
        # free: it names the source of ghost slots only)
        for k in range(count):
            self.src[self.pid[k]] = k
        # the fields a primitive recovery derives, moved into the backup's slot order: frozen
        # particles keep theirs for good, fluid ones are recomputed by the caller
        for f, t in ti.static(self._derived_pairs):
            for k in range(count):
                t[k] = f[self.src[self._bak_pid[k]]]
            for k in range(count):
                f[k] = t[k]
        for k in range(count):
            for f, b in ti.static(self._bak_pairs):
                f[k] = b[k]

    def backup(self):
        """Save the real particles' :data:`RESTORED` fields (taken right after the primitive
        recovery: the other carried fields are functions of these)."""
        self._backup(self.n_real)

    def restore_backup(self):
        """Put the state saved by :meth:`backup` back (the slot order included).  The primitives
        of fluid particles (v, n, P, γ, H, c_s) are then stale: the caller recovers them again
        from the restored S, e and N, which gives the saved values bit for bit."""
        self._restore(self.n_real)

    def raw(self) -> dict:
        """Every carried field of the real particles in memory (slot) order: the restart state."""
        return {name: getattr(self, name).to_numpy()[: self.n_real] for name in CARRIED}

    def permute(self, order, count: int):
        """Reorder the first ``count`` particles: new slot k holds old particle ``order[k]``."""
        self._gather_all(order, count)

    @ti.kernel
    def copy_component(self, vec: ti.template(), out: ti.template(), k: ti.i32, count: ti.i32):
        """out[i] = vec[i][k] for the first ``count`` slots (e.g. v_x for rendering)."""
        for i in range(count):
            out[i] = vec[i][k]

    @ti.kernel
    def fill_int(self, f: ti.template(), value: ti.i32, count: ti.i32):
        for i in range(count):
            f[i] = value

    # ---- host transfer ----------------------------------------------------------------------
    def load(self, arrays: dict):
        """Fill the first M slots from host arrays (M = len(arrays['x'])): every CARRIED key."""
        m = len(arrays["x"])
        if m > self.capacity:
            raise ValueError(f"{m} particles exceed the capacity {self.capacity}")
        for name, kind in CARRIED.items():
            field = getattr(self, name)
            full = field.to_numpy()
            a = np.asarray(arrays[name])
            if kind in ("pos", "vel") and a.ndim == 1:
                a = a[:, None]
            full[:m] = a.astype(full.dtype).reshape(full[:m].shape)
            field.from_numpy(full)
        self.n_real = self.n_total = m

    def to_numpy(self, names=None, include_frozen: bool = True) -> dict:
        """Host copies of real particles (no ghosts), sorted by particle id."""
        names = list(CARRIED) if names is None else list(names)
        m = self.n_real
        pid = self.pid.to_numpy()[:m]
        kind = self.kind.to_numpy()[:m]
        order = np.argsort(pid, kind="stable")
        if not include_frozen:
            order = order[kind[order] == FLUID]
        return {name: getattr(self, name).to_numpy()[:m][order] for name in names}
