"""2D SRGSPH: quiet triangular lattice, mirror-wall box, the jet reservoir's walls, 2D Sod, and the
KH linear theory.  Small particle counts and few steps (each Simulation costs ~2–4 s of kernel
set-up on a loaded 2-core CPU)."""
import importlib
import math

import numpy as np
import pytest

from taichi_srsph import lattice, runner
from taichi_srsph.boundaries import Periodic, Walls
from taichi_srsph.config import Numerics
from taichi_srsph.scene import get as get_scene
from taichi_srsph.simulation import Setup, Simulation
from taichi_srsph.state import FLUID

GAMMA = 5.0 / 3.0


def _uniform(points, dxx, dyy, n=1.0, p=1.0):
    m = len(points)
    return dict(dim=2, vdim=2, x=points, vel=np.zeros((m, 2)), p=np.full(m, p),
                nu=np.full(m, n * dxx * dyy), kind=np.full(m, FLUID, np.int32), h0=np.full(m, dxx))


def test_periodic_triangular_lattice_is_quiet(ti_f64):
    box = ((0.0, 1.0), (0.0, 1.0))
    pts, dxx, dyy = lattice.triangular_box(0.0, 1.0, 0.0, 1.0, 1.0 / 20, periodic_y=True)
    assert len(pts) == 20 * 24  # 23 rows rounded up to an even 24, so the shifted rows tile the period
    setup = Setup(**_uniform(pts, dxx, dyy), boundaries=[Periodic(2, box, axes=(0, 1))], box=box)
    sim = Simulation(setup, Numerics(), GAMMA)
    t0 = sim.totals()
    for _ in range(10):
        sim.step()
    a = sim.state.to_numpy(["vel", "p"])
    # every particle sees the same (periodic) neighbourhood: forces cancel by symmetry, leaving
    # the round-off of the lattice differences and image shifts (~1e-16 per pair term)
    assert np.max(np.abs(a["vel"])) <= 1e-12
    assert np.max(np.abs(a["p"] - 1.0)) <= 1e-12
    t1 = sim.totals()
    # periodic images are exact translations: Σνe conserved to round-off
    assert abs(t1["energy"] / t0["energy"] - 1.0) <= 1e-12


def _closed_box(dx=1.0 / 24):
    """Unit box with mirror walls on all four sides and the four concave corners; a Gaussian
    pressure bump off-centre (so that it reaches the walls and corners unevenly)."""
    pts, dxx, dyy = lattice.triangular_box(0.0, 1.0, 0.0, 1.0, dx)
    base = _uniform(pts, dxx, dyy)
    r2 = np.sum((pts - [0.4, 0.45]) ** 2, axis=1)
    base["p"] = 0.2 + 2.0 * np.exp(-r2 / 0.1 ** 2)
    segs = [((0, 0), (1, 0), (0, 1)), ((1, 0), (1, 1), (-1, 0)),
            ((1, 1), (0, 1), (0, -1)), ((0, 1), (0, 0), (1, 0))]
    corners = [((0, 0), (1, 0), (0, 1)), ((1, 0), (-1, 0), (0, 1)),
               ((1, 1), (-1, 0), (0, -1)), ((0, 1), (1, 0), (0, -1))]
    return Setup(**base, boundaries=[Walls(2, segs, corners)], box=((0.0, 1.0), (0.0, 1.0)))


def test_closed_mirror_box_conserves_energy(ti_f64):
    sim = Simulation(_closed_box(), Numerics(), GAMMA)
    t0 = sim.totals()
    outside = 0
    for _ in range(40):
        sim.step()
        x = sim.state.to_numpy(["x"])["x"]
        outside = max(outside, int(np.sum((x < 0.0) | (x > 1.0))))
    a = sim.state.to_numpy(["vel", "x"])
    t1 = sim.totals()
    # the blast reached the walls and corners (measured max |v| = 0.18 at t = 0.70, 672 particles)
    assert np.max(np.linalg.norm(a["vel"], axis=1)) > 0.1
    # mirror images make every wall pair a reflecting Riemann problem (v* = 0 at the wall), and
    # particles see only the images of segments in front of them, so every wall pair has its
    # mirror partner: static walls do no work
    assert abs(t1["energy"] / t0["energy"] - 1.0) <= 1e-12
    assert outside == 0


def _forbidden(x, p, tol):
    """Particles inside the wall material of scenes/jet2d.py geometry(): behind the back wall,
    above/below the reservoir, inside the wall either side of the nozzle channel."""
    L, W, a, T = p["length"], p["width"], p["aperture"], p["wall"]
    X, Y = x[:, 0], np.abs(x[:, 1])
    behind = X < -L - tol
    reservoir_side = (X < 0.0) & (Y > 0.5 * W + tol)
    in_wall = (X > tol) & (X < T - tol) & (Y > 0.5 * a + tol)
    return behind | reservoir_side | in_wall


def test_jet_walls_hold_and_do_no_work(ti_f64):
    scene = get_scene("jet2d")
    p = scene.resolve({"particles": 2000})
    setup = scene.build(p)
    sim = Simulation(setup, Numerics(), scene.gamma_ad(p))
    t0 = sim.totals()
    worst = 0
    for _ in range(40):
        sim.step()
        x = sim.state.to_numpy(["x"])["x"]
        # 1e-12: the specular correction puts a particle back exactly on the fluid side,
        # up to the round-off of x − 2d·n
        worst = max(worst, int(_forbidden(x, p, 1e-12).sum()))
    t1 = sim.totals()
    a = sim.state.to_numpy(["x", "lorentz"])
    assert worst == 0
    # gas has left through the opening (measured: 25 particles beyond x = wall at t = 0.59)
    assert np.sum(a["x"][:, 0] > p["wall"]) > 5
    # static walls do no work: Σνe conserved to round-off (momentum is not: walls push)
    assert abs(t1["energy"] / t0["energy"] - 1.0) <= 1e-12


def _sheared_sheet(dissipation):
    """khi2d without its seed (a plane vortex sheet, layers at ±0.15) for 30 steps (t ≈ 0.27)."""
    scene = get_scene("khi2d")
    p = scene.resolve({"particles": 2000, "amplitude": 0.0})
    sim = Simulation(scene.build(p), Numerics(dissipation=dissipation), scene.gamma_ad(p))
    t0 = sim.totals()
    for _ in range(30):
        sim.step()
    a = sim.state.to_numpy(["x", "vel", "nu"])
    v = 0.5 * p["shear"]
    target = np.where(a["x"][:, 1] > 0, v, -v)
    deficit = np.sum(a["nu"] * np.abs(a["vel"][:, 0] - target)) / np.sum(a["nu"])
    in_layer = int(np.sum(np.abs(a["vel"][:, 0]) < 0.9 * v))
    return deficit, in_layer, sim.totals()["energy"] / t0["energy"] - 1.0


def test_balsara_switch_keeps_a_vortex_sheet_sharp(ti_f64):
    """The pair Riemann problem across an oblique pair of a vortex sheet sees a normal-velocity
    jump and dissipates it: with full dissipation the sheet spreads (measured: mean |Δvˣ| 5.2e-3,
    168 of 2064 particles slower than 0.9 of the layer speed); dissipation=balsara drops the
    upwind part where |∇×v| ≫ |∇·v| (measured 2.6e-5, none).  Both conserve Σνe."""
    full, layer_full, drift_full = _sheared_sheet("full")
    bals, layer_bals, drift_bals = _sheared_sheet("balsara")
    assert bals < 0.05 * full
    assert layer_full > 50 and layer_bals == 0
    assert abs(drift_full) <= 1e-12 and abs(drift_bals) <= 1e-12


def test_jet_initial_state_is_the_reservoir_state_up_to_the_lips(ti_f64):
    """8000 particles, t = 0: the nozzle channel's gas has the reservoir's n₀ and H₀ (its lattice
    is fitted to the channel, so ν follows each lattice's cell area; with one ν for all it was
    at n = 0.907, H = 1.919 at 2×10⁴), and no particle near the nozzle entrance is overdense by
    more than the lattice-meets-wall pairs elsewhere (measured max n 1.104 there; the reservoir's
    concave corners 1.166).  Before wall images were culled to the particles in front of their
    own segment, the reservoir gas beside the lips saw the images of both faces: n = 1.45."""
    scene = get_scene("jet2d")
    p = scene.resolve({"particles": 8000})
    sim = Simulation(scene.build(p), Numerics(), scene.gamma_ad(p))
    a = sim.state.to_numpy(["x", "n", "H"])
    x, y = a["x"][:, 0], np.abs(a["x"][:, 1])
    channel = (x > 0.01) & (x < p["wall"] - 0.01)
    assert abs(np.median(a["n"][channel]) - 1.0) < 2e-3
    assert abs(np.median(a["H"][channel]) / p["H0"] - 1.0) < 2e-3
    entrance = (np.abs(x) < 0.03) & (y < 0.5 * p["aperture"] + 0.1)
    assert a["n"][entrance].max() < 1.12
    assert a["n"].max() < 1.17


def test_sod2d_plateau():
    """1500 particles to t = 0.2 (80 steps).  At t = 0.1 the left plateau is only ~5 lattice
    columns wide and still inside the start-up transient (measured p −13 %); at t = 0.2 it holds
    ~150 particles (12 frozen buffer layers, the default)."""
    # η = 1 (the paper's; the scene's default is 1.2): on this coarse lattice the right side has
    # ~6 rows per y-period and at η = 1.2 the force reach 3√2h ≈ 0.09 nearly spans the period
    # ly = 0.1, where Σνe then drifts 2.5e-10 (at 61 554 particles the reach is 0.014: drift 0)
    r = runner.run_scene("sod2d", {"particles": 1500, "t_end": 0.2, "frames": 2, "buffer_layers": 12,
                                   "eta": 1.0})
    s = r.summary
    assert s["status"] == "completed"
    d = s["diagnostics"]["plateaus"]
    for side in ("left", "right"):
        assert d[side]["particles"] >= 30
        # measured p 4.0 % / 4.6 %, v 1.1 % / 1.7 % (153 | 36 particles in the windows);
        # with predictor=hancock 4.8 % / 4.6 %, v 1.2 % / 1.8 %;
        # 7 % bounds that resolution error (t = 0.35: 0.55 % / 1.0 %)
        assert d[side]["p_relerr"] <= 0.07, (side, d[side])
        assert d[side]["vx_relerr"] <= 0.03, (side, d[side])
    # periodic images conserve exactly; the frozen buffers do work only where the Gaussian tails
    # of the waves reach them, at round-off amplitude (measured 3.6e-13; with the default 8
    # layers: 1.4e-9, see below)
    assert s["energy_drift_with_boundaries"] <= 1e-11


def test_sod2d_default_buffer_is_quiet(ti_f64):
    scene = get_scene("sod2d")
    p = scene.resolve({"particles": 500, "n_r": 1.0, "p_r": 1.0})  # uniform gas at rest
    sim = Simulation(scene.build(p), Numerics(), scene.gamma_ad(p))
    for _ in range(3):
        sim.step()
    a = sim.state.to_numpy(["vel", "kind"])
    # a uniform state on a uniform lattice: only round-off may move it (as with 12 layers)
    assert np.max(np.abs(a["vel"][a["kind"] == FLUID])) <= 1e-12


def test_khi_growth_theory():
    scene = get_scene("khi2d")
    tests2d = importlib.import_module(scene.build.__module__)  # taichi_srsph.scenes.tests2d
    for shear, tau in ((0.3, 0.360), (0.6, 0.189)):
        p = scene.resolve({"shear": shear})
        # docs/method.md §6: τ = 0.360 (relative velocity 0.3) and 0.189 (0.6), quoted to 3 digits
        assert round(tests2d.khi_growth_theory(p), 3) == tau
    # layers at ±0.95: beyond the critical shear the vortex sheet has no growing mode
    assert math.isinf(tests2d.khi_growth_theory(scene.resolve({"shear": 1.9})))


def test_khi_fit_window():
    """Fit from 1.5 τ_theory (past the top-hat seed's transient) to the return of its sound from
    the walls, 2 (0.5 − 0.05)/c_s with c_s = 0.745 for P = 1, n = 0.5, Γ = 5/3."""
    scene = get_scene("khi2d")
    tests2d = importlib.import_module(scene.build.__module__)
    t_start, t_stop = tests2d.khi_fit_window(scene.resolve({}))
    assert t_start == pytest.approx(1.5 * 0.35999749, rel=1e-6)
    assert t_stop == pytest.approx(0.9 / 0.74535599, rel=1e-6)


def test_khi_box_of_one_wavelength_is_a_slice_of_the_default_box(ti_f64):
    """lx = λ with a third of the particles: the same lattice spacing and the same seeded state
    as the default three-wavelength box (so a one-wavelength run is a cheaper run at the same
    resolution), and the periodic image closes the box at x = lx."""
    scene = get_scene("khi2d")
    big = scene.build(scene.resolve({"particles": 6000}))
    one = scene.build(scene.resolve({"particles": 2000, "lx": 1.0 / 3.0}))
    assert one.box[0] == (0.0, pytest.approx(1.0 / 3.0))
    assert one.h0[0] == pytest.approx(big.h0[0], rel=2e-2)
    assert len(one.x) == pytest.approx(len(big.x) / 3, rel=2e-2)
    assert np.max(np.abs(one.vel[:, 1])) == pytest.approx(np.max(np.abs(big.vel[:, 1])), rel=1e-2)
    assert np.all(one.x[:, 0] < 1.0 / 3.0)


def test_periodic_wrap_in_f32_keeps_particles_in_the_box(ti_f32):
    """Regression: the 'axis not periodic' test compared an f64 field with the f32-rounded
    literal 1e30 (f32(1e30) > 1e30), so in f32 the non-periodic axis was wrapped too."""
    from taichi_srsph import runner

    r = runner.run_scene("sod2d", {"particles": 1500, "t_end": 0.05, "frames": 2})
    assert r.summary["status"] == "completed", r.summary["message"]
    x = r.state["x"]
    assert np.all(np.abs(x[:, 0]) < 0.6) and np.all((x[:, 1] >= 0.0) & (x[:, 1] < 1.0))


def test_scene_numerics_defaults_yield_to_set():
    """sod2d defaults to η = 1.2 (its measured need); --set eta=1 restores the paper's value;
    other scenes keep the global default."""
    assert runner.prepare("sod2d", {}).numerics.eta == 1.2
    assert runner.prepare("sod2d", {"eta": "1"}).numerics.eta == 1.0
    assert runner.prepare("sod", {}).numerics.eta == 1.0
