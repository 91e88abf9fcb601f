"""Snapshots and summary.json: layout of docs/design.md §2, round trips, atomic writes, clear errors."""
import json
import math

import h5py
import numpy as np
import pytest

import taichi_srsph
from taichi_srsph import io

# every PartType0 dataset of the contract, with the dtype a run writes
N = 7
RNG = np.random.default_rng(1)
PARTICLES = {
    "Coordinates": io.pad3(RNG.random((N, 2))),
    "Velocities": io.pad3(RNG.random((N, 2)) * 0.5),
    "ParticleIDs": np.arange(N, dtype=np.int64),
    "BaryonNumbers": np.full(N, 1e-3),
    "SmoothingLengths": RNG.random(N) * 0.01,
    "LabDensities": 1.0 + RNG.random(N),
    "Densities": 1.0 + RNG.random(N),
    "Pressures": RNG.random(N),
    "InternalEnergies": RNG.random(N),
    "LorentzFactors": 1.0 + RNG.random(N),
    "CanonicalMomenta": io.pad3(RNG.random((N, 2))),
    "CanonicalEnergies": 1.0 + RNG.random(N),
}
PARAMETERS = {
    "gamma_ad": 4.0 / 3.0,
    "riemann": "exact",
    "fast_math": False,
    "n_floor": None,
    "n_particles": np.int64(400),
    "box": (0.0, 1.0),
    "names": ["a", "b"],
    "numerics": {"cfl": 0.3, "reconstruction": {"kind": "muscl", "limiter": "minmod"}},
}


def _write(path, particles=PARTICLES, **kw):
    args = dict(time=0.25, step=42, dimension=2, box_size=(1.0, 0.5), scene="kh",
                parameters=PARAMETERS, particles=particles)
    args.update(kw)
    return io.write_snapshot(path, **args)


def test_snapshot_name_and_listing(tmp_path):
    assert io.snapshot_name(0) == "snapshot_0000.h5"
    assert io.snapshot_name(12345) == "snapshot_12345.h5"
    for i in (2, 0, 10):
        _write(tmp_path / io.snapshot_name(i))
    (tmp_path / ".snapshot_0003.h5.99.tmp").write_bytes(b"partial")  # an interrupted write
    assert [p.name for p in io.list_snapshots(tmp_path)] == [
        "snapshot_0000.h5", "snapshot_0002.h5", "snapshot_0010.h5"]


def test_pad3():
    a = np.arange(4.0)
    assert io.pad3(a).shape == (4, 3)
    assert np.array_equal(io.pad3(a)[:, 0], a) and not io.pad3(a)[:, 1:].any()
    two = np.ones((4, 2), np.float32)
    p = io.pad3(two)
    assert p.dtype == np.float32 and np.array_equal(p, [[1, 1, 0]] * 4)
    assert io.pad3(np.ones((4, 1))).shape == (4, 3)
    with pytest.raises(ValueError):
        io.pad3(np.ones((4, 4)))


def test_snapshot_round_trip(tmp_path):
    path = _write(tmp_path / "snapshot_0000.h5", extra_header={"Arch": "cpu"})
    snap = io.read_snapshot(path)
    h = snap.header
    assert h["Time"] == 0.25 and h["Step"] == 42 and h["Dimension"] == 2
    assert h["NumPart_Total"] == N and snap.num_particles == N
    assert np.array_equal(h["BoxSize"], [1.0, 0.5, 0.0])
    assert h["Scene"] == "kh" and h["Code"] == "taichi_srsph"
    assert h["CodeVersion"] == taichi_srsph.__version__ and h["Arch"] == "cpu"
    assert (snap.time, snap.step, snap.dimension) == (0.25, 42, 2)
    # every dataset bit-identical, dtype kept
    assert set(snap.particles) == set(PARTICLES)
    for k, a in PARTICLES.items():
        assert snap.particles[k].dtype == a.dtype and np.array_equal(snap.particles[k], a), k
    p = snap.parameters
    assert p["gamma_ad"] == 4.0 / 3.0 and p["riemann"] == "exact"
    assert p["fast_math"] is False and p["n_floor"] == "none" and p["n_particles"] == 400
    assert np.array_equal(p["box"], [0.0, 1.0]) and list(p["names"]) == ["a", "b"]
    assert p["numerics.cfl"] == 0.3
    assert p["numerics.reconstruction.kind"] == "muscl"
    assert p["numerics.reconstruction.limiter"] == "minmod"
    # the raw file has the SWIFT/GADGET-like groups, contiguous uncompressed datasets
    with h5py.File(path, "r") as f:
        assert set(f) == {"Header", "Parameters", "PartType0"}
        d = f["PartType0/Coordinates"]
        assert d.compression is None and d.chunks is None and d.shape == (N, 3)
    only = io.read_snapshot(path, fields=["Densities"])
    assert list(only.particles) == ["Densities"]


def test_box_size_forms(tmp_path):
    for box, want in ((2.0, [2, 0, 0]), (None, [0, 0, 0]), ((1, 2, 3), [1, 2, 3])):
        snap = io.read_snapshot(_write(tmp_path / "s.h5", box_size=box))
        assert np.array_equal(snap.header["BoxSize"], want)


def test_failed_write_leaves_no_file(tmp_path):
    """An un-serialisable dataset midway: no final-name file, no temporary left behind."""
    bad = dict(PARTICLES)
    bad["Pressures"] = np.array([{"x": 1}] * N, dtype=object)
    path = tmp_path / "snapshot_0001.h5"
    with pytest.raises(TypeError):
        _write(path, particles=bad)
    assert list(tmp_path.iterdir()) == []
    # rewriting an existing snapshot that fails keeps the old, complete file
    _write(path)
    with pytest.raises(TypeError):
        _write(path, particles=bad, time=9.0)
    assert io.read_snapshot(path).time == 0.25
    assert [p.name for p in tmp_path.iterdir()] == ["snapshot_0001.h5"]


def test_row_count_mismatch_rejected(tmp_path):
    bad = dict(PARTICLES, Densities=np.ones(N + 1))
    with pytest.raises(ValueError, match="Densities"):
        _write(tmp_path / "s.h5", particles=bad)
    assert not (tmp_path / "s.h5").exists()


def test_read_errors(tmp_path):
    with pytest.raises(io.SnapshotError, match="does not exist"):
        io.read_snapshot(tmp_path / "nope.h5")
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not an hdf5 file at all")
    with pytest.raises(io.SnapshotError, match="not a readable HDF5"):
        io.read_snapshot(junk)
    partial = tmp_path / "partial.h5"
    with h5py.File(partial, "w") as f:
        f.create_group("Header")
    with pytest.raises(io.SnapshotError, match="Parameters, PartType0"):
        io.read_snapshot(partial)
    good = _write(tmp_path / "good.h5")
    with pytest.raises(io.SnapshotError, match="Entropies"):
        io.read_snapshot(good, fields=["Entropies"])
    assert issubclass(io.SnapshotError, ValueError)


def test_summary_json(tmp_path):
    summary = {
        "scene": "sod",
        "steps": np.int64(120),
        "time": np.float32(0.5),
        "energy_drift": float("nan"),
        "momentum_drift": np.float64("inf"),
        "diagnostics": {"l1": np.array([1e-3, np.nan]), "plateau": (1.0, -np.inf)},
        "ok": np.bool_(True),
        "out": tmp_path,
    }
    path = io.write_summary(tmp_path / "summary.json", summary)
    text = path.read_text()
    # strict JSON: no NaN/Infinity tokens anywhere
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard constant {c}"))
    back = io.read_summary(path)
    assert back["scene"] == "sod" and back["steps"] == 120 and back["ok"] is True
    assert math.isclose(back["time"], 0.5)
    assert back["energy_drift"] is None and back["momentum_drift"] is None
    assert back["diagnostics"] == {"l1": [1e-3, None], "plateau": [1.0, None]}
    assert back["out"] == str(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]  # no temporary left
