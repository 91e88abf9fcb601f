"""The interactive viewer, ``python -m taichi_srsph view``: scripted runs in a virtual X server
(Xvfb, started here; those tests skip when it is not installed), refusal without a display or
with bad input, and the key handling of :class:`taichi_srsph.viewer.Viewer` driven by synthetic
events."""
import os
import select
import shutil
import subprocess
import types
from pathlib import Path

import numpy as np
import pytest

from taichi_srsph import viewer

ROOT = Path(__file__).resolve().parents[2]


def run_view(cli, *args, cwd, display=None, timeout=240):
    """The command line without any display of this machine (only ``display`` when given)."""
    return cli(*args, cwd=cwd, timeout=timeout, env={"DISPLAY": display} if display else None,
               unset=("WAYLAND_DISPLAY",) + (() if display else ("DISPLAY",)))


@pytest.fixture(scope="module")
def display():
    """A private Xvfb; it picks a free display number and writes it to -displayfd once it
    accepts connections."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb)")
    r, w = os.pipe()
    proc = subprocess.Popen([xvfb, "-displayfd", str(w), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    # read up to the newline, and keep our end open while Xvfb runs: it may write the number and
    # the newline separately, and a closed pipe would kill it
    got = b""
    while not got.endswith(b"\n") and select.select([r], [], [], 30)[0]:
        chunk = os.read(r, 32)
        if not chunk:
            break
        got += chunk
    if not got.strip().isdigit():
        proc.kill()
        proc.wait()
        os.close(r)
        pytest.fail(f"Xvfb did not report a display within 30 s (got {got!r})")
    yield f":{got.decode().strip()}"
    os.close(r)
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _png(path):
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def test_jet2d_scripted_frames_and_screenshot(cli, display, tmp_path):
    shot = tmp_path / "shots" / "jet.png"
    r = run_view(cli, "view", "jet2d", "--set", "particles=2000", "--frames", 3, "--screenshot", shot,
            cwd=tmp_path, display=display)
    assert r.returncode == 0, r.stderr
    assert f"screenshot: {shot}" in r.stdout
    assert "jet2d: 3 frames" in r.stderr  # three time slices were run
    img = _png(shot)
    w, h = viewer.window_size(960, 540)  # default movie_width x movie_height + status strip
    assert img.shape == (h, w, 3)
    from taichi_srsph.render import bar_width

    view = img[:540, : 960 - bar_width(540)]  # the world view: black vacuum around the gas
    covered = np.any(view != 0, axis=2).mean()
    # the reservoir fills ~40 % of the fitted view (x in [-1, 0] of [-1, 1.28], full height)
    assert 0.25 < covered < 0.7, covered
    assert len(np.unique(view.reshape(-1, 3), axis=0)) > 10  # shaded particles and walls, not a flat fill
    strip = img[540:]
    assert strip.std() > 5  # the status read-out is drawn


def test_sod_scripted_profile_screenshot(cli, display, tmp_path):
    shot = tmp_path / "sod.png"
    r = run_view(cli, "view", "sod", "--set", "n_left=400", "--set", "n_right=50", "--frames", 2, "--screenshot",
            shot, cwd=tmp_path, display=display)
    assert r.returncode == 0, r.stderr
    img = _png(shot)
    w, h = viewer.window_size(960, 540)
    assert img.shape == (h, w, 3)
    plot = img[:540]
    inked = np.any(plot < 250, axis=2).mean()  # white figure with axes, text, dots and lines
    assert 0.01 < inked < 0.5, inked
    sph_blue = np.all(np.abs(plot.astype(int) - (31, 119, 180)) < 40, axis=2).sum()
    assert sph_blue > 200, sph_blue  # matplotlib's C0 dots of the SPH particles


def test_no_display_is_one_line_naming_the_scene_command(cli, tmp_path):
    r = run_view(cli, "view", "sod", cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "display" in lines[0] and "python -m taichi_srsph scene sod" in lines[0]
    assert r.stdout == "" and not any(tmp_path.iterdir())  # nothing written


def test_window_that_cannot_open_is_refused_the_same_way(cli, tmp_path):
    free = next(n for n in range(170, 400) if not Path(f"/tmp/.X11-unix/X{n}").exists()
                and not Path(f"/tmp/.X{n}-lock").exists())
    r = run_view(cli, "view", "sod", cwd=tmp_path, display=f":{free}")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr  # Taichi's own X11 error line is suppressed
    assert "display" in lines[0] and "taichi_srsph scene sod" in lines[0]
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("args,word", [
    (["nosuch"], "nosuch"),
    (["sod", "--set", "foo=1"], "foo"),
    (["sod", "--set", "cfl=2"], "cfl"),
    (["sod", "--screenshot", "x.png"], "--frames"),
])
def test_bad_input_is_refused_before_looking_for_a_display(cli, tmp_path, args, word):
    r = run_view(cli, "view", *args, cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert word in lines[0] and "display" not in lines[0]
    assert not any(tmp_path.iterdir())


# ------------------------------------------------------------------------ keys, in process


class FakeGUI:
    """The part of ti.GUI that Viewer.handle_events uses, fed with scripted events."""

    def __init__(self):
        import taichi as ti

        for name in ("PRESS", "RELEASE", "MOTION", "ESCAPE", "EXIT", "SPACE", "LEFT", "RIGHT", "UP",
                     "DOWN", "SHIFT", "LMB", "WHEEL"):
            setattr(self, name, getattr(ti.GUI, name))
        self.queue = []

    def press(self, *keys):
        self.queue += [types.SimpleNamespace(type=self.PRESS, key=k, pos=(0.5, 0.5), delta=(0, 0)) for k in keys]

    def get_events(self):
        events, self.queue = self.queue, []
        return events

    def is_pressed(self, *keys):
        return False


def test_keys_pause_step_field_zoom_pan_screenshot_quit(ti_f64, tmp_path, monkeypatch):
    from taichi_srsph import runner

    monkeypatch.chdir(tmp_path)
    plan = runner.prepare("sod", {"n_left": 200, "n_right": 25}, out=None, movie=False)
    v = viewer.Viewer(plan, 480, 270)
    gui = FakeGUI()
    v.draw()
    assert v.image.shape == (*viewer.window_size(480, 270)[::-1], 3)
    gui.press(gui.SPACE)
    v.handle_events(gui)
    assert v.paused
    gui.press("s", gui.RIGHT)  # single steps while paused
    assert v.handle_events(gui) and v.sim.step_count == 2 and v.paused
    gui.press("2")  # one panel: n
    v.handle_events(gui)
    assert v.field == "n"
    x0, x1 = v._view1d()
    gui.press("=")  # zoom in about the centre
    v.handle_events(gui)
    assert v.view == pytest.approx((0.5 * (x0 + x1) - 0.4 * (x1 - x0), 0.5 * (x0 + x1) + 0.4 * (x1 - x0)))
    before = v.view
    gui.press(gui.LEFT)
    v.handle_events(gui)
    assert v.view == pytest.approx((before[0] - 0.1 * (before[1] - before[0]), before[1] - 0.1 * (before[1] - before[0])))
    gui.press("2", "0")  # all panels again, home view
    v.handle_events(gui)
    assert v.field is None and v.view is None
    v.draw()
    gui.press("p")
    v.handle_events(gui)
    shots = list(tmp_path.glob("sod_step*.png"))
    assert len(shots) == 1 and _png(shots[0]).shape == v.image.shape
    gui.press("q")
    v.handle_events(gui)
    assert v.quit and v.sim.step_count == 2


def test_3d_viewer_shows_slice_and_projection_and_moves_the_slice(ti_f64):
    """jet3d: the frame is the slice beside the projection; ] and [ move the slice along z (by
    1/20 of the box) and redraw it, the projection panel staying the same."""
    from taichi_srsph import runner

    plan = runner.prepare("jet3d", {"particles": 800}, out=None, movie=False)
    v = viewer.Viewer(plan, 480, 270)
    gui = FakeGUI()
    v.draw()
    half = v.frames2d.panel_width
    first = v.image.copy()
    assert v.frames2d.panels == 2 and v.frames2d.slice_z == 0.0
    gui.press("]", "]")
    assert v.handle_events(gui)
    assert v.frames2d.slice_z == pytest.approx(2 * 0.64 / 20)
    v.draw()
    assert np.any(v.image[:270, :half] != first[:270, :half])  # a different slice
    assert np.array_equal(v.image[40:270, half:2 * half], first[40:270, half:2 * half])  # same projection
    gui.press("[")
    v.handle_events(gui)
    assert v.frames2d.slice_z == pytest.approx(0.64 / 20)
