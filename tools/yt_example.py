"""A jet2d snapshot in yt: an SPH projection of the rest-frame density and a γ–x phase plot.

    python -m taichi_srsph scene jet2d --set particles=5000 --t-end 0.5 --out runs/jet2d_small --no-movie
    python tools/yt_example.py runs/jet2d_small/snapshot_0005.h5 docs/figures/jet2d_yt.png

Needs the analysis extra (``pip install -e ".[analysis]"``: yt and swiftsimio).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

path, out = sys.argv[1], sys.argv[2]
ds = yt.load(path)  # picks taichi_srsph's yt frontend (registered with the package)
shift = ds.parameters["header"]["Shift"]  # Coordinates = code-frame position + Shift
box = ds.parameters["header"]["BoxSize"]  # the domain is [0, BoxSize]

# projection along the unused z: yt's kernel integrated over z is a 2D kernel W2, so this is the
# SPH interpolant Σ_j V_j n_j W2 of the rest-frame density n, which falls to 0 at the free edges (a
# slice, ds.slice("z", shift[2]), is normalised by Σ_j V_j W and stays flat to the last kernel's edge)
nx, ny = 1000, int(1000 * box[1] / box[0])
frb = ds.proj(("PartType0", "RestFrameDensities"), "z").to_frb(
    width=box[0], height=box[1], resolution=(nx, ny), center=[box[0] / 2, box[1] / 2, shift[2]])
n = np.asarray(frb["PartType0", "RestFrameDensities"])

# every particle: code-frame x, Lorentz factor, baryon number (yt's "mass")
ad = ds.all_data()
x = ad["PartType0", "Coordinates"][:, 0].d - shift[0]
lorentz = ad["PartType0", "LorentzFactors"].d
nu = ad["gas", "mass"].d

fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.6), gridspec_kw={"width_ratios": [1.4, 1]})
extent = [-shift[0], box[0] - shift[0], -shift[1], box[1] - shift[1]]
im = left.imshow(np.ma.masked_less(n, 1e-3), origin="lower", extent=extent, cmap="viridis",  # n < 1e-3 blank
                 norm=LogNorm(vmin=1e-3, vmax=1.0))
fig.colorbar(im, ax=left, label="rest-frame density n")
left.set(xlabel="x", ylabel="y", title=f"jet2d in yt (SPH projection), t = {float(ds.current_time.to('code_time')):.2f}")
counts, xe, ye, quad = right.hist2d(x, lorentz, bins=(120, 80), weights=nu, cmin=1e-12, norm=LogNorm())
fig.colorbar(quad, ax=right, label="baryon number per bin")
right.set(xlabel="x", ylabel="Lorentz factor γ", title="γ–x phase plot (all particles)")
fig.tight_layout()
fig.savefig(out, dpi=110)
print(f"{out}: {len(x)} particles, max γ {lorentz.max():.3f}")
