"""The study harness: resumable result rows, and measurements run in child processes.

Used by the ``tradeoff`` and ``compare`` commands and by the scripts in ``tools/``.

Rows
    A study's result file holds a list of rows (JSON objects), each with a unique ``"key"``:
    either the file is that list, or it is a JSON object with the list under one field
    (``field="rows"``: ``tradeoff.json``).  :meth:`Rows.load` reads it (no rows when the file does
    not exist yet); :meth:`Rows.put` stores a finished row and rewrites the whole file atomically
    (a temporary file in the same directory, renamed onto it), so a study stopped part-way keeps
    every finished row and, run again, skips the keys it holds (``key in rows``) and resumes.
    Rows keep the order in which they were first stored; ``put`` with a stored key replaces
    that row in place.  :func:`row_key` is the key of a run named by its overrides.

Scene children
    :func:`run_scene_child` runs ``python -m taichi_srsph scene ...`` into a directory and returns
    its ``summary.json``: every run has its own ``ti.init``, and a crash or a precision switch
    cannot leak into the next run.

Function children
    A tool measures one case in a fresh process (its own ``ti.init``, its own peak RSS) by
    running itself again: :func:`run_function_child` starts ``python TOOL.py --child JSON-ARGS``
    (or ``python -m MODULE --child JSON-ARGS``); the child (:func:`child_args` reads the JSON
    list back) measures and hands its row to the parent with :func:`emit`, which prints
    ``RESULT {json}``; the parent takes the last such line of the child's stdout.  A child that
    exits without one, or runs out of time, gives a row with ``error`` (the exit status and the
    tail of stderr, or the timeout) and the ``ident`` fields that name the case.  Python puts a
    script's own directory first on ``sys.path``, so the child of a tool may import a sibling
    tool (``import bench``); :func:`proc_status` gives its current and peak resident memory.

Every child's environment is this process's with ``TI_SKIP_VERSION_CHECK=ON`` and :data:`ROOT`
(the directory that holds this ``taichi_srsph`` package) first on ``PYTHONPATH``: a tool script run
by path, or ``-m taichi_srsph`` from any directory, imports the same checkout as its parent.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterator

#: the directory holding the ``taichi_srsph`` package (the repository root of a checkout)
ROOT = Path(__file__).resolve().parent.parent

#: the prefix of the line that carries a function child's row
RESULT_PREFIX = "RESULT "


class Rows:
    """The rows of one result file, keyed by ``row["key"]`` (module docstring).

    ``indent``: the JSON indent of the file (None: one line).  ``field``: the file is a JSON
    object with the rows under this field; ``document(rows)`` then builds that object from the
    list of rows on every save.  ``summary=True`` writes through :func:`taichi_srsph.io.write_summary`
    (strict JSON: NumPy values converted, NaN and ±inf as null, indent 2, final newline); otherwise
    ``json.dump`` writes the document as it is."""

    def __init__(self, path: str | os.PathLike, *, indent: int | None = None, field: str | None = None,
                 document: Callable[[list], Any] | None = None, summary: bool = False):
        self.path = path
        self.indent = indent
        self.field = field
        self.document = document
        self.summary = summary
        self._rows: dict[str, dict] = {}

    @classmethod
    def load(cls, path: str | os.PathLike, *, keep: Callable[[dict], bool] | None = None, **options) -> "Rows":
        """The rows stored at ``path`` (``keep``: only the rows it accepts); ``options`` as for
        the constructor.  Raises ``ValueError`` on a file that is not valid JSON."""
        return cls(path, **options).read(keep)

    def read(self, keep: Callable[[dict], bool] | None = None) -> "Rows":
        """Replace the rows held by those stored in the file (none if it does not exist)."""
        rows = {}
        if os.path.exists(self.path):
            with open(self.path) as fh:
                data = json.load(fh)
            if self.field is not None:
                data = data.get(self.field, [])
            rows = {r["key"]: r for r in data if keep is None or keep(r)}
        self._rows = rows
        return self

    def __contains__(self, key) -> bool:
        return key in self._rows

    def __len__(self) -> int:
        return len(self._rows)

    def __iter__(self) -> Iterator[str]:
        return iter(self._rows)

    def keys(self) -> list[str]:
        return list(self._rows)

    def values(self) -> list[dict]:
        return list(self._rows.values())

    def get(self, key: str, default=None):
        return self._rows.get(key, default)

    def put(self, row: dict, save: bool = True) -> dict:
        """Store ``row`` under ``row["key"]`` and (``save``) rewrite the file."""
        self._rows[row["key"]] = row
        if save:
            self.save()
        return row

    def pop(self, key: str, default=None):
        """Remove the row ``key`` (not saved until the next :meth:`save` or :meth:`put`)."""
        return self._rows.pop(key, default)

    def save(self) -> None:
        """Write every row to the file atomically."""
        from . import io

        rows = self.values()
        doc = self.document(rows) if self.document is not None else rows
        if self.summary:
            io.write_summary(self.path, doc)
            return
        with io.atomic_path(self.path, ".tmp") as tmp:
            with open(tmp, "w") as fh:
                json.dump(doc, fh, indent=self.indent)


def row_key(name: str, overrides: dict) -> str:
    """``name`` and the ``key=value`` overrides, sorted by key, each after one space (``"sod "``
    without overrides): the row key of the studies that vary scene or numerics parameters."""
    return name + " " + " ".join(f"{k}={v}" for k, v in sorted(overrides.items()))


def child_env(root: str | os.PathLike = ROOT, **extra: str) -> dict:
    """The environment of a child process: this one's, ``TI_SKIP_VERSION_CHECK=ON``, ``root``
    first on ``PYTHONPATH`` (default :data:`ROOT`), then ``extra`` variables."""
    path = os.pathsep.join([os.fspath(root), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return {**os.environ, "TI_SKIP_VERSION_CHECK": "ON", "PYTHONPATH": path, **extra}


def run_scene_child(scene: str, out: str | os.PathLike, sets: list[str], extra: list[str] = (),
                    timeout: float | None = None, final_only: bool = True) -> tuple[dict | None, str, float]:
    """Run ``scene`` into ``out`` in a child process, without movie.

    ``sets``: ``key=value`` strings; ``extra``: further CLI arguments.  ``final_only``: no
    snapshot but the final one and a two-frame time series (``snapshots=0``, ``frames=2``, set
    before ``sets``); False keeps the scene's own snapshot and frame settings (the output times
    also bound the time step, so the run is the one a plain ``scene`` command makes).  Returns
    (summary or None, a one-line reason when there is no summary, wall seconds); raises
    ``subprocess.TimeoutExpired`` after ``timeout`` seconds."""
    cmd = [sys.executable, "-m", "taichi_srsph", "scene", scene, *extra, "--out", str(out), "--no-movie",
           "--quiet"] + (["--set", "snapshots=0", "--set", "frames=2"] if final_only else [])
    for s in sets:
        cmd += ["--set", s]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=child_env())
    wall = time.perf_counter() - t0
    try:
        return json.loads((Path(out) / "summary.json").read_text()), "", wall
    except (OSError, ValueError):
        return None, (proc.stderr.strip().splitlines() or ["no summary written"])[-1], wall


def run_function_child(module_or_script: str | os.PathLike, args: list, timeout: float | None, /, *,
                       env: dict | None = None, **ident) -> dict:
    """In the parent: run ``module_or_script --child JSON(args)`` and return the row it emits.

    ``module_or_script``: a path to a Python file (a tool passes its ``__file__``), run by path,
    or a module name, run with ``-m``.  ``env``: further environment variables of the child.
    ``ident``: fields naming the case in an error row (``{**ident, "error": ...}``; any name but
    ``env``, ``args`` included).  ``timeout``: seconds, or None for no limit."""
    target = os.fspath(module_or_script)
    if target.endswith(".py") or os.path.sep in target:
        cmd = [sys.executable, os.path.abspath(target)]
    else:
        cmd = [sys.executable, "-m", target]
    cmd += ["--child", json.dumps(args)]
    try:
        p = subprocess.run(cmd, env=child_env(**(env or {})), capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {**ident, "error": f"timed out after {timeout:.0f} s"}
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith(RESULT_PREFIX)]
    if lines:
        return json.loads(lines[-1][len(RESULT_PREFIX):])
    return {**ident, "error": f"exit {p.returncode}: {p.stderr[-2000:]}"}


def child_args(text: str) -> list:
    """In the child: the argument list passed as ``--child JSON``."""
    return json.loads(text)


def emit(row: dict) -> None:
    """In the child: hand ``row`` to the parent (one ``RESULT {json}`` line on stdout)."""
    print(RESULT_PREFIX + json.dumps(row), flush=True)


def proc_status() -> dict:
    """VmHWM (peak resident set) and VmRSS of this process in bytes, from /proc/self/status."""
    out = {}
    with open("/proc/self/status") as fh:
        for line in fh:
            key, _, val = line.partition(":")
            if key in ("VmHWM", "VmRSS"):
                out[key] = int(val.split()[0]) * 1024
    return out
