"""One-dimensional special-relativistic Riemann problems from the literature (a regression set).

Each :class:`Case` holds the two initial states (rest-frame density n, pressure P, normal and
tangential velocity), the adiabatic index Γ, the end time and its source.  The exact solution,
star state included, is that of :mod:`taichi_srsph.riemann.reference` (Pons, Martí & Müller 2000).
The tube is the ``riemann1d`` scene's [-0.5, 0.5] with the discontinuity at x = 0 (the sources use
[0, 1] with x = 0.5: the same flow shifted) and equal baryon number per particle, so a side's
particle count follows from its lab-frame density.

Sources:

* MB05: Mignone & Bodo 2005, MNRAS 364, 126, Table 1, problems 1–4 (as set up in the PLUTO code's
  ``Test_Problems/RHD/Shock_Tubes``; problem 3 there has P_R = 2/3 × 10⁻⁶ for the paper's cold gas).
* MM03: Martí & Müller 2003, Living Rev. Relativ. 6, 7, §6: problem 1 (blast wave, the states of
  MB05 problem 3) and problem 2 (strong blast wave, those of MB05 problem 4); the planar shock
  heating test (cold gas hitting a reflecting wall), here in its symmetric form, two equal streams
  colliding at x = 0 (the wall is the contact, v* = 0); the tangential-velocity Sod family of
  their Fig. 2 (from Pons, Martí & Müller 2000, Γ = 1.4), here with v_t on the left only.
* KIS25: Kitajima, Inutsuka & Seno 2025, test 5 (the Pons+00 blast with v_t = 0.9 on both sides,
  until the shock reaches x = 0.2).
"""
from __future__ import annotations

import dataclasses

from . import reference


@dataclasses.dataclass(frozen=True)
class Case:
    """A 1D Riemann problem: states are (n, P, vˣ, vᵗ)."""

    name: str
    source: str
    waves: str
    left: tuple
    right: tuple
    gamma_ad: float
    t_end: float | None  # None: when the right shock reaches x = 0.2 (KIS25 test 5)
    numerics: dict = dataclasses.field(default_factory=dict)  # scheme settings the case needs (reasoned)

    def star(self) -> reference.StarState:
        return reference.star_state(self.left, self.right, self.gamma_ad)

    def end_time(self) -> float:
        if self.t_end is not None:
            return self.t_end
        return 0.2 / self.star().xi_r[0]

    def overrides(self, n_left: int) -> dict:
        """``riemann1d`` parameters of this case with ``n_left`` particles left of x = 0."""
        (nl, pl, vxl, vtl), (nr, pr, vxr, vtr) = self.left, self.right
        return {"n_l": nl, "p_l": pl, "vx_l": vxl, "vt_l": vtl, "n_r": nr, "p_r": pr, "vx_r": vxr, "vt_r": vtr,
                "gamma_ad": self.gamma_ad, "t_end": self.end_time(), "n_left": n_left, "equal_nu": True,
                **self.numerics}


CASES = (
    Case("mb05_p1", "MB05 Table 1, problem 1", "shock into the v = 0.9 inflow | shock",
         (1.0, 1.0, 0.9, 0.0), (1.0, 10.0, 0.0, 0.0), 4.0 / 3.0, 0.4),
    Case("mb05_p2", "MB05 Table 1, problem 2", "rarefaction | rarefaction",
         (1.0, 10.0, -0.6, 0.0), (10.0, 20.0, 0.5, 0.0), 5.0 / 3.0, 0.4),
    Case("mm03_p1", "MM03 §6 problem 1 = MB05 problem 3 (blast wave)", "rarefaction | shock",
         (10.0, 40.0 / 3.0, 0.0, 0.0), (1.0, 2.0 / 3.0 * 1e-6, 0.0, 0.0), 5.0 / 3.0, 0.4),
    Case("mm03_p2", "MM03 §6 problem 2 = MB05 problem 4 (strong blast wave)", "rarefaction | shock",
         (1.0, 1000.0, 0.0, 0.0), (1.0, 0.01, 0.0, 0.0), 5.0 / 3.0, 0.4),
    # cold gas (c_s = 0.036) closing at 1.8: the lab Courant speed c_s lets the first particles
    # cross several spacings of each other in one step (measured: e < 0 at step 9 with 400 and
    # 800 particles); the comoving criterion adds the neighbours' approach speed (as ultra_shock)
    Case("wall_0.9", "MM03 §6 planar shock heating (symmetric form), v = 0.9", "shock | shock (v* = 0)",
         (1.0, 1e-3, 0.9, 0.0), (1.0, 1e-3, -0.9, 0.0), 4.0 / 3.0, 0.4, {"dt_frame": "comoving"}),
    Case("sod_vt0.9", "MM03 Fig. 2 / Pons+00 Sod family (Γ = 1.4), v_t,L = 0.9", "rarefaction with v_t | shock",
         (1.0, 1.0, 0.0, 0.9), (0.125, 0.1, 0.0, 0.0), 1.4, 0.4),
    Case("kis25_t5_vt0.9", "KIS25 test 5 (Pons+00 blast), v_t,L = v_t,R = 0.9", "rarefaction with v_t | shock",
         (1.0, 1000.0, 0.0, 0.9), (1.0, 0.01, 0.0, 0.9), 5.0 / 3.0, None),
)

BY_NAME = {c.name: c for c in CASES}
