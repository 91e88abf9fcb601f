"""Command line: a thin argparse front end over the library (docs/design.md §2).

    python -m taichi_srsph list
    python -m taichi_srsph scene NAME [--set key=value ...] [--arch ...] [--precision ...] [--restart SNAP]
                                      [--out DIR] [--t-end T] [--no-movie] [--quiet]

A user mistake (unknown scene or key, invalid value, unavailable backend) is answered with one
line on stderr and exit status 2, before anything is written.
"""
from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from .config import ConfigError, parse_set_args


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _scene_args(sc):
    sc.add_argument("name")
    sc.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scene or numerics parameter (repeatable)")
    sc.add_argument("--arch", choices=("cpu", "cuda", "vulkan", "auto"), default=None)
    sc.add_argument("--precision", choices=("f32", "f64"), default=None)
    sc.add_argument("--out", default=None, help="output directory (default runs/NAME)")
    sc.add_argument("--t-end", type=float, default=None)
    sc.add_argument("--no-movie", action="store_true")
    sc.add_argument("--quiet", action="store_true")
    sc.add_argument("--restart", default=None, metavar="DIR/snapshot_NNNN.h5",
                    help="continue a run from one of its snapshots (outputs go to its directory "
                         "unless --out is given)")


def _name_arg(sp):
    sp.add_argument("name")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m taichi_srsph", description="Special-relativistic Godunov SPH on Taichi")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, (help_, add_args, _) in COMMANDS.items():
        add_args(sub.add_parser(name, help=help_))
    return p


def _list(args):
    from .scene import registry

    scenes = registry()
    width = max(len(n) for n in scenes)
    for name in sorted(scenes):
        print(f"{name:<{width}}  {scenes[name].description}")
    return 0


def _params(args):
    from .config import NUMERICS
    from .scene import get

    scene = get(args.name)
    for title, table in (("scene", scene.all_params()), ("numerics", NUMERICS)):
        print(f"[{title}]")
        for key, prm in table.items():
            if title == "numerics" and key in scene.numerics:  # this scene's own default
                print(f"  {key} = {scene.numerics[key]!r}   (scene default; global {prm.default!r}; "
                      f"{prm.allowed()}) {prm.help}")
            else:
                print(f"  {key} = {prm.default!r}   ({prm.allowed()}) {prm.help}")
    return 0


def _scene(args):
    from . import backend, runner

    overrides = parse_set_args(args.sets)
    for flag, key in ((args.arch, "arch"), (args.precision, "precision"), (args.t_end, "t_end")):
        if flag is not None:
            overrides[key] = flag
    if args.out:
        out = Path(args.out)
    else:
        out = Path(args.restart).parent if args.restart else Path("runs") / args.name
    plan = runner.prepare(args.name, overrides, out=out, movie=not args.no_movie, quiet=args.quiet,
                          restart=args.restart)
    try:
        backend.select(plan.numerics.arch, plan.numerics.precision)
    except backend.BackendUnavailable as err:
        raise ConfigError(str(err)) from None
    # SIGTERM and SIGINT (Ctrl-C) end a run after its current step: the movie is closed, a final
    # snapshot and summary.json (status "interrupted") are written; a second signal aborts at
    # once.  SIGINT explicitly: a shell starts background jobs with SIGINT ignored, and Python then
    # keeps it ignored, so `kill -INT` would not stop the run
    signal.signal(signal.SIGTERM, _terminate)
    signal.signal(signal.SIGINT, _terminate)
    result = runner.execute(plan)
    s = result.summary
    if not args.quiet:
        print(f"{s['scene']}: {s['status']} at t = {s['time']:.6g} after {s['steps']} steps, "
              f"{s['wall_seconds']:.1f} s wall, {s['particle_steps_per_second'] or 0:.3g} particle-steps/s; "
              f"outputs in {out}", file=sys.stderr)
    if (s.get("diagnostics") or {}).get("warning"):
        print(f"warning: {s['diagnostics']['warning']}", file=sys.stderr)
    if s["status"] == "failed":
        print(f"error: {s['message']}", file=sys.stderr)
        return 1
    return 130 if s["status"] == "interrupted" else 0


def _terminate(signum, frame):
    """Stop between two steps (never inside a step or a file write); a second signal at once."""
    from . import runner  # imported by the scene command before the handler is installed

    if runner.request_stop():
        raise KeyboardInterrupt


def _lazy(module: str, attr: str):
    """A command implemented in another module, imported only when it runs."""

    def run(args):
        import importlib

        return getattr(importlib.import_module(module, __package__), attr)(args)

    return run


def _lazy_args(module: str, attr: str):
    def add(sp):
        import importlib

        getattr(importlib.import_module(module, __package__), attr)(sp)

    return add


# command name -> (help, add_arguments(subparser), run(args) -> exit status)
COMMANDS = {
    "list": ("list the scenes", lambda sp: None, _list),
    "params": ("list the parameters of a scene with defaults", _name_arg, _params),
    "scene": ("run a scene to its end", _scene_args, _scene),
    "compare": ("one scene on several backends and precisions: speed and differences",
                _lazy_args(".compare", "add_arguments"), _lazy(".compare", "main")),
    "tradeoff": ("error against run time over a grid of settings (--vary key=v1,v2)",
                 _lazy_args(".tradeoff", "add_arguments"), _lazy(".tradeoff", "main")),
    "view": ("run a scene live in a window", _lazy_args(".viewer", "add_arguments"), _lazy(".viewer", "main")),
}


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        return COMMANDS[args.command][2](args)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`
        sys.stderr.close()
        return 0
