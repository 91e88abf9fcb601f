"""The SRGSPH passes of one step, one module each, wired by :class:`Hydro`.

* :mod:`.density` — smoothing length hᵢ = η V*ᵢ^{1/d} and volume Vᵢ, lab density Nᵢ = νᵢ/Vᵢ;
* :mod:`.primitives` — (S, e, N) → (γ, v, H, n, P, c_s) and the check of every state;
* :mod:`.timestep` — the Courant step (lab or comoving sound speed);
* :mod:`.gradients` — linearly corrected gradients of n, P, v and ∇V;
* :mod:`.reconstruction` — V²ᵢⱼ interpolation, the MUSCL states with the limiter, the
  monotonicity switch, the half-step predictor, Balsara dissipation;
* :mod:`.forces` — the pair list: each unordered pair's Riemann problem once, gathered per
  particle with opposite signs;
* :mod:`.standard` — ``scheme=standard``: the pair terms of standard SPH with artificial
  viscosity (and conductivity) in place of the Riemann problem;
* :mod:`.integrator` — the update (forward Euler, positions by the drift rule) and the
  reductions over particles.

Every pass loops over neighbours with :meth:`taichi_srsph.neighbours.Grid.gather`; every choice
of the scheme (dimension, solver, interpolation, reconstruction, switch sign) is bound at compile
time with ``ti.static``.  Equation references: KIS25 = Kitajima, Inutsuka & Seno 2025;
docs/method.md §n for the equations as implemented.
"""
from .density import Density
from .forces import MAX_PARTICLES_I32, PairForces
from .gradients import Gradients
from .integrator import Integrator
from .primitives import Primitives
from .reconstruction import Reconstruction, lagrangian_rates
from .timestep import TimeStep, comoving_sound_speed

__all__ = ["Hydro", "lagrangian_rates", "comoving_sound_speed", "MAX_PARTICLES_I32"]


class Hydro:
    """The passes of one simulation, sharing its particle state and neighbour grid."""

    def __init__(self, state, grid, numerics, gamma_ad: float, solver):
        self.s, self.g, self.num = state, grid, numerics
        self.dim, self.vdim = state.dim, state.vdim
        self.gamma_ad = float(gamma_ad)
        self.density_pass = Density(state, grid, numerics)
        self.primitive_pass = Primitives(state, gamma_ad)
        self.timestep_pass = TimeStep(state, grid, numerics)
        self.gradient_pass = Gradients(state, grid)
        self.reconstruction = Reconstruction(state, numerics)
        self.pairs = PairForces(state, grid, numerics, gamma_ad, solver, self.reconstruction)
        self.integrator = Integrator(state, numerics, gamma_ad)

    @property
    def h_max_abs(self):
        """The cap on h (a 0-d field): max(h_cap × largest initial h, h_max)."""
        return self.density_pass.h_max_abs

    def smoothing_length(self, count: int) -> float:
        return self.density_pass.smoothing_length(count)

    def density(self, count: int):
        self.density_pass.density(count)

    def primitives(self, count: int) -> int:
        return self.primitive_pass.primitives(count)

    def timestep(self, count: int) -> float:
        return self.timestep_pass.timestep(count)

    def gradients(self, count: int):
        self.gradient_pass.gradients(count)

    def forces(self, count: int, dt: float):
        self.pairs.forces(count, dt)

    def update(self, count: int, dt: float):
        self.integrator.update(count, dt)

    def h_range(self, count: int):
        return self.integrator.h_range(count)

    def lorentz_max(self, count: int) -> float:
        return self.integrator.lorentz_max(count)

    @property
    def n_pairs(self) -> int:
        return self.pairs.n_pairs

    @property
    def pair_capacity(self) -> int:
        return self.pairs.lists.capacity if self.pairs.lists is not None else 0
