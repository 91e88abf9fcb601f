"""The update (forward Euler for S and e, KIS25 §5; positions by the ``drift`` rule, docs/method.md §5)
and the reductions over particles."""
import taichi as ti

from .. import con2prim
from ..state import FLUID, GHOST


@ti.data_oriented
class Integrator:
    def __init__(self, state, numerics, gamma_ad: float):
        self.s, self.num = state, numerics
        self.dim = state.dim
        self.gamma_ad = float(gamma_ad)
        self.red = ti.field(state.real, shape=())
        self.red2 = ti.field(state.real, shape=())

    @ti.kernel
    def update(self, count: ti.i32, dt: float):
        """Sᵢ += Δt(νṠ)ᵢ/νᵢ, eᵢ += Δt(νė)ᵢ/νᵢ (forward Euler, KIS25 §5), then the positions:

        * ``drift=euler`` (KIS25 §5): xᵢ += vᵢⁿ Δt;
        * ``drift=trapezoid``: xᵢ += ½(vᵢⁿ + vᵢⁿ⁺¹) Δt, with vⁿ⁺¹ = v(Sⁿ⁺¹, eⁿ⁺¹) (the per-baryon
          S and e fix v without N, :mod:`taichi_srsph.con2prim`): I02's time-centred ẋ;
        * ``scheme=standard`` (forces of tⁿ): xᵢ += vᵢⁿ⁺¹ Δt, kick then drift (leapfrog).

        With the half-step states the forces are centred at tⁿ⁺½.  For one sound mode of
        frequency ω (z = ωΔt), ξ̈ = −ω²ξ with the force taken at ξⁿ + ½Δt vⁿ, the Euler drift
        amplifies the displacement–velocity pair by √(1 + z²/2) per step and the trapezoid keeps
        it (a velocity-Verlet pair): long waves, which the upwinding hardly damps, grow under the
        Euler drift wherever the gas runs at the full Courant number (docs/method.md §5).  Frozen
        buffer particles keep their state and drift with their (constant) velocity."""
        for i in range(count):
            dtr = ti.cast(dt, self.s.real)
            if self.s.kind[i] == FLUID:
                self.s.S[i] += dtr * self.s.dS[i] / self.s.nu[i]
                self.s.e[i] += dtr * self.s.de[i] / self.s.nu[i]
            if self.s.kind[i] != GHOST:
                u = self.s.vel[i]
                if ti.static(self.num.scheme == "standard" or self.num.drift == "trapezoid"):
                    if self.s.kind[i] == FLUID:
                        S = self.s.S[i]
                        _, _, vfac, _, _, _ = con2prim.primitives(S.dot(S), self.s.e[i], self.s.N[i], self.gamma_ad)
                        if ti.static(self.num.scheme == "standard"):
                            u = vfac * S  # kick, then drift with vⁿ⁺¹ (leapfrog)
                        else:
                            u = 0.5 * (u + vfac * S)
                        # until the next primitive recovery vel holds the velocity the particle
                        # moved with (the walls' crossing test reconstructs xⁿ from it)
                        self.s.vel[i] = u
                for d in ti.static(range(self.dim)):
                    self.s.x[i][d] += dtr * u[d]

    @ti.kernel
    def _h_range(self, count: ti.i32):
        self.red[None] = 1e30
        self.red2[None] = 0.0
        for i in range(count):
            ti.atomic_min(self.red[None], self.s.h[i])
            ti.atomic_max(self.red2[None], self.s.h[i])

    def h_range(self, count: int):
        """(min h, max h) over the first ``count`` particles."""
        self._h_range(count)
        return float(self.red[None]), float(self.red2[None])

    @ti.kernel
    def _lorentz_max(self, count: ti.i32):
        self.red2[None] = 0.0
        for i in range(count):
            ti.atomic_max(self.red2[None], self.s.lorentz[i])

    def lorentz_max(self, count: int) -> float:
        """Largest Lorentz factor over the first ``count`` particles (a device reduction)."""
        self._lorentz_max(count)
        return float(self.red2[None])
