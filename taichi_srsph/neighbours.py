"""Dense uniform grid for neighbour search: counting sort by cell.

Each build
1. measures the particles' bounding box and picks a cell size ``cs ≥ cell_min`` such that the
   number of cells stays below a fixed budget (memory never grows as gas spreads into vacuum;
   the cells only get larger),
2. counts particles per cell, scans the counts (:mod:`taichi_srsph.scan`, parallel), and places
   particle indices into ``order``,
3. sorts each cell's slice of ``order`` by particle slot, so neighbour order — and therefore every
   floating-point sum — is deterministic (two runs are bitwise identical).

Every neighbour loop is :meth:`Grid.gather`: it visits the cells of a stencil around a particle and
hands each particle of their slices of ``order`` to a body function.  :meth:`Grid.sort_particles` additionally permutes the
real particles into cell order (2–4× faster neighbour passes from memory locality).
"""

import math

import numpy as np
import taichi as ti

from . import backend
from .scan import Scan
from .state import CELLS_SMALL, padded


@ti.data_oriented
class Grid:
    def __init__(self, dim: int, capacity: int, max_cells=None):
        self.dim, self.capacity = dim, capacity
        # at most max_cells cells are used (the cell size grows until they suffice); the cell
        # fields hold padded(max_cells) so that nearby sizes share field shapes (state.padded)
        self.max_cells = int(max_cells or max(64, 2 * capacity))
        cells = padded(self.max_cells, CELLS_SMALL)
        real = backend.real()
        self.cell_of = ti.field(ti.i32, shape=capacity)
        self.order = ti.field(ti.i32, shape=capacity)
        self.count = ti.field(ti.i32, shape=cells)
        self.start = ti.field(ti.i32, shape=cells + 1)
        self.cursor = ti.field(ti.i32, shape=cells)
        self.lo = ti.Vector.field(dim, real, shape=())
        self.hi = ti.Vector.field(dim, real, shape=())
        self.origin = ti.Vector.field(dim, real, shape=())
        self.ncell = ti.Vector.field(dim, ti.i32, shape=())
        self.cs = ti.field(real, shape=())
        # largest h within `reach` of each cell (max-filter of the per-cell maximum): lets a
        # particle search exactly as far as the widest kernel that can touch it
        self.hcell = ti.field(real, shape=cells)
        self.hnear = ti.field(real, shape=cells)
        self.scan = Scan(cells)
        self.n_particles = 0
        self.cell_size = 0.0
        self.shape = (0,) * dim

    # ---- build ------------------------------------------------------------------------------
    @ti.kernel
    def _bbox(self, x: ti.template(), count: ti.i32):
        for d in ti.static(range(self.dim)):
            self.lo[None][d] = x[0][d]
            self.hi[None][d] = x[0][d]
        for i in range(count):
            for d in ti.static(range(self.dim)):
                ti.atomic_min(self.lo[None][d], x[i][d])
                ti.atomic_max(self.hi[None][d], x[i][d])

    @ti.func
    def cell_coord(self, xi):
        c = ti.Vector([0] * self.dim)
        for d in ti.static(range(self.dim)):
            q = ti.floor((xi[d] - self.origin[None][d]) / self.cs[None])
            c[d] = ti.min(ti.max(ti.cast(q, ti.i32), 0), self.ncell[None][d] - 1)
        return c

    @ti.func
    def flat(self, c):
        idx = 0
        for d in ti.static(range(self.dim)):
            idx = idx * self.ncell[None][d] + c[d]
        return idx

    @ti.kernel
    def _count(self, x: ti.template(), count: ti.i32, ncells: ti.i32):
        for c in range(ncells):
            self.count[c] = 0
        for i in range(count):
            c = self.flat(self.cell_coord(x[i]))
            self.cell_of[i] = c
            ti.atomic_add(self.count[c], 1)

    @ti.kernel
    def _place(self, count: ti.i32, ncells: ti.i32):
        for c in range(ncells):
            self.cursor[c] = self.start[c]
        for i in range(count):
            k = ti.atomic_add(self.cursor[self.cell_of[i]], 1)
            self.order[k] = i
        # deterministic order inside each cell: insertion sort by slot index
        for c in range(ncells):
            a, b = self.start[c], self.start[c + 1]
            for k in range(a + 1, b):
                v = self.order[k]
                m = k - 1
                while m >= a and self.order[m] > v:
                    self.order[m + 1] = self.order[m]
                    m -= 1
                self.order[m + 1] = v

    @ti.kernel
    def _identity(self, x: ti.template(), count: ti.i32):
        for k in range(count):
            self.order[k] = k
            self.cell_of[k] = self.flat(self.cell_coord(x[k]))  # the same cell as when binned

    @ti.kernel
    def _cell_hmax(self, h: ti.template(), count: ti.i32, ncells: ti.i32):
        for c in range(ncells):
            self.hcell[c] = 0.0
        for i in range(count):
            ti.atomic_max(self.hcell[self.cell_of[i]], h[i])

    @ti.kernel
    def _dilate(self, src: ti.template(), dst: ti.template(), stride: ti.i32, n_a: ti.i32, k: ti.i32,
                ncells: ti.i32):
        """dst[c] = max of src over cells c ± k along one axis (flat stride ``stride``, ``n_a``
        cells along it): one pass of a separable max-filter."""
        for f in range(ncells):
            c_a = (f // stride) % n_a
            m = src[f]
            for q in range(ti.max(c_a - k, 0), ti.min(c_a + k, n_a - 1) + 1):
                m = ti.max(m, src[f + (q - c_a) * stride])
            dst[f] = m

    @ti.func
    def h_near(self, xi):
        """Largest smoothing length of any particle within the dilation reach of xi's cell."""
        return self.hnear[self.flat(self.cell_coord(xi))]

    def dilate_h(self, h, reach: float, h_max: float):
        """Fill ``hnear``: per-cell maximum of ``h``, max-filtered over reach·h_max."""
        ncells = math.prod(self.shape)
        self._cell_hmax(h, self.n_particles, ncells)
        k = int(math.ceil(reach * h_max / self.cell_size))
        src, dst = self.hcell, self.hnear
        for axis in range(self.dim):
            stride = math.prod(self.shape[axis + 1:])
            self._dilate(src, dst, stride, self.shape[axis], k, ncells)
            src, dst = dst, src
        if self.dim % 2 == 0:  # result must end in hnear
            self._copy(self.hcell, self.hnear, ncells)

    @ti.kernel
    def _copy(self, a: ti.template(), b: ti.template(), n: ti.i32):
        for c in range(n):
            b[c] = a[c]

    def build(self, x, count: int, cell_min: float):
        """Bin the first ``count`` positions of field ``x`` with cells of at least ``cell_min``."""
        if count < 1:
            raise ValueError("no particles to bin")
        self._bbox(x, count)
        lo, hi = self.lo.to_numpy().astype(float), self.hi.to_numpy().astype(float)
        extent = np.maximum(hi - lo, 0.0)
        cs = float(cell_min)
        if not (math.isfinite(cs) and cs > 0) or not np.all(np.isfinite(extent)):
            raise FloatingPointError("non-finite particle positions or smoothing lengths")
        while True:
            shape = tuple(int(e // cs) + 1 for e in extent)
            if math.prod(shape) <= self.max_cells:
                break
            cs *= 1.25
        self.origin[None] = lo
        self.cs[None] = cs
        self.ncell[None] = shape
        ncells = math.prod(shape)
        self._count(x, count, ncells)
        self.scan.exclusive(self.count, self.start, ncells)
        self._place(count, ncells)
        self.n_particles, self.cell_size, self.shape = count, cs, shape

    def sort_particles(self, state, count: int):
        """Permute the first ``count`` particles of ``state`` into the grid's cell order."""
        state.permute(self.order, count)
        self._identity(state.x, count)

    # ---- queries (inside kernels) -----------------------------------------------------------
    @ti.func
    def stencil(self, xi, radius):
        """Lower and upper cell coordinates (inclusive) of the cells within ``radius`` of xi."""
        lo = ti.Vector([0] * self.dim)
        hi = ti.Vector([0] * self.dim)
        for d in ti.static(range(self.dim)):
            a = ti.floor((xi[d] - radius - self.origin[None][d]) / self.cs[None])
            b = ti.floor((xi[d] + radius - self.origin[None][d]) / self.cs[None])
            lo[d] = ti.max(ti.cast(ti.max(a, -1.0), ti.i32), 0)
            hi[d] = ti.min(ti.cast(ti.min(b, self.ncell[None][d] * 1.0), ti.i32), self.ncell[None][d] - 1)
        return lo, hi

    @ti.func
    def cell_range(self, c):
        f = self.flat(c)
        return self.start[f], self.start[f + 1]

    @ti.func
    def visit_key_less(self, a, b):
        """Whether :meth:`gather` visits slot a before slot b: cells in increasing flat index (the
        stencil loop runs the last axis fastest, as :meth:`flat` does), then slots in increasing
        order within a cell.  Lists filled in visiting order are sorted by this key."""
        ca, cb = self.cell_of[a], self.cell_of[b]
        return ca < cb or (ca == cb and a < b)

    @ti.func
    def lowest_slot(self, xi, radius, i):
        """The lowest slot :meth:`gather` would visit from xi within ``radius`` (i if lower): each
        cell's slice of ``order`` is sorted by slot, so its first entry is the cell's lowest."""
        low = i
        lo, hi = self.stencil(xi, radius)
        for c in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
            a, b = self.cell_range(c)
            if b > a:
                low = ti.min(low, self.order[a])
        return low

    @ti.func
    def gather(self, xi, radius, body: ti.template(), i, ctx, acc):
        """The neighbour loop of every pass: ``acc = body(i, j, ctx, acc)`` for each particle j in
        the cells within ``radius`` of ``xi`` (i's position), cell by cell and, within a cell, by
        slot (so every sum is taken in a fixed order).  ``body`` is a ``ti.func`` that tests its
        own distance criterion; ``ctx`` carries what it needs from i (radii, h)."""
        lo, hi = self.stencil(xi, radius)
        for c in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
            a, b = self.cell_range(c)
            for k in range(a, b):
                acc = body(i, self.order[k], ctx, acc)
        return acc
