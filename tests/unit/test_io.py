"""Snapshots and summary.json: layout of docs/design.md §2, round trips, atomic writes, clear errors."""
import json
import math

import h5py
import numpy as np
import pytest

import taichi_srsph
from taichi_srsph import io

# every particle array write_snapshot takes (io.SOURCES), with the dtype a run hands it
N = 7
RNG = np.random.default_rng(1)
PARTICLES = {
    "x": RNG.random((N, 2)) * [1.0, 0.5] + [0.0, -0.25],
    "vel": RNG.random((N, 2)) * 0.5,
    "pid": np.arange(N, dtype=np.int32),
    "nu": np.full(N, 1e-3),
    "h": RNG.random(N) * 0.01,
    "N": 1.0 + RNG.random(N),
    "n": 1.0 + RNG.random(N),
    "p": RNG.random(N),
    "u": RNG.random(N),
    "lorentz": 1.0 + RNG.random(N),
    "S": RNG.random((N, 2)),
    "e": 1.0 + RNG.random(N),
}
BOX = ((0.0, 1.0), (-0.25, 0.25))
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
    args = dict(time=0.25, step=42, dimension=2, box=BOX, scene="kh", parameters=PARAMETERS,
                particles=particles)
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
    assert h["Time"] == 0.25 and h["Step"] == 42 and h["Dimension"] == 2  # length-1 arrays unwrapped
    assert list(h["NumPart_ThisFile"]) == [N, 0, 0, 0, 0, 0, 0] and snap.num_particles == N
    assert list(h["NumPart_Total"]) == [N, 0, 0, 0, 0, 0, 0] and not h["NumPart_Total_HighWord"].any()
    # the box [0, 1] x [-0.25, 0.25] moved to [0, BoxSize]; the unused z as wide as the widest axis
    assert np.array_equal(h["BoxSize"], [1.0, 0.5, 1.0]) and np.array_equal(h["Shift"], [0.0, 0.25, 0.5])
    assert h["Scene"] == "kh" and h["Code"] == "SWIFT" and h["Producer"] == "taichi_srsph"
    assert h["CodeVersion"] == taichi_srsph.__version__ and h["Arch"] == "cpu"
    assert (snap.time, snap.step, snap.dimension) == (0.25, 42, 2)
    # every dataset is its source array by the schema, bit for bit, dtype kept
    assert set(snap.particles) == set(io.SCHEMA)
    want = {
        "Coordinates": io.pad3(PARTICLES["x"]) + h["Shift"], "Velocities": io.pad3(PARTICLES["vel"]),
        "Masses": PARTICLES["nu"], "Densities": PARTICLES["N"],
        "SmoothingLengths": PARTICLES["h"] * np.sqrt(2.0), "InternalEnergies": PARTICLES["u"],
        "Pressures": PARTICLES["p"], "ParticleIDs": PARTICLES["pid"].astype(np.int64),
        "BaryonNumbers": PARTICLES["nu"], "LabDensities": PARTICLES["N"],
        "RestFrameDensities": PARTICLES["n"], "GaussianWidths": PARTICLES["h"],
        "LorentzFactors": PARTICLES["lorentz"], "CanonicalMomenta": io.pad3(PARTICLES["S"]),
        "CanonicalEnergies": PARTICLES["e"],
    }
    assert set(want) == set(io.SCHEMA)
    for k, a in want.items():
        assert snap.particles[k].dtype == a.dtype and np.array_equal(snap.particles[k], a), k
    # code-frame positions back: to the rounding of adding the shift, the unused axis exactly 0
    assert np.allclose(snap.positions[:, :2], PARTICLES["x"], rtol=0, atol=1e-15)
    assert np.all(snap.positions[:, 2] == 0)
    p = snap.parameters
    assert p["gamma_ad"] == 4.0 / 3.0 and p["riemann"] == "exact"
    assert p["fast_math"] is False and p["n_floor"] == "none" and p["n_particles"] == 400
    assert np.array_equal(p["box"], [0.0, 1.0]) and list(p["names"]) == ["a", "b"]
    assert p["numerics.cfl"] == 0.3
    assert p["numerics.reconstruction.kind"] == "muscl"
    assert p["numerics.reconstruction.limiter"] == "minmod"
    # the raw file has the SWIFT groups, contiguous uncompressed datasets with unit metadata
    with h5py.File(path, "r") as f:
        assert set(f) == {"Header", "Units", "InternalCodeUnits", "Cosmology", "Policy", "RuntimePars",
                          "HydroScheme", "SubgridScheme", "Code", "Parameters", "PartType0"}
        assert f["Header"].attrs["Time"].shape == (1,)  # as SWIFT writes it
        d = f["PartType0/Coordinates"]
        assert d.compression is None and d.chunks is None and d.shape == (N, 3)
        dens = f["PartType0/Densities"].attrs  # mass per area in 2D
        assert (dens["U_M exponent"][0], dens["U_L exponent"][0], dens["U_t exponent"][0]) == (1, -2, 0)
        v = f["PartType0/Velocities"].attrs  # v in units of c: 1 cm per (1 cm/c)
        assert v["Conversion factor to CGS (not including cosmological corrections)"][0] == pytest.approx(
            io.C_CGS, rel=1e-15)
        assert f["Units"].attrs["Unit time in cgs (U_t)"][0] == 1.0 / io.C_CGS
        assert f["HydroScheme"].attrs["Adiabatic index"][0] == 4.0 / 3.0
    only = io.read_snapshot(path, fields=["Densities"])
    assert list(only.particles) == ["Densities"]


def test_domain_holds_every_particle(tmp_path):
    """Particles outside the scene's box widen it by 3 h on that side; no box: the particles'
    extent ± 3 h; a periodic axis keeps its box and wraps positions into it."""
    x = np.array([[-0.5, 0.0], [0.5, 0.1], [1.5, 0.2]])
    h = np.full(3, 0.01)
    shift, size = io.snapshot_domain(x, h, 2, box=((0.0, 1.0), (0.0, 1.0)))
    assert np.allclose(-shift[:2], [-0.53, 0.0]) and np.allclose(size[:2] - shift[:2], [1.53, 1.0])
    assert size[2] == size[0] and shift[2] == size[2] / 2
    shift, size = io.snapshot_domain(x, h, 2, box=None)
    assert np.allclose(-shift[:2], [-0.53, -0.03]) and np.allclose(size[:2], [2.06, 0.26])
    shift, size = io.snapshot_domain(x[:, :1], h, 1, box=((0.0, 1.0),), periodic=(True,))
    assert np.array_equal(shift, [0.0, 0.5, 0.5]) and np.array_equal(size, [1.0, 1.0, 1.0])
    particles = dict(PARTICLES, **{k: v[:3] for k, v in PARTICLES.items() if k != "x"}, x=x)
    snap = io.read_snapshot(_write(tmp_path / "s.h5", particles=particles, box=((0.0, 1.0), (0.0, 1.0)),
                                   periodic=(True, False)))
    c = snap.particles["Coordinates"]
    assert np.allclose(c[:, 0], [0.5, 0.5, 0.5]) and np.all((c >= 0) & (c < snap.header["BoxSize"]))
    assert list(snap.header["Periodicity"]) == [1, 0, 0]


def test_failed_write_leaves_no_file(tmp_path):
    """An un-serialisable dataset midway: no final-name file, no temporary left behind."""
    bad = dict(PARTICLES)
    bad["p"] = np.array([{"x": 1}] * N, dtype=object)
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


def test_bad_particle_arrays_rejected(tmp_path):
    with pytest.raises(ValueError, match="'n': 8"):
        _write(tmp_path / "s.h5", particles=dict(PARTICLES, n=np.ones(N + 1)))
    with pytest.raises(ValueError, match="lorentz"):
        _write(tmp_path / "s.h5", particles={k: v for k, v in PARTICLES.items() if k != "lorentz"})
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
