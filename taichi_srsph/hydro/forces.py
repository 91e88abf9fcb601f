"""Pair forces (KIS25 §2.4; docs/method.md §2.5).  With r_ij = xᵢ − xⱼ, e_ij = r_ij/|r_ij|,
K_ij = W(r, √2hᵢ)/hᵢ² + W(r, √2hⱼ)/hⱼ² and V²ᵢⱼ = ½[V²ᵢⱼ(hᵢ) + V²ᵢⱼ(hⱼ)]:

    νᵢ dSᵢ/dt = Σⱼ P*ᵢⱼ V²ᵢⱼ K_ij r_ij,       νᵢ deᵢ/dt = Σⱼ P*ᵢⱼ v*ᵢⱼ |r_ij| V²ᵢⱼ K_ij.

Each unordered pair is solved once, in a canonical orientation (the lower slot is the "right"
state), into a pair list: the pairs of particle i with partners j > i are counted, the counts
scanned into offsets (:mod:`taichi_srsph.scan`), and each pair's P*V²K and v* stored in i's slice,
in i's neighbour-visiting order (so the gather for j finds the pair in i's slice by bisection).
Both members then read the same two numbers with opposite signs, so Σν**S** and Σνe are conserved
to round-off for any Δt and any h.  Pairs are those within 3√2 max(hᵢ, hⱼ) with at least one
fluid member that see each other (:func:`taichi_srsph.boundaries.sees`); the work of a pair with
a wall image is cancelled by its mirror partner, so static walls do no work.

**Blocks.**  The pair list is the largest allocation of a run (≈ 27 pairs per particle in 2D).
Particles are handled in blocks of ``pair_block`` consecutive slots (numerics key): the gather
of block [a, b) needs the slices of its members and of every lower partner, i.e. of the slots
[w, b) with w the lowest neighbour candidate of its fluid particles (:meth:`Grid.lowest_slot`).
The list holds one such window at a time; the pairs of [w, a), solved with the block before, are
solved again.  A pair's terms are a function of the pair alone, so every block size gives the
same forces bit for bit; a run of at most ``pair_block`` slots is one block.
"""
import taichi as ti

from .. import backend, kernel
from ..boundaries import sees
from ..scan import Scan
from ..state import FLUID, PAIRS_SMALL, padded
from .standard import StandardPairs

R_FORCE = kernel.CUTOFF["force"]
#: particles whose pair list (≲ 10³ pairs each) a 32-bit offset can address
MAX_PARTICLES_I32 = 2 ** 31 // 1024


@ti.data_oriented
class PairList:
    """Per pair: the partner slot j, P*V²K and v* (``capacity`` pairs)."""

    def __init__(self, capacity: int, real):
        self.capacity = capacity
        self.pj = ti.field(ti.i32, shape=capacity)
        self.pc = ti.field(real, shape=capacity)
        self.pv = ti.field(real, shape=capacity)


@ti.data_oriented
class PairForces:
    def __init__(self, state, grid, numerics, gamma_ad: float, solver, reconstruction):
        self.s, self.g, self.num = state, grid, numerics
        # slots per block of the pair pass (module docstring); 0: one block
        self.block = int(numerics.pair_block) or state.capacity
        n_blocks = -(-state.capacity // self.block)
        self.block_lo = ti.field(ti.i32, shape=n_blocks)  # lowest neighbour candidate per block
        self.dim, self.vdim = state.dim, state.vdim
        self.gamma_ad = float(gamma_ad)
        self.solver = solver  # a ti.func with the registry's pair signature
        self.recon = reconstruction
        self.standard = StandardPairs(state, numerics, gamma_ad)  # scheme=standard
        self.red_i = ti.field(ti.i32, shape=())
        self.npair = ti.field(ti.i32, shape=state.capacity)
        # pair offsets: 64-bit where the device has it (the pair count passes 2³¹ near 10⁷
        # particles in 2D); 32-bit integers bound the particle count
        self.offset_type = ti.i64 if backend.current().i64 else ti.i32
        if self.offset_type == ti.i32 and state.capacity > MAX_PARTICLES_I32:
            raise backend.BackendUnavailable(
                f"this device has no 64-bit integers, which runs of more than {MAX_PARTICLES_I32} "
                f"particles need for their pair list")
        self.poff = ti.field(self.offset_type, shape=state.capacity + 1)
        self.pair_scan = Scan(state.capacity, self.offset_type)
        self.Sums = ti.types.struct(fS=ti.types.vector(state.vdim, state.real), fe=state.real, m=self.offset_type)
        self.window = ti.field(self.offset_type, shape=n_blocks)  # pairs of each block's window
        self.lists = None
        self.n_pairs = 0
        self.n_solved = 0  # pairs solved in the last force pass (windows overlap: ≥ n_pairs)
        self.n_window = 0  # pairs of its largest block window: what the pair list must hold

    @property
    def pj(self):
        return self.lists.pj

    @property
    def pc(self):
        return self.lists.pc

    @property
    def pv(self):
        return self.lists.pv

    @ti.func
    def is_pair(self, i, j):
        """Symmetric pair criterion: within 3√2·max(hᵢ, hⱼ), at least one member is fluid, and
        each sees the other."""
        # nested tests: Taichi's `and` evaluates both sides, and most candidates a neighbour loop
        # visits fail the distance test
        ok = False
        r = self.s.x[i] - self.s.x[j]
        rc = R_FORCE * ti.max(self.s.h[i], self.s.h[j])
        if r.dot(r) < rc * rc:
            if self.s.kind[i] == FLUID or self.s.kind[j] == FLUID:
                ok = sees(self.s, i, j) and sees(self.s, j, i)
        return ok

    @ti.func
    def reach(self, i):
        """How far i's partners can be: the force cut-off of the widest kernel near i."""
        return R_FORCE * ti.max(self.s.h[i], self.g.h_near(self.s.x[i]))

    @ti.func
    def pair(self, i, j, r, dt):
        """Riemann problem between i (right state) and j (left state) along e = (xᵢ−xⱼ)/|r|
        (``scheme=standard``: the standard-SPH pair terms of :mod:`.standard` instead).

        Returns (P* V² K, v*): the momentum term is that times r, the energy term times v*|r|."""
        ds = ti.sqrt(r.dot(r))
        e = r / ds
        ev = ti.Vector.zero(self.s.real, self.vdim)
        for d in ti.static(range(self.dim)):
            ev[d] = e[d]
        v2, sstar = self.recon.v2_interp(self.s.V[i], self.s.V[j], self.s.grad_V[i].dot(e),
                                         self.s.grad_V[j].dot(e), ds, self.s.h[i], self.s.h[j])
        p_star = 0.0
        v_star = 0.0
        if ti.static(self.num.scheme == "standard"):
            p_star, v_star = self.standard.terms(i, j, ev)
        else:
            p_jump = self.recon.pressure_jump(self.s.p[i], self.s.p[j])
            n_l, p_l, u_l, vt_j, n_r, p_r, u_r, vt_i = self.recon.states(i, j, e, ev, ds, sstar, p_jump, dt)
            p_star, v_star = self.solver(n_l, p_l, u_l, vt_j, n_r, p_r, u_r, vt_i, self.gamma_ad)
            p_star, v_star = self.recon.dissipation(i, j, p_jump, p_star, v_star, p_l, p_r, u_l, u_r)
        r2 = ds * ds
        K = kernel.force_weight(r2, self.s.h[i], self.dim) + kernel.force_weight(r2, self.s.h[j], self.dim)
        return p_star * v2 * K, v_star

    # ---- the three passes over i's partners -------------------------------------------------
    @ti.func
    def _count(self, i, j, ctx, c):
        if j > i:
            if self.is_pair(i, j):
                c += 1
        return c

    @ti.func
    def _solve(self, i, j, ctx, m):
        dt, lists = ctx
        if j > i:
            if self.is_pair(i, j):
                coef, v_star = self.pair(i, j, self.s.x[i] - self.s.x[j], dt)
                lists.pj[m] = j
                lists.pc[m] = coef
                lists.pv[m] = v_star
                m += 1
        return m

    @ti.func
    def _slot_of(self, j, i, lists, base):
        """The slot of partner i in j's slice (list position poff[j] − base), or −1: the slice
        is in j's visiting order (:meth:`Grid.visit_key_less`), so a bisection finds it."""
        lo = self.poff[j] - base
        end = lo + self.npair[j]
        hi = end
        while lo < hi:
            mid = lo + (hi - lo) // 2
            if self.g.visit_key_less(lists.pj[mid], i):
                lo = mid + 1
            else:
                hi = mid
        q = ti.cast(-1, self.offset_type)  # offsets may be 64-bit
        if lo < end:
            if lists.pj[lo] == i:
                q = lo
        return q

    @ti.func
    def _gather(self, i, j, ctx, acc):
        lists, base = ctx
        if j != i:
            if self.is_pair(i, j):
                coef = 0.0
                v_star = 0.0
                sign = 1.0
                rr = self.s.x[i] - self.s.x[j]
                if j > i:
                    coef, v_star = lists.pc[acc.m], lists.pv[acc.m]
                    acc.m += 1
                else:  # stored in j's slice
                    sign = -1.0
                    rr = self.s.x[j] - self.s.x[i]
                    q = self._slot_of(j, i, lists, base)
                    if q >= 0:
                        coef, v_star = lists.pc[q], lists.pv[q]
                    else:  # cannot happen: the pair criterion is symmetric
                        self.red_i[None] = i
                for d in ti.static(range(self.dim)):
                    acc.fS[d] += sign * coef * rr[d]
                acc.fe += sign * coef * v_star * ti.sqrt(rr.dot(rr))
        return acc

    @ti.kernel
    def _count_pairs(self, count: ti.i32):
        for i in range(count):
            self.npair[i] = self.g.gather(self.s.x[i], self.reach(i), self._count, i, 0, 0)

    @ti.kernel
    def _block_lows(self, count: ti.i32, block: ti.i32):
        """block_lo[k] = the lowest slot a fluid particle of block k visits (at most the block's
        first slot)."""
        for k in range((count + block - 1) // block):
            self.block_lo[k] = k * block
        for i in range(count):
            if self.s.kind[i] == FLUID:  # only fluid particles gather
                low = self.g.lowest_slot(self.s.x[i], self.reach(i), i)
                if low < (i // block) * block:
                    ti.atomic_min(self.block_lo[i // block], low)

    @ti.kernel
    def _window(self, count: ti.i32, block: ti.i32):
        """The pair count of each block's window [w, b) (module docstring; no atomics: some
        devices have no 64-bit ones)."""
        for k in range((count + block - 1) // block):
            end = ti.min(count, (k + 1) * block)
            self.window[k] = self.poff[end] - self.poff[self.block_lo[k]]

    @ti.kernel
    def _solve_pairs(self, lo: ti.i32, hi: ti.i32, dt: float, lists: ti.template()):
        """Riemann problem of every pair (i < j) of the slots [lo, hi), stored in i's slice
        (list position poff[i] − poff[lo]): j, P*V²K, v*."""
        base = self.poff[lo]
        for i in range(lo, hi):
            self.g.gather(self.s.x[i], self.reach(i), self._solve, i, (ti.cast(dt, self.s.real), lists),
                          self.poff[i] - base)

    @ti.kernel
    def _accumulate(self, lo: ti.i32, a: ti.i32, b: ti.i32, lists: ti.template()):
        """νᵢṠᵢ = Σⱼ P*V²K r_ij, νᵢėᵢ = Σⱼ P*v*|r_ij|V²K for the slots [a, b): each pair term read
        from the lower slot's slice (the same numbers for i and j, with opposite signs: exact
        antisymmetry); the list holds the window [lo, b)."""
        base = self.poff[lo]
        for i in range(a, b):
            if self.s.kind[i] == FLUID:
                zero = self.Sums(fS=ti.Vector.zero(self.s.real, self.vdim), fe=0.0, m=self.poff[i] - base)
                acc = self.g.gather(self.s.x[i], self.reach(i), self._gather, i, (lists, base), zero)
                self.s.dS[i] = acc.fS
                self.s.de[i] = acc.fe

    def forces(self, count: int, dt: float):
        """Accumulate νᵢ dSᵢ/dt and νᵢ deᵢ/dt for fluid particles: count pairs, then block by
        block solve each unordered pair of the block's window once into the pair list and gather
        per particle of the block."""
        block = self.block
        self._count_pairs(count)
        total = self.pair_scan.exclusive(self.npair, self.poff, count, total=True)
        blocks = [(0, 0, count)]
        need = solved = total
        if count > block:
            self._block_lows(count, block)
            lows = self.block_lo.to_numpy()
            blocks = [(int(lows[k]), k * block, min(count, (k + 1) * block)) for k in range(-(-count // block))]
            self._window(count, block)
            sizes = self.window.to_numpy()[: len(blocks)]
            need, solved = int(sizes.max()), int(sizes.sum())
        if self.lists is None or need > self.lists.capacity:
            self.lists = PairList(padded(int(1.3 * need) + 1024, PAIRS_SMALL), self.s.real)
        self.n_pairs, self.n_solved, self.n_window = total, solved, need
        self.red_i[None] = -1
        for w, a, b in blocks:
            self._solve_pairs(w, b, dt, self.lists)
            self._accumulate(w, a, b, self.lists)
        if self.red_i[None] >= 0:
            raise RuntimeError(f"pair list inconsistent at slot {self.red_i[None]} (neighbour reach too short)")
