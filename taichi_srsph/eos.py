"""Ideal-gas equation of state, per baryon, c = 1 (KIS25 §2; srgsph-method.md §1).

With P = (Γ−1) n u and X ≡ Γ/(Γ−1):

* H = 1 + u + P/n = 1 + X P/n        enthalpy per baryon, rest mass included
* u = (H−1)/Γ,   P = n (H−1)/X       thermal energy per baryon, pressure
* c_s² = (Γ−1)(H−1)/H  (= Γ P/(n H)) sound speed

Lab-frame variables built from the primitives (n, P, v): γ = (1−v²)^(-1/2), N = γ n,
S = γ H v (canonical momentum per baryon) and e = γ H − P/N = γ H − (H−1)/(X γ)
(canonical energy per baryon, rest mass included).

Each ``@ti.func`` has a NumPy twin ``*_np`` (same formula, array in, array out) for scene
set-up and diagnostics on the host.  ``gamma_ad`` is Γ; the funcs take whatever precision
their arguments carry.
"""
from __future__ import annotations

import numpy as np
import taichi as ti


@ti.func
def enthalpy(n, p, gamma_ad):
    """H = 1 + X P/n, X = Γ/(Γ−1)."""
    return 1.0 + gamma_ad / (gamma_ad - 1.0) * p / n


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


def x_factor(gamma_ad: float) -> float:
    """X = Γ/(Γ−1)."""
    return gamma_ad / (gamma_ad - 1.0)


def enthalpy_np(n, p, gamma_ad):
    """H = 1 + X P/n."""
    return 1.0 + x_factor(gamma_ad) * np.asarray(p) / np.asarray(n)


def sound_speed_np(H, gamma_ad):
    """c_s = sqrt((Γ−1)(H−1)/H)."""
    H = np.asarray(H)
    return np.sqrt((gamma_ad - 1.0) * (H - 1.0) / H)


def pressure_np(n, H, gamma_ad):
    """P = n (H−1)/X."""
    return np.asarray(n) * (np.asarray(H) - 1.0) / x_factor(gamma_ad)


def internal_energy_np(H, gamma_ad):
    """u = (H−1)/Γ."""
    return (np.asarray(H) - 1.0) / gamma_ad


def conserved_np(n, p, v2, gamma_ad):
    """(γ, H, e) from (n, P, |v|²), as :func:`conserved`."""
    lorentz = 1.0 / np.sqrt(1.0 - np.asarray(v2))
    H = enthalpy_np(n, p, gamma_ad)
    e = lorentz * H - (H - 1.0) / (x_factor(gamma_ad) * lorentz)
    return lorentz, H, e
