"""The states of a pair's Riemann problem (docs/method.md §2.4, §3.2, §3.4).

* **V²ᵢⱼ interpolation** (I02; KIS25 §2.4): V²ᵢⱼ = ½[V²ᵢⱼ(hᵢ) + V²ᵢⱼ(hⱼ)], the mean of V(s)² over
  the Gaussian of width h/2 along the pair, with V(s) linear or Hermite cubic between the two
  particles (``interp``; ``mean`` is the cheap ½(Vᵢ² + Vⱼ²), not the paper's), and the mean
  interface position s*ᵢⱼ.
* **MUSCL states** (``recon=muscl``): n, P and vⁿ of each side evaluated at the interface from
  the particle's gradient, where the monotonicity switch allows it (KIS25 §3.4: C_shock e·(vⱼ −
  vᵢ) ≤ min c_s, sign per ``switch``; never across a pressure jump |ln Pᵢ/Pⱼ| > C_cd ln 10), with
  the I02 limiter (no reconstruction of a variable whose two slopes disagree in sign, the result
  bounded by the two particle values) and the half-step predictor (``predictor``: the I02 shift
  ±c_sΔt/2 of the sampling point, or Hancock: +½Δt × the particle's Lagrangian rates).
* **Balsara dissipation** (``dissipation=balsara``, Balsara 1995, not in KIS25): p*, v* blended
  towards the pair means by f = |∇·v|/(|∇·v| + |∇×v|), except across pressure jumps.
"""
import math

import taichi as ti

from .. import fmath
from ..riemann.exact import _eps


def lagrangian_rates(n, w, c2, D, gp, v, ev):
    """(dn/dt, dP/dt, ev·dv/dt) along a fluid element's path (d/dt = ∂t + v·∇), from the local
    gradients: SR Euler in primitive form, with w = nH, c² = c_s², D = ∇·v, g = v·∇P:

        dP/dt = −c² (w D − g/γ²)/(1 − v²c²)          (entropy: dP/dt = Γ(P/n) dn/dt)
        dn/dt = −n (D − g/(wγ²))/(1 − v²c²)          (baryons: d(γn)/dt = −γn D)
        w γ² dv/dt = −∇P − v (dP/dt − g)             (momentum, with ∂t P = dP/dt − g)

    The MUSCL–Hancock predictor in Lagrangian form (``predictor=hancock``): it vanishes for a
    steady shear (D = 0, ∇P = 0), where a shift of the sampling point (I02) treats every slope as
    a sound wave.  Plain arithmetic and ``.dot``: used by the Taichi kernels (as ``_rates``) and
    by the NumPy tests alike."""
    g = v.dot(gp)
    v2 = v.dot(v)
    g2 = g * (1.0 - v2)  # g/γ²
    den = 1.0 - v2 * c2
    pdot = -c2 * (w * D - g2) / den
    ndot = -n * (D - g2 / w) / den
    udot = -(ev.dot(gp) + ev.dot(v) * (pdot - g)) * (1.0 - v2) / w
    return ndot, pdot, udot


_rates = ti.func(lagrangian_rates)


@ti.data_oriented
class Reconstruction:
    def __init__(self, state, numerics):
        self.s, self.num = state, numerics
        self.dim, self.vdim = state.dim, state.vdim

    @ti.func
    def v2_interp(self, Vi, Vj, dVi, dVj, ds, hi, hj):
        """V²ᵢⱼ = ½[V²ᵢⱼ(hᵢ)+V²ᵢⱼ(hⱼ)] and the mean interface position s*ᵢⱼ (docs/method.md §2.4)."""
        v2 = 0.0
        sstar = 0.0
        if ti.static(self.num.interp == "mean"):
            v2 = 0.5 * (Vi * Vi + Vj * Vj)  # cheap variant, not the paper's
        else:
            A = 0.0
            B = 0.0
            C = (Vi - Vj) / ds
            D = 0.5 * (Vi + Vj)
            if ti.static(self.num.interp == "cubic"):
                if dVi * dVj >= 0.0:  # Hermite cubic; linear fallback on opposite slopes
                    A = -2.0 * (Vi - Vj) / ds ** 3 + (dVi + dVj) / ds ** 2
                    B = 0.5 * (dVi - dVj) / ds
                    C = 1.5 * (Vi - Vj) / ds - 0.25 * (dVi + dVj)
                    D = 0.5 * (Vi + Vj) - 0.125 * (dVi - dVj) * ds
            for q in ti.static(range(2)):
                h = hi if q == 0 else hj
                h2 = h * h
                m = ((15.0 / 64.0) * h2 ** 3 * A * A + (3.0 / 16.0) * h2 * h2 * (2.0 * A * C + B * B)
                     + 0.25 * h2 * (2.0 * B * D + C * C) + D * D)
                num = (15.0 / 32.0) * h2 ** 3 * A * B + (3.0 / 8.0) * h2 * h2 * (A * D + B * C) \
                    + 0.5 * h2 * C * D
                v2 += 0.5 * m
                sstar += 0.5 * num / m
        return v2, sstar

    @ti.func
    def pressure_jump(self, p_r, p_l):
        """The C_cd switch: |ln(P_R/P_L)| > C_cd ln 10 (read by the MUSCL switch and by Balsara)."""
        return ti.abs(fmath.log(p_r / p_l)) > self.num.c_cd * ti.static(math.log(10.0))

    @ti.func
    def states(self, i, j, e, ev, ds, sstar, p_jump, dt):
        """(n, P, vⁿ, vᵗ) of the left (j) and right (i) state along e: the particles' values, or
        their MUSCL reconstruction at the interface (module docstring) where it is allowed and
        stays physical (n, P > 0, |v| < 1)."""
        vn_i = self.s.vel[i].dot(ev)
        vn_j = self.s.vel[j].dot(ev)
        vt_i = ti.sqrt(ti.max((self.s.vel[i] - vn_i * ev).norm_sqr(), 0.0))
        vt_j = ti.sqrt(ti.max((self.s.vel[j] - vn_j * ev).norm_sqr(), 0.0))
        n_r, p_r, u_r = self.s.n[i], self.s.p[i], vn_i
        n_l, p_l, u_l = self.s.n[j], self.s.p[j], vn_j
        if ti.static(self.num.recon == "muscl"):
            # monotonicity switch (KIS25 §3.4; sign per docs/method.md §3.4: compression = I02)
            approach = e.dot(ti.Vector([self.s.vel[j][d] - self.s.vel[i][d] for d in range(self.dim)]))
            if ti.static(self.num.switch == "expansion"):
                approach = -approach
            elif ti.static(self.num.switch == "both"):
                approach = ti.abs(approach)
            csmin = ti.min(self.s.cs[i], self.s.cs[j])
            smooth = (self.num.c_shock * approach <= csmin) and not p_jump
            if smooth:
                if ti.static(self.num.interface == "midpoint"):
                    sstar = 0.0
                shift_i = sstar - 0.5 * ds
                shift_j = sstar + 0.5 * ds
                if ti.static(self.num.halfstep and self.num.predictor == "shift"):
                    # I02 domain-of-dependence shift
                    shift_i += 0.5 * self.s.cs[i] * dt
                    shift_j -= 0.5 * self.s.cs[j] * dt
                dn_i, dn_j = self.s.grad_n[i].dot(e), self.s.grad_n[j].dot(e)
                dp_i, dp_j = self.s.grad_p[i].dot(e), self.s.grad_p[j].dot(e)
                du_i = ev.dot(self.s.grad_v[i] @ e)
                du_j = ev.dot(self.s.grad_v[j] @ e)
                # Hancock predictor: + ½Δt × the Lagrangian rate of each particle's state
                tn_i, tp_i, tu_i, tn_j, tp_j, tu_j = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
                if ti.static(self.num.halfstep and self.num.predictor == "hancock"):
                    tn_i, tp_i, tu_i = self.rates(i, ev, 0.5 * dt)
                    tn_j, tp_j, tu_j = self.rates(j, ev, 0.5 * dt)
                nr = self.limited(n_r, n_l, dn_i, dn_j, shift_i, tn_i)
                nl = self.limited(n_l, n_r, dn_j, dn_i, shift_j, tn_j)
                pr = self.limited(p_r, p_l, dp_i, dp_j, shift_i, tp_i)
                pl = self.limited(p_l, p_r, dp_j, dp_i, shift_j, tp_j)
                ur = self.limited(u_r, u_l, du_i, du_j, shift_i, tu_i)
                ul = self.limited(u_l, u_r, du_j, du_i, shift_j, tu_j)
                # SR safety: positive n, P and subluminal states, else first order
                if nr > 0.0 and nl > 0.0 and pr > 0.0 and pl > 0.0 and \
                        ur * ur + vt_i * vt_i < 1.0 and ul * ul + vt_j * vt_j < 1.0:
                    n_r, p_r, u_r, n_l, p_l, u_l = nr, pr, ur, nl, pl, ul
        return n_l, p_l, u_l, vt_j, n_r, p_r, u_r, vt_i

    @ti.func
    def limited(self, f_own, f_other, d_own, d_other, shift, dt_term):
        """f_own + d_own·shift (+ the time term), with the I02 sign check on the slopes, bounded by
        the two particle values."""
        out = f_own + dt_term
        # a slope whose change over the pair is below the round-off of the values is noise (the
        # gradient of a uniform field): it counts as zero, so its sign decides nothing
        noise = ti.static(64.0 * _eps()) * (ti.abs(f_own) + ti.abs(f_other))
        if d_own * d_other > 0.0 and ti.abs(d_own * shift) > noise and ti.abs(d_other * shift) > noise:
            out += d_own * shift
        return ti.min(ti.max(out, ti.min(f_own, f_other)), ti.max(f_own, f_other))

    @ti.func
    def rates(self, i, ev, tau):
        """τ × (dn/dt, dP/dt, e·dv/dt) of particle i from its gradients (:func:`lagrangian_rates`)."""
        D = 0.0
        for d in ti.static(range(self.dim)):
            D += self.s.grad_v[i][d, d]
        gp = ti.Vector.zero(self.s.real, self.vdim)
        for d in ti.static(range(self.dim)):
            gp[d] = self.s.grad_p[i][d]
        ndot, pdot, udot = _rates(self.s.n[i], self.s.n[i] * self.s.H[i], self.s.cs[i] ** 2, D, gp, self.s.vel[i],
                                  ev)
        return tau * ndot, tau * pdot, tau * udot

    @ti.func
    def balsara(self, i):
        """Balsara (1995) switch f = |∇·v| / (|∇·v| + |∇×v| + 10⁻⁴ c_s/h) ∈ [0, 1] of particle i: 1 in
        compression or expansion, 0 in pure shear.  Only the in-plane vorticity counts (none in
        1D): the shear of v_t across a 1D tube rides on its shocks and fans, whose upwinding must
        stay (with it counted, tangential 0.9/0.9 failed at step 34)."""
        g = self.s.grad_v[i]
        div = 0.0
        for d in ti.static(range(self.dim)):
            div += g[d, d]
        w2 = 0.0
        for a in ti.static(range(self.dim)):
            for b in ti.static(range(a + 1, self.dim)):
                w2 += (g[b, a] - g[a, b]) ** 2
        return ti.abs(div) / (ti.abs(div) + ti.sqrt(w2) + 1e-4 * self.s.cs[i] / self.s.h[i])

    @ti.func
    def dissipation(self, i, j, p_jump, p_star, v_star, p_l, p_r, u_l, u_r):
        """``dissipation=balsara``: keep the upwind dissipation where the flow compresses or
        expands, drop it in shear; a pressure jump keeps the full Riemann solution (at t = 0 of a
        tube nothing moves yet and the Balsara factor would be 0).  ``full``: unchanged."""
        if ti.static(self.num.dissipation == "balsara"):
            f = 1.0
            if not p_jump:
                f = ti.max(self.balsara(i), self.balsara(j))
            p_mean, v_mean = 0.5 * (p_l + p_r), 0.5 * (u_l + u_r)
            p_star = p_mean + f * (p_star - p_mean)
            v_star = v_mean + f * (v_star - v_mean)
        return p_star, v_star
