"""The Courant time step (KIS25 §5; docs/method.md §5).

    Δt = C_CFL minᵢ hᵢ / sᵢ  over fluid particles,

with sᵢ = c_s,ᵢ (``dt_frame=lab``, the paper's; ``dt_signal``: at least |vᵢ|) or, in 1D
(``dt_frame=comoving``), the speed of sound relative to the particle plus the fastest approach of
a neighbour within 3hᵢ (:func:`comoving_sound_speed`, :meth:`TimeStep.approach_speed`).
"""
import taichi as ti

from .. import kernel
from ..boundaries import sees
from ..state import FLUID

R_DENS = kernel.CUTOFF["density"]


def comoving_sound_speed(vx, vt2, one_m_v2, cs):
    """max± |λ± − vˣ|: the lab-frame speed of sound relative to a fluid element moving at (vˣ, vᵗ)
    along x (1D), from the characteristic speeds (Pons, Martí & Müller 2000; docs/method.md §3.3)

        λ± = [vˣ(1 − c²) ± c R]/(1 − v²c²),  R = √((1 − v²)(1 − vₓ² − vₜ²c²)),
        λ± − vˣ = c (±R − vˣ c (1 − v²))/(1 − v²c²),

    written with 1 − v² = 1/γ² so that it keeps its digits as v → 1.  At rest it is c; it falls as
    c/(γ²(1 ∓ vc)) for fast flow: time dilation and length contraction of the element, which is
    what bounds an explicit Lagrangian step (Δt ∝ γ² h/c instead of h/c).  Plain arithmetic: the
    kernels (as ``_comoving_cs``) and the NumPy tests use the same code."""
    R = (one_m_v2 * (one_m_v2 + vt2 * (1.0 - cs * cs))) ** 0.5
    return cs * (R + abs(vx) * cs * one_m_v2) / (1.0 - cs * cs + cs * cs * one_m_v2)


_comoving_cs = ti.func(comoving_sound_speed)


@ti.data_oriented
class TimeStep:
    def __init__(self, state, grid, numerics):
        self.s, self.g, self.num = state, grid, numerics
        self.dim = state.dim
        self.red = ti.field(state.real, shape=())

    @ti.kernel
    def timestep(self, count: ti.i32) -> float:
        """Δt = C_CFL minᵢ hᵢ/sᵢ over fluid particles (module docstring)."""
        self.red[None] = 1e30
        for i in range(count):
            if self.s.kind[i] == FLUID:
                sig = self.s.cs[i]
                if ti.static(self.num.dt_frame == "comoving"):
                    sig = _comoving_cs(self.s.vel[i][0], self.s.vel[i].dot(self.s.vel[i]) - self.s.vel[i][0] ** 2,
                                       1.0 / self.s.lorentz[i] ** 2, self.s.cs[i]) + self.approach_speed(i)
                if ti.static(self.num.dt_signal):
                    sig = ti.max(sig, ti.sqrt(self.s.vel[i].dot(self.s.vel[i])))
                ti.atomic_min(self.red[None], self.s.h[i] / ti.max(sig, 1e-30))
        return self.num.cfl * self.red[None]

    @ti.func
    def _approach(self, i, j, rc2, out):
        r = self.s.x[i] - self.s.x[j]
        r2 = r.dot(r)
        if r2 < rc2 and j != i:  # nested: Taichi's `and` evaluates both sides
            if sees(self.s, i, j):
                dv = ti.Vector([self.s.vel[j][d] - self.s.vel[i][d] for d in range(self.dim)])
                out = ti.max(out, dv.dot(r) / ti.sqrt(r2))
        return out

    @ti.func
    def approach_speed(self, i):
        """maxⱼ (vⱼ − vᵢ)·(xᵢ − xⱼ)/|xᵢ − xⱼ| ≥ 0 over neighbours within 3hᵢ: how fast the
        nearest gas closes in on particle i in the lab frame."""
        rc2 = (R_DENS * self.s.h[i]) ** 2
        return self.g.gather(self.s.x[i], R_DENS * self.s.h[i], self._approach, i, rc2, 0.0)
