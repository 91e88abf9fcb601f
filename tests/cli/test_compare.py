import pytest
"""The ``compare`` command: backends this machine lacks are listed, not errors; the GPU rows
(lavapipe in CI) carry their differences from cpu; two cpu-f64 runs agree bit for bit; f32 stays
close to f64 over a few steps."""
import json

import device_checks as dc
from taichi_srsph import backend



@pytest.mark.slow
def test_compare_lists_backends_and_checks_cpu_determinism(cli, tmp_path):
    """jet2d at the size and step count of tests/device_checks.py, so that each run finds its
    kernels in Taichi's offline cache when the other test compiled them first."""
    out = tmp_path / "cmp"
    steps = dc.STEPS
    r = cli("compare", "jet2d", "--set", f"particles={dc.SCENES['jet2d']['particles']}", "--steps", steps,
            "--archs", "cpu,cuda,vulkan", "--precision", "f32,f64", "--out", out, timeout=900)
    assert r.returncode == 0, r.stderr
    res = json.load(open(out / "compare.json"))
    assert res["cpu_f64_bitwise"] is True  # deterministic neighbour order and summation
    rows = {row["label"]: row for row in res["rows"]}
    for arch in ("cuda", "vulkan"):
        for prec in ("f32", "f64"):
            row = rows[f"{arch}-{prec}"]
            if not backend.probe(arch):
                assert row["status"] == "unavailable"
                continue
            assert row["status"] == "stopped" and row["device"] == backend.device(arch).name, row
            d = row["difference_from_cpu_f64"]
            assert all(d[k]["median_rel"] <= (1e-12 if prec == "f64" else 1e-5) for k in d), d
            if prec == "f32":
                assert "difference_from_cpu_same_precision" in row
    f32 = rows["cpu-f32"]
    assert f32["status"] == "stopped" and f32["steps"] == steps
    d = f32["difference_from_cpu_f64"]
    # f32 round-off (6e-8) grows over 10 steps of pair sums; measured ~4e-6, bound 1e-3
    for k in ("n", "P", "lorentz"):
        assert 0 < d[k]["max_rel"] < 1e-3, (k, d[k])
    assert rows["cpu-f64"]["particle_steps_per_second"] > 0
    assert "bitwise identical: True" in (out / "compare.txt").read_text()


def test_compare_refuses_bad_lists(cli, tmp_path):
    for args, word in [(["--archs", "tpu"], "archs"), (["--precision", "f16"], "precision"),
                       (["--set", "arch=cpu"], "--archs"), (["--steps", "1"], "steps")]:
        r = cli("compare", "sod", *args, "--out", tmp_path / "x")
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and word in lines[0], (args, r.stderr)
        assert not (tmp_path / "x").exists()
