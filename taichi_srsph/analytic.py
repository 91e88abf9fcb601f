"""Exact solutions the scenes are measured against (docs/method.md §8): hot gas at rest
expanding into vacuum in 1D (the simple-wave fan, its front and the distribution of its baryons
in γ) and the steady sonic throat of a nozzle fed from rest (Bernoulli with the sonic condition).
"""
from __future__ import annotations

import math

import numpy as np


def _psi(c, gamma_ad):
    """ψ(c) = (2/√(Γ−1)) atanh(c/√(Γ−1)): ∫ c_s dn/n along an isentrope (docs/method.md §8.1)."""
    g = math.sqrt(gamma_ad - 1.0)
    return (2.0 / g) * np.arctanh(np.asarray(c) / g)


def vacuum_front_lorentz(H0: float, gamma_ad: float) -> float:
    """γ_max = cosh y_max, y_max = (2/√(Γ−1)) ln(√H₀ + √(H₀−1)) (docs/method.md §8.1)."""
    y = (2.0 / math.sqrt(gamma_ad - 1.0)) * math.log(math.sqrt(H0) + math.sqrt(H0 - 1.0))
    return math.cosh(y)


def vacuum_fan(xi, n0: float, p0: float, gamma_ad: float) -> dict:
    """Exact rarefaction of gas at rest (x < 0) into vacuum (x > 0), sampled at ξ = x/t.

    Simple wave: rapidity y = ψ(c₀) − ψ(c), ξ = (v − c)/(1 − vc) on the C₋ characteristics;
    n = n₀ ((H−1)/(H₀−1))^{1/(Γ−1)} with c² = (Γ−1)(H−1)/H."""
    X = gamma_ad / (gamma_ad - 1.0)
    H0 = 1.0 + X * p0 / n0
    c0 = math.sqrt((gamma_ad - 1.0) * (H0 - 1.0) / H0)
    xi = np.asarray(xi, dtype=float)
    v_front = math.tanh(_psi(c0, gamma_ad))

    def xi_of(c):
        v = np.tanh(_psi(c0, gamma_ad) - _psi(c, gamma_ad))
        return (v - c) / (1.0 - v * c)

    lo, hi = np.zeros_like(xi), np.full_like(xi, c0)  # ξ(c) decreases with c
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        too_slow = xi_of(mid) < xi
        hi = np.where(too_slow, mid, hi)
        lo = np.where(too_slow, lo, mid)
    c = 0.5 * (lo + hi)
    H = 1.0 / (1.0 - c * c / (gamma_ad - 1.0))
    v = np.tanh(_psi(c0, gamma_ad) - _psi(c, gamma_ad))
    n = n0 * ((H - 1.0) / (H0 - 1.0)) ** (1.0 / (gamma_ad - 1.0))
    p = n * (H - 1.0) / X
    inside = (xi > -c0) & (xi < v_front)
    ahead = xi >= v_front
    n = np.where(inside, n, np.where(ahead, 0.0, n0))
    p = np.where(inside, p, np.where(ahead, 0.0, p0))
    v = np.where(inside, v, np.where(ahead, v_front, 0.0))
    return {"n": n, "p": p, "vx": v, "vt": np.zeros_like(v), "lorentz": 1.0 / np.sqrt(1.0 - v * v),
            "head": -c0, "front": v_front}


def fan_fraction_above(n0: float, p0: float, gamma_ad: float, samples: int = 200_001):
    """(γ grid, fraction of fan baryons with Lorentz factor above γ) for the vacuum fan.

    Baryons per unit ξ in the fan: t·N(ξ) = t·γn (lab density)."""
    fan = vacuum_fan(np.array([0.0]), n0, p0, gamma_ad)
    xi = np.linspace(fan["head"], fan["front"], samples)
    sol = vacuum_fan(xi, n0, p0, gamma_ad)
    dens = sol["lorentz"] * sol["n"]
    # cumulative baryons counted from the front backwards (trapezoid rule)
    seg = 0.5 * (dens[1:] + dens[:-1]) * np.diff(xi)
    from_front = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
    return sol["lorentz"], from_front / from_front[0], from_front[0]


def throat_state(H0, gamma_ad):
    """The steady sonic throat of gas at rest with H₀ (docs/method.md §8.3): H* is the real root of
    H³ − (2−Γ)H₀²H − (Γ−1)H₀² = 0, γ* = H₀/H*, v* = c_s*, and n*, P* from the isentrope."""
    roots = np.roots([1.0, 0.0, -(2.0 - gamma_ad) * H0 ** 2, -(gamma_ad - 1.0) * H0 ** 2])
    H = float(max(r.real for r in roots if abs(r.imag) < 1e-9))
    lorentz = H0 / H
    v = math.sqrt(1.0 - 1.0 / lorentz ** 2)
    n_ratio = ((H - 1.0) / (H0 - 1.0)) ** (1.0 / (gamma_ad - 1.0))  # isentrope
    p_ratio = n_ratio * (H - 1.0) / (H0 - 1.0)
    return {"H": H, "lorentz": lorentz, "v": v, "n_ratio": n_ratio, "p_ratio": p_ratio,
            "mach": 1.0, "flux_ratio": lorentz * n_ratio * v}
