"""SRGSPH passes: smoothing length, volume and density, primitives, gradients, pair forces.

Equation references are to Kitajima, Inutsuka & Seno 2025 (KIS25) and to the method spec
(``srgsph-method.md``, §n).  Every pass loops, for each particle i, over the cells of a stencil
of the neighbour grid; all choices (dimension, Riemann solver, V² interpolation, reconstruction,
switch sign) are bound at compile time with ``ti.static``.

Pair forces (§2.5), with r_ij = xᵢ − xⱼ, e_ij = r_ij/|r_ij|,
K_ij = W(r,√2hᵢ)/hᵢ² + W(r,√2hⱼ)/hⱼ²  and  V²ᵢⱼ = ½[V²ᵢⱼ(hᵢ) + V²ᵢⱼ(hⱼ)]:

    νᵢ dSᵢ/dt = Σⱼ P*ᵢⱼ V²ᵢⱼ K_ij r_ij,       νᵢ deᵢ/dt = Σⱼ P*ᵢⱼ v*ᵢⱼ |r_ij| V²ᵢⱼ K_ij.

Each unordered pair is evaluated in a canonical orientation (lower slot index = "right" state),
so the terms seen by i and by j are bitwise negatives of each other: Σν S and Σν e are conserved
to round-off for any Δt and any h.
"""

import math

import taichi as ti

from . import con2prim, kernel
from .state import FLUID, GHOST

R_DENS = kernel.CUTOFF["density"]
R_FORCE = kernel.CUTOFF["force"]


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


def comoving_sound_speed(vx, vt2, one_m_v2, cs):
    """max± |λ± − vˣ|: the lab-frame speed of sound relative to a fluid element moving at (vˣ, vᵗ)
    along x (1D), from the characteristic speeds (Pons+00; spec §3.3)

        λ± = [vˣ(1 − c²) ± c R]/(1 − v²c²),  R = √((1 − v²)(1 − vₓ² − vₜ²c²)),
        λ± − vˣ = c (±R − vˣ c (1 − v²))/(1 − v²c²),

    written with 1 − v² = 1/γ² so that it keeps its digits as v → 1.  At rest it is c; it falls as
    c/(γ²(1 ∓ vc)) for fast flow: time dilation and length contraction of the element, which is
    what bounds an explicit Lagrangian step (Δt ∝ γ² h/c instead of h/c)."""
    R = (one_m_v2 * (one_m_v2 + vt2 * (1.0 - cs * cs))) ** 0.5
    return cs * (R + abs(vx) * cs * one_m_v2) / (1.0 - cs * cs + cs * cs * one_m_v2)


_comoving_cs = ti.func(comoving_sound_speed)


@ti.data_oriented
class Hydro:
    def __init__(self, state, grid, numerics, gamma_ad: float, solver):
        self.s, self.g, self.num = state, grid, numerics
        self.dim, self.vdim = state.dim, state.vdim
        self.gamma_ad = float(gamma_ad)
        self.solver = solver  # a ti.func with the registry's pair signature
        self.h_max_abs = ti.field(state.real, shape=())  # cap on h (free edges)
        self.h_max_abs[None] = 1e30
        self.red = ti.field(state.real, shape=())
        self.red2 = ti.field(state.real, shape=())
        self.red_i = ti.field(ti.i32, shape=())
        self.npair = ti.field(ti.i32, shape=state.capacity)
        self.poff = ti.field(ti.i64, shape=state.capacity)
        self.pair_capacity = 0
        self.n_pairs = 0

    # ---- smoothing length (KIS25 §2.3, method spec §2.3) ------------------------------------
    @ti.kernel
    def smoothing_length(self, count: ti.i32) -> ti.f64:
        """One update hᵢ ← η V*ᵢ^{1/d}, V*ᵢ = [Σⱼ W(xᵢ−xⱼ, C_smooth hᵢ)]⁻¹ (fluid particles).

        Returns the largest relative change of h (for the t = 0 iteration)."""
        cs_fac = ti.static(self.num.c_smooth)
        self.red[None] = 0.0
        for i in range(count):
            if self.s.kind[i] == FLUID:
                hs = cs_fac * self.s.h[i]
                rc2 = (R_DENS * hs) ** 2
                acc = 0.0
                lo, hi = self.g.stencil(self.s.x[i], R_DENS * hs)
                for c in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
                    a, b = self.g.cell_range(c)
                    for k in range(a, b):
                        j = self.g.order[k]
                        r = self.s.x[i] - self.s.x[j]
                        r2 = r.dot(r)
                        if r2 < rc2 and self.sees(i, j):
                            acc += kernel.w(r2, hs, self.dim)
                self.s.Vstar[i] = 1.0 / acc
                h_new = ti.min(self.num.eta * (1.0 / acc) ** (1.0 / self.dim), self.h_max_abs[None])
                ti.atomic_max(self.red[None], ti.abs(h_new / self.s.h[i] - 1.0))
                self.s.h[i] = h_new
        return ti.cast(self.red[None], ti.f64)

    # ---- volume and lab density (KIS25 §2.3) -------------------------------------------------
    @ti.kernel
    def density(self, count: ti.i32):
        """Vᵢ = [Σⱼ W(xᵢ−xⱼ, hᵢ)]⁻¹ (j = i included), Nᵢ = νᵢ/Vᵢ (non-frozen particles)."""
        for i in range(count):
            if self.s.kind[i] == FLUID:
                h_i = self.s.h[i]
                rc2 = (R_DENS * h_i) ** 2
                acc = 0.0
                lo, hi = self.g.stencil(self.s.x[i], R_DENS * h_i)
                for c in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
                    a, b = self.g.cell_range(c)
                    for k in range(a, b):
                        j = self.g.order[k]
                        r = self.s.x[i] - self.s.x[j]
                        r2 = r.dot(r)
                        if r2 < rc2 and self.sees(i, j):
                            acc += kernel.w(r2, h_i, self.dim)
                self.s.V[i] = 1.0 / acc
                self.s.N[i] = self.s.nu[i] * acc

    # ---- primitive recovery (KIS25 §4) ----------------------------------------------------------
    @ti.kernel
    def primitives(self, count: ti.i32) -> ti.i32:
        """(S, e, N) → (γ, v, H, n, P, c_s) for fluid particles; returns the first bad slot or -1."""
        self.red_i[None] = -1
        for i in range(count):
            if self.s.kind[i] == FLUID:
                lorentz, H, vfac, n, p, cs = con2prim.primitives(self.s.S[i].dot(self.s.S[i]), self.s.e[i], self.s.N[i],
                                                                 self.gamma_ad)
                self.s.lorentz[i], self.s.H[i], self.s.n[i], self.s.p[i], self.s.cs[i] = lorentz, H, n, p, cs
                self.s.vel[i] = vfac * self.s.S[i]
                v2 = self.s.vel[i].dot(self.s.vel[i])
                # e > 0 and finite: the floors of con2prim must not hide a corrupted state
                ok = (v2 < 1.0) and (n > 0.0) and (p >= 0.0) and (lorentz >= 1.0) and (cs >= 0.0) \
                    and (self.s.e[i] > 0.0) and (self.s.e[i] < 1e300)
                if not ok or not (ti.abs(p) < 1e300 and ti.abs(lorentz) < 1e300):
                    ti.atomic_max(self.red_i[None], i)
        return self.red_i[None]

    # ---- time step (KIS25 §5) ---------------------------------------------------------------------
    @ti.kernel
    def timestep(self, count: ti.i32) -> ti.f64:
        """Δt = C_CFL minᵢ hᵢ/sᵢ over fluid particles.  ``dt_frame=lab`` (KIS25 §5): sᵢ = c_s,ᵢ
        (``dt_signal``: at least |vᵢ|).  ``dt_frame=comoving`` (1D): sᵢ = the speed of sound
        relative to the particle, max± |λ± − vˣ| (:func:`comoving_sound_speed`), plus the fastest
        approach of a neighbour within 3hᵢ, maxⱼ eᵢⱼ·(vⱼ − vᵢ)."""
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
        return ti.cast(self.num.cfl * self.red[None], ti.f64)

    @ti.func
    def approach_speed(self, i):
        """maxⱼ (vⱼ − vᵢ)·(xᵢ − xⱼ)/|xᵢ − xⱼ| ≥ 0 over neighbours within 3hᵢ: how fast the
        nearest gas closes in on particle i in the lab frame."""
        out = 0.0
        rc2 = (R_DENS * self.s.h[i]) ** 2
        lo, hi = self.g.stencil(self.s.x[i], R_DENS * self.s.h[i])
        for c in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
            a, b = self.g.cell_range(c)
            for k in range(a, b):
                j = self.g.order[k]
                r = self.s.x[i] - self.s.x[j]
                r2 = r.dot(r)
                if r2 < rc2 and j != i and self.sees(i, j):
                    dv = ti.Vector([self.s.vel[j][d] - self.s.vel[i][d] for d in range(self.dim)])
                    out = ti.max(out, dv.dot(r) / ti.sqrt(r2))
        return out

    # ---- gradients for MUSCL (method spec §3.4 item 4) -------------------------------------
    @ti.kernel
    def gradients(self, count: ti.i32):
        """Linearly-corrected SPH gradients of n, P, v:  ∇fᵢ = Bᵢ⁻¹ Σⱼ Vⱼ (fⱼ−fᵢ) ∇W(xᵢ−xⱼ, hᵢ),
        Bᵢ = Σⱼ Vⱼ ∇W ⊗ (xⱼ−xᵢ) (exact for linear fields); and ∇Vᵢ ≈ −Vᵢ² Σⱼ ∇W (cubic V²)."""
        D = ti.static(self.dim)
        for i in range(count):
            h_i = self.s.h[i]
            rc2 = (R_DENS * h_i) ** 2
            B = ti.Matrix.zero(self.s.real, D, D)
            gn = ti.Vector.zero(self.s.real, D)
            gp = ti.Vector.zero(self.s.real, D)
            gV = ti.Vector.zero(self.s.real, D)
            gv = ti.Matrix.zero(self.s.real, self.vdim, D)
            lo, hi = self.g.stencil(self.s.x[i], R_DENS * h_i)
            for c in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
                a, b = self.g.cell_range(c)
                for k in range(a, b):
                    j = self.g.order[k]
                    r = self.s.x[i] - self.s.x[j]
                    r2 = r.dot(r)
                    if r2 < rc2 and j != i and self.sees(i, j):
                        dw = kernel.grad_w(r, h_i, D)
                        Vj = self.s.V[j]
                        B += Vj * dw.outer_product(-r)
                        gn += Vj * (self.s.n[j] - self.s.n[i]) * dw
                        gp += Vj * (self.s.p[j] - self.s.p[i]) * dw
                        gv += Vj * (self.s.vel[j] - self.s.vel[i]).outer_product(dw)
                        gV += dw
            det = B.determinant()
            if ti.abs(det) > 1e-6:  # B ≈ identity on a full neighbourhood
                Binv = B.inverse()
                gn = Binv @ gn
                gp = Binv @ gp
                gv = gv @ Binv.transpose()
            self.s.grad_n[i], self.s.grad_p[i], self.s.grad_v[i] = gn, gp, gv
            self.s.grad_V[i] = -self.s.V[i] ** 2 * gV

    # ---- V²_ij interpolation (method spec §2.4) --------------------------------------------
    @ti.func
    def v2_interp(self, Vi, Vj, dVi, dVj, ds, hi, hj):
        """V²ᵢⱼ = ½[V²ᵢⱼ(hᵢ)+V²ᵢⱼ(hⱼ)] and the mean interface position s*ᵢⱼ (I02; spec §2.4)."""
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

    # ---- one pair (canonical orientation) ---------------------------------------------------
    @ti.func
    def pair(self, i, j, r, dt):
        """Riemann problem between i (right state) and j (left state) along e = (xᵢ−xⱼ)/|r|.

        Returns (P* V² K, v*): the momentum term is that times r, the energy term times v*|r|."""
        ds = ti.sqrt(r.dot(r))
        e = r / ds
        ev = ti.Vector.zero(self.s.real, self.vdim)
        for d in ti.static(range(self.dim)):
            ev[d] = e[d]
        # primitive states
        vn_i = self.s.vel[i].dot(ev)
        vn_j = self.s.vel[j].dot(ev)
        vt_i = ti.sqrt(ti.max((self.s.vel[i] - vn_i * ev).norm_sqr(), 0.0))
        vt_j = ti.sqrt(ti.max((self.s.vel[j] - vn_j * ev).norm_sqr(), 0.0))
        n_r, p_r, u_r = self.s.n[i], self.s.p[i], vn_i
        n_l, p_l, u_l = self.s.n[j], self.s.p[j], vn_j
        v2, sstar = self.v2_interp(self.s.V[i], self.s.V[j], self.s.grad_V[i].dot(e), self.s.grad_V[j].dot(e), ds,
                                   self.s.h[i], self.s.h[j])
        # the C_cd pressure-ratio switch: read by the MUSCL switch and by dissipation=balsara
        p_jump = ti.abs(ti.log(p_r / p_l)) > self.num.c_cd * ti.static(math.log(10.0))
        if ti.static(self.num.recon == "muscl"):
            # monotonicity switch (KIS25 §3.4; sign per method spec §3.4: compression = I02)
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
                    tn_i, tp_i, tu_i = self.lagrangian_rates(i, ev, 0.5 * dt)
                    tn_j, tp_j, tu_j = self.lagrangian_rates(j, ev, 0.5 * dt)
                # I02 limiter: no reconstruction of a variable whose two slopes disagree in sign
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
        p_star, v_star = self.solver(n_l, p_l, u_l, vt_j, n_r, p_r, u_r, vt_i, self.gamma_ad)
        if ti.static(self.num.dissipation == "balsara"):
            # keep the upwind dissipation where the flow compresses or expands, drop it in
            # shear; a pressure jump (the C_cd switch) keeps the full Riemann solution (at t = 0
            # of a tube nothing moves yet and the Balsara factor would be 0)
            f = 1.0
            if not p_jump:
                f = ti.max(self.balsara(i), self.balsara(j))
            p_mean, v_mean = 0.5 * (p_l + p_r), 0.5 * (u_l + u_r)
            p_star = p_mean + f * (p_star - p_mean)
            v_star = v_mean + f * (v_star - v_mean)
        r2 = ds * ds
        K = kernel.force_weight(r2, self.s.h[i], self.dim) + kernel.force_weight(r2, self.s.h[j], self.dim)
        return p_star * v2 * K, v_star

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
    def limited(self, f_own, f_other, d_own, d_other, shift, dt_term):
        """f_own + d_own·shift (+ the time term), with the I02 sign check on the slopes, bounded by
        the two particle values."""
        out = f_own + dt_term
        if d_own * d_other > 0.0:
            out += d_own * shift
        return ti.min(ti.max(out, ti.min(f_own, f_other)), ti.max(f_own, f_other))

    @ti.func
    def lagrangian_rates(self, i, ev, tau):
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

    # ---- which images a particle sees ------------------------------------------------------
    @ti.func
    def sees(self, i, j):
        """Whether particle i interacts with j.  A wall image (gtr ≥ 0) counts only for particles
        in front of its own wall element — those the element imaged too (imask bit): at a convex
        lip the images of two faces overlap inside the wall, and a particle seeing both was 40 %
        overdense (jet2d's nozzle entrance).  It also makes every wall pair (i, image of j) come
        with its mirror partner (j, image of i), so static walls do no work."""
        ok = True
        if self.s.kind[j] == GHOST and self.s.gtr[j] >= 0:
            ok = ((self.s.imask[i] >> self.s.gtr[j]) & 1) == 1
        return ok

    # ---- pair forces: each unordered pair solved once ----------------------------------------
    @ti.func
    def is_pair(self, i, j):
        """Symmetric pair criterion: within 3√2·max(hᵢ, hⱼ), at least one member is fluid, and
        each sees the other (:meth:`sees`)."""
        r = self.s.x[i] - self.s.x[j]
        rc = R_FORCE * ti.max(self.s.h[i], self.s.h[j])
        return (r.dot(r) < rc * rc) and (self.s.kind[i] == FLUID or self.s.kind[j] == FLUID) and \
            self.sees(i, j) and self.sees(j, i)

    @ti.kernel
    def _count_pairs(self, count: ti.i32):
        for i in range(count):
            c = 0
            reach = R_FORCE * ti.max(self.s.h[i], self.g.h_near(self.s.x[i]))
            lo, hi = self.g.stencil(self.s.x[i], reach)
            for cc in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
                a, b = self.g.cell_range(cc)
                for k in range(a, b):
                    j = self.g.order[k]
                    if j > i and self.is_pair(i, j):
                        c += 1
            self.npair[i] = c

    @ti.kernel
    def _scan_pairs(self, count: ti.i32) -> ti.i64:
        ti.loop_config(serialize=True)
        total = ti.i64(0)
        for i in range(count):
            self.poff[i] = total
            total += self.npair[i]
        return total

    @ti.kernel
    def _solve_pairs(self, count: ti.i32, dt: ti.f64, pj: ti.template(), pc: ti.template(),
                     pv: ti.template()):
        """Riemann problem of every pair (i < j), stored at i's slice: j, P*V²K, v*."""
        for i in range(count):
            m = self.poff[i]
            reach = R_FORCE * ti.max(self.s.h[i], self.g.h_near(self.s.x[i]))
            lo, hi = self.g.stencil(self.s.x[i], reach)
            for cc in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
                a, b = self.g.cell_range(cc)
                for k in range(a, b):
                    j = self.g.order[k]
                    if j > i and self.is_pair(i, j):
                        # the work of (i, image of j) is cancelled by its mirror partner
                        # (j, image of i), which exists whenever the pair does (is_pair → sees):
                        # static walls do no work (Σνe conserved to round-off)
                        coef, v_star = self.pair(i, j, self.s.x[i] - self.s.x[j], ti.cast(dt, self.s.real))
                        pj[m] = j
                        pc[m] = coef
                        pv[m] = v_star
                        m += 1

    @ti.kernel
    def _accumulate(self, count: ti.i32, pj: ti.template(), pc: ti.template(), pv: ti.template()):
        """νᵢṠᵢ = Σⱼ P*V²K r_ij, νᵢėᵢ = Σⱼ P*v*|r_ij|V²K: each pair term read from the lower
        slot's slice (the same numbers for i and j, with opposite signs: exact antisymmetry)."""
        for i in range(count):
            if self.s.kind[i] == FLUID:
                fS = ti.Vector.zero(self.s.real, self.vdim)
                fe = 0.0
                m = self.poff[i]
                reach = R_FORCE * ti.max(self.s.h[i], self.g.h_near(self.s.x[i]))
                lo, hi = self.g.stencil(self.s.x[i], reach)
                for cc in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(self.dim))])):
                    a, b = self.g.cell_range(cc)
                    for k in range(a, b):
                        j = self.g.order[k]
                        if j != i and self.is_pair(i, j):
                            coef = 0.0
                            v_star = 0.0
                            sign = 1.0
                            rr = self.s.x[i] - self.s.x[j]
                            if j > i:
                                coef, v_star = pc[m], pv[m]
                                m += 1
                            else:  # stored in j's slice: find i there
                                sign = -1.0
                                rr = self.s.x[j] - self.s.x[i]
                                q = self.poff[j]
                                end = q + self.npair[j]
                                while q < end and pj[q] != i:
                                    q += 1
                                if q < end:
                                    coef, v_star = pc[q], pv[q]
                                else:  # cannot happen: the pair criterion is symmetric
                                    self.red_i[None] = i
                            for d in ti.static(range(self.dim)):
                                fS[d] += sign * coef * rr[d]
                            fe += sign * coef * v_star * ti.sqrt(rr.dot(rr))
                self.s.dS[i] = fS
                self.s.de[i] = fe

    def forces(self, count: int, dt: float):
        """Accumulate νᵢ dSᵢ/dt and νᵢ deᵢ/dt for fluid particles (KIS25 §2.4; spec §2.5):
        count pairs, solve each unordered pair once into a pair list, gather per particle."""
        self._count_pairs(count)
        total = int(self._scan_pairs(count))
        if total > self.pair_capacity:
            self.pair_capacity = int(1.3 * total) + 1024
            self.pj = ti.field(ti.i32, shape=self.pair_capacity)
            self.pc = ti.field(self.s.real, shape=self.pair_capacity)
            self.pv = ti.field(self.s.real, shape=self.pair_capacity)
        self.n_pairs = total
        self._solve_pairs(count, dt, self.pj, self.pc, self.pv)
        self.red_i[None] = -1
        self._accumulate(count, self.pj, self.pc, self.pv)
        if self.red_i[None] >= 0:
            raise RuntimeError(f"pair list inconsistent at slot {self.red_i[None]} (neighbour reach too short)")

    # ---- update (KIS25 §5) ---------------------------------------------------------------------
    @ti.kernel
    def update(self, count: ti.i32, dt: ti.f64):
        """Sᵢ += Δt(νṠ)ᵢ/νᵢ, eᵢ += Δt(νė)ᵢ/νᵢ (forward Euler, KIS25 §5), then the positions:

        * ``drift=euler`` (KIS25 §5): xᵢ += vᵢⁿ Δt;
        * ``drift=trapezoid``: xᵢ += ½(vᵢⁿ + vᵢⁿ⁺¹) Δt, with vⁿ⁺¹ = v(Sⁿ⁺¹, eⁿ⁺¹) (the per-baryon
          S and e fix v without N, :mod:`con2prim`): I02's time-centred ẋ + ½Δẋ.

        With the half-step states the forces are centred at tⁿ⁺½.  For one sound mode of
        frequency ω (z = ωΔt), ξ̈ = −ω²ξ with the force taken at ξⁿ + ½Δt vⁿ, the Euler drift
        amplifies the displacement–velocity pair by √(1 + z²/2) per step and the trapezoid by 1
        (a velocity-Verlet pair): long waves, which the upwinding hardly damps, grow under the
        Euler drift wherever the gas runs at the full Courant number.  Frozen buffer particles keep
        their state and drift with their (constant) velocity."""
        for i in range(count):
            dtr = ti.cast(dt, self.s.real)
            if self.s.kind[i] == FLUID:
                self.s.S[i] += dtr * self.s.dS[i] / self.s.nu[i]
                self.s.e[i] += dtr * self.s.de[i] / self.s.nu[i]
            if self.s.kind[i] != GHOST:
                u = self.s.vel[i]
                if ti.static(self.num.drift == "trapezoid"):
                    if self.s.kind[i] == FLUID:
                        S = self.s.S[i]
                        _, _, vfac, _, _, _ = con2prim.primitives(S.dot(S), self.s.e[i], self.s.N[i], self.gamma_ad)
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
