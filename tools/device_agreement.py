"""How closely a GPU arch reproduces cpu: ``compare`` on jet2d and khi2d (cpu and the arch, f32 and
f64), jet2d to t = 0.05 in f64, and the discrete switches that round-off flipped.

    python tools/device_agreement.py [--arch vulkan] [--particles 2000] [--steps 10]
                                     [--out docs/results/device_agreement_vulkan.json]

For every run pair the JSON holds the ``compare`` rows (largest, median and L1 relative
differences of n, P, γ, particle by particle).  "Switch flips": in the two final states of a pair
of f64 runs, the pairs of particles within the force reach whose first-order switch decisions
differ — the C_cd pressure-ratio switch (|ln(P_i/P_j)| > C_cd ln 10) and the MUSCL monotonicity
switch (C_shock e·(v_j − v_i) ≤ min c_s) — counted on the host from the snapshots (wall images
are not included).  On a CPU Vulkan driver (lavapipe) the timings are not GPU speed.
"""
import argparse
import json
import math
from pathlib import Path

import numpy as np

from taichi_srsph import cli, io
from taichi_srsph.config import Numerics
from taichi_srsph.kernel import CUTOFF


def compare(scene, arch, sets, steps, out: Path, precisions="f32,f64"):
    """The ``compare`` command on cpu and ``arch`` (each run in its own child process), its JSON."""
    argv = ["compare", scene, "--archs", f"cpu,{arch}", "--precision", precisions, "--out", str(out), "--quiet"]
    if steps:
        argv += ["--steps", str(steps)]
    for s in sets:
        argv += ["--set", s]
    cli.main(argv)
    return json.loads((out / "compare.json").read_text())


def _state(run_dir: Path, gamma_ad: float):
    snap = io.read_snapshot(io.list_snapshots(run_dir)[-1])
    p = snap.particles
    order = np.argsort(p["ParticleIDs"])
    x = snap.positions[order][:, :2]
    v = np.asarray(p["Velocities"])[order][:, :2]
    n = np.asarray(p[io.STORED_AS["n"]])[order]
    pr = np.asarray(p["Pressures"])[order]
    h = np.asarray(p[io.STORED_AS["h"]])[order]
    H = 1.0 + gamma_ad / (gamma_ad - 1.0) * pr / n
    cs = np.sqrt((gamma_ad - 1.0) * (H - 1.0) / H)
    return x, v, pr, h, cs


def switch_flips(dir_a: Path, dir_b: Path, gamma_ad: float = 5.0 / 3.0) -> dict:
    """Pairs whose C_cd or monotonicity decision differs between two runs' final states."""
    num = Numerics()
    a, b = _state(dir_a, gamma_ad), _state(dir_b, gamma_ad)
    x, _, _, h, _ = a
    pi, pj = [], []
    for k in range(len(x) - 1):  # all pairs within the force reach (small runs: brute force)
        d2 = np.sum((x[k + 1:] - x[k]) ** 2, axis=1)
        m = np.flatnonzero(d2 < (CUTOFF["force"] * np.maximum(h[k], h[k + 1:])) ** 2)
        pi.append(np.full(len(m), k))
        pj.append(k + 1 + m)
    i, j = np.concatenate(pi), np.concatenate(pj)

    def decisions(s):
        xs, vs, ps, hs, cs = s
        r = xs[i] - xs[j]
        e = r / np.linalg.norm(r, axis=1)[:, None]
        jump = np.abs(np.log(ps[i] / ps[j])) > num.c_cd * math.log(10.0)
        approach = np.sum(e * (vs[j] - vs[i]), axis=1)
        smooth = (num.c_shock * approach <= np.minimum(cs[i], cs[j])) & ~jump
        return jump, smooth

    ja, sa = decisions(a)
    jb, sb = decisions(b)
    return {"pairs": int(len(i)), "c_cd_flips": int(np.sum(ja != jb)), "monotonicity_flips": int(np.sum(sa != sb))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--arch", default="vulkan")
    ap.add_argument("--particles", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--work", default="runs/device_agreement")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    out = Path(args.out or f"docs/results/device_agreement_{args.arch}.json")
    work = Path(args.work)
    result = {"arch": args.arch, "particles": args.particles, "steps": args.steps, "runs": {}}
    for scene in ("jet2d", "khi2d"):
        d = work / f"{scene}_{args.steps}steps"
        res = compare(scene, args.arch, [f"particles={args.particles}"], args.steps, d)
        res["switch_flips_f64"] = switch_flips(d / "cpu-f64", d / f"{args.arch}-f64")
        result["runs"][f"{scene} {args.steps} steps"] = res
        print((d / "compare.txt").read_text(), res["switch_flips_f64"], flush=True)
    d = work / "jet2d_t0.05"
    res = compare("jet2d", args.arch, [f"particles={args.particles}", "t_end=0.05"], None, d, precisions="f64")
    res["switch_flips_f64"] = switch_flips(d / "cpu-f64", d / f"{args.arch}-f64")
    result["runs"]["jet2d to t = 0.05, f64"] = res
    print((d / "compare.txt").read_text(), res["switch_flips_f64"], flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
