"""``compare`` command: the same scene on several backends and precisions, side by side.

    python -m taichi_srsph compare SCENE [--archs cpu,cuda,vulkan] [--precision f32,f64]
                                         [--set key=value ...] [--steps N] [--out DIR]

Each available (arch, precision) runs as its own ``scene`` subprocess (one ``ti.init`` per
process).  For each the table gives the device (GPU, driver or CPU model), the wall time per step
(after the first), particle-steps per second, the compile time (first step minus a steady step)
and the difference of n, P and γ, particle by particle (matched by id), from the cpu-f64 run and
from the cpu run in the same precision: the largest relative difference and the relative L1
difference Σ|a − b| / Σ|b|.  An arch that this machine lacks is listed as ``unavailable``; a
Vulkan driver that runs on the CPU (lavapipe) is marked, since its timings are not GPU speed.  The cpu-f64 reference runs twice: ``cpu_f64_bitwise`` says whether the two
runs agree bit for bit (the neighbour order is deterministic, every sum is taken in a fixed
order, so they must).

``--steps N`` stops every run after N steps (a fixed amount of work; the runs then end at times
that differ by round-off only); without it each run goes to the scene's t_end.  Outputs:
``DIR/compare.json`` and ``DIR/compare.txt`` (default ``runs/compare_SCENE``).
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from . import io
from .config import ConfigError

#: the compared quantities and their datasets (io.STORED_AS)
FIELDS = {"n": io.STORED_AS["n"], "P": io.STORED_AS["p"], "lorentz": io.STORED_AS["lorentz"]}


def add_arguments(sp):
    sp.add_argument("name", help="scene")
    sp.add_argument("--archs", default="cpu,cuda,vulkan", help="comma-separated: cpu, cuda, vulkan")
    sp.add_argument("--precision", default="f32,f64", help="comma-separated: f32, f64")
    sp.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    sp.add_argument("--steps", type=int, default=None, help="stop every run after this many steps")
    sp.add_argument("--out", default=None, help="output directory (default runs/compare_SCENE)")
    sp.add_argument("--no-repeat", action="store_true", help="run the cpu-f64 reference only once")
    sp.add_argument("--timeout", type=float, default=None, help="seconds allowed per run")
    sp.add_argument("--quiet", action="store_true")


def _split(text: str, allowed, what: str) -> list[str]:
    items = [a.strip() for a in text.split(",") if a.strip()]
    bad = [a for a in items if a not in allowed]
    if bad or not items:
        raise ConfigError(f"--{what} {text!r} is invalid: expected a comma-separated list of "
                          f"{', '.join(allowed)}")
    return list(dict.fromkeys(items))


def _final_state(run_dir: Path) -> dict:

    snaps = io.list_snapshots(run_dir)
    if not snaps:
        raise FileNotFoundError(f"no snapshot in {run_dir}")
    snap = io.read_snapshot(snaps[-1], ["ParticleIDs", *FIELDS.values()])
    order = np.argsort(snap.particles["ParticleIDs"])
    return {k: np.asarray(snap.particles[v])[order].astype(np.float64) for k, v in FIELDS.items()} | \
        {"pid": snap.particles["ParticleIDs"][order], "time": snap.time}


def differences(a: dict, ref: dict) -> dict:
    """Largest, median and L1 relative differences of n, P, γ between two final states (same ids)."""
    if not np.array_equal(a["pid"], ref["pid"]):
        return {"error": "different particle sets"}
    out = {}
    for k in FIELDS:
        d = np.abs(a[k] - ref[k])
        scale = np.abs(ref[k])
        rel = d / np.maximum(scale, 1e-300)
        out[k] = {"max_rel": float(np.max(rel)) if d.size else 0.0,
                  "median_rel": float(np.median(rel)) if d.size else 0.0,
                  "l1_rel": float(d.sum() / max(scale.sum(), 1e-300))}
    return out


def _bitwise(a: dict, b: dict) -> bool:
    return all(np.array_equal(a[k], b[k]) for k in (*FIELDS, "pid")) and a["time"] == b["time"]


def _run(scene, arch, precision, sets, steps, run_dir: Path, timeout):
    from .study import run_scene_child

    sets = list(sets) + ([f"max_steps={steps}"] if steps is not None else [])
    try:
        s, reason, wall = run_scene_child(scene, run_dir, sets, ["--arch", arch, "--precision", precision],
                                          timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "message": f"no result within {timeout:g} s"}
    if s is None:
        return {"status": "error", "message": reason}
    steady = s.get("steady_step_seconds")
    return {"status": s["status"], "message": s.get("message"), "device": s.get("device"),
            "device_kind": s.get("device_kind"), "steps": s["steps"], "time": s["time"],
            "particles": s["particles"], "process_seconds": wall, "step_seconds": steady,
            "particle_steps_per_second": s["particles"] / steady if steady else None,
            "compile_seconds": (s["first_step_seconds"] - steady) if steady else None,
            "energy_drift": s.get("energy_drift")}


def main(args) -> int:
    from . import backend, runner
    from .config import parse_set_args

    archs = _split(args.archs, ("cpu", "cuda", "vulkan"), "archs")
    precs = _split(args.precision, ("f32", "f64"), "precision")
    if args.steps is not None and args.steps < 2:
        raise ConfigError(f"--steps {args.steps} is invalid: expected an integer >= 2")
    over = parse_set_args(args.sets)
    for key in ("arch", "precision"):
        if key in over:
            raise ConfigError(f"--set {key}=... is chosen by compare itself; use --archs / --precision")
    runner.prepare(args.name, over)  # validates the scene and every key before anything runs
    out = Path(args.out) if args.out else Path("runs") / f"compare_{args.name}"
    say = (lambda m: None) if args.quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    available = {a: (a == "cpu" or backend.probe(a)) for a in archs}
    out.mkdir(parents=True, exist_ok=True)
    combos = [("cpu", "f64")] + [(a, p) for a in archs for p in precs if (a, p) != ("cpu", "f64")]
    if not args.no_repeat:
        combos.insert(1, ("cpu", "f64#2"))
    rows, states = [], {}
    for arch, prec in combos:
        label = f"{arch}-{prec}"
        if not available.get(arch, True):
            rows.append({"arch": arch, "precision": prec, "label": label, "status": "unavailable",
                         "message": f"{arch} is not available on this machine"})
            say(f"{label}: unavailable")
            continue
        say(f"{label}: running ...")
        row = {"arch": arch, "precision": prec.split("#")[0], "label": label,
               **_run(args.name, arch, prec.split("#")[0], args.sets, args.steps, out / label.replace("#", "_"),
                      args.timeout)}
        if row["status"] in ("completed", "stopped"):
            states[label] = _final_state(out / label.replace("#", "_"))
        rows.append(row)
        say(f"{label}: {row['status']}" + (f", {row['step_seconds'] * 1e3:.1f} ms/step" if row.get("step_seconds") else ""))
    ref = states.get("cpu-f64")
    for row in rows:
        if row["label"] not in states or row["label"] == "cpu-f64":
            continue
        if ref is not None:
            row["difference_from_cpu_f64"] = differences(states[row["label"]], ref)
        same = states.get(f"cpu-{row['precision']}")
        if row["arch"] != "cpu" and row["precision"] != "f64" and same is not None:
            row["difference_from_cpu_same_precision"] = differences(states[row["label"]], same)
    result = {"scene": args.name, "set": args.sets, "steps": args.steps, "rows": rows,
              "cpu_f64_bitwise": (_bitwise(states["cpu-f64"], states["cpu-f64#2"])
                                  if "cpu-f64" in states and "cpu-f64#2" in states else None)}

    io.write_summary(out / "compare.json", result)
    table = format_table(result)
    tmp = out / ".compare.txt.tmp"
    tmp.write_text(table + "\n")
    tmp.replace(out / "compare.txt")
    if not args.quiet:
        print(table)
    return 0 if ref is not None else 1


def format_table(result: dict) -> str:
    def f(x, fmt):
        return format(x, fmt) if isinstance(x, (int, float)) else "-"

    rows = result["rows"]
    width = max([len(str(r.get("device") or "")) for r in rows] + [6])
    lines = [f"compare {result['scene']}" + (f" ({result['steps']} steps)" if result["steps"] else ""),
             f"{'run':<11} {'device':<{width}} {'status':<11} {'ms/step':>9} {'p-steps/s':>10} {'compile s':>9}"]
    for r in rows:
        st = r.get("step_seconds")
        dev = str(r.get("device") or "")
        lines.append(f"{r['label']:<11} {dev:<{width}} {r['status']:<11} {f(st * 1e3 if st else None, '.2f'):>9} "
                     f"{f(r.get('particle_steps_per_second'), '.3g'):>10} {f(r.get('compile_seconds'), '.2f'):>9}")
    if any(r.get("device_kind") == "cpu" and r["arch"] == "vulkan" for r in rows):
        lines.append("(the Vulkan device is a driver that runs on the CPU: its timings are not GPU speed)")
    lines += ["", "differences of n, P, γ particle by particle (relative: largest, median, L1):",
              f"{'run':<11} {'against':<8} " + " ".join(f"{h:>9}" for h in
                                                   ("n max", "n median", "n L1", "P max", "P median", "P L1",
                                                    "γ max", "γ median", "γ L1"))]
    for r in rows:
        for key, against in (("difference_from_cpu_f64", "cpu-f64"),
                             ("difference_from_cpu_same_precision", f"cpu-{r['precision']}")):
            d = r.get(key)
            if not d or "error" in d:
                continue
            cells = []
            for k in FIELDS:
                cells += [f(d[k]["max_rel"], ".2e"), f(d[k]["median_rel"], ".2e"), f(d[k]["l1_rel"], ".2e")]
            lines.append(f"{r['label']:<11} {against:<8} " + " ".join(f"{c:>9}" for c in cells))
    bw = result["cpu_f64_bitwise"]
    lines.append(f"two cpu-f64 runs bitwise identical: {bw if bw is not None else 'not checked'}")
    return "\n".join(lines)
