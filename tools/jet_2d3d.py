"""The jet in 2D against 3D at matched resolution across the opening: a figure and a table.

    python tools/jet_2d3d.py [--particles 16000] [--jet3d-run runs/jet3d] [--out docs/results/jet_2d3d.json]
                             [--figure docs/figures/jet_2d3d.png]

Runs ``jet3d`` (or reads the ``summary.json`` of a finished run with ``--jet3d-run``, which must
have the same parameters) and ``jet2d`` in the same reservoir (width, length, wall, aperture and
end time of jet3d) with the same numerics (jet3d's scene defaults) and the same number of
lattice spacings across the opening, so that what differs is the dimension: a square opening
in a box against a slot in a rectangle.  Writes, per run, the time series of the flux-weighted
opening Mach number and γ, γ at the sonic plane, the ejecta's fastest 10⁻¹/10⁻²/10⁻³ and the
shares of baryons and of the energy Σνe that have left the reservoir, the steady-window means
(second half of the run), and a three-panel figure.
"""
import argparse
import importlib
import json
import math
import sys
import time
from pathlib import Path


from taichi_srsph import io, runner
from taichi_srsph.scene import get as get_scene

ROOT = Path(__file__).resolve().parent.parent
KEYS3D = ("width", "length", "wall", "aperture", "t_end", "H0", "gamma_ad")


def _jet3d_params(particles):
    return get_scene("jet3d").resolve({"particles": particles})


def _matched_2d(p3):
    """jet2d parameters in jet3d's reservoir with the same spacings across the opening."""
    dx = importlib.import_module(get_scene("jet3d").build.__module__).spacing(p3)
    area2 = p3["length"] * p3["width"] + p3["wall"] * p3["aperture"]
    n2 = int(round(2.0 * area2 / (math.sqrt(3.0) * dx * dx)))
    numerics = get_scene("jet3d").numerics
    return {**{k: p3[k] for k in KEYS3D}, "particles": max(n2, 500), **numerics}, p3["aperture"] / dx


def _series(summary):
    rows = []
    for r in summary["diagnostics"].get("series", []):
        op, so, ej = r.get("opening") or {}, r.get("sonic") or {}, r.get("ejecta") or {}
        rows.append({"t": r["t"], "mach": op.get("mach"), "lorentz": op.get("lorentz"),
                     "sonic_lorentz": so.get("lorentz"),
                     **{f"fastest_{f}": ej.get(f"lorentz_fastest_{f}") for f in ("0.1", "0.01", "0.001")},
                     "baryon_fraction_out": ej.get("baryon_fraction_out"),
                     "energy_fraction_out": ej.get("energy_fraction_out")})
    return rows


def _row(name, summary, across):
    d = summary["diagnostics"]
    op, so = d.get("steady_opening", {}), d.get("steady_sonic", {})
    ej = d["final"]["ejecta"]
    return {"run": name, "particles": summary["particles"], "spacings_across": across, "steps": summary["steps"],
            "wall_seconds": summary["wall_seconds"], "opening_mach": op.get("mach"), "opening_lorentz": op.get("lorentz"),
            "sonic_lorentz": so.get("lorentz"), "sonic_x_over_wall": so.get("x_over_wall"),
            "stagnation_bernoulli": d.get("steady_stagnation_bernoulli"),
            **{f"fastest_{f}": ej.get(f"lorentz_fastest_{f}") for f in ("0.1", "0.01", "0.001")},
            "max_lorentz": ej.get("max_lorentz"), "baryon_fraction_out": ej.get("baryon_fraction_out"),
            "energy_fraction_out": ej.get("energy_fraction_out"), "energy_drift": summary["energy_drift"],
            "series": _series(summary)}


def _figure(path, rows, throat, limit):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    for r, c in zip(rows, ("C0", "C3")):
        s = [q for q in r["series"] if q["mach"] is not None]
        t = [q["t"] for q in s]
        ax[0].plot(t, [q["mach"] for q in s], "-", color=c, label=f"{r['run']}: Mach")
        ax[0].plot(t, [q["lorentz"] / throat for q in s], "--", color=c, label=f"{r['run']}: γ/γ*")
        e = [q for q in r["series"] if q["fastest_0.1"] is not None]
        for f, st in (("0.1", "-"), ("0.01", "--"), ("0.001", ":")):
            ax[1].plot([q["t"] for q in e], [q[f"fastest_{f}"] for q in e], st, color=c,
                       label=f"{r['run']}: fastest {f}")
        b = [q for q in r["series"] if q["energy_fraction_out"] is not None]
        ax[2].plot([q["t"] for q in b], [q["energy_fraction_out"] for q in b], "-", color=c,
                   label=f"{r['run']}: energy")
        ax[2].plot([q["t"] for q in b], [q["baryon_fraction_out"] for q in b], "--", color=c,
                   label=f"{r['run']}: baryons")
    ax[0].axhline(1.0, color="k", lw=0.6)
    ax[0].set(xlabel="t", ylabel="opening (flux-weighted over the channel)", ylim=(0.0, 1.5),
              title="Mach number and γ/γ* at the opening")
    ax[1].axhline(limit, color="k", lw=0.6, ls=":")
    ax[1].text(0.02, limit, f" 1D vacuum limit {limit:.3f}", va="bottom", transform=ax[1].get_yaxis_transform())
    ax[1].set(xlabel="t", ylabel="γ", title="fastest ejecta (baryon fraction)")
    ax[2].set(xlabel="t", ylabel="share that has left (x > wall)", title="reservoir drained")
    for a in ax:
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--particles", type=int, default=None, help="jet3d particles (default: the scene's)")
    ap.add_argument("--jet3d-run", type=Path, default=None, help="a finished jet3d run to read instead of running it")
    ap.add_argument("--out", type=Path, default=ROOT / "docs/results/jet_2d3d.json")
    ap.add_argument("--figure", type=Path, default=ROOT / "docs/figures/jet_2d3d.png")
    args = ap.parse_args()
    if args.jet3d_run is not None:
        s3 = io.read_summary(args.jet3d_run / "summary.json")
        p3 = {**_jet3d_params(s3["parameters"]["particles"]), **s3["parameters"]}
        if args.particles is not None and args.particles != p3["particles"]:
            sys.exit(f"error: {args.jet3d_run} has particles={p3['particles']}, not {args.particles}")
    else:
        p3 = _jet3d_params(args.particles)
        t0 = time.perf_counter()
        s3 = runner.run_scene("jet3d", {"particles": p3["particles"]}, quiet=False).summary
        print(f"jet3d: {time.perf_counter() - t0:.0f} s", flush=True)
    p2, across = _matched_2d(p3)
    s2 = runner.run_scene("jet2d", p2, quiet=True).summary
    rows = [_row(f"jet2d ({s2['particles']})", s2, across), _row(f"jet3d ({s3['particles']})", s3, across)]
    exact = s3["diagnostics"]["exact"]
    out = {"command": "python tools/jet_2d3d.py" + (f" --jet3d-run {args.jet3d_run}" if args.jet3d_run else ""),
           "jet3d_parameters": {k: p3[k] for k in (*KEYS3D, "particles")}, "jet2d_parameters": p2,
           "exact": exact, "rows": rows}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=1) + "\n")
    _figure(args.figure, rows, exact["throat"]["lorentz"], exact["lorentz_1d_vacuum_limit"])
    hdr = ("run", "spacings_across", "opening_mach", "opening_lorentz", "sonic_lorentz", "fastest_0.1",
           "fastest_0.01", "fastest_0.001", "baryon_fraction_out", "energy_fraction_out", "wall_seconds")
    print("  ".join(hdr))
    for r in rows:
        print("  ".join(f"{r[k]:.4g}" if isinstance(r[k], float) else str(r[k]) for k in hdr))
    print(f"wrote {args.out} and {args.figure}")


if __name__ == "__main__":
    main()
