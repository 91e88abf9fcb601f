"""Godunov SPH against standard SPH (``scheme=standard``): the talk's three comparisons, and every
scene of the paper run with the standard scheme.

    python tools/standard_sph.py contact   # Sod's contact: the pressure blip, equal ν and equal spacing
    python tools/standard_sph.py shocks    # blast and strong_blast: shock position, overshoot, noise
    python tools/standard_sph.py khi       # khi2d (5000 and 20000 particles, seed 0.0025, t = 1.5): Godunov,
                                           # standard, standard + conductivity
    python tools/standard_sph.py scenes    # scheme=standard on every scene of the paper (the studies'
                                           # rows and ultra_shock, tangential, sod2d at their defaults)

Each study writes ``docs/results/standard_<study>.json`` (rows; a study run again skips the rows
it holds and resumes) and ``docs/figures/standard_<study>.png`` (scenes: no figure), and prints a
Markdown table.
``--particles`` (contact, shocks: scale the paper's counts; khi: one count) makes a quick run;
the docs' tables are at the defaults.  Runs are in-process, one ``ti.init`` each.
"""
from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import numpy as np

from taichi_srsph import runner
from taichi_srsph.study import Rows

ROOT = Path(__file__).resolve().parent.parent
SCHEMES = {"godunov": {}, "standard": {"scheme": "standard"}}


def _run(scene: str, over: dict, frames: int | None = 2):
    """One run; ``frames`` output times (2: none inside the run, so Δt is never shortened to land
    on one; None: the scene's default, whose time series the khi2d growth fit needs)."""
    t0 = time.time()
    r = runner.run_scene(scene, {**({"frames": frames} if frames else {}), **over}, quiet=True)
    return r, time.time() - t0


def _stars(summary: dict):
    """(ξ_tail, ξ_contact, ξ_shock) of a 1D Riemann scene's left fan/shock, contact and right shock,
    from the plateau windows of its summary (each window is its region shrunk by 20 % at each end)."""
    d = summary["diagnostics"]
    v_star = d["exact_star"]["v_star"]
    lo_l, hi_l = d["plateaus"]["left"]["xi_range"]
    lo_r, hi_r = d["plateaus"]["right"]["xi_range"]
    return lo_l - (hi_l - lo_l) / 3.0, v_star, hi_r + (hi_r - lo_r) / 3.0


def _sorted(state, x0: float, t: float):
    x = state["x"][:, 0]
    o = np.argsort(x)
    return (x[o] - x0) / t, state["p"][o], state["n"][o], state["vel"][o, 0]


# ---- contact --------------------------------------------------------------------------------------
def contact_row(label: str, over: dict) -> dict:
    """The pressure around Sod's contact: within half of each star region of it, the largest
    |P − P*|/P*, its sign, and the width (in units of x) where |P − P*|/P* > 1 %."""
    r, wall = _run("sod", over)
    s = r.summary
    row = {"key": label, "scene": "sod", "overrides": over, "status": s["status"], "steps": s["steps"],
           "wall_seconds": wall, "particles": s["particles"], "message": s.get("message") or "",
           "time": s["time"]}
    if s["status"] != "completed":
        return row
    params = s["parameters"]
    xi, p, n, vx = _sorted(r.state, params["x0"], params["t_end"])
    tail, c, shock = _stars(s)
    p_star = s["diagnostics"]["exact_star"]["p_star"]
    win = (xi > c - 0.5 * (c - tail)) & (xi < c + 0.5 * (shock - c))
    dev = (p[win] - p_star) / p_star
    k = int(np.argmax(np.abs(dev)))
    x_win = xi[win] * params["t_end"]
    off = x_win[np.abs(dev) > 0.01]
    keep = (xi > c - 0.8 * (c - tail)) & (xi < c + 0.8 * (shock - c))
    return {**row, "p_star": p_star,
            "blip": float(dev[k]), "blip_abs": float(abs(dev[k])),
            "blip_width": float(off.max() - off.min()) if off.size else 0.0,
            "particles_off_1pc": int(off.size), "l1": s["diagnostics"]["l1"],
            "profile": {"xi": xi[keep].tolist(), "p": p[keep].tolist(), "n": n[keep].tolist()},
            "xi_contact": c}


def contact(args):
    rows = Rows.load(args.out or ROOT / "docs/results/standard_contact.json")
    f = args.particles / 3200.0 if args.particles else 1.0
    cases = {"equal ν (3200 | 400)": {"n_left": max(16, round(3200 * f))},
             "equal spacing (1800 | 1800)": {"equal_nu": False, "n_left": max(16, round(1800 * f)),
                                             "n_right": max(16, round(1800 * f))}}
    for case, base in cases.items():
        for scheme, extra in SCHEMES.items():
            label = f"{case} {scheme}" + (f" scaled {f:g}" if f != 1.0 else "")
            if label not in rows:
                rows.put({"case": case, "scheme": scheme, **contact_row(label, {**base, **extra})})
                _say(rows.get(label), "blip_abs")
    print("| case | scheme | particles | largest (P − P*)/P* near the contact | width with |ΔP| > 1 % | "
          "rms (P − P*)/P* over the star region | L1(P) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows.values():
        if r["status"] != "completed":
            print(f"| {r['case']} | {r['scheme']} | {r['particles']} | {r['status']} at t = {r['time']:.4g} after "
                  f"{r['steps']} steps: {r['message']} | | | |")
            continue
        rms = np.sqrt(np.mean((np.array(r["profile"]["p"]) / r["p_star"] - 1.0) ** 2))
        print(f"| {r['case']} | {r['scheme']} | {r['particles']} | {100 * r['blip']:+.2f} % | "
              f"{r['blip_width']:.4f} ({r['particles_off_1pc']} particles) | {100 * rms:.2f} % | "
              f"{r['l1']['p']:.2e} |")
    _figure_contact(rows, ROOT / "docs/figures/standard_contact.png")


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"figure: {path}", file=sys.stderr)


def _figure_contact(rows, path):
    plt = _pyplot()
    cases = sorted({r["case"] for r in rows.values()})
    fig, axes = plt.subplots(1, len(cases), figsize=(6 * len(cases), 4), squeeze=False)
    for ax, case in zip(axes[0], cases):
        for r in rows.values():
            if r["case"] != case or r["status"] != "completed":
                continue
            pr = r["profile"]
            ax.plot(pr["xi"], np.array(pr["p"]) / r["p_star"], ".", ms=2, label=r["scheme"])
            ax.axvline(r["xi_contact"], color="0.7", lw=0.8)
        ax.set_title(f"sod, {case}")
        ax.set_xlabel("x / t")
        ax.set_ylabel("P / P* (exact)")
        ax.legend()
    _save(fig, path)


# ---- shocks ---------------------------------------------------------------------------------------
SHOCK_CASES = {"blast": {"n_left": 5000}, "strong_blast": {"n_left": 900, "n_right": 900}}
SHOCK_VARIANTS = {"godunov": {}, "standard α=0.5": {"scheme": "standard", "av_alpha": 0.5},
                  "standard α=1": {"scheme": "standard"}, "standard α=2": {"scheme": "standard", "av_alpha": 2.0}}


def shock_row(label: str, scene: str, over: dict) -> dict:
    """Right shock position (the outermost particle with n above the mean of n_R and n_R*) against
    the exact ξ_s, the largest n in the shell against n_R*, and the plateau medians and scatter."""
    r, wall = _run(scene, over)
    s = r.summary
    row = {"key": label, "scene": scene, "overrides": over, "status": s["status"], "steps": s["steps"],
           "wall_seconds": wall, "particles": s["particles"], "message": s.get("message") or ""}
    if s["status"] != "completed":
        return row
    params = s["parameters"]
    d = s["diagnostics"]
    xi, p, n, vx = _sorted(r.state, params["x0"], params["t_end"])
    _, _, shock = _stars(s)
    n_rs = d["exact_star"]["n_r_star"]
    jump = 0.5 * (params["n_r"] + n_rs)
    right = xi > d["exact_star"]["v_star"]
    above = np.where(right & (n > jump))[0]
    row.update({
        "xi_shock_exact": shock, "xi_shock": float(xi[above.max()]) if above.size else None,
        "shell_n_max_over_exact": float(n[right].max() / n_rs),
        "plateaus": {side: {k: d["plateaus"][side].get(k) for k in
                            ("p_relerr", "vx_relerr", "n_relerr", "p_scatter", "n_scatter", "vx_scatter")}
                     for side in ("left", "right")},
        "l1": d["l1"], "profile": {"xi": xi[right].tolist(), "n": (n[right] / n_rs).tolist()}})
    return row


def shocks(args):
    rows = Rows.load(args.out or ROOT / "docs/results/standard_shocks.json")
    for scene, base in SHOCK_CASES.items():
        f = args.particles / base["n_left"] if args.particles else 1.0
        base = {k: max(16, round(v * f)) for k, v in base.items()}
        for variant, extra in SHOCK_VARIANTS.items():
            label = f"{scene} {variant}" + (f" scaled {f:g}" if f != 1.0 else "")
            if label not in rows:
                rows.put({"variant": variant, **shock_row(label, scene, {**base, **extra})})
                _say(rows.get(label), "status")
    print("| scene | variant | ξ_shock (exact) | max n / n_R* in the shell | shell P error, scatter | "
          "shell n error, scatter | L1(n) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows.values():
        if r["status"] != "completed":
            print(f"| {r['scene']} | {r['variant']} | {r['status']}: {r.get('message', '')} | | | | |")
            continue
        pr = r["plateaus"]["right"]
        xs = "–" if r["xi_shock"] is None else f"{r['xi_shock']:.4f}"
        print(f"| {r['scene']} | {r['variant']} | {xs} ({r['xi_shock_exact']:.4f}) | "
              f"{r['shell_n_max_over_exact']:.3f} | {100 * pr['p_relerr']:.2f} %, {_pc(pr['p_scatter'])} | "
              f"{100 * pr['n_relerr']:.2f} %, {_pc(pr['n_scatter'])} | {r['l1']['n']:.2e} |")
    _figure_shocks(rows, ROOT / "docs/figures/standard_shocks.png")


def _pc(x):
    return "–" if x is None else f"{100 * x:.2f} %"


def _figure_shocks(rows, path):
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(SHOCK_CASES), figsize=(6 * len(SHOCK_CASES), 4), squeeze=False)
    for ax, scene in zip(axes[0], SHOCK_CASES):
        for r in rows.values():
            if r["scene"] != scene or r["status"] != "completed":
                continue
            ax.plot(r["profile"]["xi"], r["profile"]["n"], ".-", ms=2, lw=0.5, label=r["variant"])
            ax.axvline(r["xi_shock_exact"], color="0.7", lw=0.8)
        ax.set_title(f"{scene}: the shocked shell")
        ax.set_xlabel("x / t")
        ax.set_ylabel("n / n_R* (exact)")
        ax.legend()
    _save(fig, path)


# ---- Kelvin–Helmholtz -----------------------------------------------------------------------------
KHI_VARIANTS = {"godunov": {}, "standard": {"scheme": "standard"},
                "standard + conductivity": {"scheme": "standard", "av_cond": 1.0}}
#: a seed 10× below the scene's, so that the mode grows linearly through the fit window
#: (1.5 τ ≤ t ≤ the sound crossing, amplitude < shear/8) before it saturates
KHI_SEED = 0.0025
KHI_COUNTS = (5000, 20000)


def khi(args):
    rows = Rows.load(args.out or ROOT / "docs/results/standard_khi.json")
    for particles, (variant, extra) in itertools.product([args.particles] if args.particles else KHI_COUNTS,
                                                         KHI_VARIANTS.items()):
        label = f"khi2d particles={particles} amplitude={KHI_SEED} t_end={args.t_end} {variant}"
        if label in rows:
            continue
        r, wall = _run("khi2d", {"particles": particles, "amplitude": KHI_SEED, "t_end": args.t_end, **extra},
                       frames=None)
        s = r.summary
        d = s["diagnostics"]
        rows.put({"key": label, "variant": variant, "particles": s["particles"], "status": s["status"],
                  "steps": s["steps"], "wall_seconds": wall, "tau_theory": d.get("tau_theory"),
                  "tau_measured": d.get("tau_measured"), "fit_window": d.get("fit_window"),
                  "energy_drift": s.get("energy_drift"),
                  "amplitude": [[q["t"], q["amplitude"]] for q in d.get("series", [])]})
        _say(rows.get(label), "tau_measured")
    print("| particles | variant | τ of the scene's fit (linear theory) | e-folding rate 1/τ over the fit window | "
          "amplitude at the window's start → end | steps |")
    print("|---|---|---|---|---|---|")
    for r in rows.values():
        tau = "none (no growth)" if r["tau_measured"] is None else f"{r['tau_measured']:.3f}"
        a = np.array(r["amplitude"])
        lo, hi = r["fit_window"] or (a[0, 0], a[-1, 0])
        w = (a[:, 0] >= lo) & (a[:, 0] <= hi)
        rate = np.polyfit(a[w, 0], np.log(a[w, 1]), 1)[0]  # least squares ln A = rate t + c
        print(f"| {r['particles']} | {r['variant']} | {tau} ({r['tau_theory']:.3f}) | {rate:+.3f} "
              f"(theory {1 / r['tau_theory']:+.3f}) | {a[w, 1][0]:.2e} → {a[w, 1][-1]:.2e} "
              f"(t = {lo:.2f} → {hi:.2f}) | {r['steps']} |")
    _figure_khi(rows, ROOT / "docs/figures/standard_khi.png")


def _figure_khi(rows, path):
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    tau = None
    for r in rows.values():
        a = np.array(r["amplitude"])
        if a.size:
            ax.semilogy(a[:, 0], a[:, 1], label=f"{r['variant']} ({r['particles']})")
            tau = r["tau_theory"]
    if tau:
        first = np.array(next(iter(rows.values()))["amplitude"])
        t = np.linspace(0, first[-1, 0], 50)
        ax.semilogy(t, first[0, 1] * np.exp(t / tau), "k:", label=f"linear growth, τ = {tau:.3f}")
    ax.set_xlabel("t")
    ax.set_ylabel("mode amplitude of v_y")
    ax.set_title("khi2d")
    ax.legend(fontsize=8)
    _save(fig, path)


# ---- every scene of the paper ---------------------------------------------------------------------
#: run here (scheme=standard, the scene's defaults); sod, blast, strong_blast and khi2d are the
#: standard-scheme rows of the three studies above, read from their result files
PAPER_SCENES = {"ultra_shock": {}, "tangential vt 0.9 | 0.9": {"scene": "tangential", "vt_l": 0.9, "vt_r": 0.9},
                "sod2d": {}}
FROM_STUDIES = (("sod", "contact", "equal ν (3200 | 400) standard"), ("blast", "shocks", "blast standard α=1"),
                ("strong_blast", "shocks", "strong_blast standard α=1"), ("khi2d", "khi", None))


def scenes(args):
    rows = Rows.load(args.out or ROOT / "docs/results/standard_scenes.json")
    for label, over in PAPER_SCENES.items():
        if label in rows:
            continue
        over = dict(over)
        scene = over.pop("scene", label)
        t0 = time.time()
        r = runner.run_scene(scene, {"frames": 2, "scheme": "standard", **over}, quiet=True)
        s = r.summary
        d = s.get("diagnostics", {})
        row = {"key": label, "scene": scene, "status": s["status"], "steps": s["steps"], "t": s["time"],
               "message": s.get("message") or "", "particles": s["particles"], "l1": d.get("l1"),
               "plateaus": {k: {q: v.get(q) for q in ("p_relerr", "vx_relerr", "n_relerr", "p_scatter")}
                            for k, v in d.get("plateaus", {}).items()},
               "wall_seconds": time.time() - t0}
        rows.put(row)
        _say(row, "status")
    table = []
    for scene, study, key in FROM_STUDIES:
        found = Rows.load(ROOT / f"docs/results/standard_{study}.json")
        if key is None:  # khi: the plain standard variant
            key = next((k for k in found.keys() if k.endswith(" standard")), None)
        r = found.get(key) if key else None
        table.append((scene, r if r else {"status": f"not run (python tools/standard_sph.py {study})"}))
    table += [(r["key"], r) for r in rows.values()]
    print("| scene | particles | status | steps | right (shell) plateau P error | L1(n) |")
    print("|---|---|---|---|---|---|")
    for label, r in table:
        pl = (r.get("plateaus") or {}).get("right", {})
        pe = "–" if not pl or pl.get("p_relerr") is None else f"{100 * pl['p_relerr']:.2f} %"
        l1 = "–" if not r.get("l1") else f"{r['l1']['n']:.2e}"
        status = r["status"] + (f" ({r['message']})" if r.get("message") else "")
        print(f"| {label} | {r.get('particles', '–')} | {status} | {r.get('steps', '–')} | {pe} | {l1} |")


def _say(row, field):
    print(f"{row['key']}: {field} = {row.get(field)} ({row.get('wall_seconds', 0):.0f} s)", file=sys.stderr,
          flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("study", choices=("contact", "shocks", "khi", "scenes"))
    ap.add_argument("--particles", type=int, default=None, help="quick run: scale the counts (see above)")
    ap.add_argument("--t-end", type=float, default=1.5, help="khi: end time (default 1.5, past the fit window)")
    ap.add_argument("--out", default=None, help="result file (default docs/results/standard_STUDY.json)")
    args = ap.parse_args(argv)
    {"contact": contact, "shocks": shocks, "khi": khi, "scenes": scenes}[args.study](args)


if __name__ == "__main__":
    main()
