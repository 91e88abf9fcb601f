"""Standard SR SPH pair terms (``scheme=standard``; docs/method.md §9): the pair pressure and
velocity from the two particles' own states plus artificial dissipation, in place of a Riemann
solution.  The pair geometry (V²ᵢⱼ, K_ij, the pair list) is the Godunov scheme's, so the force
and energy sums of :mod:`.forces` and their exact antisymmetry are unchanged:

    νᵢ dSᵢ/dt = Σⱼ P*ᵢⱼ V²ᵢⱼ K_ij r_ij,        νᵢ deᵢ/dt = Σⱼ (Pv)*ᵢⱼ |r_ij| V²ᵢⱼ K_ij,

with j the left and i the right member along e = r_ij/|r_ij|, uₐ = vₐ·e, and

    P*    = ½(Pᵢ + Pⱼ) + Π,
    (Pv)* = ½(Pᵢuⱼ + Pⱼuᵢ) + Ω + Q.

The cross form ½(Pᵢuⱼ + Pⱼuᵢ) makes the pressure work on each particle its own pressure:
(Pv)* − uᵢP* = ½Pᵢ(uⱼ − uᵢ) without dissipation, as in the energy equation of standard SPH.
Both members read the same P* and (Pv)*, so Σν**S** and Σνe are conserved to round-off.

* **Viscosity** (Chow & Monaghan 1997; Rosswog 2010), on approaching pairs only (uᵢ < uⱼ): the
  dissipative part of a local Lax–Friedrichs flux along e, Π = ½ α v_sig N̄ (S*ⱼ − S*ᵢ) and
  Ω = ½ α v_sig N̄ (ε*ⱼ − ε*ᵢ), with S*ₐ = γ*ₐHₐuₐ and ε*ₐ = γ*ₐHₐ − Pₐ/(γ*ₐnₐ) the momentum and the
  canonical energy per baryon with the line-of-sight Lorentz factor γ*ₐ = (1 − uₐ²)^{-1/2},
  N̄ = ½(Nᵢ + Nⱼ), and the signal speed v_sig = max over both particles of |λ±|, the SR
  characteristic speeds along e.  ε* holds the thermal energy, so approaching pairs also
  exchange heat.
* **Conductivity** (Price 2008 in SR form; ``av_cond`` = α_u, 0 = none): Q = ½ α_u v_u N̄
  (εⱼ − εᵢ), the heat flux from the hotter to the colder member, with ε = (H − 1)/Γ the thermal
  energy per baryon (:func:`taichi_srsph.eos.internal_energy`) and the pressure-jump signal speed
  v_u = min(1, (|Pᵢ − Pⱼ| / w̄)^{1/2}), w̄ = ½(nᵢHᵢ + nⱼHⱼ); it acts on the energy alone, on every
  pair.

The forces are those of tⁿ, so the positions move with vⁿ⁺¹ (kick, then drift; the leapfrog of
standard SPH codes, :mod:`.integrator`): a sound mode keeps its amplitude, where the trapezoid
drift of the Godunov scheme (made for forces centred at tⁿ⁺½) would amplify it.

MUSCL states, the half-step predictor, the monotonicity switch and Balsara dissipation belong to
the Godunov scheme and do not apply here.
"""
import taichi as ti

from .. import eos


@ti.func
def signal_speed(vn, v2, c):
    """max(|λ₊|, |λ₋|) of the SR characteristic speeds along e for a state of normal velocity vn,
    |v|² = v2 and sound speed c:

        λ± = [vn(1 − c²) ± c √((1 − v²)(1 − v²c² − vn²(1 − c²)))] / (1 − v²c²)."""
    c2 = c * c
    den = 1.0 - v2 * c2
    root = c * ti.sqrt(ti.max((1.0 - v2) * (den - vn * vn * (1.0 - c2)), 0.0))
    lp = (vn * (1.0 - c2) + root) / den
    lm = (vn * (1.0 - c2) - root) / den
    return ti.max(ti.abs(lp), ti.abs(lm))


@ti.data_oriented
class StandardPairs:
    def __init__(self, state, numerics, gamma_ad: float):
        self.s, self.num = state, numerics
        self.gamma_ad = float(gamma_ad)

    @ti.func
    def terms(self, i, j, ev):
        """(P*, (Pv)*/P*) of the pair (j left, i right along ev): the scalar pair pressure and the
        velocity that gives the energy term (Pv)* when multiplied by P*."""
        s = self.s
        ui = s.vel[i].dot(ev)
        uj = s.vel[j].dot(ev)
        p_star = 0.5 * (s.p[i] + s.p[j])
        pv = 0.5 * (s.p[i] * uj + s.p[j] * ui)
        nbar = 0.5 * (s.N[i] + s.N[j])
        if ui < uj:  # approaching
            vsig = ti.max(signal_speed(ui, s.vel[i].norm_sqr(), s.cs[i]),
                          signal_speed(uj, s.vel[j].norm_sqr(), s.cs[j]))
            gi = 1.0 / ti.sqrt(1.0 - ui * ui)  # line-of-sight Lorentz factors
            gj = 1.0 / ti.sqrt(1.0 - uj * uj)
            p_star += 0.5 * self.num.av_alpha * vsig * nbar * (gj * s.H[j] * uj - gi * s.H[i] * ui)
            eps_i = gi * s.H[i] - s.p[i] / (gi * s.n[i])
            eps_j = gj * s.H[j] - s.p[j] / (gj * s.n[j])
            pv += 0.5 * self.num.av_alpha * vsig * nbar * (eps_j - eps_i)
        if ti.static(self.num.av_cond > 0.0):
            wbar = 0.5 * (s.n[i] * s.H[i] + s.n[j] * s.H[j])
            vu = ti.min(1.0, ti.sqrt(ti.abs(s.p[i] - s.p[j]) / wbar))
            pv += 0.5 * self.num.av_cond * vu * nbar * (eos.internal_energy(s.H[j], self.gamma_ad)
                                                        - eos.internal_energy(s.H[i], self.gamma_ad))
        v_star = 0.0
        if p_star > 0.0:
            v_star = pv / p_star
        return p_star, v_star
