"""Measurements of a run: errors against exact solutions, plateaus, conservation, vacuum fans.

Definitions used in summary.json
--------------------------------
* ``l1``: volume-weighted mean absolute error over fluid particles,
  L1(f) = Σᵢ Vᵢ |fᵢ − f_exact(xᵢ)| / Σᵢ Vᵢ, with Vᵢ the particle volume (lab frame).
* ``plateaus``: medians of p, v_x, n over the particles inside each exact star plateau, shrunk by
  15 % of its width on each side (to stay clear of the smeared waves); ``*_relerr`` relative to
  the exact value, ``vx_abserr`` the v_x error in units of c (defined where v* = 0).
* ``plateaus.*.{p,vx,n}_scatter``: the robust scatter of the same quantity on the plateau,
  1.4826 × median |fᵢ − median f| (the MAD, scaled to equal the standard deviation of Gaussian
  noise), divided by |f_exact|.  Its plateau: the particles whose exact state at their final
  position is that star state (ξ = x/t between the wave's tail and the contact), trimmed by 20 %
  of its width at each end (``scatter_particles``, ``scatter_xi_range``); ``vx_scatter_abs`` is
  the v_x scatter in units of c (defined where v* = 0).  The median measures a
  bias, the scatter noise (post-shock ringing, unstable modes), which the median hides.
* resolution rule (:func:`resolution_breaches`): across a resolution series L1 and the plateau
  scatter must not grow.
* ``energy_drift``/``momentum_drift``: |Σνe(t) − Σνe(0)| / |Σνe(0)|; for momentum the change of
  |Σν**S**| is divided by the scale Σν|**S**| + Σν e (momentum may be zero initially).
"""
from __future__ import annotations

import numpy as np


def l1_errors(V, fields: dict, exact: dict) -> dict:
    w = np.asarray(V, dtype=float)
    return {k: float(np.sum(w * np.abs(fields[k] - exact[k])) / np.sum(w)) for k in exact if k in fields}


#: fraction of each star plateau's width dropped at both ends: medians, scatter
MEDIAN_SHRINK = 0.15
SCATTER_TRIM = 0.20
#: 1.4826 × MAD is the standard deviation of normally distributed values
MAD_TO_SIGMA = 1.4826


def robust_scatter(values, exact: float) -> float | None:
    """1.4826 × median |fᵢ − median f| / |exact| (None for no values or exact = 0)."""
    f = np.asarray(values, dtype=float)
    if f.size == 0 or exact == 0:
        return None
    return float(MAD_TO_SIGMA * np.median(np.abs(f - np.median(f))) / abs(exact))


#: the trend removed by :func:`detrended_scatter`: its degree, and the refits that leave out
#: values more than TREND_CLIP robust standard deviations from it
TREND_DEGREE = 2
TREND_PASSES = 5
TREND_CLIP = 3.0


def detrended_scatter(xi, values, exact: float, degree: int = TREND_DEGREE) -> float | None:
    """Robust scatter (:func:`robust_scatter`) of f about its least-squares polynomial of
    ``degree`` in ξ over the same particles (refitted without the values beyond TREND_CLIP robust
    standard deviations, so that a few particles of a smeared contact do not bend it): the
    particle-scale noise without a smooth profile across the window, taken over the values the
    last fit kept.  A plateau that has not yet converged to the self-similar state (a ramp
    or a bend in n across a shell) raises the scatter of f but not this.  Waves (the sound waves an
    unstable step grows) pass through the fit the more fully the shorter they are: a wave a third
    of the window long keeps 90 % of its scatter, a sixth 98 %, one as long as the window about
    half.  None for fewer than ``degree`` + 3 values or exact = 0."""
    xi, f = np.asarray(xi, dtype=float), np.asarray(values, dtype=float)
    if f.size < degree + 3 or exact == 0:
        return None
    centre, half = 0.5 * (xi.max() + xi.min()), 0.5 * (xi.max() - xi.min()) or 1.0
    u = (xi - centre) / half  # a well-conditioned abscissa on [-1, 1]
    def inliers(r):  # within TREND_CLIP robust standard deviations of the median
        return np.abs(r - np.median(r)) <= TREND_CLIP * robust_scatter(r, 1.0)

    keep = inliers(f)  # the first fit leaves out the values far from the plateau's median
    if keep.sum() < degree + 3:
        keep[:] = True
    for _ in range(TREND_PASSES):  # refit without the outliers (a smeared contact, a spike)
        residual = f - np.polyval(np.polyfit(u[keep], f[keep], degree), u)
        new = inliers(residual)
        if new.sum() < degree + 3 or np.array_equal(new, keep):
            break
        keep = new
    return robust_scatter(residual[keep], exact)


def plateau_windows(star, shrink: float = MEDIAN_SHRINK) -> dict:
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


def plateau_medians(xi, fields: dict, windows: dict, exact_at, scatter_windows: dict | None = None) -> dict:
    """Median of p, v_x, n inside each window, beside the exact value at the window centre; with
    ``scatter_windows`` (same names, e.g. ``plateau_windows(star, SCATTER_TRIM)``) also their
    robust scatter (:func:`robust_scatter`, ``*_scatter``) and the scatter about a quadratic
    trend (:func:`detrended_scatter`, ``*_detrended``) inside those."""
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
        # in units of c: defined also where v* = 0 (symmetric collisions)
        entry["vx_abserr"] = abs(entry["vx"] - entry["vx_exact"]) if entry["vx"] is not None else None
        if scatter_windows is not None and name in scatter_windows:
            slo, shi = scatter_windows[name]
            ssel = (xi >= slo) & (xi <= shi)
            entry["scatter_particles"] = int(ssel.sum())
            entry["scatter_xi_range"] = [float(slo), float(shi)]
            for k in ("p", "vx", "n"):
                entry[k + "_scatter"] = robust_scatter(fields[k][ssel], float(centre[k][0]))
                entry[k + "_detrended"] = detrended_scatter(xi[ssel], fields[k][ssel], float(centre[k][0]))
            # in units of c: defined also where v* = 0 (symmetric collisions)
            entry["vx_scatter_abs"] = robust_scatter(fields["vx"][ssel], 1.0)
        out[name] = entry
    return out


#: the resolution rule: L1 must not grow; a plateau scatter may not exceed RULE_SCATTER_GROWTH ×
#: the previous value unless it stays at or below RULE_SCATTER_FLOOR
RULE_SCATTER_FLOOR = 1e-3
RULE_SCATTER_GROWTH = 1.1
#: fewest particles in a scatter window for its MAD to enter the rule
RULE_MIN_PARTICLES = 10


def resolution_breaches(runs: list, quantities=("n", "p", "vx"), measure: str = "scatter") -> list:
    """Where errors grow with resolution, for runs of one problem: dicts with ``n_left``, ``l1``
    and ``plateaus`` (as in summary.json).  Consecutive resolutions are compared: L1 must not
    grow, and a star-plateau ``measure`` (``scatter``, or ``detrended``: the scatter about the
    quadratic trend) counts as growing when it exceeds RULE_SCATTER_GROWTH × the previous value
    and RULE_SCATTER_FLOOR (below a 0.1 % scatter a plateau is quiet and the sampling noise of the
    MAD dominates); plateaus with fewer than RULE_MIN_PARTICLES particles in either scatter window
    are not compared.  Returns one sentence per breach."""
    runs = sorted(runs, key=lambda r: r["n_left"])
    out = []
    for a, b in zip(runs, runs[1:]):
        span = f"({a['n_left']} → {b['n_left']})"
        for q in quantities:
            la, lb = (a.get("l1") or {}).get(q), (b.get("l1") or {}).get(q)
            if la is not None and lb is not None and lb > la:
                out.append(f"L1({q}) {la:.3g} → {lb:.3g} {span}")
        pa, pb = a.get("plateaus") or {}, b.get("plateaus") or {}
        for side in sorted(set(pa) & set(pb)):
            if min(pa[side].get("scatter_particles") or 0, pb[side].get("scatter_particles") or 0) < RULE_MIN_PARTICLES:
                continue
            for q in quantities:
                sa, sb = pa[side].get(f"{q}_{measure}"), pb[side].get(f"{q}_{measure}")
                if sa is not None and sb is not None and sb > RULE_SCATTER_GROWTH * sa and sb > RULE_SCATTER_FLOOR:
                    out.append(f"{side} {measure}({q}) {100 * sa:.3g} % → {100 * sb:.3g} % {span}")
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
