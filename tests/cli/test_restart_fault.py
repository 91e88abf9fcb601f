"""Restart from a snapshot (bitwise on cpu f64), refusal of impossible restarts, and fault
handling: an unphysical particle stops the run with its description, the last verified state is
written as a snapshot, and the exit status is non-zero."""

import h5py
import numpy as np
import pytest

from taichi_srsph import cli, io
from taichi_srsph.simulation import Simulation


SOD = ["--set", "n_left=200", "--set", "n_right=25", "--set", "snapshots=4", "--no-movie", "--quiet"]


def _particles(path):
    with h5py.File(path, "r") as f:
        return {k: f["PartType0"][k][()] for k in f["PartType0"]}, dict(f["Header"].attrs)


def _assert_bitwise(a_dir, b_dir, names):
    for name in names:
        (pa, ha), (pb, hb) = _particles(a_dir / name), _particles(b_dir / name)
        assert ha["Step"] == hb["Step"] and np.array_equal(ha["Time"], hb["Time"]), name
        for k in pa:
            assert np.array_equal(pa[k], pb[k]), (name, k)  # bit for bit, not approximately


@pytest.mark.parametrize("scene,sets", [
    ("sod", ["--set", "n_left=200", "--set", "n_right=25"]),  # frozen buffers
    ("jet2d", ["--set", "particles=1200", "--set", "t_end=0.2"]),  # walls, time series, report
], ids=["sod", "jet2d"])  # jet3d: tests/scene/test_3d.py
@pytest.mark.slow
def test_restart_reproduces_the_uninterrupted_run_bitwise(cli, tmp_path, scene, sets):
    full, cont = tmp_path / "full", tmp_path / "cont"
    common = [*sets, "--set", "snapshots=4", "--no-movie", "--quiet"]
    r = cli("scene", scene, *common, "--out", full)
    assert r.returncode == 0, r.stderr
    cont.mkdir()
    (cont / "snapshot_0002.h5").write_bytes((full / "snapshot_0002.h5").read_bytes())
    r = cli("scene", scene, *common, "--restart", cont / "snapshot_0002.h5")
    assert r.returncode == 0, r.stderr
    _assert_bitwise(full, cont, ["snapshot_0003.h5", "snapshot_0004.h5"])
    sa, sb = io.read_summary(full / "summary.json"), io.read_summary(cont / "summary.json")
    assert sa["steps"] == sb["steps"]
    assert sb["restarted_from"]["index"] == 2
    assert sa["totals_final"] == sb["totals_final"]
    assert sa["diagnostics"] == sb["diagnostics"]  # the time series was carried over too


def test_restart_can_extend_t_end(cli, tmp_path):
    r = cli("scene", "sod", *SOD, "--t-end", "0.1", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    r = cli("scene", "sod", *SOD, "--t-end", "0.15", "--restart", tmp_path / "snapshot_0004.h5")
    assert r.returncode == 0, r.stderr
    s = io.read_summary(tmp_path / "summary.json")
    assert s["status"] == "completed" and abs(s["time"] - 0.15) < 1e-12


def test_impossible_restarts_are_refused_in_one_line(cli, tmp_path):
    r = cli("scene", "sod", *SOD, "--t-end", "0.05", "--out", tmp_path / "a")
    assert r.returncode == 0, r.stderr
    snap = tmp_path / "a" / "snapshot_0002.h5"
    (tmp_path / "junk.h5").write_bytes(b"not hdf5")
    cases = [
        (["scene", "sod", "--restart", tmp_path / "missing" / "snapshot_0001.h5"], "does not exist"),
        (["scene", "sod", "--restart", tmp_path / "junk.h5"], "junk.h5"),
        (["scene", "blast", "--restart", snap], "scene 'sod'"),
        (["scene", "sod", "--set", "n_left=300", "--restart", snap], "n_left cannot change"),
        (["scene", "sod", "--t-end", "0.01", "--restart", snap], "not after the snapshot time"),
    ]
    before = sorted(p.name for p in (tmp_path / "a").iterdir())
    for args, words in cases:
        r = cli(*args)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and words in lines[0], (args, r.stderr)
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == before  # nothing written


@pytest.mark.slow
def test_fault_stops_with_the_particle_and_writes_the_last_good_state(tmp_path, monkeypatch):
    """Corrupt one particle's energy after step 5 (e < 0 has no primitive state): step 6 must stop
    the run naming that particle, and the last verified state (start of step 5) is written."""
    original = Simulation.step
    victim = {}

    def step(self, dt_max=None):
        dt = original(self, dt_max)
        if self.step_count == 5:
            e = self.state.e.to_numpy()
            slot = int(np.argmax(self.state.kind.to_numpy()[: self.state.n_real] == 0))
            victim["pid"] = int(self.state.pid.to_numpy()[slot])
            e[slot] = -1.0
            self.state.e.from_numpy(e)
        return dt

    monkeypatch.setattr(Simulation, "step", step)
    out = tmp_path / "run"
    status = cli.main(["scene", "sod", "--set", "n_left=200", "--set", "n_right=25", "--no-movie",
                       "--quiet", "--out", str(out)])
    assert status == 1  # non-zero: the run failed
    s = io.read_summary(out / "summary.json")
    assert s["status"] == "failed"
    assert f"particle {victim['pid']}:" in s["message"] and "step 5" in s["message"]
    assert "e=-1" in s["message"]  # the particle's state is in the message
    good = s["last_good_snapshot"]
    parts, header = _particles(good)
    assert header["Step"] == 4 and header["Status"] == "last good state before a fault"
    assert np.all(np.isfinite(parts["Pressures"])) and np.all(parts["Pressures"] > 0)
    assert np.all(parts["CanonicalEnergies"] > 0)
    # the last good state can be continued (here: the corruption hook is gone)
    monkeypatch.setattr(Simulation, "step", original)
    assert cli.main(["scene", "sod", "--set", "n_left=200", "--set", "n_right=25", "--no-movie",
                     "--quiet", "--restart", good]) == 0


def test_f32_refuses_an_initial_lorentz_factor_it_cannot_represent(cli, tmp_path):
    r = cli("scene", "ultra_shock", "--precision", "f32", "--set", "n_left=50", "--set", "n_right=50",
                "--out", tmp_path / "x")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "f32" in lines[0] and "f64" in lines[0], r.stderr
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("scene,sets", [
    ("sod", {"n_left": "200", "n_right": "25"}),  # frozen buffers
    ("jet2d", {"particles": "500"}),  # walls: ghosts, reordering by cell
])
def test_restore_last_good_gives_the_verified_state_bitwise(scene, sets, monkeypatch):
    """The fault backup keeps only the fields that cannot be recomputed; after the particles have
    moved and been reordered, restore_last_good gives back every carried field of the verified
    state bit for bit (fluid primitives recovered again, frozen ones carried along)."""
    from taichi_srsph import runner
    from taichi_srsph.state import ParticleState

    plan = runner.prepare(scene, sets, out=None, movie=False)
    sim = runner.build(plan)
    saved = {}
    original = ParticleState.backup

    def backup(self):
        original(self)
        saved["raw"] = self.raw()
        saved["step"] = sim.step_count

    monkeypatch.setattr(ParticleState, "backup", backup)
    for _ in range(4):
        sim.step()
    want, step = saved["raw"], saved["step"]  # the backup of the last step
    sim._bin()  # the next step's start: particles reordered by cell, ghosts rebuilt
    now = sim.state.raw()
    assert any(not np.array_equal(want[k], now[k]) for k in ("x", "pid", "n"))  # moved, reordered
    assert sim.restore_last_good() and sim.step_count == step
    got = sim.state.raw()
    for k in want:
        assert np.array_equal(got[k], want[k]), k
