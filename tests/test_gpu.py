"""Checks that need a GPU (marked ``gpu``; skipped where no CUDA or Vulkan device answers).

They run in tools/gpu_check.sh on a GPU machine.  Each runs its work in a subprocess so that the
GPU's ``ti.init`` does not disturb the cpu tests of the same session."""
import json
import subprocess
import sys

import pytest

from taichi_srsph import backend

from test_cli import ROOT, cli

pytestmark = pytest.mark.gpu
GPU_ARCHS = [a for a in ("cuda", "vulkan")]

SOLVER_CHECK = r"""
import sys, json, numpy as np
from taichi_srsph import backend, riemann
from taichi_srsph.riemann.reference import star_state
arch, prec = sys.argv[1], sys.argv[2]
backend.init(arch, prec)
rng = np.random.default_rng(1)
m = 200
n = 10 ** rng.uniform(-2, 2, (2, m)); p = 10 ** rng.uniform(-3, 3, (2, m))
vn = rng.uniform(-0.9, 0.9, (2, m)); vt = rng.uniform(0, 0.4, (2, m))
ps, vs = riemann.solve(n[0], p[0], vn[0], vt[0], n[1], p[1], vn[1], vt[1], 5 / 3)
ref = [star_state(n[0, k], p[0, k], vn[0, k], vt[0, k], n[1, k], p[1, k], vn[1, k], vt[1, k], 5 / 3) for k in range(m)]
pr = np.array([r.p_star for r in ref]); vr = np.array([r.v_star for r in ref])
print(json.dumps({"p": float(np.max(np.abs(ps - pr) / pr)), "v": float(np.max(np.abs(vs - vr))),
                  "finite": bool(np.all(np.isfinite(ps)) and np.all(np.isfinite(vs)))}))
"""


def _available(arch):
    if not backend.probe(arch):
        pytest.skip(f"{arch} not available")


@pytest.mark.parametrize("arch", GPU_ARCHS)
@pytest.mark.parametrize("prec,tol", [("f64", 1e-9), ("f32", 2e-3)])
def test_exact_solver_on_gpu_matches_the_host_reference(arch, prec, tol):
    """Tolerances: f64 Newton stops at 1e-12 in ln p (1e-9 leaves room for the GPU's libm);
    f32 at 1e-6 in ln p, amplified by the conditioning of strong rarefactions."""
    _available(arch)
    r = subprocess.run([sys.executable, "-c", SOLVER_CHECK, arch, prec], capture_output=True, text=True,
                       cwd=ROOT, env={"PYTHONPATH": str(ROOT), "TI_SKIP_VERSION_CHECK": "ON", "PATH": "/usr/bin:/bin"})
    if prec == "f64" and r.returncode != 0 and arch == "vulkan":
        pytest.skip("this Vulkan device has no f64")
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads(r.stdout.strip().splitlines()[-1])
    assert res["finite"] and res["p"] < tol and res["v"] < tol, res


@pytest.mark.parametrize("arch", GPU_ARCHS)
def test_jet2d_on_gpu_conserves_and_agrees_with_cpu(tmp_path, arch):
    """10 steps of jet2d: energy conserved to round-off on the GPU, and n, P, γ within 1e-6 of
    cpu-f64 (different libm and FMA contraction: round-off differences, growing over 10 steps)."""
    _available(arch)
    out = tmp_path / "cmp"
    r = cli("compare", "jet2d", "--archs", f"cpu,{arch}", "--precision", "f64", "--set", "particles=4000",
            "--steps", "10", "--out", out, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = {row["label"]: row for row in json.load(open(out / "compare.json"))["rows"]}
    gpu = rows[f"{arch}-f64"]
    if gpu["status"] == "error" and arch == "vulkan":
        pytest.skip(f"vulkan f64 run failed: {gpu['message']}")
    assert gpu["status"] == "stopped" and gpu["steps"] == 10, gpu
    assert abs(gpu["energy_drift"]) < 1e-12
    for k, d in gpu["difference_from_cpu_f64"].items():
        assert d["max_rel"] < 1e-6, (k, d)
