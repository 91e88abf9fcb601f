"""Run one measurement of a tool in a fresh process (its own ti.init and its own peak RSS).

The tool calls itself with ``--child JSON-ARGS``; the child prints ``RESULT {json}`` as its last
such line.  :func:`run_child` returns that row, or a row with ``error`` (exit status and stderr
tail, or the timeout)."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def emit(row: dict):
    """In the child: hand the result to the parent."""
    print("RESULT " + json.dumps(row), flush=True)


def run_child(script: str, args: list, timeout: float, **ident) -> dict:
    """In the parent: run ``script --child args`` and return its row (``ident`` keys name the
    case in an error row)."""
    cmd = [sys.executable, os.path.abspath(script), "--child", json.dumps(args)]
    env = {**os.environ, "TI_SKIP_VERSION_CHECK": "ON", "PYTHONPATH": ROOT}
    try:
        p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {**ident, "error": f"timed out after {timeout:.0f} s"}
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
    if lines:
        return json.loads(lines[-1][len("RESULT "):])
    return {**ident, "error": f"exit {p.returncode}: {p.stderr[-2000:]}"}
