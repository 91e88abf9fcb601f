"""``tradeoff`` command: accuracy against cost over a grid of settings.

    python -m taichi_srsph tradeoff SCENE --vary key=v1,v2,... [--vary ...] [--set key=value ...]
                                          [--out DIR] [--metric NAME] [--quiet]

Every combination of the ``--vary`` values is run as its own ``scene`` subprocess (so a crash or
a precision switch cannot leak into the next run).  Each row records the error against the
scene's exact solution (``diagnostics.l1`` of a 1D Riemann scene: volume-weighted L1 errors
Σ V|f − f_exact| / Σ V of n, P, vˣ, vᵗ, in the units of each field), the run time, the particle-steps per second and the status.  Rows go to
``DIR/tradeoff.csv`` and ``DIR/tradeoff.json`` as they finish; a second call with the same
``--out`` skips the rows already there, so an interrupted study resumes.  ``DIR/tradeoff.png``
plots error against run time on log axes, one marker per configuration, with the Pareto front
(no other configuration is both faster and more accurate).

Keys: any scene or numerics parameter, plus two shorthands:

* ``particles=N`` on a scene with ``n_left``/``n_right`` scales both, keeping their ratio;
* ``order=1|2``: 1 = first-order states (``recon=first``, ``halfstep=false``), 2 = MUSCL with
  the half-step shift (the defaults).

Run time is ``steady_step_seconds × steps`` from the run's summary: the first step, which
compiles the kernels, is replaced by a steady one, so that the study compares the schemes and not
the JIT; ``run_cpu_seconds`` is the same in CPU seconds of the run's process (all threads),
the steadier measure when other jobs share the machine.  ``--metric`` picks the error: ``l1``
(mean of the non-zero L1 entries, default; on one scene a fixed mixture, so it ranks
configurations consistently), ``l1.n``, ``l1.p``, ``l1.vx``, ``l1.vt``, or any dotted numeric
path of the scene's diagnostics.
"""
from __future__ import annotations

import csv
import itertools
import os
import sys
import time
from pathlib import Path

from .config import ConfigError
from .study import Rows, run_scene_child

ORDER = {"1": {"recon": "first", "halfstep": "false"}, "2": {"recon": "muscl", "halfstep": "true"}}
CSV_COLUMNS = ["key", "status", "error", "l1_n", "l1_p", "l1_vx", "l1_vt", "run_seconds", "run_cpu_seconds",
               "wall_seconds",
               "steps", "particles", "particle_steps_per_second", "message"]


def add_arguments(sp):
    sp.add_argument("name", help="scene")
    sp.add_argument("--vary", action="append", default=[], metavar="KEY=V1,V2,...",
                    help="a parameter and the values to try (repeatable; every combination runs)")
    sp.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="a parameter fixed for every run")
    sp.add_argument("--out", default=None, help="output directory (default runs/tradeoff_SCENE)")
    sp.add_argument("--metric", default="l1", help="error measure (default: mean of the L1 errors)")
    sp.add_argument("--quiet", action="store_true")


def parse_vary(items) -> list[tuple[str, list[str]]]:
    out = []
    for item in items:
        key, sep, values = item.partition("=")
        vals = [v.strip() for v in values.split(",") if v.strip()]
        if not sep or not key.strip() or not vals:
            raise ConfigError(f"--vary expects key=v1,v2,..., got {item!r}")
        if any(k == key.strip() for k, _ in out):
            raise ConfigError(f"--vary {key.strip()} is given twice")
        out.append((key.strip(), vals))
    if not out:
        raise ConfigError("tradeoff needs at least one --vary key=v1,v2,...")
    return out


def expand(scene, key: str, value: str, fixed: dict) -> dict:
    """The ``--set`` overrides one ``key=value`` of the study stands for (shorthands resolved)."""
    params = scene.all_params()
    if key == "particles" and "particles" not in params and "n_left" in params:
        try:
            total = int(value)
        except ValueError:
            raise ConfigError(f"particles={value!r} is invalid: expected an integer") from None
        nl = int(fixed.get("n_left", params["n_left"].default))
        nr = int(fixed.get("n_right", params["n_right"].default))
        left = max(1, round(total * nl / (nl + nr)))
        return {"n_left": str(left), "n_right": str(max(1, total - left))}
    if key == "order":
        if value not in ORDER:
            raise ConfigError(f"order={value!r} is invalid: expected one of {', '.join(ORDER)}")
        return dict(ORDER[value])
    return {key: value}


def configurations(scene, vary, fixed: dict) -> list[tuple[str, dict]]:
    """(row key, overrides) for every combination, validated before anything runs."""
    from . import runner

    rows = []
    for combo in itertools.product(*[[(k, v) for v in vals] for k, vals in vary]):
        over = dict(fixed)
        for k, v in combo:
            over.update(expand(scene, k, v, fixed))
        runner.prepare(scene.name, over)  # raises ConfigError naming a bad key or value
        rows.append((" ".join(f"{k}={v}" for k, v in combo), over))
    return rows


def metric_value(diag: dict, metric: str):
    if metric == "l1":
        l1 = diag.get("l1") or {}
        vals = [float(v) for v in l1.values() if v is not None and float(v) > 0.0]
        return sum(vals) / len(vals) if vals else None
    node = diag
    for part in metric.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return float(node) if isinstance(node, (int, float)) else None


def _run_one(scene: str, over: dict, out: Path, metric: str) -> dict:
    s, reason, wall = run_scene_child(scene, out, [f"{k}={v}" for k, v in over.items()])
    if s is None:
        return {"status": "error", "message": reason, "wall_seconds": wall}
    diag = s.get("diagnostics") or {}
    l1 = diag.get("l1") or {}
    steady = s.get("steady_step_seconds")
    run_s = steady * s["steps"] if steady else s.get("step_seconds")
    return {"status": s["status"], "message": s.get("message"), "error": metric_value(diag, metric),
            **{f"l1_{k}": l1.get(k) for k in ("n", "p", "vx", "vt")},
            "run_seconds": run_s, "wall_seconds": wall,
            "run_cpu_seconds": (s["steady_step_cpu_seconds"] * s["steps"]
                                if s.get("steady_step_cpu_seconds") else None), "steps": s["steps"], "particles": s["particles"],
            "particle_steps_per_second": (s["particles"] * s["steps"] / run_s) if run_s else None,
            "diagnostics": diag}


def pareto(rows: list[dict]) -> list[dict]:
    """Rows not dominated in (run_seconds, error): sorted by time, each more accurate than all
    faster ones."""
    ok = sorted((r for r in rows if r.get("error") is not None and r.get("run_seconds")),
                key=lambda r: (r["run_seconds"], r["error"]))
    front, best = [], float("inf")
    for r in ok:
        if r["error"] < best:
            front.append(r)
            best = r["error"]
    return front


def study_rows(out: Path, scene: str, vary, metric: str) -> Rows:
    """The study's rows in ``out/tradeoff.json`` (the finished ones: completed or stopped; a file
    that is not valid JSON counts as none), saved with the study's settings and Pareto front."""
    def document(rows):
        return {"scene": scene, "vary": dict(vary), "metric": metric, "rows": rows,
                "pareto": [r["key"] for r in pareto(rows)]}

    rows = Rows(out / "tradeoff.json", field="rows", document=document, summary=True)
    try:
        rows.read(keep=lambda r: r.get("status") in ("completed", "stopped"))
    except ValueError:
        pass
    return rows


def _write(out: Path, rows: Rows):
    tmp = out / ".tradeoff.csv.tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows.values():
            w.writerow(r)
    os.replace(tmp, out / "tradeoff.csv")
    rows.save()


def plot(out: Path, scene: str, rows: list[dict], metric: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    good = [r for r in rows if r.get("error") is not None and r.get("run_seconds")]
    if not good:
        return None
    fig, ax = plt.subplots(figsize=(11, 5.5), dpi=110)
    markers = "osD^v<>pP*Xh"
    for k, r in enumerate(good):
        ax.loglog(r["run_seconds"], r["error"], markers[k % len(markers)], ms=7, label=r["key"],
                  mfc="none" if r["status"] != "completed" else None)
    front = pareto(good)
    ax.loglog([r["run_seconds"] for r in front], [r["error"] for r in front], "k--", lw=1,
              drawstyle="steps-post", label="Pareto front")
    ax.set_xlabel("run time [s] (compilation excluded)")
    ax.set_ylabel(f"error ({metric})")
    ax.set_title(f"{scene}: accuracy against cost")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), ncol=1 if len(good) <= 20 else 2)
    fig.tight_layout()
    tmp = out / ".tradeoff.png.tmp.png"
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, out / "tradeoff.png")
    return out / "tradeoff.png"


def main(args) -> int:
    from .scene import get as get_scene

    scene = get_scene(args.name)
    vary = parse_vary(args.vary)
    from .config import parse_set_args

    fixed = parse_set_args(args.sets)
    configs = configurations(scene, vary, fixed)
    out = Path(args.out) if args.out else Path("runs") / f"tradeoff_{args.name}"
    out.mkdir(parents=True, exist_ok=True)
    rows = study_rows(out, args.name, vary, args.metric)
    todo = [(k, o) for k, o in configs if k not in rows]
    say = (lambda *a: None) if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    say(f"tradeoff {args.name}: {len(configs)} configurations, {len(configs) - len(todo)} already done")
    try:
        for n, (key, over) in enumerate(todo, 1):
            t0 = time.perf_counter()
            say(f"[{n}/{len(todo)}] {key} ...")
            row = {"key": key, "overrides": over, **_run_one(args.name, over, out / "runs" / _slug(key), args.metric)}
            rows.put(row, save=False)
            _write(out, rows)
            err = row.get("error")
            say(f"[{n}/{len(todo)}] {key}: {row['status']}, error {err:.3g}" if err is not None else
                f"[{n}/{len(todo)}] {key}: {row['status']} ({row.get('message')})")
            say(f"          run {row.get('run_seconds') or 0:.2f} s, {time.perf_counter() - t0:.1f} s wall")
    except KeyboardInterrupt:
        say("interrupted: the finished rows are kept; run the same command again to resume")
        _write(out, rows)
        plot(out, args.name, rows.values(), args.metric)
        return 130
    _write(out, rows)
    png = plot(out, args.name, rows.values(), args.metric)
    order = {k: i for i, (k, _) in enumerate(configs)}
    if not args.quiet:
        print(f"{'configuration':<44} {'status':<10} {'error':>10} {'run [s]':>9} {'p-steps/s':>10}")
        for r in sorted(rows.values(), key=lambda r: order.get(r["key"], 1e9)):
            e = f"{r['error']:.3e}" if r.get("error") is not None else "-"
            rs = f"{r['run_seconds']:.2f}" if r.get("run_seconds") else "-"
            ps = f"{r['particle_steps_per_second']:.3g}" if r.get("particle_steps_per_second") else "-"
            print(f"{r['key']:<44} {r['status']:<10} {e:>10} {rs:>9} {ps:>10}")
        print(f"Pareto front: {', '.join(r['key'] for r in pareto(rows.values()))}")
        print(f"wrote {out / 'tradeoff.csv'}, {out / 'tradeoff.json'}" + (f", {png}" if png else ""))
    return 0


def _slug(key: str) -> str:
    return "".join(c if c.isalnum() or c in "=.-_" else "_" for c in key) or "default"
