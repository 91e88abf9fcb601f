"""Boundary hooks a scene opts into: periodic axes and reflecting walls made of mirror ghosts.

Both are *image* boundaries: each step, every real particle (and every ghost made by an earlier
boundary) that lies within the interaction range r of a boundary element gets an image
x' = R x + b, v' = R v (spatial components; extra velocity components are copied), carrying the
same n, P, h, V, N, ν.  Images enter every sum (V*_p, V_p, gradients, forces, docs/method.md §7);
a wall image only those of particles in front of its own segment (see ``marks_images``).

* :class:`Periodic` — translation by ±L along an axis (and the corner images for two axes).
* :class:`Walls` — specular reflection across wall segments (a polyline or polygon, each segment
  with the unit normal pointing into the fluid), plus a point reflection at each concave corner.
  The pair Riemann problem between a particle and its mirror image is then exactly a reflecting
  wall (v^n_L = −v^n_R).  As a last line of defence a particle that would end a step behind a
  segment is reflected back (specular), so no particle ever crosses a wall.
* :class:`Walls3D` — the same in 3D: rectangular faces, a rotation by π about each concave
  edge (the product of its two faces' reflections) and a point reflection at each concave
  corner.

Ghosts are counted per particle, the counts scanned (:mod:`taichi_srsph.scan`) and each
particle's images written at its offset, so the ghost order — and with it every sum — is that
of a serial loop over (particle, image) on every arch and thread count.  Ghost slots follow the real particles; capacity is fixed at set-up from the
initial particles (a clear error, never a silent overflow, if it is ever exceeded).
"""

import numpy as np
import taichi as ti

from . import backend
from .kernel import CUTOFF
from .scan import Scan
from .state import FLUID, GHOST

INF = 1e30
# "finite" test inside kernels: a literal is compiled in the default float type, and f32(1e30)
# exceeds the f64 1e30 stored in the fields, so never compare against INF itself
FINITE = 0.5 * INF


class BoundaryError(RuntimeError):
    pass


@ti.func
def sees(s, i, j):
    """Whether particle i interacts with particle j of state ``s``.  A wall image (gtr ≥ 0)
    counts only for the particles in front of its own wall element — those the element imaged
    too (the imask bit that :meth:`ImageBoundary._make` sets): at a convex lip the images of two
    faces overlap inside the wall, and a particle seeing both was 40 % overdense (jet2d's nozzle
    entrance).  It also makes every wall pair (i, image of j) come with its mirror partner
    (j, image of i), so static walls do no work."""
    ok = True
    if s.kind[j] == GHOST and s.gtr[j] >= 0:
        if ti.static(s.wide_mask):
            ok = ((s.imask[i] >> ti.cast(s.gtr[j], ti.i64)) & 1) == 1
        else:
            ok = ((s.imask[i] >> s.gtr[j]) & 1) == 1
    return ok


@ti.data_oriented
class ImageBoundary:
    """A set of affine images, each selected by up to three slabs and two extent conditions.

    Image k applies to x when, for each slab (q, m): 0 ≤ (x−q)·m < r, and for each extent
    (q, u, L): 0 ≤ (x−q)·u ≤ L.  Unused slabs/extents have m = 0 / L = INF.  (A 2D wall segment
    is one slab and one extent, a 3D face one slab and two; a concave edge two slabs, a concave
    corner two slabs in 2D, three in 3D.)"""

    SLABS, EXTENTS = 3, 2

    conserves_energy = False  # does Σνe stay exact with this boundary?
    conserves_momentum = False
    #: wall images carry their element's bit (gtr; elements of one group share it), and every
    #: particle an element images gets the bit in its imask: a particle sees a wall image only
    #: if the same element imaged it (:func:`sees`), so each wall pair (i, image of j) has its
    #: mirror partner (j, image of i) and static walls do no work
    marks_images = False

    def __init__(self, dim: int, images: list):
        self.dim = dim
        self.bit0 = -1  # first global image bit, assigned by the Simulation
        self.images = images
        k = max(1, len(images))
        wide = self.wide = backend.wide()  # the geometry's float type (f64 where the device has it)
        self.R = ti.Matrix.field(dim, dim, wide, shape=k)
        self.b = ti.Vector.field(dim, wide, shape=k)
        ns, ne = self.SLABS, self.EXTENTS
        self.q = ti.Vector.field(dim, wide, shape=(k, ns + ne))
        self.m = ti.Vector.field(dim, wide, shape=(k, ns + ne))
        self.L = ti.field(wide, shape=(k, ne))
        self.depth = ti.field(wide, shape=k)  # ghosts only within this distance of the element
        self.reach_now = ti.field(wide, shape=())  # interaction range in units of h (make_ghosts)
        self.dt_now = ti.field(wide, shape=())  # the step just taken (after_step)
        self.hfront = ti.field(wide, shape=k)  # widest h in front of each element (front_limited)
        self.nimg = len(images)
        # one mask bit per group of images: coplanar rectangles of one wall face (a face with a
        # hole, cut into pieces) share a bit, so a particle imaged by one piece also sees the
        # images its neighbours got from the next piece (each pair still has its mirror partner:
        # the reflection is the same); an image without a group is a group of its own
        groups = {}
        bit = [groups.setdefault(img.get("group", ("image", i)), len(groups)) for i, img in enumerate(images)]
        self.nbits = len(groups)
        # length rounded up to 8: on Vulkan (lavapipe) this field with jet2d's 13 entries read its
        # last one as 0 (that image then set bit 0 instead of bit 12); a lone i32 field of odd
        # length round-trips there, so the cause lies in how it shares its buffer, not isolated
        kb = -(-k // 8) * 8
        self.bit = ti.field(ti.i32, shape=kb)
        self.bit.from_numpy(np.array(bit + [0] * (kb - len(bit)), np.int32))
        R = np.zeros((k, dim, dim)); b = np.zeros((k, dim))
        q = np.zeros((k, ns + ne, dim)); m = np.zeros((k, ns + ne, dim)); L = np.full((k, ne), INF)
        depth = np.full(k, INF)
        for i, img in enumerate(images):
            R[i], b[i] = img["R"], img["b"]
            depth[i] = img.get("depth", INF)
            for s, (qq, mm) in enumerate(img.get("slabs", [])):
                q[i, s], m[i, s] = qq, mm
            extents = img.get("extents", [img["extent"]] if "extent" in img else [])
            for e, (qq, uu, ll) in enumerate(extents):
                q[i, ns + e], m[i, ns + e], L[i, e] = qq, uu, ll
        self.R.from_numpy(R); self.b.from_numpy(b); self.q.from_numpy(q)
        self.m.from_numpy(m); self.L.from_numpy(L); self.depth.from_numpy(depth)
        self._host = (R, b, q, m, L)
        self._depth = depth
        self.g0 = self.g1 = 0

    # ---- host-side selection (capacity estimate) ------------------------------------------
    def _select_np(self, x, r):
        R, b, q, m, L = self._host
        total = 0
        ns = self.SLABS
        for k in range(self.nimg):
            ok = np.ones(len(x), bool)
            for s in range(ns):
                if np.any(m[k, s]):
                    d = (x - q[k, s]) @ m[k, s]
                    ok &= (d >= 0) & (d < min(r, self._depth[k]))
            for e in range(self.EXTENTS):
                if L[k, e] < INF:
                    t = (x - q[k, ns + e]) @ m[k, ns + e]
                    ok &= (t >= 0) & (t <= L[k, e])
            total += int(ok.sum())
        return total

    def ghost_capacity(self, setup, numerics) -> int:
        # band of the gas near the walls, whose h stays near its initial value (h_cap of it); the
        # expanded gas that may grow h up to h_max is a few per cent of the particles, covered by
        # the factor 2 (the band is h_cap ≈ 4× wider than the images the dense gas needs)
        r = self.reach(numerics) * numerics.h_cap * float(np.max(setup.h0))
        return 2 * self._select_np(np.asarray(setup.x, float).reshape(len(setup.x), -1), r) + 256

    @staticmethod
    def reach(numerics) -> float:
        """Largest interaction range in units of h: the C_smooth sum (3 C_smooth h) or forces."""
        return max(CUTOFF["density"] * numerics.c_smooth, CUTOFF["force"])

    # ---- device kernels -----------------------------------------------------------------
    @ti.func
    def selects(self, k, xi, r):
        ok = True
        for s in ti.static(range(self.SLABS)):
            mm = self.m[k, s]
            if mm.norm_sqr() > 0.0:
                d = (ti.cast(xi, self.wide) - self.q[k, s]).dot(mm)
                if d < 0.0 or d >= ti.min(r, self.depth[k]):
                    ok = False
        for e in ti.static(range(self.EXTENTS)):
            if self.L[k, e] < FINITE:
                t = (ti.cast(xi, self.wide) - self.q[k, self.SLABS + e]).dot(self.m[k, self.SLABS + e])
                if t < 0.0 or t > self.L[k, e]:
                    ok = False
        return ok

    #: limit each element's image radius by the widest kernel of the particles in front of it
    #: (:meth:`_front_h`); on for the 3D walls, whose elements see disjoint parts of the gas
    front_limited = False

    @ti.func
    def _radius(self, s, g, i):
        """The image of particle i is needed within the widest kernel that can reach it."""
        return self.reach_now[None] * ti.cast(ti.max(s.h[i], g.h_near(s.x[i])), self.wide)

    @ti.func
    def _radius_k(self, r, k):
        """The radius for element k: with ``front_limited``, at most the reach of the widest
        kernel in front of k.  An image of i by k is seen only by particles that k images too
        (:func:`sees`), which lie in front of k, so a wider kernel elsewhere (expanded gas beyond
        the wall) cannot need it."""
        out = r
        if ti.static(self.front_limited):
            out = ti.min(r, self.reach_now[None] * self.hfront[k])
        return out

    @ti.kernel
    def _front_h(self, s: ti.template(), n_from: ti.i32):
        """hfront[k] = the largest h of the particles in front of element k (within its slabs,
        depth and extents).  One serial loop per element: deterministic, no float atomics."""
        for k in range(self.nimg):
            m = ti.cast(0.0, self.wide)
            for i in range(n_from):
                if self.selects(k, s.x[i], INF):
                    m = ti.max(m, ti.cast(s.h[i], self.wide))
            self.hfront[k] = m

    @ti.kernel
    def _count_images(self, s: ti.template(), g: ti.template(), n_from: ti.i32):
        for i in range(n_from):
            r = self._radius(s, g, i)
            c = 0
            for k in range(self.nimg):
                if self.selects(k, s.x[i], self._radius_k(r, k)):
                    c += 1
            self.gcount[i] = c

    @ti.kernel
    def _make(self, s: ti.template(), g: ti.template(), n_from: ti.i32, start: ti.i32):
        """Write the images of particles 0..n_from−1 from slot ``start`` on: particle i's at
        ``start + goff[i]``, in image order, so the ghost order is that of a serial loop over
        (particle, image) whatever the thread count."""
        for i in range(n_from):
            r = self._radius(s, g, i)
            m = start + self.goff[i]
            bits = ti.cast(0, s.mask_type)  # i's bits from this boundary: one store after the loop
            for k in range(self.nimg):
                if self.selects(k, s.x[i], self._radius_k(r, k)):
                    s.src[m] = i
                    s.tr[m] = k
                    s.gtr[m] = -1
                    if ti.static(self.marks_images):
                        s.gtr[m] = self.bit0 + self.bit[k]
                        bits |= ti.cast(1, s.mask_type) << ti.cast(self.bit0 + self.bit[k], s.mask_type)
                    s.kind[m] = GHOST
                    s.pid[m] = -1 - s.pid[i]
                    xg = self.R[k] @ ti.cast(s.x[i], self.wide) + self.b[k]
                    s.x[m] = ti.cast(xg, s.real)
                    m += 1
            if ti.static(self.marks_images):
                # a plain store, not an atomic OR inside the loop (each i is one thread's; Mesa's
                # lavapipe loses atomics made in a loop inside a parallel task)
                s.imask[i] = s.imask[i] | bits

    @ti.func
    def _rot_vel(self, Rk, v, vdim: ti.template()):
        """R applied to the spatial components of a vdim-vector; extra components unchanged."""
        out = v
        for a in ti.static(range(self.dim)):
            acc = 0.0
            for c in ti.static(range(self.dim)):
                acc += Rk[a, c] * v[c]
            out[a] = acc
        return out

    @ti.kernel
    def _refresh(self, s: ti.template(), g0: ti.i32, g1: ti.i32):
        """Copy the source's state into its images (vectors transformed by R)."""
        for g in range(g0, g1):
            i, k = s.src[g], s.tr[g]
            Rk = ti.cast(self.R[k], s.real)
            for f in ti.static([s.e, s.nu, s.h, s.n, s.p, s.lorentz, s.V, s.N, s.H, s.cs]):
                f[g] = f[i]
            s.vel[g] = self._rot_vel(Rk, s.vel[i], s.vdim)
            s.S[g] = self._rot_vel(Rk, s.S[i], s.vdim)

    @ti.kernel
    def _refresh_gradients(self, s: ti.template(), g0: ti.i32, g1: ti.i32):
        """Images carry the transformed gradients of their source, so that the reconstructed
        pair states at a mirror are exactly mirror-symmetric (a wall does no work)."""
        for g in range(g0, g1):
            i, k = s.src[g], s.tr[g]
            Rk = ti.cast(self.R[k], s.real)
            s.grad_n[g] = Rk @ s.grad_n[i]
            s.grad_p[g] = Rk @ s.grad_p[i]
            s.grad_V[g] = Rk @ s.grad_V[i]
            Rv = ti.Matrix.identity(s.real, s.vdim)
            for a in ti.static(range(self.dim)):
                for c in ti.static(range(self.dim)):
                    Rv[a, c] = Rk[a, c]
            s.grad_v[g] = Rv @ s.grad_v[i] @ Rk.transpose()

    def refresh_gradients(self, sim):
        if self.g1 > self.g0:
            self._refresh_gradients(sim.state, self.g0, self.g1)

    def make_ghosts(self, sim):
        """Append this boundary's images of every particle so far (real, and earlier images)."""
        s = sim.state
        if getattr(self, "gcount", None) is None or self.gcount.shape[0] < s.capacity:
            self.gcount = ti.field(ti.i32, shape=s.capacity)
            self.goff = ti.field(ti.i32, shape=s.capacity + 1)
            self.scan = Scan(s.capacity)
        self.g0 = n_from = s.n_total
        self.reach_now[None] = self.reach(sim.numerics)
        if self.front_limited:
            self._front_h(s, n_from)
        self._count_images(s, sim.grid, n_from)
        count = n_from + self.scan.exclusive(self.gcount, self.goff, n_from, total=True)
        if count > s.capacity:
            raise BoundaryError(f"{count - s.n_real} boundary ghosts exceed the capacity "
                                f"{s.capacity - s.n_real}; lower h_cap, h_max or the resolution")
        self._make(s, sim.grid, n_from, n_from)
        self.g1 = s.n_total = count
        self._refresh(s, self.g0, self.g1)

    def refresh_ghosts(self, sim):
        if self.g1 > self.g0:
            self._refresh(sim.state, self.g0, self.g1)

    def after_step(self, sim, dt):
        pass


class Periodic(ImageBoundary):
    """Periodic along the given axes of the box ((lo, hi) per axis)."""

    conserves_energy = True
    conserves_momentum = True

    def __init__(self, dim: int, box, axes):
        self.box, self.axes = box, tuple(axes)
        images = []
        shifts = []
        for a in self.axes:
            lo, hi = box[a]
            e = np.eye(dim)[a]
            shifts.append([(+(hi - lo) * e, (lo * e, e)), (-(hi - lo) * e, (hi * e, -e))])
        for combo_len in range(1, len(shifts) + 1):
            import itertools

            for axes_combo in itertools.combinations(range(len(shifts)), combo_len):
                for choice in itertools.product(*[shifts[i] for i in axes_combo]):
                    b = sum(c[0] for c in choice)
                    images.append({"R": np.eye(dim), "b": b, "slabs": [c[1] for c in choice]})
        super().__init__(dim, images)
        lo = np.zeros(dim); span = np.full(dim, INF)
        for a in self.axes:
            lo[a], span[a] = box[a][0], box[a][1] - box[a][0]
        self._lo, self._span = lo, span
        self.wrap_lo = ti.Vector.field(dim, self.wide, shape=())
        self.wrap_span = ti.Vector.field(dim, self.wide, shape=())
        self.wrap_lo[None], self.wrap_span[None] = lo, span

    @ti.kernel
    def _wrap(self, s: ti.template(), n: ti.i32):
        for i in range(n):
            for a in ti.static(range(self.dim)):
                span = self.wrap_span[None][a]
                if span < FINITE:
                    lo = self.wrap_lo[None][a]
                    x = ti.cast(s.x[i][a], self.wide)
                    if x < lo:
                        s.x[i][a] = ti.cast(x + span, s.real)
                    elif x >= lo + span:
                        s.x[i][a] = ti.cast(x - span, s.real)

    def after_step(self, sim, dt):
        self._wrap(sim.state, sim.state.n_real)


class Walls(ImageBoundary):
    """Reflecting walls: ``segments`` is a list of (p0, p1, normal_into_fluid[, depth]) — depth is
    the wall's thickness behind the segment, beyond which no ghost is placed (so images of gas on
    one side of a thin wall never reach the other side); ``corners`` a list of (point, n1, n2)
    concave corners (interior angle 90°) that get a point-reflection image."""

    marks_images = True
    conserves_energy = True  # static walls do no work (every wall pair has its mirror partner); they do exert forces

    def __init__(self, dim: int, segments, corners=(), infinite=()):
        if dim != 2:
            raise ValueError("wall segments are 2D; 1D tubes use frozen buffers")
        images = []
        self.segments = []
        for idx, seg in enumerate(segments):
            p0, p1, nrm = (np.asarray(v, float) for v in seg[:3])
            depth = float(seg[3]) if len(seg) > 3 else INF
            nrm = nrm / np.linalg.norm(nrm)
            u = p1 - p0
            L = float(np.linalg.norm(u))
            u = u / L
            R = np.eye(2) - 2.0 * np.outer(nrm, nrm)
            b = 2.0 * (p0 @ nrm) * nrm
            img = {"R": R, "b": b, "slabs": [(p0, nrm)], "depth": depth}
            if idx not in infinite:
                img["extent"] = (p0, u, L)
            images.append(img)
            self.segments.append((p0, p1, nrm))
        for c, n1, n2 in corners:
            c = np.asarray(c, float)
            images.append({"R": -np.eye(2), "b": 2.0 * c,
                           "slabs": [(c, np.asarray(n1, float)), (c, np.asarray(n2, float))]})
        super().__init__(dim, images)
        k = max(1, len(self.segments))
        self.seg = ti.Vector.field(6, self.wide, shape=k)  # p0, p1, n
        arr = np.zeros((k, 6))
        for i, (p0, p1, nrm) in enumerate(self.segments):
            arr[i] = np.concatenate([p0, p1, nrm])
        self.seg.from_numpy(arr)
        self.nseg = len(self.segments)

    def polylines(self):
        """Wall segments as (2, 2) arrays for drawing."""
        return [np.array([p0, p1]) for p0, p1, _ in self.segments]

    @ti.kernel
    def _no_crossing(self, s: ti.template(), n: ti.i32) -> ti.i32:
        """Reflect a particle that moved from the fluid side of a segment to behind it (its start
        xⁿ = x − vΔt, with vel the velocity of that move, which the integrator's update leaves there)."""
        hits = 0
        for i in range(n):
            if s.kind[i] == FLUID:
                for k in range(self.nseg):
                    sg = self.seg[k]
                    p0 = ti.Vector([sg[0], sg[1]])
                    p1 = ti.Vector([sg[2], sg[3]])
                    nrm = ti.Vector([sg[4], sg[5]])
                    x1 = ti.Vector([ti.cast(s.x[i][0], self.wide), ti.cast(s.x[i][1], self.wide)])
                    v = ti.Vector([ti.cast(s.vel[i][0], self.wide), ti.cast(s.vel[i][1], self.wide)])
                    x0 = x1 - v * self.dt_now[None]
                    d0 = (x0 - p0).dot(nrm)
                    d1 = (x1 - p0).dot(nrm)
                    if d0 >= 0.0 and d1 < 0.0:
                        # crossing point inside the segment?
                        f = d0 / (d0 - d1)
                        xc = x0 + f * (x1 - x0)
                        u = p1 - p0
                        t = (xc - p0).dot(u) / u.norm_sqr()
                        if 0.0 <= t <= 1.0:
                            xr = x1 - 2.0 * d1 * nrm
                            s.x[i][0] = ti.cast(xr[0], s.real)
                            s.x[i][1] = ti.cast(xr[1], s.real)
                            # specular reflection of S (so that v follows at the next recovery)
                            Sn = ti.cast(s.S[i][0], self.wide) * nrm[0] + ti.cast(s.S[i][1], self.wide) * nrm[1]
                            if Sn < 0.0:
                                s.S[i][0] = ti.cast(s.S[i][0] - 2.0 * Sn * nrm[0], s.real)
                                s.S[i][1] = ti.cast(s.S[i][1] - 2.0 * Sn * nrm[1], s.real)
                            hits += 1
        return hits

    def after_step(self, sim, dt):
        self.dt_now[None] = dt
        self.crossings = getattr(self, "crossings", 0) + self._no_crossing(sim.state, sim.state.n_real)


class Walls3D(ImageBoundary):
    """Reflecting walls in 3D made of planar rectangles.

    ``faces``: (p0, normal into the fluid, (u1, L1), (u2, L2), depth[, group]) — the rectangle
    p0 + s u1 + t u2, 0 ≤ s ≤ L1, 0 ≤ t ≤ L2 (u1, u2 unit vectors in the plane), imaging gas up
    to ``depth`` in front of it (so its images lie at most ``depth`` behind it); coplanar
    rectangles that tile one face around a hole name the same ``group`` (one image-mask bit:
    see :class:`ImageBoundary`).

    ``edges``: (point, n1, n2, u, L[, depth]) — a concave 90° edge from ``point`` along u over L
    where the faces of normals n1 and n2 meet; its image is the product of the two reflections
    (a rotation by π about the edge), for the particles within reach of both faces.
    ``corners``: (point, n1, n2, n3[, depth]) — a concave corner of three faces, imaged by the
    point reflection x' = 2·point − x.  ``depth`` limits how far in front of its faces an edge
    or corner images gas.  Each element's selection should cover the gas it serves and no
    more: the widest kernel in front of it bounds its image radius (``front_limited``).

    ``outline``: (K, 2) polylines of the walls in the plane z = 0, for drawing.  As in 2D, a
    particle that would end a step behind a face is reflected back, so none ever crosses a
    wall."""

    marks_images = True
    conserves_energy = True
    front_limited = True  # the expanded gas beyond the outer face must not widen the reservoir's images

    def __init__(self, faces, edges=(), corners=(), outline=()):
        images, rows = [], []
        eye = np.eye(3)
        for face in faces:
            p0, nrm, (u1, l1), (u2, l2), depth = face[:5]
            group = face[5] if len(face) > 5 else None
            p0, nrm, u1, u2 = (np.asarray(v, float) for v in (p0, nrm, u1, u2))
            nrm, u1, u2 = (v / np.linalg.norm(v) for v in (nrm, u1, u2))
            if abs(nrm @ u1) > 1e-12 or abs(nrm @ u2) > 1e-12 or abs(u1 @ u2) > 1e-12:
                raise ValueError("a face needs two orthogonal in-plane directions")
            images.append({"R": eye - 2.0 * np.outer(nrm, nrm), "b": 2.0 * (p0 @ nrm) * nrm,
                           "slabs": [(p0, nrm)], "extents": [(p0, u1, float(l1)), (p0, u2, float(l2))],
                           "depth": float(depth), **({"group": group} if group is not None else {})})
            rows.append(np.concatenate([p0, nrm, u1, u2, [l1, l2]]))
        for edge in edges:
            c, n1, n2, u = (np.asarray(v, float) for v in edge[:4])
            R = (eye - 2.0 * np.outer(n1, n1)) @ (eye - 2.0 * np.outer(n2, n2))
            images.append({"R": R, "b": c - R @ c, "slabs": [(c, n1), (c, n2)],
                           "extents": [(c, u / np.linalg.norm(u), float(edge[4]))],
                           "depth": float(edge[5]) if len(edge) > 5 else INF})
        for corner in corners:
            c = np.asarray(corner[0], float)
            images.append({"R": -eye, "b": 2.0 * c, "slabs": [(c, np.asarray(n, float)) for n in corner[1:4]],
                           "depth": float(corner[4]) if len(corner) > 4 else INF})
        super().__init__(3, images)
        k = max(1, len(rows))
        self.face = ti.Vector.field(14, self.wide, shape=k)  # p0, n, u1, u2, L1, L2
        self.face.from_numpy(np.array(rows) if rows else np.zeros((1, 14)))
        self.nface = len(rows)
        self._outline = [np.asarray(o, float) for o in outline]

    @classmethod
    def box(cls, lo, hi):
        """The six walls of the box [lo, hi] (gas inside), with its 12 edges and 8 corners."""
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        eye, size = np.eye(3), hi - lo
        faces, edges, corners = [], [], []
        for a in range(3):
            b, c = [k for k in range(3) if k != a]
            for side, nrm in ((lo, eye[a]), (hi, -eye[a])):
                p0 = lo.copy()
                p0[a] = side[a]
                faces.append((p0, nrm, (eye[b], size[b]), (eye[c], size[c]), INF))
        for a in range(3):  # edges along axis a
            b, c = [k for k in range(3) if k != a]
            for sb in (lo, hi):
                for sc in (lo, hi):
                    p = lo.copy()
                    p[b], p[c] = sb[b], sc[c]
                    nb = eye[b] if sb is lo else -eye[b]
                    nc = eye[c] if sc is lo else -eye[c]
                    edges.append((p, nb, nc, eye[a], size[a]))
        for sx in (lo, hi):
            for sy in (lo, hi):
                for sz in (lo, hi):
                    p = np.array([sx[0], sy[1], sz[2]])
                    corners.append((p, *[eye[k] if s is lo else -eye[k] for k, s in enumerate((sx, sy, sz))]))
        outline = [np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]], [lo[0], lo[1]]])]
        return cls(faces, edges, corners, outline=outline)

    def polylines(self):
        """The walls' cross-section in the plane z = 0, as (K, 2) arrays for drawing."""
        return list(self._outline)

    @ti.kernel
    def _no_crossing(self, s: ti.template(), n: ti.i32) -> ti.i32:
        """Reflect a particle that moved from the fluid side of a face to behind it, where the
        crossing point lies inside the face (as :meth:`Walls._no_crossing`)."""
        hits = 0
        for i in range(n):
            if s.kind[i] == FLUID:
                for k in range(self.nface):
                    f = self.face[k]
                    p0 = ti.Vector([f[0], f[1], f[2]])
                    nrm = ti.Vector([f[3], f[4], f[5]])
                    u1 = ti.Vector([f[6], f[7], f[8]])
                    u2 = ti.Vector([f[9], f[10], f[11]])
                    x1 = ti.Vector([ti.cast(s.x[i][a], self.wide) for a in ti.static(range(3))])
                    v = ti.Vector([ti.cast(s.vel[i][a], self.wide) for a in ti.static(range(3))])
                    x0 = x1 - v * self.dt_now[None]
                    d0 = (x0 - p0).dot(nrm)
                    d1 = (x1 - p0).dot(nrm)
                    if d0 >= 0.0 and d1 < 0.0:
                        xc = x0 + d0 / (d0 - d1) * (x1 - x0)
                        t1 = (xc - p0).dot(u1)
                        t2 = (xc - p0).dot(u2)
                        if 0.0 <= t1 <= f[12] and 0.0 <= t2 <= f[13]:
                            xr = x1 - 2.0 * d1 * nrm
                            Sn = 0.0
                            for a in ti.static(range(3)):
                                s.x[i][a] = ti.cast(xr[a], s.real)
                                Sn += ti.cast(s.S[i][a], self.wide) * nrm[a]
                            if Sn < 0.0:
                                for a in ti.static(range(3)):
                                    s.S[i][a] = ti.cast(s.S[i][a] - 2.0 * Sn * nrm[a], s.real)
                            hits += 1
        return hits

    def after_step(self, sim, dt):
        self.dt_now[None] = dt
        self.crossings = getattr(self, "crossings", 0) + self._no_crossing(sim.state, sim.state.n_real)
