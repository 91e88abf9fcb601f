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


def lorentz_at_fraction(lorentz, nu, fraction: float, total: float | None = None) -> float:
    """γ exceeded by the fastest ``fraction`` of the baryons (of ``total``, default Σν)."""
    order = np.argsort(lorentz)[::-1]
    cum = np.cumsum(np.asarray(nu)[order])
    total = cum[-1] if total is None else total
    k = int(np.searchsorted(cum, fraction * total))
    return float(np.asarray(lorentz)[order][min(k, len(order) - 1)])
