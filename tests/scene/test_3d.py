"""The engine in 3D: uniform states stay uniform on the rectangular lattice (periodic and between
walls), Σνe and Σν·S exact in a closed box with walls (Walls3D: faces, edges, corners), no
particle crosses a wall, a planar Sod tube in 3D against the 1D tube at the same spacing, and a
tiny jet3d run and its restart."""
import importlib

import h5py
import numpy as np
import pytest

from taichi_srsph import lattice, runner
from taichi_srsph.boundaries import Periodic, Walls3D
from taichi_srsph.config import Numerics
from taichi_srsph.scene import Setup
from taichi_srsph.scene import get as get_scene
from taichi_srsph.simulation import Simulation
from taichi_srsph.state import FLUID, FROZEN

riemann1d = importlib.import_module(get_scene("sod").build.__module__)


def _box(lo, hi, dx, vel=None, boundary="walls"):
    x, steps = lattice.cubic_box(lo, hi, dx)
    m = len(x)
    b = Walls3D.box(lo, hi) if boundary == "walls" else Periodic(3, tuple(zip(lo, hi)), axes=(0, 1, 2))
    return Setup(dim=3, vdim=3, x=x, vel=np.zeros((m, 3)) if vel is None else vel(x), p=np.ones(m),
                 nu=np.full(m, np.prod(steps)), kind=np.full(m, FLUID, np.int32), h0=np.full(m, dx),
                 boundaries=[b], box=tuple(zip(lo, hi)))


def test_uniform_state_stays_uniform_between_3d_walls(ti_f64):
    """A closed box of gas at rest on an anisotropic lattice (spacings 0.05, 0.05625, 0.05): every
    particle has the same n at t = 0, and after 5 steps nothing moves: the images across faces,
    edges and corners continue the lattice."""
    lo, hi = np.array([-0.4, -0.225, -0.2]), np.array([0.0, 0.225, 0.2])
    sim = Simulation(_box(lo, hi, 0.05), Numerics(), 5.0 / 3.0)
    n0 = sim.state.to_numpy(["n"])["n"]
    assert np.ptp(n0) < 1e-12 * n0.mean()
    for _ in range(5):
        sim.step()
    a = sim.state.to_numpy(["n", "vel"])
    assert np.abs(a["vel"]).max() < 1e-13
    assert np.ptp(a["n"]) < 1e-12 * n0.mean()


def test_closed_box_conserves_energy_and_momentum_exactly(ti_f64):
    """Random velocities up to 0.15 in a closed box: Σνe stays exact over 6 steps (static walls
    do no work: every wall pair has its mirror partner) and no particle leaves; in the same box
    made periodic Σν·S is exact too."""
    lo, hi = np.array([-0.4, -0.225, -0.2]), np.array([0.0, 0.225, 0.2])
    rng = np.random.default_rng(7)
    sim = Simulation(_box(lo, hi, 0.05, vel=lambda x: 0.3 * (rng.random(x.shape) - 0.5)), Numerics(), 5.0 / 3.0)
    a0 = sim.state.to_numpy(["nu", "e"])
    e0 = np.sum(a0["nu"] * a0["e"])
    for _ in range(6):
        sim.step()
    a = sim.state.to_numpy(["x", "nu", "e", "vel"])
    assert abs(np.sum(a["nu"] * a["e"]) / e0 - 1.0) < 1e-14
    assert np.abs(a["vel"]).max() > 1e-3  # the gas did move
    assert np.all((a["x"] >= lo) & (a["x"] <= hi))
    # the periodic box has no walls: there Σν·S is exact as well
    psim = Simulation(_box(lo, hi, 0.05, vel=lambda x: 0.3 * (rng.random(x.shape) - 0.5), boundary="periodic"),
                      Numerics(), 5.0 / 3.0)
    s0 = psim.state.to_numpy(["nu", "S"])
    S0 = np.sum(s0["nu"][:, None] * s0["S"], axis=0)
    for _ in range(3):
        psim.step()
    s = psim.state.to_numpy(["nu", "S"])
    assert np.abs(np.sum(s["nu"][:, None] * s["S"], axis=0) - S0).max() < 1e-14


def _sod3d(n_side, k):
    """The 1D Sod tube (equal spacing, n_side | n_side, 12 frozen particles beyond each end)
    extruded into a k × k periodic cross-section at the same spacing."""
    p = get_scene("sod").resolve({"equal_nu": False, "n_left": n_side, "n_right": n_side, "buffer": 12,
                                  "t_end": 0.1})
    one = riemann1d.build(p)
    dx = (p["x0"] - p["x_min"]) / n_side
    yz = (np.stack(np.meshgrid(np.arange(k), np.arange(k), indexing="ij"), -1).reshape(-1, 2) + 0.5) * dx
    m1, m2 = len(one.x), len(yz)
    x = np.column_stack([np.repeat(one.x[:, 0], m2), np.tile(yz, (m1, 1))])
    rep = lambda a: np.repeat(a, m2)  # noqa: E731
    vel = np.zeros((m1 * m2, 3))
    vel[:, 0] = rep(one.vel[:, 0])
    box = ((p["x_min"], p["x_max"]), (0.0, k * dx), (0.0, k * dx))
    setup = Setup(dim=3, vdim=3, x=x, vel=vel, p=rep(one.p), nu=rep(one.nu) * dx * dx, kind=rep(one.kind),
                  h0=rep(one.h0), boundaries=[Periodic(3, box, axes=(1, 2))], box=box)
    return p, one, setup


@pytest.mark.slow
def test_planar_sod_in_3d_matches_the_1d_tube(ti_f64):
    """Sod 20 | 20 at equal spacing, to t = 0.1: the 3D tube (6 × 6 cross-section, periodic:
    wider than the kernel's reach, so one periodic image per side completes every sum) against
    the 1D tube on the same x lattice.  Each x column stays uniform across the section;
    the 3D rest-frame density profile is within 3 % (L1, relative to the left state) of the 1D one
    — the same scheme, with the 3D kernel in place of the 1D one.

    C_cd = 1.01 in both: Sod's pressure ratio 10 sits exactly on the default C_cd = 1 threshold
    (|ln Pᵢ/Pⱼ| > ln 10) of the MUSCL switch, so at t = 0 the last-bit round-off of P across a
    column decides per pair whether it is reconstructed, and the column's symmetry breaks by
    1 % within two steps (measured; with 1.01 it holds to 1e-15)."""
    p, one, setup = _sod3d(20, 6)
    sim = Simulation(setup, Numerics(c_cd=1.01), p["gamma_ad"])
    assert sim.run(p["t_end"]) == "completed"
    a = sim.state.to_numpy(["x", "n", "kind"])
    fluid = a["kind"] == FLUID
    cols = a["x"][fluid, 0].reshape(-1, 36)
    n3 = a["n"][fluid].reshape(-1, 36)
    assert np.ptp(n3, axis=1).max() < 1e-9 * p["n_l"]  # every column uniform across the section
    # positions too, to round-off amplified by the scheme's switches (measured 2.6e-8 of a spacing)
    assert np.ptp(cols, axis=1).max() < 1e-7 * (p["x0"] - p["x_min"]) / 20
    r1 = runner.run_scene("sod", {"equal_nu": False, "n_left": 20, "n_right": 20, "buffer": 12,
                                  "t_end": p["t_end"], "c_cd": 1.01})
    s1 = r1.state
    order = np.argsort(s1["x"][:, 0])
    n1 = np.interp(cols[:, 0], s1["x"][order, 0], s1["n"][order])
    l1 = np.mean(np.abs(n3[:, 0] - n1)) / p["n_l"]
    assert l1 < 0.03, l1
    assert FROZEN in a["kind"]


def test_tiny_jet3d_runs_and_restarts_bitwise(tmp_path):
    """jet3d at 800 particles to t = 0.12: the run completes with Σνe at round-off, no particle
    inside a wall, the movie and the diagnostics figure written and jet2d's diagnostics keys in
    the summary; continued from its second snapshot it reproduces the last two bit for bit (3D
    walls, 64-bit image mask)."""
    over = {"particles": 800, "t_end": 0.12, "frames": 3, "snapshots": 4}
    full, cont = tmp_path / "full", tmp_path / "cont"
    r = runner.run_scene("jet3d", over, out=full, quiet=True, movie=True)
    s = r.summary
    assert s["status"] == "completed" and s["steps"] >= 3
    assert abs(s["energy_drift"]) < 1e-14
    x = r.state["x"]
    assert not np.any((x[:, 0] > 0.0) & (x[:, 0] < 0.1) & np.any(np.abs(x[:, 1:]) > 0.08, axis=1))  # in a wall
    d = s["diagnostics"]
    for key in ("exact", "final", "axis_steady", "wall_over_force_reach", "spacings_across_opening"):
        assert key in d
    assert d["exact"]["throat"]["lorentz"] == pytest.approx(1.1528, abs=1e-4)
    assert (full / "movie.mp4").stat().st_size > 0 and (full / "jet_diagnostics.png").exists()
    cont.mkdir()
    (cont / "snapshot_0002.h5").write_bytes((full / "snapshot_0002.h5").read_bytes())
    plan = runner.prepare("jet3d", {}, out=cont, movie=False, restart=cont / "snapshot_0002.h5")
    assert runner.execute(plan).summary["steps"] == s["steps"]
    for name in ("snapshot_0003.h5", "snapshot_0004.h5"):
        with h5py.File(full / name) as a, h5py.File(cont / name) as b:
            for k in a["PartType0"]:
                assert np.array_equal(a["PartType0"][k][()], b["PartType0"][k][()]), (name, k)


def test_jet3d_presets_fill_what_is_not_given():
    scene = get_scene("jet3d")
    cpu = scene.resolve({})
    assert (cpu["particles"], cpu["width"], cpu["length"], cpu["t_end"]) == (16000, 0.64, 0.4, 1.0)
    gpu = scene.resolve({"preset": "gpu1m"})
    assert (gpu["particles"], gpu["width"], gpu["t_end"]) == (1_000_000, 0.64, 1.0)
    assert scene.resolve({"preset": "gpu6m", "particles": 5000})["particles"] == 5000
