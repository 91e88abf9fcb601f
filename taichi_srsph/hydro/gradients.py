"""Gradients for the MUSCL reconstruction (docs/method.md §3.4): linearly corrected SPH
gradients of n, P and v, exact for linear fields,

    ∇fᵢ = Bᵢ⁻¹ Σⱼ Vⱼ (fⱼ − fᵢ) ∇W(xᵢ − xⱼ, hᵢ),   Bᵢ = Σⱼ Vⱼ ∇W ⊗ (xⱼ − xᵢ),

and ∇Vᵢ ≈ −Vᵢ² Σⱼ ∇W(xᵢ − xⱼ, hᵢ) for the cubic V² interpolation.
"""
import taichi as ti

from .. import kernel
from ..boundaries import sees

R_DENS = kernel.CUTOFF["density"]


@ti.data_oriented
class Gradients:
    def __init__(self, state, grid):
        self.s, self.g = state, grid
        self.dim, self.vdim = state.dim, state.vdim
        D, real = state.dim, state.real
        self.Sums = ti.types.struct(B=ti.types.matrix(D, D, real), gn=ti.types.vector(D, real),
                                    gp=ti.types.vector(D, real), gV=ti.types.vector(D, real),
                                    gv=ti.types.matrix(state.vdim, D, real))

    @ti.func
    def _terms(self, i, j, ctx, acc):
        h_i, rc2 = ctx
        r = self.s.x[i] - self.s.x[j]
        r2 = r.dot(r)
        if r2 < rc2 and j != i:  # nested: Taichi's `and` evaluates both sides
            if sees(self.s, i, j):
                dw = kernel.grad_w(r, h_i, ti.static(self.dim))
                Vj = self.s.V[j]
                acc.B += Vj * dw.outer_product(-r)
                acc.gn += Vj * (self.s.n[j] - self.s.n[i]) * dw
                acc.gp += Vj * (self.s.p[j] - self.s.p[i]) * dw
                acc.gv += Vj * (self.s.vel[j] - self.s.vel[i]).outer_product(dw)
                acc.gV += dw
        return acc

    @ti.kernel
    def gradients(self, count: ti.i32):
        """grad_n, grad_p, grad_v, grad_V of the first ``count`` particles (B is inverted only
        where it is well conditioned: |det B| > 10⁻⁶, ≈ 1 on a full neighbourhood)."""
        D = ti.static(self.dim)
        for i in range(count):
            h_i = self.s.h[i]
            rc2 = (R_DENS * h_i) ** 2
            zero = self.Sums(B=ti.Matrix.zero(self.s.real, D, D), gn=ti.Vector.zero(self.s.real, D),
                             gp=ti.Vector.zero(self.s.real, D), gV=ti.Vector.zero(self.s.real, D),
                             gv=ti.Matrix.zero(self.s.real, self.vdim, D))
            acc = self.g.gather(self.s.x[i], R_DENS * h_i, self._terms, i, (h_i, rc2), zero)
            B, gn, gp, gv = acc.B, acc.gn, acc.gp, acc.gv
            det = B.determinant()
            if ti.abs(det) > 1e-6:
                Binv = B.inverse()
                gn = Binv @ gn
                gp = Binv @ gp
                gv = gv @ Binv.transpose()
            self.s.grad_n[i], self.s.grad_p[i], self.s.grad_v[i] = gn, gp, gv
            self.s.grad_V[i] = -self.s.V[i] ** 2 * acc.gV
