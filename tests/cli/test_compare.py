"""The ``compare`` command refuses bad lists in one line (its full run over every backend is in
tests/device/test_gpu.py, beside the device children whose compiled kernels it reuses)."""


def test_compare_refuses_bad_lists(cli, tmp_path):
    for args, word in [(["--archs", "tpu"], "archs"), (["--precision", "f16"], "precision"),
                       (["--set", "arch=cpu"], "--archs"), (["--steps", "1"], "steps")]:
        r = cli("compare", "sod", *args, "--out", tmp_path / "x")
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and word in lines[0], (args, r.stderr)
        assert not (tmp_path / "x").exists()
