"""The command line (docs/design.md §2): scene list, refusal of bad input, and the outputs of a run.

Every run is a subprocess of ``python -m taichi_srsph`` with the repository on PYTHONPATH, as a
user would run it from a checkout; the refusals of bad input decided before Taichi starts
call the command's entry point in this process (one of them, and those decided after Taichi
starts, as subprocesses)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENES = ("sod", "blast", "strong_blast", "ultra_shock", "tangential", "vacuum1d", "riemann1d", "jet2d",
          "jet2d_hot", "jet3d", "jet3d_hot", "sod2d", "khi2d", "sound1d")




def test_list_names_every_scene_with_a_description(cli):
    r = cli("list")
    assert r.returncode == 0, r.stderr
    rows = {line.split()[0]: line.split(None, 1)[1] for line in r.stdout.splitlines() if line.strip()}
    for name in SCENES:
        assert name in rows, name
        assert len(rows[name].strip()) > 10, (name, rows[name])  # a real one-line description


def test_params_lists_scene_and_numerics_keys(cli):
    r = cli("params", "sod")
    assert r.returncode == 0, r.stderr
    for key in ("n_left", "t_end", "frames", "cfl", "riemann", "interp", "recon", "precision"):
        assert f"  {key} = " in r.stdout, key


def test_params_shows_a_scenes_own_numerics_default(cli):
    r = cli("params", "sod2d")
    assert r.returncode == 0
    assert "eta = 1.2   (scene default; global 1.0" in r.stdout, r.stdout


# (arguments, substrings the one-line message must contain: the key or problem, allowed values)
BAD = [
    (["scene", "nosuch"], ["nosuch", "sod"]),
    (["scene", "sod", "--set", "foo=1"], ["foo", "cfl"]),
    (["scene", "sod", "--set", "cfl=abc"], ["cfl", "number"]),
    (["scene", "sod", "--set", "cfl=2"], ["cfl", "<= 1"]),
    (["scene", "sod", "--set", "gamma_ad=3"], ["gamma_ad", "<= 2"]),
    (["scene", "sod", "--set", "vx_l=1.5"], ["vx_l"]),
    (["scene", "sod", "--set", "n_left=1.5"], ["n_left", "integer"]),
    (["scene", "sod", "--set", "frames=1"], ["frames", ">= 2"]),
    (["scene", "sod", "--set", "halfstep=maybe"], ["halfstep", "true or false"]),
    (["scene", "sod", "--set", "predictor=rk4"], ["predictor", "shift, hancock"]),
    (["scene", "sod", "--set", "drift=leapfrog"], ["drift", "euler, trapezoid"]),
    (["scene", "sound1d", "--set", "modes=200"], ["modes=200", "400 particles"]),
    (["scene", "khi2d", "--set", "dt_frame=comoving"], ["dt_frame=comoving", "1D"]),
    (["scene", "sod", "--set", "interp=quadratic"], ["interp", "linear, cubic, mean"]),
    (["scene", "sod", "--set", "riemann=foo"], ["riemann", "exact"]),
    (["scene", "sod", "--set", "cfl"], ["--set", "key=value", "cfl"]),
    (["scene", "sod", "--set", "=3"], ["--set", "key=value"]),
    (["scene", "sod", "--set", "vx_l=0.8", "--set", "vt_l=0.8"], ["vx_l", "vt_l"]),  # a bad combination
    (["scene", "sod", "--set", "x0=0.7"], ["x0"]),
    (["scene", "jet2d", "--set", "aperture=2"], ["aperture", "width"]),
    (["scene", "khi2d", "--set", "lx=0.5"], ["wavelength", "lx"]),
    (["scene", "sod", "--t-end", "-1"], ["t_end"]),
    (["scene", "sod", "--precision", "f16"], ["precision", "f32"]),
    (["scene", "sod", "--set", "p_l=0"], ["p_l", "> 0"]),
    (["scene", "sod", "--set", "n_r=-1"], ["n_r", "> 0"]),
    (["scene", "sod", "--set", "gamma_ad=1"], ["gamma_ad", "> 1"]),
    (["scene", "sod", "--set", "vx_l=1"], ["vx_l", "< 1"]),
    (["scene", "sod", "--set", "vx_l=nan"], ["vx_l"]),
    (["scene", "sod", "--set", "n_left=3"], ["n_left", ">= 8"]),
    (["scene", "jet2d", "--set", "particles=0"], ["particles"]),
    (["scene", "vacuum1d", "--set", "H0=1"], ["H0", "> 1"]),
    (["scene", "sod", "--set", "c_smooth=10"], ["c_smooth", "<= 4"]),
    (["scene", "sod", "--set", "eta=0.1"], ["eta", ">= 0.5"]),
    (["scene", "sod", "--set", "recon=weno"], ["recon", "muscl, first"]),
    (["scene", "sod", "--arch", "tpu"], ["arch", "cpu"]),
    (["scene", "sod", "--set", "snapshots=-1"], ["snapshots", ">= 0"]),
]
# refusals decided after Taichi has started (the set-up must be built to find them): each runs as
# a subprocess, so that it does not initialise Taichi in the test process
BAD_AFTER_INIT = [
    (["scene", "ultra_shock", "--precision", "f32", "--set", "n_left=20", "--set", "n_right=20"],
     ["f32", "Lorentz", "f64"]),  # a combination that cannot work
]


def _refused(code, stdout, stderr, out, words):
    assert code == 2, (code, stderr)
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr  # one line, no traceback
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not out.exists()  # nothing written, not even the directory
    assert stdout == ""


@pytest.mark.parametrize("args,words", BAD, ids=[" ".join(a[1:]) for a, _ in BAD])
def test_bad_input_is_refused_before_anything_is_written(tmp_path, capsys, args, words):
    """Each refusal through the command's own entry point, in this process (each of BAD is decided
    before Taichi starts); the subprocess test below checks that ``python -m`` gives the same."""
    from taichi_srsph import cli as command

    out = tmp_path / "run"
    try:
        code = command.main([*args, "--out", str(out)])
    except SystemExit as exit_:  # what argparse would raise
        code = exit_.code
    got = capsys.readouterr()
    _refused(code, got.out, got.err, out, words)


@pytest.mark.parametrize("args,words", [BAD[1], *BAD_AFTER_INIT],
                         ids=[" ".join(a[1:]) for a, _ in [BAD[1], *BAD_AFTER_INIT]])
def test_bad_input_is_refused_through_python_m(cli, tmp_path, args, words):
    """``python -m taichi_srsph`` in a subprocess, as a user types it: exit status 2, the one line."""
    out = tmp_path / "run"
    r = cli(*args, "--out", out)
    _refused(r.returncode, r.stdout, r.stderr, out, words)


# ---- a small 1D run ---------------------------------------------------------------------------
SNAP_DATASETS = {  # name -> columns (None: one value per particle)
    "Coordinates": 3, "Velocities": 3, "Masses": None, "Densities": None, "SmoothingLengths": None,
    "InternalEnergies": None, "Pressures": None, "ParticleIDs": None, "BaryonNumbers": None,
    "LabDensities": None, "RestFrameDensities": None, "GaussianWidths": None, "LorentzFactors": None,
    "CanonicalMomenta": 3, "CanonicalEnergies": None,
}
SUMMARY_KEYS = ("scene", "parameters", "arch", "precision", "particles", "steps", "time", "wall_seconds",
                "particle_steps_per_second", "energy_drift", "momentum_drift", "status", "diagnostics")


@pytest.fixture(scope="module")
def sod_run(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "sod"
    r = cli("scene", "sod", "--set", "n_left=100", "--set", "frames=5", "--out", out)
    assert r.returncode == 0, r.stderr
    return out, r


def test_run_writes_snapshots(sod_run):
    out, _ = sod_run
    snaps = sorted(out.glob("snapshot_*.h5"))
    # the initial snapshot plus the scene's 5 (default snapshots=5), numbered from 0000
    assert [p.name for p in snaps] == [f"snapshot_{k:04d}.h5" for k in range(6)]
    assert not list(out.glob(".*tmp"))  # no temporary file left behind
    times = []
    for path in snaps:
        with h5py.File(path, "r") as f:
            h = f["Header"].attrs
            for k in ("Time", "Step", "Dimension", "NumPart_ThisFile", "BoxSize", "Shift", "Scene",
                      "Code", "Producer", "CodeVersion"):
                assert k in h, (path.name, k)
            assert h["Dimension"][0] == 1 and h["Scene"] == "sod"
            assert h["Code"] == b"SWIFT" and h["Producer"] == b"taichi_srsph"
            # [-0.5, 0.5] moved to [0, 1]; the unused axes as wide, the particles in their middle
            assert np.array_equal(h["BoxSize"], [1.0, 1.0, 1.0])
            assert np.array_equal(h["Shift"], [0.5, 0.5, 0.5])
            n = int(h["NumPart_ThisFile"][0])
            assert n == 100 + 12  # fluid only: 100 | round(12.5) (equal ν), frozen buffers excluded
            par = f["Parameters"].attrs
            assert float(par["cfl"]) == 0.3 and int(par["n_left"]) == 100 and par["riemann"] == "exact"
            g = f["PartType0"]
            for name, cols in SNAP_DATASETS.items():
                assert name in g, (path.name, name)
                assert g[name].shape == ((n, cols) if cols else (n,)), (name, g[name].shape)
            assert np.all(g["Coordinates"][:, 1:] == 0.5) and np.all(g["Velocities"][:, 1:] == 0)
            assert np.array_equal(np.sort(g["ParticleIDs"][()]), g["ParticleIDs"][()])
            assert np.all(g["LorentzFactors"][()] >= 1.0)
            times.append(float(h["Time"][0]))
    # initial at t = 0, then every t_end/5, the last at t_end exactly
    assert np.allclose(times, np.linspace(0.0, 0.35, 6), rtol=0, atol=1e-12)


def test_run_writes_summary(sod_run):
    out, _ = sod_run
    s = json.loads((out / "summary.json").read_text())
    for k in SUMMARY_KEYS:
        assert k in s, k
    assert s["scene"] == "sod" and s["status"] == "completed"
    assert s["arch"] == "cpu" and s["precision"] == "f64"
    assert s["particles"] == 112 and s["steps"] > 0 and abs(s["time"] - 0.35) <= 1e-12
    assert s["parameters"]["n_left"] == 100 and s["parameters"]["cfl"] == 0.3
    assert s["wall_seconds"] > 0 and s["particle_steps_per_second"] > 0
    # frozen buffers do work once waves reach them: no conservation claim (docs/design.md §2)
    assert s["energy_drift"] is None and s["momentum_drift"] is None
    d = s["diagnostics"]
    assert set(d["l1"]) >= {"n", "p", "vx"} and set(d["plateaus"]) == {"left", "right"}
    assert d["l1"]["p"] < 0.05  # at 100 | 13 particles (measured 0.011)


def test_run_writes_profiles_and_movie(sod_run):
    import imageio.v2 as imageio

    out, _ = sod_run
    assert (out / "profiles.png").stat().st_size > 10_000
    with imageio.get_reader(out / "movie.mp4") as reader:
        frames = [f for f in reader]
    assert len(frames) == 5
    assert frames[0].shape == (540, 960, 3)


def test_no_movie_writes_no_movie(cli, tmp_path):
    out = tmp_path / "run"
    r = cli("scene", "sod", "--set", "n_left=100", "--t-end", "0.05", "--no-movie", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    assert not (out / "movie.mp4").exists()
    assert (out / "summary.json").exists() and (out / "profiles.png").exists()
    assert json.loads((out / "summary.json").read_text())["time"] == pytest.approx(0.05, abs=1e-12)


# ---- a small 2D run ---------------------------------------------------------------------------
def test_jet2d_run(cli, tmp_path):
    import imageio.v2 as imageio

    out = tmp_path / "jet"
    r = cli("scene", "jet2d", "--set", "particles=1500", "--set", "t_end=0.05", "--set", "frames=3",
            "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed" and s["scene"] == "jet2d"
    assert {"exact", "final"} <= set(s["diagnostics"])
    # static walls do no work (measured 0.0); they push, so no momentum claim
    assert s["energy_drift"] <= 1e-12 and s["momentum_drift"] is None
    assert s["diagnostics"]["exact"]["throat"]["lorentz"] == pytest.approx(1.1528, abs=1e-4)  # docs/method.md §8.3
    assert (out / "jet_diagnostics.png").stat().st_size > 10_000
    with h5py.File(sorted(out.glob("snapshot_*.h5"))[-1], "r") as f:
        assert f["Header"].attrs["Dimension"][0] == 2
        # the unused axis: as wide as the widest used one, the particles in its middle
        box, shift = f["Header"].attrs["BoxSize"], f["Header"].attrs["Shift"]
        assert box[2] == max(box[:2]) and shift[2] == box[2] / 2
        assert np.all(f["PartType0/Coordinates"][:, 2] == shift[2])
    with imageio.get_reader(out / "movie.mp4") as reader:
        frames = [f for f in reader]
    assert len(frames) == 3
    from taichi_srsph import render

    last = frames[-1][:, : 960 - render.bar_width(540)]  # the world view, colour bar excluded
    # the particles are drawn: a colour-mapped field gives many distinct colours (H.264 noise is
    # reduced by quantising to 4 bits per channel; measured 75)
    colours = np.unique((last[::2, ::2] // 16).reshape(-1, 3), axis=0)
    assert len(colours) >= 20, len(colours)
    # gas at rest (γ = 1, the bottom of the colour map) is visibly not vacuum: the lit area is the
    # reservoir's share of the view, 1.08/2.28 of the width (measured 0.43); beyond the opening
    # (right quarter of the view) there is no gas yet at t = 0.05
    lit = last.max(axis=2) > 40
    assert 0.3 < lit.mean() < 0.6, lit.mean()
    assert lit[:, -last.shape[1] // 4:].mean() < 0.01


def test_velocity_bound_message_does_not_contradict_itself(cli, tmp_path):
    r = cli("scene", "sod", "--set", "vx_l=1", "--out", tmp_path / "run")
    assert r.returncode == 2
    assert "<= 1" not in r.stderr, r.stderr  # 1 itself is refused, so the message must say < 1


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGINT"])
def test_sigterm_finishes_outputs(tmp_path, signame):
    """SIGTERM or SIGINT (Ctrl-C) mid-run: exit 130, a playable movie, a final snapshot and
    summary 'interrupted'."""
    import signal
    import time

    out = tmp_path / "run"
    env = {**os.environ, "TI_SKIP_VERSION_CHECK": "ON",
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
    # 40 movie frames: the signal comes at t_end/5 with four fifths of the run (~1000 steps) left
    proc = subprocess.Popen([sys.executable, "-m", "taichi_srsph", "scene", "sod", "--set", "n_left=300",
                             "--set", "frames=40", "--out", str(out), "--quiet"], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while not (out / "snapshot_0001.h5").exists() and time.time() < deadline:  # t = t_end/5 reached
        time.sleep(0.1)
    proc.send_signal(getattr(signal, signame))
    assert proc.wait(timeout=120) == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert 0 < summary["time"] < summary["t_end"]
    import imageio.v2 as imageio

    frames = [f for f in imageio.get_reader(out / "movie.mp4")]
    assert len(frames) >= 1
    snaps = sorted(out.glob("snapshot_*.h5"))
    with h5py.File(snaps[-1]) as f:
        assert f["Header"].attrs["Time"][0] == pytest.approx(summary["time"])
