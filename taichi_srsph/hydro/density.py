"""Smoothing length and particle volume: the volume-based variable h (KIS25 §2.3;
docs/method.md §2.3).

    V*ᵢ = [Σⱼ W(xᵢ − xⱼ, C_smooth hᵢ)]⁻¹,   hᵢ ← η V*ᵢ^{1/d}   (capped at h_max_abs),
    Vᵢ  = [Σⱼ W(xᵢ − xⱼ, hᵢ)]⁻¹ (j = i included),   Nᵢ = νᵢ / Vᵢ.

Sums run over the neighbours within 3 × the kernel width that i sees (wall images only in
front of their own element: :func:`taichi_srsph.boundaries.sees`).
"""
import taichi as ti

from .. import fmath, kernel
from ..boundaries import sees
from ..state import FLUID

R_DENS = kernel.CUTOFF["density"]


@ti.data_oriented
class Density:
    def __init__(self, state, grid, numerics):
        self.s, self.g, self.num = state, grid, numerics
        self.dim = state.dim
        self.h_max_abs = ti.field(state.real, shape=())  # cap on h (free edges)
        self.h_max_abs[None] = 1e30
        self.red = ti.field(state.real, shape=())

    @ti.func
    def _w(self, i, j, ctx, acc):
        """+ W(xᵢ − xⱼ, h) for a neighbour within the cut-off that i sees; ctx = (h, cut-off²)."""
        h, rc2 = ctx
        r = self.s.x[i] - self.s.x[j]
        r2 = r.dot(r)
        if r2 < rc2:  # nested: Taichi's `and` evaluates both sides
            if sees(self.s, i, j):
                acc += kernel.w(r2, h, self.dim)
        return acc

    @ti.kernel
    def smoothing_length(self, count: ti.i32) -> float:
        """One update hᵢ ← η V*ᵢ^{1/d} for fluid particles; returns the largest relative change
        of h (the t = 0 iteration stops on it)."""
        cs_fac = ti.static(self.num.c_smooth)
        self.red[None] = 0.0
        for i in range(count):
            if self.s.kind[i] == FLUID:
                hs = cs_fac * self.s.h[i]
                rc2 = (R_DENS * hs) ** 2
                acc = self.g.gather(self.s.x[i], R_DENS * hs, self._w, i, (hs, rc2), 0.0)
                h_new = ti.min(self.num.eta * fmath.root(1.0 / acc, self.dim), self.h_max_abs[None])
                ti.atomic_max(self.red[None], ti.abs(h_new / self.s.h[i] - 1.0))
                self.s.h[i] = h_new
        return self.red[None]

    @ti.kernel
    def density(self, count: ti.i32):
        """Vᵢ and Nᵢ = νᵢ/Vᵢ of fluid particles."""
        for i in range(count):
            if self.s.kind[i] == FLUID:
                h_i = self.s.h[i]
                rc2 = (R_DENS * h_i) ** 2
                acc = self.g.gather(self.s.x[i], R_DENS * h_i, self._w, i, (h_i, rc2), 0.0)
                self.s.V[i] = 1.0 / acc
                self.s.N[i] = self.s.nu[i] * acc
