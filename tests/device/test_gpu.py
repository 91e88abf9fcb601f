"""The GPU path (marked ``gpu``: skipped where neither CUDA nor Vulkan answers the probe).

With Debian's ``mesa-vulkan-drivers`` (lavapipe, a Vulkan driver that runs on the CPU) these
run on every CI machine; on a machine with an NVIDIA GPU they run on cuda too.  For each (arch,
precision) the same script (``tests/device_checks.py``) runs twice at once, on the GPU arch and on
cpu, each in its own process (Taichi initialised once, kernels compiled once); the tests compare
what the two wrote.  Every tolerance states its reason.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from taichi_srsph import backend

import device_checks as dc

ROOT = Path(__file__).resolve().parents[2]

pytestmark = [pytest.mark.gpu, pytest.mark.slow]  # the device children take minutes
GPU_ARCHS = ("cuda", "vulkan")


def _child_env():
    return {**os.environ, "TI_SKIP_VERSION_CHECK": "ON",
            "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}


@pytest.fixture(scope="module", params=[(a, p) for a in GPU_ARCHS for p in ("f32", "f64")],
                ids=lambda ap: f"{ap[0]}-{ap[1]}")
def device_run(request, tmp_path_factory):
    """tests/device_checks.py on (arch, precision) and on (cpu, precision), side by side.
    Returns (arch, precision, device dir, device results, cpu dir, cpu results)."""
    arch, prec = request.param
    dev = backend.device(arch)
    if dev is None:
        pytest.skip(f"{arch} is not available on this machine")
    if not all(getattr(dev, k) for k in backend.needs(arch, prec)):
        pytest.skip(f"the {arch} device {dev.name} lacks what {prec} runs need")
    dirs = {a: tmp_path_factory.mktemp(f"{a}_{prec}") for a in (arch, "cpu")}
    procs = {a: subprocess.Popen([sys.executable, str(ROOT / "tests" / "device_checks.py"), a, prec, str(d)],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_child_env(),
                                 cwd=ROOT) for a, d in dirs.items()}
    for a, p in procs.items():
        _, err = p.communicate(timeout=900)
        assert p.returncode == 0, f"{a}: {err[-3000:]}"
    res = {a: json.loads((d / "results.json").read_text()) for a, d in dirs.items()}
    return arch, prec, dirs[arch], res[arch], dirs["cpu"], res["cpu"]


def _rel(a, b, floor=1e-300):
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    return np.abs(a - b) / np.maximum(np.abs(b), floor)


# ---- building blocks --------------------------------------------------------------------------
def test_riemann_solvers_agree_with_cpu(device_run):
    """Every registered solver on 4000 random pairs (strong and weak, vᵗ up to 0.95):
    |Δp*| ≤ tol·|p*| + 64ε·S, with S = max over the sides of γ²nH, the size of the conserved
    energies the approximate solvers difference (where p* ≪ S they lose digits to cancellation
    on any device, a few ε·S).  f64: the exact solver's Newton stops at 10⁻¹² in ln p and two
    libms differ in the last bits, so 10⁻⁹ is asked (p* relative, v* absolute).  f32: Newton
    stops at 10⁻⁶ in ln p and fast math reorders sums: 10⁻³ in p*, 10⁻⁴ in v*."""
    from taichi_srsph import riemann

    arch, prec, out, res, ref_dir, _ = device_run
    n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r, vt_r = dc.pair_states()
    x = 2.5  # Γ/(Γ−1) for Γ = 5/3
    size = np.maximum(n_l * (1 + x * p_l / n_l) / (1 - vn_l ** 2 - vt_l ** 2),
                      n_r * (1 + x * p_r / n_r) / (1 - vn_r ** 2 - vt_r ** 2))
    eps = float(np.finfo(np.float64 if prec == "f64" else np.float32).eps)
    tol_p, tol_v = (1e-9, 1e-9) if prec == "f64" else (1e-3, 1e-4)
    got, want = np.load(out / "solvers.npz"), np.load(ref_dir / "solvers.npz")
    for name in sorted(riemann.SOLVERS):
        gp, gv = got[f"{name}_p"].astype(np.float64), got[f"{name}_v"].astype(np.float64)
        p, v = want[f"{name}_p"].astype(np.float64), want[f"{name}_v"].astype(np.float64)
        assert np.all(np.isfinite(gp)) and np.all(np.isfinite(gv)), name
        excess = np.abs(gp - p) - (tol_p * np.abs(p) + 64 * eps * size)
        assert np.max(excess) <= 0.0, (name, float(np.max(excess)))
        assert np.max(np.abs(gv - v)) <= tol_v, name


def test_primitive_recovery_agrees_with_cpu(device_run):
    """(S, e, N) → (n, v, P, γ) for γ up to 10⁴ and P/n from 10⁻⁶: both sides solve the same
    quartic to round-off, but the map amplifies one ulp of e by ~γ² in H (con2prim docstring), so
    the bound grows with γ²: 10⁻¹¹·γ² relative (f64), 10⁻⁴·γ² (f32); v to 10⁻¹² / 10⁻⁵."""
    arch, prec, out, res, ref_dir, _ = device_run
    got, want = np.load(out / "con2prim.npz"), np.load(ref_dir / "con2prim.npz")
    scale = (1e-11 if prec == "f64" else 1e-4) * want["lorentz"].astype(np.float64) ** 2
    for k in ("n", "p", "lorentz"):
        assert np.all(_rel(got[k], want[k]) <= scale), k
    assert np.max(np.abs(got["v"] - want["v"])) <= (1e-12 if prec == "f64" else 1e-5)


def test_f64_special_functions_are_accurate(device_run):
    """exp, log, tanh, expm1 and the cube root against NumPy on 10⁶ points each over their whole
    ranges (in units of 2⁻⁵² relative): on Vulkan the project's own (SPIR-V has no 64-bit
    Exp/Log/Pow/Tanh), on cuda the native ones; a few units either way."""
    arch, prec, out, res, _, _ = device_run
    if prec != "f64":
        pytest.skip("f32 uses the native functions everywhere")
    assert res["fmath_own"] == (arch == "vulkan")
    for name, ulp in res["fmath_max_ulp"].items():
        assert ulp <= 4.0, (name, ulp)


# ---- whole scenes -----------------------------------------------------------------------------
def test_scenes_agree_with_cpu(device_run):
    """10 steps of sod, sod2d (f32), khi2d (f64) and jet2d (both) against cpu in the same precision,
    particle by particle.  f64: the
    exact solver's last Newton iterate and the libms differ at 10⁻¹⁵–10⁻¹³, and ten steps of pair
    sums carry that along: the median relative difference of n, P, γ must stay ≤ 10⁻¹² and the
    largest ≤ 10⁻⁶ (a discrete switch — the MUSCL monotonicity switch, C_cd — that round-off
    flips changes one pair's reconstruction at first order, locally: measured for jet2d 4×10⁻⁸).
    f32: round-off 6×10⁻⁸ and fast math: median ≤ 10⁻⁵, largest ≤ 10⁻²."""
    arch, prec, out, res, ref_dir, ref_res = device_run
    assert res["scenes"] == list(dc.RUN[prec])
    med, big = (1e-12, 1e-6) if prec == "f64" else (1e-5, 1e-2)
    for scene in res["scenes"]:
        got, want = np.load(out / f"{scene}_state.npz"), np.load(ref_dir / f"{scene}_state.npz")
        assert np.array_equal(got["pid"], want["pid"]), scene
        assert res[f"{scene}_steps"] == ref_res[f"{scene}_steps"] == dc.STEPS, scene
        for k in ("n", "p", "lorentz"):
            d = _rel(got[k], want[k])
            assert np.median(d) <= med and np.max(d) <= big, (scene, k, float(np.median(d)), float(np.max(d)))


def test_grid_ghost_and_pair_lists_equal_cpu(device_run):
    """The parallel scans, the ghost construction (walls and periodic images) and the pair
    count give the CPU's lists exactly for the same particle state (made on the host,
    dc.host_state)."""
    arch, prec, out, res, ref_dir, _ = device_run
    for scene in res["scenes"]:
        got, want = np.load(out / f"{scene}_lists.npz"), np.load(ref_dir / f"{scene}_lists.npz")
        assert set(got.files) == set(want.files), scene
        for k in want.files:
            assert np.array_equal(got[k], want[k]), (scene, k)


def test_energy_and_momentum_are_conserved_on_the_device(device_run):
    """Every pair term is exactly antisymmetric on the device as on cpu and static walls do no
    work: over 10 steps Σνe of jet2d (and of khi2d, run in f64) and khi2d's Σν Sˣ (periodic in
    x, walls normal to y) change only by the round-off of the forward-Euler sums (f64: 10⁻¹³;
    f32: 10⁻⁶)."""
    arch, prec, out, res, _, _ = device_run
    tol = 1e-13 if prec == "f64" else 1e-6
    for scene in {"jet2d", "khi2d"} & set(res["scenes"]):
        t0, t1 = res[f"{scene}_totals"]
        assert abs(t1["energy"] - t0["energy"]) <= tol * abs(t0["energy"]), scene
        if scene == "khi2d":
            assert abs(t1["momentum"][0] - t0["momentum"][0]) <= tol * abs(t0["energy"])


def test_movie_frame_matches_cpu(device_run):
    """A jet2d frame splatted on the device against cpu, from the two runs' final states: the
    sums are fixed point (32-bit atomics on Vulkan, a packed 64-bit word on cpu/cuda) and the
    weights come from each device's f32 exp, so a pixel at the fluid's fringe, whose colour is
    the ratio of two small fixed-point sums, can differ by a few levels; the frame as a whole
    agrees: ≤ 0.1 % of the pixels differ by more than one level, none by more than 8."""
    arch, prec, out, res, ref_dir, _ = device_run
    got, want = np.load(out / "frame.npy"), np.load(ref_dir / "frame.npy")
    assert got.shape == want.shape
    d = np.abs(got.astype(int) - want.astype(int)).max(axis=-1)
    assert (d > 1).mean() <= 1e-3 and d.max() <= 8, ((d > 1).mean(), d.max())


def test_cpu_snapshot_restarts_on_the_device(cli, tmp_path):
    """A sod run to its third snapshot on cpu, continued on each GPU arch, against the cpu run
    continued, in f32 (the cheaper compile on lavapipe): agreement to 10⁻⁴ relative — the two
    devices' f32 round-off and fast-math orderings, carried over the remaining steps; not bitwise
    (the arch changes).  The summary names the device."""
    import h5py

    archs = [a for a in GPU_ARCHS if backend.device(a) is not None]
    if not archs:
        pytest.skip("no GPU arch here")
    sets = ["--set", "n_left=100", "--set", "n_right=13", "--set", "snapshots=4", "--set", "t_end=0.05",
            "--precision", "f32", "--no-movie", "--quiet"]
    full = tmp_path / "cpu"
    assert cli("scene", "sod", *sets, "--out", full).returncode == 0
    for arch in archs:
        cont = tmp_path / arch
        cont.mkdir()
        (cont / "snapshot_0002.h5").write_bytes((full / "snapshot_0002.h5").read_bytes())
        r = cli("scene", "sod", *sets, "--restart", cont / "snapshot_0002.h5", "--arch", arch, timeout=900)
        assert r.returncode == 0, r.stderr
        with h5py.File(full / "snapshot_0004.h5") as a, h5py.File(cont / "snapshot_0004.h5") as b:
            assert a["Header"].attrs["Step"] == b["Header"].attrs["Step"]
            for k in ("RestFrameDensities", "Pressures", "Velocities"):
                x, y = a["PartType0"][k][()], b["PartType0"][k][()]
                assert np.max(np.abs(x - y)) <= 1e-4 * max(np.max(np.abs(x)), 1e-30), k
        s = json.loads((cont / "summary.json").read_text())
        assert s["arch"] == arch and s["device"] == backend.device(arch).name


@pytest.mark.slow
def test_compare_lists_backends_and_checks_cpu_determinism(cli, tmp_path):
    """``compare``: backends this machine lacks are listed, not errors; the GPU rows carry their
    differences from cpu; two cpu-f64 runs agree bit for bit; f32 stays close to f64.  jet2d at
    the size and step count of device_checks.py, in this module (one xdist worker, after the
    device children), so that its runs find their kernels in Taichi's offline cache.  The GPU
    rows run in f32 only (``--precision f32``: compare always adds the cpu-f64 reference): the
    device's f64 path on this scene is test_scenes_agree_with_cpu's, and on lavapipe an f64 row
    costs as much as the rest of the command."""
    out = tmp_path / "cmp"
    steps = dc.STEPS
    r = cli("compare", "jet2d", "--set", f"particles={dc.SCENES['jet2d']['particles']}", "--steps", steps,
            "--archs", "cpu,cuda,vulkan", "--precision", "f32", "--out", out, timeout=900)
    assert r.returncode == 0, r.stderr
    res = json.load(open(out / "compare.json"))
    assert res["cpu_f64_bitwise"] is True  # deterministic neighbour order and summation
    rows = {row["label"]: row for row in res["rows"]}
    assert set(rows) == {"cpu-f64", "cpu-f64#2", "cpu-f32", "cuda-f32", "vulkan-f32"}, sorted(rows)
    for arch in ("cuda", "vulkan"):
        row = rows[f"{arch}-f32"]
        if not backend.probe(arch):
            assert row["status"] == "unavailable"
            continue
        assert row["status"] == "stopped" and row["device"] == backend.device(arch).name, row
        d = row["difference_from_cpu_f64"]
        assert all(d[k]["median_rel"] <= 1e-5 for k in d), d
        assert "difference_from_cpu_same_precision" in row
    f32 = rows["cpu-f32"]
    assert f32["status"] == "stopped" and f32["steps"] == steps
    d = f32["difference_from_cpu_f64"]
    # f32 round-off (6e-8) grows over 10 steps of pair sums; measured ~4e-6, bound 1e-3
    for k in ("n", "P", "lorentz"):
        assert 0 < d[k]["max_rel"] < 1e-3, (k, d[k])
    assert rows["cpu-f64"]["particle_steps_per_second"] > 0
    assert "bitwise identical: True" in (out / "compare.txt").read_text()
