"""The equation of state: the ideal gas, per baryon, c = 1 (KIS25 §2; docs/method.md §1).

With P = (Γ−1) n u and X ≡ Γ/(Γ−1):

* H = 1 + u + P/n = 1 + X P/n        enthalpy per baryon, rest mass included
* u = (H−1)/Γ,   P = n (H−1)/X       thermal energy per baryon, pressure
* c_s² = (Γ−1)(H−1)/H  (= Γ P/(n H)) sound speed; c_s < √(Γ−1) as H → ∞

Lab-frame variables built from the primitives (n, P, v): γ = (1−v²)^(-1/2), N = γ n,
S = γ H v (canonical momentum per baryon) and e = γ H − P/N = γ H − (H−1)/(X γ)
(canonical energy per baryon, rest mass included).

Every kernel takes these relations from here: the Riemann solvers, primitive recovery and the
pair states.  Two algorithms are written for this equation of state in closed form and would
need their own versions for another one: the recovery equation Q(h) of
:mod:`taichi_srsph.con2prim` and the wave curves of :mod:`taichi_srsph.riemann.exact` (the
isentrope H − 1 ∝ P^{1/X}, parametrised by φ = asinh √(H − 1) with c_s = √(Γ−1) tanh φ).
Quantities are formed from the thermal part h = H − 1 where it is known, which keeps its digits
for cold gas.

Each ``@ti.func`` has a NumPy twin ``*_np`` (same formula, array in, array out) for scene
set-up and diagnostics on the host.  ``gamma_ad`` is Γ; the funcs take whatever precision
their arguments carry.
"""
from __future__ import annotations

import numpy as np
import taichi as ti


@ti.func
def x_factor(gamma_ad):
    """X = Γ/(Γ−1): H = 1 + X P/n."""
    return gamma_ad / (gamma_ad - 1.0)


@ti.func
def thermal(n, p, gamma_ad):
    """h = H − 1 = X P/n, the thermal part of the enthalpy per baryon."""
    return x_factor(gamma_ad) * p / n


@ti.func
def enthalpy(n, p, gamma_ad):
    """H = 1 + X P/n, X = Γ/(Γ−1)."""
    return 1.0 + gamma_ad / (gamma_ad - 1.0) * p / n


@ti.func
def enthalpy_density(n, p, gamma_ad):
    """nH = n + X P (rest mass included)."""
    return n + x_factor(gamma_ad) * p


@ti.func
def sound_speed_sq(nh, p, gamma_ad):
    """c_s² = Γ P/(n H) from the enthalpy density nH."""
    return gamma_ad * p / nh


@ti.func
def sound_speed_thermal(h, H, gamma_ad):
    """c_s = √((Γ−1) h/H) from h = H − 1 (full precision for cold gas)."""
    return ti.sqrt((gamma_ad - 1.0) * h / H)


@ti.func
def pressure_thermal(n, h, gamma_ad):
    """P = n h (Γ−1)/Γ from h = H − 1."""
    return n * h * (gamma_ad - 1.0) / gamma_ad


@ti.func
def sound_speed_limit(gamma_ad):
    """√(Γ−1): the sound speed of infinitely hot gas; c_s = √(Γ−1) tanh φ, φ = asinh √(H−1)."""
    return ti.sqrt(gamma_ad - 1.0)


@ti.func
def sound_speed_sq_tanh(th, gamma_ad):
    """c_s² = (Γ−1) tanh²φ from th = tanh φ, φ = asinh √(H−1)."""
    return (gamma_ad - 1.0) * th * th


@ti.func
def isentrope_exponent(gamma_ad):
    """κ = (Γ−1)/(2Γ) = 1/(2X): on an isentrope √(H−1) ∝ P^κ."""
    return 0.5 * (gamma_ad - 1.0) / gamma_ad


@ti.func
def sound_speed(H, gamma_ad):
    """c_s = sqrt((Γ−1)(H−1)/H)  (KIS25 §2; = sqrt(Γ P/(n H)))."""
    return ti.sqrt((gamma_ad - 1.0) * (H - 1.0) / H)


@ti.func
def pressure(n, H, gamma_ad):
    """P = n (H−1)/X.  For cold gas pass H−1 exactly where you have it (see con2prim)."""
    return n * (H - 1.0) * (gamma_ad - 1.0) / gamma_ad


@ti.func
def internal_energy(H, gamma_ad):
    """u = (H−1)/Γ, thermal energy per baryon."""
    return (H - 1.0) / gamma_ad


@ti.func
def conserved(n, p, v2, gamma_ad):
    """(γ, H, e) from (n, P, |v|²); the caller forms S = γ H v and N = γ n.

    e = γH − P/N = γH − (H−1)/(Xγ).  γ = 1/sqrt(1−v²) loses relative accuracy ~ ulp·γ² as
    |v| → 1; build from γ directly where it is known.
    """
    lorentz = 1.0 / ti.sqrt(1.0 - v2)
    H = enthalpy(n, p, gamma_ad)
    e = lorentz * H - (H - 1.0) * (gamma_ad - 1.0) / (gamma_ad * lorentz)
    return lorentz, H, e


# ----------------------------------------------------------------------------- NumPy twins


def x_factor_np(gamma_ad: float) -> float:
    """X = Γ/(Γ−1)."""
    return gamma_ad / (gamma_ad - 1.0)


def enthalpy_np(n, p, gamma_ad):
    """H = 1 + X P/n."""
    return 1.0 + x_factor_np(gamma_ad) * np.asarray(p) / np.asarray(n)


def sound_speed_np(H, gamma_ad):
    """c_s = sqrt((Γ−1)(H−1)/H)."""
    H = np.asarray(H)
    return np.sqrt((gamma_ad - 1.0) * (H - 1.0) / H)


def pressure_np(n, H, gamma_ad):
    """P = n (H−1)/X."""
    return np.asarray(n) * (np.asarray(H) - 1.0) / x_factor_np(gamma_ad)


def internal_energy_np(H, gamma_ad):
    """u = (H−1)/Γ."""
    return (np.asarray(H) - 1.0) / gamma_ad


def conserved_np(n, p, v2, gamma_ad):
    """(γ, H, e) from (n, P, |v|²), as :func:`conserved`."""
    lorentz = 1.0 / np.sqrt(1.0 - np.asarray(v2))
    H = enthalpy_np(n, p, gamma_ad)
    e = lorentz * H - (H - 1.0) / (x_factor_np(gamma_ad) * lorentz)
    return lorentz, H, e
