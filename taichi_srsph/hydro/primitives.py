"""Primitive recovery of every fluid particle and the check of its state (KIS25 §4;
docs/method.md §4): (S, e, N) → (γ, v, H, n, P, c_s) by :func:`taichi_srsph.con2prim.primitives`.
"""
import taichi as ti

from .. import con2prim
from ..state import FLUID


@ti.data_oriented
class Primitives:
    def __init__(self, state, gamma_ad: float):
        self.s = state
        self.gamma_ad = float(gamma_ad)
        self.red_i = ti.field(ti.i32, shape=())

    @ti.kernel
    def primitives(self, count: ti.i32) -> ti.i32:
        """Recover the primitives of fluid particles; returns the highest bad slot or −1.

        A state is bad when |v| ≥ 1, n ≤ 0, P < 0, γ < 1, c_s < 0, e ≤ 0 or anything is not
        finite: the floors of con2prim must not hide a corrupted state."""
        self.red_i[None] = -1
        for i in range(count):
            if self.s.kind[i] == FLUID:
                lorentz, H, vfac, n, p, cs = con2prim.primitives(self.s.S[i].dot(self.s.S[i]), self.s.e[i], self.s.N[i],
                                                                 self.gamma_ad)
                self.s.lorentz[i], self.s.H[i], self.s.n[i], self.s.p[i], self.s.cs[i] = lorentz, H, n, p, cs
                self.s.vel[i] = vfac * self.s.S[i]
                v2 = self.s.vel[i].dot(self.s.vel[i])
                ok = (v2 < 1.0) and (n > 0.0) and (p >= 0.0) and (lorentz >= 1.0) and (cs >= 0.0) \
                    and (self.s.e[i] > 0.0) and (self.s.e[i] < 1e300)
                if not ok or not (ti.abs(p) < 1e300 and ti.abs(lorentz) < 1e300):
                    ti.atomic_max(self.red_i[None], i)
        return self.red_i[None]
