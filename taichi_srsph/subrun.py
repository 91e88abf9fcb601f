"""One scene run in a child process (``python -m taichi_srsph scene ...``), for commands that
compare runs (``tradeoff``, ``compare``): each gets its own ``ti.init``, and a crash or a
precision switch cannot leak into the next run."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path


def run_scene_process(scene: str, out: Path, sets: list[str], extra: list[str] = (),
                      timeout: float | None = None) -> tuple[dict | None, str, float]:
    """Run ``scene`` into ``out`` without movie or snapshots beyond the final one.

    ``sets``: ``key=value`` strings; ``extra``: further CLI arguments.  Returns
    (summary or None, a one-line reason when there is no summary, wall seconds); raises
    ``subprocess.TimeoutExpired`` after ``timeout`` seconds."""
    cmd = [sys.executable, "-m", "taichi_srsph", "scene", scene, *extra, "--out", str(out), "--no-movie",
           "--quiet", "--set", "snapshots=0", "--set", "frames=2"]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    try:
        return json.loads((Path(out) / "summary.json").read_text()), "", wall
    except (OSError, ValueError):
        return None, (proc.stderr.strip().splitlines() or ["no summary written"])[-1], wall
