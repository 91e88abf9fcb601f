"""Measurements of a run: errors against exact solutions, plateaus, conservation, vacuum fans.

Definitions used in summary.json
--------------------------------
* ``l1``: volume-weighted mean absolute error over fluid particles,
  L1(f) = Σᵢ Vᵢ |fᵢ − f_exact(xᵢ)| / Σᵢ Vᵢ, with Vᵢ the particle volume (lab frame).
* ``plateaus``: medians of p, v_x, n over the particles inside each exact star plateau, shrunk by
  15 % of its width on each side (to stay clear of the smeared waves).
* ``energy_drift``/``momentum_drift``: |Σνe(t) − Σνe(0)| / |Σνe(0)|; for momentum the change of
  |Σν**S**| is divided by the scale Σν|**S**| + Σν e (momentum may be zero initially).
"""
from __future__ import annotations

import math

import numpy as np


def l1_errors(V, fields: dict, exact: dict) -> dict:
    w = np.asarray(V, dtype=float)
    return {k: float(np.sum(w * np.abs(fields[k] - exact[k])) / np.sum(w)) for k in exact if k in fields}


def plateau_windows(star, shrink: float = 0.15) -> dict:
    """ξ ranges of the left and right star plateaus of an exact solution (reference.StarState):
    left from the left wave's tail to the contact, right from the contact to the right wave's
    tail; each shrunk by ``shrink`` of its width on both sides."""
    if star.vacuum:
        return {}
    out = {}
    for name, lo, hi in (("left", star.xi_l[1], star.v_star), ("right", star.v_star, star.xi_r[1])):
        w = hi - lo
        if w > 0:
            out[name] = (lo + shrink * w, hi - shrink * w)
    return out


def plateau_medians(xi, fields: dict, windows: dict, exact_at) -> dict:
    """Median of p, v_x, n inside each window, beside the exact value at the window centre."""
    out = {}
    for name, (lo, hi) in windows.items():
        sel = (xi >= lo) & (xi <= hi)
        centre = exact_at(np.array([0.5 * (lo + hi)]))
        entry = {"particles": int(sel.sum()), "xi_range": [float(lo), float(hi)]}
        for k in ("p", "vx", "n"):
            entry[k] = float(np.median(fields[k][sel])) if sel.any() else None
            entry[k + "_exact"] = float(centre[k][0])
            if entry[k] is not None and centre[k][0] != 0:
                entry[k + "_relerr"] = abs(entry[k] / float(centre[k][0]) - 1.0)
        out[name] = entry
    return out


def drift(initial: dict, final: dict) -> tuple[float, float]:
    e0 = initial["energy"]
    de = abs(final["energy"] - e0) / abs(e0) if e0 else float("nan")
    m0, m1 = np.asarray(initial["momentum"]), np.asarray(final["momentum"])
    scale = abs(e0) + float(np.linalg.norm(m0))
    dm = float(np.linalg.norm(m1 - m0)) / scale
    return float(de), dm


# ---- 1D expansion of gas at rest into vacuum (method spec §8.1) --------------------------------
def _psi(c, gamma_ad):
    """ψ(c) = (2/√(Γ−1)) atanh(c/√(Γ−1)): ∫ c_s dn/n along an isentrope (spec §8.1)."""
    g = math.sqrt(gamma_ad - 1.0)
    return (2.0 / g) * np.arctanh(np.asarray(c) / g)


def vacuum_front_lorentz(H0: float, gamma_ad: float) -> float:
    """γ_max = cosh y_max, y_max = (2/√(Γ−1)) ln(√H₀ + √(H₀−1)) (spec §8.1)."""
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


def lorentz_at_fraction(lorentz, nu, fraction: float, total: float | None = None) -> float:
    """γ exceeded by the fastest ``fraction`` of the baryons (of ``total``, default Σν)."""
    order = np.argsort(lorentz)[::-1]
    cum = np.cumsum(np.asarray(nu)[order])
    total = cum[-1] if total is None else total
    k = int(np.searchsorted(cum, fraction * total))
    return float(np.asarray(lorentz)[order][min(k, len(order) - 1)])
