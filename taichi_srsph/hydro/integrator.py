"""Forward Euler (KIS25 §5; docs/method.md §5) and the reductions over particles."""
import taichi as ti

from ..state import FLUID, GHOST


@ti.data_oriented
class Integrator:
    def __init__(self, state):
        self.s = state
        self.dim = state.dim
        self.red = ti.field(state.real, shape=())
        self.red2 = ti.field(state.real, shape=())

    @ti.kernel
    def update(self, count: ti.i32, dt: float):
        """Sᵢ += Δt(νṠ)ᵢ/νᵢ, eᵢ += Δt(νė)ᵢ/νᵢ, xᵢ += vᵢⁿ Δt (fluid particles).

        Frozen buffer particles keep their state and drift with their velocity."""
        for i in range(count):
            dtr = ti.cast(dt, self.s.real)
            if self.s.kind[i] == FLUID:
                self.s.S[i] += dtr * self.s.dS[i] / self.s.nu[i]
                self.s.e[i] += dtr * self.s.de[i] / self.s.nu[i]
            if self.s.kind[i] != GHOST:
                for d in ti.static(range(self.dim)):
                    self.s.x[i][d] += dtr * self.s.vel[i][d]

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
