"""Error of the linearised pair solution against the exact solver, as a function of the wave strength.

    python tools/adaptive_error.py [--pairs 400000] [--seed 1] [--out docs/results/adaptive_error.json]

Random pairs per adiabatic index Γ ∈ GAMMAS: a left state with n = 10^U(−3,3), P = 10^U(−4,4) (cold
to ultra-hot gas, H − 1 from 10⁻⁷ to 10⁷), Lorentz factor 10^U(0,2) in a uniformly random direction
(so v^t up to 0.99995 and |v^n| up to the same); a right state with ln P shifted by δ N(0,1), the
normal rapidity by δ c_s N(0,1), v^t scaled by e^{δ N(0,1)/10} and n by e^{U(−2,2)} (a contact),
δ = 10^U(−4,0).  The linearised solution is ``adaptive.make(LINEAR_ALL)`` (every pair with strength
s = max|x* − x_s| < 0.99 linearised); s is measured by ``adaptive.strength_batch``.  Per bin of s:
max and 99th percentile of |Δ ln p*|/s² and of |Δy*|/(k̄ s²) (y* = atanh v*, k̄ the mean slope
du/d ln p of the two sides: the rapidity error in ln p units), and the largest |Δ ln p*|, |Δv*|.
f64 (fast math off) for the law; f32 (fast math on): the adaptive solver at the default threshold
and the exact solver, both in f32 against the f64 exact solver (the f32 floor: f32 rapidities of
|v^n| → 1 and f32 ln p of cold gas carry errors that 1/k amplifies in p*, for both solvers alike).
Inputs are rounded to f32 first, so both precisions solve the same pairs.

Also: the smallest strength of any pair the exact solver finds a vacuum for (receding random
pairs), to be compared with the bound X/2 (docs/adaptive_solver.md) below which the adaptive
solver may linearise.
"""
import argparse
import json
import sys

import numpy as np

from taichi_srsph import backend, riemann
from taichi_srsph.riemann import adaptive, batch

GAMMAS = (4.0 / 3.0, 1.4, 5.0 / 3.0, 2.0)
EDGES = 10.0 ** np.arange(-4.0, 0.01, 0.5)
LINEAR_ALL = 0.99  # threshold of the linearised solution: every pair below it (< X/2 for Γ ≤ 2)


def states(rng, m, gamma):
    n = 10.0 ** rng.uniform(-3, 3, m)
    p = 10.0 ** rng.uniform(-4, 4, m)
    lor = 10.0 ** rng.uniform(0, 2, m)
    v = np.sqrt(1.0 - 1.0 / lor**2)
    th = rng.uniform(0.0, np.pi, m)
    vn, vt = v * np.cos(th), v * np.sin(th)
    X = gamma / (gamma - 1.0)
    cs = np.sqrt(gamma * p / (n + X * p))
    delta = 10.0 ** rng.uniform(-4, 0, m)
    p2 = p * np.exp(delta * rng.standard_normal(m))
    vn2 = np.tanh(np.arctanh(vn) + delta * cs * rng.standard_normal(m))
    vt2 = vt * np.exp(0.1 * delta * rng.standard_normal(m))
    n2 = n * np.exp(rng.uniform(-2, 2, m))
    ok = vn2**2 + vt2**2 < 1.0
    return [np.ascontiguousarray(a[ok]) for a in (n, p, vn, vt, n2, p2, vn2, vt2)]


def slopes(arrays, gamma):
    """Mean du/d ln p of the two sides, F c_s/Γ (host copy of exact._slope)."""
    out = []
    for n, p, vn, vt in (arrays[:4], arrays[4:]):
        X = gamma / (gamma - 1.0)
        e = X * p / n
        cs2 = (gamma - 1.0) * e / (1.0 + e)
        alpha2 = vt**2 / (1.0 - vn**2 - vt**2)
        out.append(np.sqrt(1.0 + alpha2 * (1.0 - cs2)) / (1.0 + alpha2) * np.sqrt(cs2) / gamma)
    return 0.5 * (out[0] + out[1])


def solve_both(arrays, gamma, theta):
    """(strength, exact p*, v*, adaptive(θ) p*, v*) in the current precision, as float64."""
    dtype = backend.np_real()
    arrays = [a.astype(dtype) for a in arrays]
    m = len(arrays[0])
    s = np.zeros(m, dtype)
    adaptive.strength_batch(*arrays, gamma, s)
    p_ex, v_ex = riemann.solve(*arrays, gamma, solver="exact")
    p_lin, v_lin = np.zeros(m, dtype), np.zeros(m, dtype)
    batch.solve_batch(adaptive.make(theta), *arrays, gamma, p_lin, v_lin)
    return tuple(a.astype(np.float64) for a in (s, p_ex, v_ex, p_lin, v_lin))


def bins(s):
    for lo, hi in zip(EDGES[:-1], EDGES[1:]):
        sel = (s >= lo) & (s < hi)
        if sel.any():
            yield [float(lo), float(hi)], sel


def table(arrays, gamma, f64):
    """The f64 error law per strength bin (module docstring)."""
    s, p_ex, v_ex, p_lin, v_lin = f64
    k = slopes(arrays, gamma)
    dlnp = np.abs(np.log(p_lin / p_ex))
    dy = np.abs(np.arctanh(v_lin) - np.arctanh(v_ex)) / k
    rows = []
    for edge, sel in bins(s):
        s2 = s[sel] ** 2
        rows.append({"strength": edge, "pairs": int(sel.sum()),
                     "lnp_over_s2_max": float(np.max(dlnp[sel] / s2)),
                     "lnp_over_s2_p99": float(np.percentile(dlnp[sel] / s2, 99)),
                     "y_over_k_s2_max": float(np.max(dy[sel] / s2)),
                     "y_over_k_s2_p99": float(np.percentile(dy[sel] / s2, 99)),
                     "lnp_max": float(np.max(dlnp[sel])), "v_max": float(np.max(np.abs(v_lin - v_ex)[sel]))})
    return rows


def table_f32(f64, f32):
    """f32 adaptive (default θ) and f32 exact, both against the f64 exact solver, per f64 strength bin."""
    s, p_ex, v_ex = f64[:3]
    _, p32, v32, p_lin, v_lin = f32
    rows = []
    for edge, sel in bins(s):
        rows.append({"strength": edge, "pairs": int(sel.sum()),
                     "adaptive_lnp_max": float(np.max(np.abs(np.log(p_lin / p_ex))[sel])),
                     "exact_lnp_max": float(np.max(np.abs(np.log(p32 / p_ex))[sel])),
                     "adaptive_v_max": float(np.max(np.abs(v_lin - v_ex)[sel])),
                     "exact_v_max": float(np.max(np.abs(v32 - v_ex)[sel]))})
    return rows


def vacuum_strength(rng, m, gamma):
    """Smallest strength among random receding pairs that the exact solver finds a vacuum for."""
    n = 10.0 ** rng.uniform(-3, 3, (2, m))
    p = 10.0 ** rng.uniform(-4, 4, (2, m))
    v = np.sqrt(1.0 - 1.0 / (10.0 ** rng.uniform(0, 2, (2, m))) ** 2)
    th = rng.uniform(0.0, np.pi, (2, m))
    vn, vt = v * np.cos(th), v * np.sin(th)
    vn = np.stack([-np.abs(vn[0]), np.abs(vn[1])])  # receding
    arrays = [np.ascontiguousarray(a) for a in (n[0], p[0], vn[0], vt[0], n[1], p[1], vn[1], vt[1])]
    p_ex, _ = riemann.solve(*arrays, gamma)
    s = np.zeros(m)
    adaptive.strength_batch(*arrays, gamma, s)
    vac = p_ex == 0.0
    return {"pairs": m, "vacuum_pairs": int(vac.sum()),
            "min_strength_of_vacuum_pairs": float(np.min(s[vac])) if vac.any() else None}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", type=int, default=400_000, help="random pairs per Γ")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="docs/results/adaptive_error.json")
    args = ap.parse_args()
    out = {"command": "python tools/adaptive_error.py " + " ".join(sys.argv[1:]), "edges": EDGES.tolist(),
           "linear_all": LINEAR_ALL,
           "default_threshold": adaptive.DEFAULT_THRESHOLD,
           "f64": {}, "f32": {}, "vacuum": {}}
    samples, f64 = {}, {}
    backend.init("cpu", "f64")
    for gamma in GAMMAS:
        key = f"{gamma:.4f}"
        # f32-representable inputs, so that f32 and f64 solve the same pairs
        arrays = [a.astype(np.float32).astype(np.float64) for a in states(np.random.default_rng(args.seed),
                                                                             args.pairs, gamma)]
        ok = (arrays[2] ** 2 + arrays[3] ** 2 < 1.0) & (arrays[6] ** 2 + arrays[7] ** 2 < 1.0)
        samples[key] = [np.ascontiguousarray(a[ok]) for a in arrays]
        f64[key] = solve_both(samples[key], gamma, LINEAR_ALL)
        out["f64"][key] = rows = table(samples[key], gamma, f64[key])
        print(f"f64 Γ = {key}", file=sys.stderr)
        for r in rows:
            print(f"  s {r['strength'][0]:8.1e}-{r['strength'][1]:8.1e} {r['pairs']:7d}  "
                  f"|Δln p*|/s² max {r['lnp_over_s2_max']:.3f} p99 {r['lnp_over_s2_p99']:.3f}   "
                  f"|Δy*|/(k s²) max {r['y_over_k_s2_max']:.3f} p99 {r['y_over_k_s2_p99']:.3f}   "
                  f"max |Δln p*| {r['lnp_max']:.2e} |Δv*| {r['v_max']:.2e}", file=sys.stderr)
        out["vacuum"][key] = vacuum_strength(np.random.default_rng(args.seed + 1), args.pairs // 4, gamma)
        print(f"  vacuum: {out['vacuum'][key]}", file=sys.stderr)
    backend.init("cpu", "f32")
    for gamma in GAMMAS:
        key = f"{gamma:.4f}"
        out["f32"][key] = rows = table_f32(f64[key], solve_both(samples[key], gamma, adaptive.DEFAULT_THRESHOLD))
        print(f"f32 Γ = {key} (against f64 exact; adaptive θ = {adaptive.DEFAULT_THRESHOLD:g})", file=sys.stderr)
        for r in rows:
            print(f"  s {r['strength'][0]:8.1e}-{r['strength'][1]:8.1e} {r['pairs']:7d}  max |Δln p*| adaptive "
                  f"{r['adaptive_lnp_max']:.2e} exact {r['exact_lnp_max']:.2e}   max |Δv*| adaptive "
                  f"{r['adaptive_v_max']:.2e} exact {r['exact_v_max']:.2e}", file=sys.stderr)
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
