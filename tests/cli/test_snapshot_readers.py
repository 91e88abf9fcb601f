"""yt and swiftsimio read the snapshots (io.py's SWIFT layout) of every dimension: the values they
return are the project's own (up to the stated shift and smoothing-length factors), and a yt SPH
slice of a sod2d snapshot reproduces the exact star-plateau densities."""
import logging
from pathlib import Path

import h5py
import numpy as np
import pytest
import swiftsimio
import unyt
import yt
from yt.frontends.gadget.api import GadgetHDF5Dataset
from yt.frontends.swift.api import SwiftDataset

from taichi_srsph import io
from taichi_srsph.yt_frontend import TaichiSRSPHDataset, support_per_swift_h


yt.set_log_level(logging.WARNING)
SQRT2 = np.sqrt(2.0)
# sod2d at 916 fluid particles: a short periodic strip and a tube just longer than the waves,
# so that the right plateau (between the contact and the shock) is ~10 particles wide
# (the code's own plateau medians: n within 0.1 % left, 1.3 % right of exact)
SOD2D = ["--set", "particles=800", "--set", "ly=0.02", "--set", "x_min=-0.3", "--set", "x_max=0.35"]


def _run(cli, tmp_path_factory, name, *sets):
    out = tmp_path_factory.mktemp(name)
    r = cli("scene", name, *sets, "--set", "snapshots=1", "--set", "frames=2", "--no-movie", "--quiet",
            "--out", out)
    assert r.returncode == 0, r.stderr
    return out, io.list_snapshots(out)[-1]


@pytest.fixture(scope="module")
def vacuum1d(cli, tmp_path_factory):
    return _run(cli, tmp_path_factory, "vacuum1d", "--set", "particles=200", "--t-end", "0.1")


@pytest.fixture(scope="module")
def sod2d(cli, tmp_path_factory):
    return _run(cli, tmp_path_factory, "sod2d", *SOD2D)


@pytest.fixture(scope="module")
def jet2d(cli, tmp_path_factory):
    """Walls, an opening and gas in vacuum: the domain is widened beyond the box where gas left."""
    return _run(cli, tmp_path_factory, "jet2d", "--set", "particles=1200", "--t-end", "0.05")


@pytest.fixture(scope="module")
def synthetic3d(tmp_path_factory):
    """A 3D snapshot written directly (no 3D scene yet): a jittered 6³ lattice in [-1, 1]³ moving
    radially, with a density and pressure profile."""
    rng = np.random.default_rng(3)
    g = (np.arange(6) + 0.5) / 3.0 - 1.0
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) + rng.normal(0, 0.02, (216, 3))
    r2 = np.sum(x**2, axis=1)
    vel = 0.3 * x / np.sqrt(3.0)
    lorentz = 1.0 / np.sqrt(1.0 - np.sum(vel**2, axis=1))
    n = 1.0 + np.exp(-r2)
    nu = np.full(len(x), (2.0 / 6) ** 3)
    p = 0.5 * n**(5.0 / 3.0)
    H = 1.0 + 2.5 * p / n
    particles = {"x": x, "vel": vel, "pid": np.arange(len(x))[::-1].copy(), "nu": nu,
                 "h": np.full(len(x), 1.2 / 3.0), "N": lorentz * n, "n": n, "p": p, "u": (H - 1) / (5 / 3),
                 "lorentz": lorentz, "S": (lorentz * H)[:, None] * vel, "e": lorentz * H - p / (lorentz * n)}
    path = tmp_path_factory.mktemp("synthetic3d") / "snapshot_0000.h5"
    io.write_snapshot(path, time=0.75, step=10, dimension=3, box=((-1.0, 1.0),) * 3, scene="synthetic",
                      parameters={"gamma_ad": 5.0 / 3.0}, particles=particles)
    return path.parent, path


def _snapshot(request, which):
    return request.getfixturevalue(which)[1]


def _by_id(ids, *arrays):
    order = np.argsort(ids)
    return [np.asarray(a)[order] for a in arrays]


@pytest.mark.parametrize("which,dim", [("vacuum1d", 1), ("sod2d", 2), ("jet2d", 2), ("synthetic3d", 3)])
def test_yt_returns_the_project_values(request, which, dim):
    path = _snapshot(request, which)
    own = io.read_snapshot(path)
    ds = yt.load(path)
    assert isinstance(ds, TaichiSRSPHDataset) and ds.dimensionality == dim
    assert float(ds.current_time.to("code_time")) == own.time
    assert np.array_equal(ds.domain_left_edge.d, [0, 0, 0])
    assert np.array_equal(ds.domain_right_edge.to("code_length").d, own.header["BoxSize"])
    ad = ds.all_data()
    ids = ad["PartType0", "ParticleIDs"].d
    assert len(ids) == own.num_particles
    x, v, dens, p, hsml, m = _by_id(ids, ad["PartType0", "Coordinates"].to("code_length").d,
                                    ad["PartType0", "Velocities"].to("code_velocity").d,
                                    ad["gas", "density"].d, ad["PartType0", "Pressures"].d,
                                    ad["PartType0", "smoothing_length"].to("code_length").d,
                                    ad["gas", "mass"].to("code_mass").d)
    ref = dict(zip(["x", "v", "N", "p", "h", "nu"], _by_id(
        own.particles["ParticleIDs"], own.positions, own.particles["Velocities"], own.particles["LabDensities"],
        own.particles["Pressures"], own.particles["GaussianWidths"], own.particles["BaryonNumbers"])))
    assert np.allclose(x - own.shift, ref["x"], rtol=0, atol=1e-14)  # Coordinates − Shift
    assert np.allclose(v, ref["v"], rtol=1e-14, atol=1e-300)  # units of c
    assert np.array_equal(dens, ref["N"]) and np.array_equal(p, ref["p"]) and np.array_equal(m, ref["nu"])
    # yt's kernel radius: H = γ_K(cubic, d) · √2 h, the cubic spline with the Gaussian's second moment
    assert np.allclose(hsml, support_per_swift_h("cubic", dim) * SQRT2 * ref["h"], rtol=1e-14)


@pytest.mark.parametrize("which,dim", [("vacuum1d", 1), ("sod2d", 2), ("jet2d", 2), ("synthetic3d", 3)])
def test_swiftsimio_returns_the_project_values(request, which, dim):
    path = _snapshot(request, which)
    own = io.read_snapshot(path)
    data = swiftsimio.load(str(path))
    meta = data.metadata
    assert meta.time.value == own.time and meta.dimension == dim and meta.n_gas == own.num_particles
    assert np.array_equal(meta.boxsize.value, own.header["BoxSize"])
    gas = data.gas
    assert np.array_equal(gas.coordinates.value - own.shift, own.positions)
    assert np.array_equal(gas.particle_ids.value, own.particles["ParticleIDs"])
    for name, key in (("velocities", "Velocities"), ("densities", "LabDensities"), ("pressures", "Pressures"),
                      ("masses", "BaryonNumbers"), ("rest_frame_densities", "RestFrameDensities"),
                      ("internal_energies", "InternalEnergies"), ("lorentz_factors", "LorentzFactors")):
        assert np.array_equal(getattr(gas, name).value, own.particles[key]), name
    assert np.array_equal(gas.smoothing_lengths.value, SQRT2 * own.particles["GaussianWidths"])  # 2σ
    # the unit metadata: a density is a mass per length^d, a velocity is in units of c
    assert gas.densities.units == unyt.g / unyt.cm**dim
    assert gas.velocities.to_value("cm/s").max() == pytest.approx(
        own.particles["Velocities"].max() * io.C_CGS, rel=2e-5)  # swiftsimio keeps 5 digits of U_t


def test_yt_without_the_package_frontend_sees_a_swift_file(synthetic3d):
    """yt's own SWIFT frontend claims the file and its GADGET-HDF5 frontend declines it (Header/Code
    is "SWIFT"), so no ambiguity; the registered subclass is the one yt.load picks."""
    path = str(synthetic3d[1])
    assert SwiftDataset._is_valid(path) and not GadgetHDF5Dataset._is_valid(path)
    assert TaichiSRSPHDataset._is_valid(path)
    with h5py.File(path, "r") as f:
        assert f["Header"].attrs["Producer"] == b"taichi_srsph" and f["Code"].attrs["Code"] == b"taichi_srsph"


def test_yt_kernel_choice_sets_the_kernel_radius(synthetic3d):
    """Another yt kernel gets its own γ_K: the radius still gives the Gaussian's second moment."""
    path = synthetic3d[1]
    ds = yt.load(path, kernel_name="wendland2")
    assert ds.kernel_name == "wendland2"
    hsml = ds.all_data()["PartType0", "smoothing_length"].to("code_length").d
    own = io.read_snapshot(path).particles["GaussianWidths"]
    assert np.allclose(hsml, support_per_swift_h("wendland2", 3) * SQRT2 * own, rtol=1e-14)


def test_support_factors_are_dehnen_aly_table1():
    """γ_K = H/(2σ) from the kernels' second moments (Dehnen & Aly 2012, Table 1)."""
    table = {"cubic": (1.732051, 1.778002, 1.825742), "quartic": (1.936492, 1.977173, 2.018932),
             "quintic": (2.121321, 2.158131, 2.195775)}
    for kernel, values in table.items():
        for dim, value in zip((1, 2, 3), values):
            assert support_per_swift_h(kernel, dim) == pytest.approx(value, abs=2e-6), (kernel, dim)
    # yt's Wendland C2 is the 3D polynomial in every dimension: Table 1's 2D and 3D values
    assert support_per_swift_h("wendland2", 2) == pytest.approx(1.897367, abs=2e-6)
    assert support_per_swift_h("wendland2", 3) == pytest.approx(1.936492, abs=2e-6)


def _plateau_medians(path, field):
    """Median of a yt SPH slice of ``field`` along the tube's mid-line inside each star-plateau
    window of the run's diagnostics, with the window's exact values."""
    summary = io.read_summary(path.parent / "summary.json")
    ds = yt.load(path)
    shift, size = ds.parameters["header"]["Shift"], ds.parameters["header"]["BoxSize"]
    frb = ds.slice("z", shift[2]).to_frb(width=size[0], height=size[1], resolution=(2000, 40),
                                         center=[size[0] / 2, size[1] / 2, shift[2]])
    image = np.asarray(frb[field])
    xs = (np.arange(2000) + 0.5) / 2000 * size[0] - shift[0]
    line = np.median(image, axis=0)
    t, x0 = summary["time"], summary["parameters"]["x0"]
    out = {}
    for side, entry in summary["diagnostics"]["plateaus"].items():
        lo, hi = (x0 + xi * t for xi in entry["xi_range"])
        out[side] = (float(np.median(line[(xs >= lo) & (xs <= hi)])), entry)
    return out, summary


def test_yt_slice_reproduces_the_sod2d_star_plateaus(sod2d):
    """The rest-frame density n, the one the exact solution gives (n*_L, n*_R), sliced by yt's SPH
    interpolation Σ_j V_j n_j W / Σ_j V_j W (V = Masses/Densities): within 3 % of exact on both
    plateaus; and yt's "density", the lab-frame N = γ n, within 3 % of γ* n*."""
    _, path = sod2d
    rest, summary = _plateau_medians(path, ("PartType0", "RestFrameDensities"))
    lab, _ = _plateau_medians(path, ("gas", "density"))
    lorentz_star = 1.0 / np.sqrt(1.0 - summary["diagnostics"]["exact_star"]["v_star"] ** 2)
    for side in ("left", "right"):
        value, entry = rest[side]
        assert value == pytest.approx(entry["n_exact"], rel=0.03), (side, value, entry["n_exact"])
        assert lab[side][0] == pytest.approx(lorentz_star * entry["n_exact"], rel=0.03), side


def test_yt_projection_of_a_2d_run_is_its_lab_density(sod2d):
    """A projection along the unused axis integrates yt's 3D kernel into a 2D one: Σ_j ν_j W₂(R) is
    the 2D lab density N (mass per area) without any normalisation, so it checks the masses and
    the kernel radii together: within 3 % of γ* n* on the left plateau."""
    _, path = sod2d
    summary = io.read_summary(path.parent / "summary.json")
    ds = yt.load(path)
    shift, size = ds.parameters["header"]["Shift"], ds.parameters["header"]["BoxSize"]
    proj = ds.proj(("gas", "density"), "z")
    frb = proj.to_frb(width=size[0], height=size[1], resolution=(2000, 40),
                      center=[size[0] / 2, size[1] / 2, shift[2]])
    line = np.median(np.asarray(frb["gas", "density"]), axis=0)
    xs = (np.arange(2000) + 0.5) / 2000 * size[0] - shift[0]
    entry = summary["diagnostics"]["plateaus"]["left"]
    t, x0 = summary["time"], summary["parameters"]["x0"]
    lo, hi = (x0 + xi * t for xi in entry["xi_range"])
    lorentz_star = 1.0 / np.sqrt(1.0 - summary["diagnostics"]["exact_star"]["v_star"] ** 2)
    assert float(np.median(line[(xs >= lo) & (xs <= hi)])) == pytest.approx(
        lorentz_star * entry["n_exact"], rel=0.03)


def test_the_readme_yt_example_runs_as_written(sod2d, tmp_path, monkeypatch):
    """The README's yt block, on a 2D snapshot of this module (only the path differs)."""
    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    section = text[text.index("## Analysis in yt and swiftsimio"):]
    block = section[section.index("```python\n") + len("```python\n"):section.index("```\n", section.index("```python"))]
    assert 'yt.load("runs/jet2d/snapshot_0005.h5")' in block
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(block.replace("runs/jet2d/snapshot_0005.h5", str(sod2d[1])), scope)
    assert (tmp_path / "jet2d_n.png").stat().st_size > 0
    snap = io.read_snapshot(sod2d[1])
    order = np.argsort(snap.particles["ParticleIDs"])
    ids = scope["ad"]["PartType0", "ParticleIDs"].d
    np.testing.assert_allclose(np.sort(scope["x"]), np.sort(snap.positions[order][:, 0]), rtol=0, atol=1e-12)
    assert len(scope["gamma"]) == len(ids) == len(order)
