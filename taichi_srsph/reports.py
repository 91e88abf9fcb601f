"""Figures and files a scene writes beside its summary at the end of a run (``Scene.report``);
each written to a temporary name and renamed, like every output."""
from . import io


def jet_report(out, p, diag):
    """``jet_diagnostics.png`` of a jet run (the flux-weighted state in the opening against the
    steady throat, the ejecta Lorentz factors by baryon fraction against the 1D vacuum and
    Bernoulli limits, the axis profile) and its time series as ``timeseries.json``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = diag.get("series", [])
    io.write_summary(out / "timeseries.json", series)
    throat = diag["exact"]["throat"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    t = [r["t"] for r in series if r["opening"]]
    ax = axes[0]
    for key, ref, lab in (("mach", 1.0, "Mach γv/(γ_s c_s)"), ("lorentz", throat["lorentz"], "γ"),
                          ("n_ratio", throat["n_ratio"], "n/n₀"), ("p_ratio", throat["p_ratio"], "P/P₀")):
        line, = ax.plot(t, [r["opening"][key] for r in series if r["opening"]], label=lab)
        ax.axhline(ref, color=line.get_color(), ls=":", lw=1)
    for name, ls in (("entrance", "--"), ("exit", "-.")):
        te = [r["t"] for r in series if r.get(name)]
        ax.plot(te, [r[name]["mach"] for r in series if r.get(name)], color="C0", ls=ls, lw=0.8,
                label=f"Mach at the channel {name}")
    ts = [r["t"] for r in series if r.get("stagnation_bernoulli")]
    ax.plot(ts, [r["stagnation_bernoulli"] for r in series if r.get("stagnation_bernoulli")], color="k", lw=0.8,
            label="reservoir γH/H₀ (a ≤ r ≤ 2a)")
    if diag.get("steady_opening"):
        ax.axvspan(*diag["steady_opening"]["window"], color="0.9", zorder=0)
    ax.set_xlabel("t"); ax.set_title("flux-weighted state in the opening (dotted: steady throat)", fontsize=10)
    ax.legend(fontsize=7)
    ax = axes[1]
    te = [r["t"] for r in series if "max_lorentz" in r["ejecta"]]
    for key, lab in (("max_lorentz", "max"), ("lorentz_fastest_0.001", "fastest 10⁻³"),
                     ("lorentz_fastest_0.01", "fastest 10⁻²"), ("lorentz_fastest_0.1", "fastest 10⁻¹")):
        ax.plot(te, [r["ejecta"][key] for r in series if "max_lorentz" in r["ejecta"]], label=lab)
    ax.axhline(diag["exact"]["lorentz_1d_vacuum_limit"], color="k", ls="--", lw=1, label="1D vacuum limit")
    ax.axhline(diag["exact"]["bernoulli_limit"], color="k", ls=":", lw=1, label="Bernoulli limit H₀")
    ax.set_xlabel("t"); ax.set_ylabel("γ"); ax.set_title("ejecta Lorentz factor by baryon fraction")
    ax.legend(fontsize=8)
    ax = axes[2]
    prof = diag.get("axis_profile", [])
    ax.plot([r["x"] for r in prof], [r["bernoulli"] for r in prof], "o-", color="C0", label="γH/H₀")
    ax.plot([r["x"] for r in prof], [r["lorentz"] for r in prof], "s-", color="C1", label="γ")
    steady = (diag.get("axis_steady") or {}).get("profile", [])
    if steady:
        ax.plot([r["x"] for r in steady], [r["bernoulli"] for r in steady], "o", color="C0", ms=9, mfc="none",
                label="γH/H₀, gas that left in the steady window")
    ax.axhline(1.0, color="k", ls=":", lw=1)
    ax.axhline(diag["exact"]["bernoulli_limit"], color="k", ls="--", lw=1)
    ax.set_xlabel("x (axis, beyond the opening)"); ax.set_title(f"axis at t = {diag['final']['t']:.3g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    with io.atomic_path(out / "jet_diagnostics.png", ".png") as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)
