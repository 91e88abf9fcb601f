"""Interactive viewer: run a scene live in a window, drawn by the movie renderer.

    python -m taichi_srsph view SCENE [--set key=value ...] [--arch ...] [--precision ...]
                                      [--frames N --screenshot PATH]

Contract
--------
* Input is validated exactly as for ``scene`` (:func:`runner.prepare`): an unknown scene or key
  or a bad value gets one line on stderr and exit status 2.
* The window is a ``ti.GUI`` (X11, so it also works under Xvfb; no Vulkan needed) of
  :func:`window_size`: the movie frame (``movie_width`` x ``movie_height``: 2D scenes splatted by
  :class:`render.SimulationFrames` with a colour bar, 1D scenes the :func:`render.profile_frame`
  panels) above a status strip with t, step, particle count, max γ, particle-steps/s and the keys.
* Without a display (no ``DISPLAY`` on Linux, or the window cannot be created) one line on
  stderr says so and names ``python -m taichi_srsph scene NAME``; exit status 2, nothing written.
* Each frame advances the simulation by t_end / (frames − 1) of simulated time (the movie
  cadence; ``--set frames=...`` changes it).  At t_end the simulation stops and the window keeps
  showing the last frame until it is closed.
* Scripted use: ``--frames N`` runs N frames and exits 0 (1 if the run hit an unphysical
  state); ``--screenshot PATH`` then saves the last frame (the whole window) as PNG to PATH.

Keys: 1–5 colour field (lorentz, n, p, vx, vy; in 1D one panel, the same key again all
panels), space pause/resume, s or → single step (→ pans while running; Shift+arrows always pan),
+/− or the mouse wheel zoom, arrows or dragging pan, 0 home view, r refit the colour range to
the current frame, [ and ] move a 3D scene's slice plane along z (the frame shows the slice
beside the projection), p screenshot into the current directory, q or Esc quit.

This module imports Taichi only inside functions: the CLI builds its parser from here for every
command.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time as _time
from collections import deque
from pathlib import Path

FIELDS = ("lorentz", "n", "p", "vx", "vy")  # keys 1..5
FIELDS_1D = ("lorentz", "n", "p", "vx", "vt")  # 1D: vt is |v_t|
#: colour settings of the fields the scene's movie spec does not cover
FIELD_SPECS = {
    "lorentz": {"field": "lorentz", "vmin": 1.0, "cmap": "plasma"},
    "n": {"field": "n", "cmap": "viridis"},
    "p": {"field": "p", "cmap": "inferno"},
    "vx": {"field": "vx", "vmin": -1.0, "vmax": 1.0, "cmap": "RdBu_r"},
    "vy": {"field": "vy", "vmin": -1.0, "vmax": 1.0, "cmap": "RdBu_r"},
}
ZOOM = 1.25  # one key press or one wheel notch
PAN = 0.1  # fraction of the view per arrow key
STEP_BUDGET = 0.1  # seconds of stepping between looks at the keyboard
REDRAW_AFTER = 1.0  # seconds: redraw even if the frame's time slice is not done yet
FPS = 30
MAX_RADIUS_PX = 256  # footprint cap of a particle in pixels (the movie's is 64)


def add_arguments(sp: argparse.ArgumentParser) -> None:
    sp.add_argument("name", metavar="SCENE")
    sp.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scene or numerics parameter (repeatable)")
    sp.add_argument("--arch", choices=("cpu", "cuda", "vulkan", "auto"), default=None)
    sp.add_argument("--precision", choices=("f32", "f64"), default=None)
    sp.add_argument("--frames", type=_count, default=None, metavar="N",
                    help="run N frames, then exit (scripted use)")
    sp.add_argument("--screenshot", default=None, metavar="PATH",
                    help="with --frames: save the last frame as PNG to PATH")


def _count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"expects an integer >= 0, got {text!r}")
    return n


def status_height(height: int) -> int:
    """Height in pixels of the status strip below a ``height``-pixel frame (two text lines)."""
    return 2 * (_font_size(height) + 6) + 4


def window_size(width: int, height: int) -> tuple:
    """``(width, height)`` of the window showing a ``width`` x ``height`` movie frame."""
    return int(width), int(height) + status_height(height)


def _font_size(height: int) -> int:
    return max(10, int(height) // 40)


# ------------------------------------------------------------------------------- entry point


def main(args) -> int:
    from . import backend, runner
    from .config import ConfigError, parse_set_args

    overrides = parse_set_args(args.sets)
    for flag, key in ((args.arch, "arch"), (args.precision, "precision")):
        if flag is not None:
            overrides[key] = flag
    plan = runner.prepare(args.name, overrides, out=None, movie=False, quiet=True)
    if args.screenshot is not None and args.frames is None:
        raise ConfigError("--screenshot needs --frames N (the frame to save is the N-th); "
                          "in the window, key p saves a screenshot")
    try:
        backend.select(plan.numerics.arch, plan.numerics.precision)
    except backend.BackendUnavailable as err:
        raise ConfigError(str(err)) from None
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        return _no_display(args.name, "DISPLAY is not set")
    scene, params = plan.scene, plan.params
    info = backend.init(plan.numerics.arch, plan.numerics.precision)
    width, height = params["movie_width"], params["movie_height"]
    gui = _open_window(f"taichi_srsph view {scene.name}", window_size(width, height))
    if gui is None:
        return _no_display(args.name, f"cannot open a window on DISPLAY={os.environ.get('DISPLAY', '')!r}")
    try:
        _show(gui, _message_frame(width, height, f"building {scene.name} ({info.arch}, {info.precision}) ..."))
        viewer = Viewer(plan, width, height)
        return viewer.run(gui, frames=args.frames,
                          screenshot=Path(args.screenshot) if args.screenshot is not None else None)
    except KeyboardInterrupt:
        return 130
    finally:
        _COOKED.pop(id(gui), None)
        gui.close()


def _no_display(name: str, reason: str) -> int:
    print(f"error: no display ({reason}); the viewer needs a window. Without one, run "
          f"python -m taichi_srsph scene {name}", file=sys.stderr)
    return 2


def _open_window(title: str, res):
    """A ``ti.GUI`` window, or None when none can be opened (Taichi's own log line suppressed)."""
    import taichi as ti

    sys.stderr.flush()
    saved = os.dup(2)
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
        try:
            gui = ti.GUI(title, res=tuple(res), background_color=0x000000)
        except Exception:  # Taichi raises RuntimeError when X11 refuses the window
            return None
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    gui.fps_limit = FPS
    return gui


_COOKED: dict = {}  # id(gui) -> (the image last shown, its ti.GUI canvas buffer)


def _show(gui, image) -> None:
    """Put an ``(H, W, 3)`` image (row 0 on top) into the window and present it.

    ``ti.GUI.show`` clears the canvas, so every call hands the image over again; the conversion
    to the canvas' float RGBA buffer (~40 ms at 960x580) is done once per distinct image."""
    import numpy as np

    last = _COOKED.get(id(gui))
    if last is None or last[0] is not image:
        # ti.GUI indexes [x, y] with y up
        last = _COOKED[id(gui)] = (image, gui.cook_image(np.ascontiguousarray(image[::-1].transpose(1, 0, 2))))
    gui.img = last[1]  # what GUI.set_image does after cooking
    gui.core.set_img(gui.img.ctypes.data)
    gui.show()


def _message_frame(width: int, height: int, text: str):
    import numpy as np
    from PIL import Image, ImageDraw

    from .render import _font

    w, h = window_size(width, height)
    pil = Image.fromarray(np.zeros((h, w, 3), np.uint8))
    size = _font_size(height) + 4
    ImageDraw.Draw(pil).text((size, size), text, font=_font(size), fill=(255, 255, 255))
    return np.asarray(pil)


def save_png(path: Path, image) -> Path:
    """Write ``image`` as PNG to ``path`` (atomically: a complete file or none)."""
    from PIL import Image

    from .io import atomic_path

    with atomic_path(path, ".png") as tmp:
        Image.fromarray(image).save(tmp, format="PNG")
    return Path(path)


# ------------------------------------------------------------------------------- the viewer


class Viewer:
    """A live simulation with its view state (field, zoom, pause) and the frame it shows."""

    def __init__(self, plan, width: int, height: int):
        from . import render, runner

        self.plan, self.scene, self.params = plan, plan.scene, plan.params
        self.width, self.height = int(width), int(height)
        self.sim = runner.build(plan)  # refuses what `scene` refuses
        self.box = self.sim.box
        self.t_end = float(self.scene.t_end(self.params))
        self.slice = self.t_end / (self.params["frames"] - 1)
        self.n_fluid = self.sim.n_fluid
        self.dim = self.sim.dim
        self.paused = self.quit = False
        self.failed = None  # message of a PhysicsError
        self.fresh = True  # primitives match the positions (Simulation.__init__ computed them)
        self.image = None  # the window content last drawn
        self.image_step = 0
        self.perf = deque(maxlen=40)  # (steps, seconds) of recent stepping chunks
        self.drag = None  # (cursor position, view) at the start of a drag
        self.max_lorentz = 1.0
        if self.dim >= 2:
            self.frames2d = render.SimulationFrames(self.sim, self.box, self.width, self.height,
                                                    slice_z=self.params.get("slice_z", 0.0))
            self.spec = render.frame_spec(self.scene.movie, self.params["movie_field"])
            self.field = self.spec["field"]
            self.renderers = {}
            self.home = render.fit_extent(self.box[:2], self.frames2d.panel_width, self.height)
            self.view = self.home
        else:
            self.field = None  # all panels
            self.view = None  # None: all particles (autoscaled, like the movie)

    # ---- simulation ------------------------------------------------------------------------
    @property
    def finished(self) -> bool:
        return self.sim.time >= self.t_end * (1 - 1e-12)

    def _target(self) -> float:
        """End of the current frame's time slice."""
        k = math.floor(self.sim.time / self.slice * (1 + 1e-12) + 1e-9) + 1
        return min(self.t_end, k * self.slice)

    def advance(self, target: float, budget: float | None = None, max_steps: int | None = None) -> bool:
        """Step towards simulated time ``target`` (landing on it exactly) for at most ``budget``
        wall seconds / ``max_steps`` steps; True once ``target`` is reached."""
        from .outputs import StepClock
        from .simulation import PhysicsError

        sim = self.sim
        clock = StepClock(sim.step_count)
        first = sim.step_count == 0
        try:
            sim.run(target, [clock], max_steps=None if max_steps is None else sim.step_count + max_steps,
                    max_wall=budget)
        except PhysicsError as err:
            self.failed = str(err)
            print(f"error: {err}", file=sys.stderr)
        taken = sim.step_count - clock.steps0
        if taken:
            self.fresh = False
        # the sim's first step compiles the kernels: not a speed to report
        steps, secs = (taken - 1, clock.wall - clock.first_wall) if first else (taken, clock.wall)
        if steps > 0:
            self.perf.append((steps, secs))
        return sim.time >= target - 1e-12 * self.t_end

    def particle_steps_per_second(self) -> float | None:
        steps = sum(s for s, _ in self.perf)
        secs = sum(w for _, w in self.perf)
        return self.n_fluid * steps / secs if secs > 0 else None

    # ---- drawing ---------------------------------------------------------------------------
    def _refresh(self):
        """Primitives at the current positions (as the movie frames have them)."""
        from .simulation import PhysicsError

        if not self.fresh and self.failed is None:
            try:
                self.sim.finish_primitives()
            except PhysicsError as err:
                self.failed = str(err)
            self.fresh = True
        st = self.sim.state
        lor = st.lorentz.to_numpy()[: st.n_real]
        finite = lor[lor == lor]
        self.max_lorentz = float(finite.max()) if finite.size else float("nan")

    def renderer(self, field: str):
        """The 2D renderer of ``field`` (created on first use, colours kept afterwards)."""
        if field not in self.renderers:
            spec = self.spec if field == self.spec["field"] else FIELD_SPECS[field]
            # zoomed in, a particle covers many pixels: a wider footprint cap than the movie's
            self.renderers[field] = self.frames2d.renderer(spec, max_radius_px=MAX_RADIUS_PX)
        return self.renderers[field]

    def draw(self):
        """Render the current state into ``self.image`` (frame above the status strip)."""
        import numpy as np

        self._refresh()
        t = self.sim.time
        if self.dim >= 2:
            rnd = self.renderer(self.field)
            rnd.extent = self.view
            frame = self.frames2d.frame(rnd, self.field, t)
        else:
            frame = self._frame1d(t)
        self.image = np.concatenate([frame, self._status_strip()], axis=0)
        self.image_step = self.sim.step_count
        return self.image

    def _frame1d(self, t):
        import numpy as np

        from . import render

        x, fields = render.profile_fields(self.sim)
        if self.field is not None and self.field in fields:
            fields = {self.field: fields[self.field]}
        lo, hi = self._view1d(x)
        if self.view is not None:
            sel = (x >= lo) & (x <= hi)
            x, fields = x[sel], {k: v[sel] for k, v in fields.items()}
        ex = None
        if self.scene.exact is not None and t > 0 and hi > lo:
            xs = np.linspace(lo, hi, 2000)
            e = self.scene.exact(self.params, xs, t)
            ex = {"x": xs, **{k: e[k] for k in fields if k in e}}
        return render.profile_frame(x, fields, ex, t, (self.width, self.height), title=self.scene.name)

    def _view1d(self, x=None):
        if self.view is not None:
            return self.view
        if x is None:
            from . import render

            x, _ = render.profile_fields(self.sim)
        return (float(x.min()), float(x.max())) if len(x) else tuple(self.box[0])

    def state_text(self) -> str:
        if self.failed is not None:
            return "FAILED: " + self.failed
        if self.finished:
            return "finished (t_end)"
        return "paused" if self.paused else "running"

    def _status_strip(self):
        import numpy as np
        from PIL import Image, ImageDraw

        from .render import _font

        fs = _font_size(self.height)
        pil = Image.fromarray(np.full((status_height(self.height), self.width, 3), 24, np.uint8))
        draw = ImageDraw.Draw(pil)
        pss = self.particle_steps_per_second()
        field = self.field or "all panels"
        line1 = (f"t = {self.sim.time:.5g} / {self.t_end:.4g}   step {self.sim.step_count}   "
                 f"{self.n_fluid} particles   max γ = {self.max_lorentz:.5g}   "
                 f"{'–' if pss is None else f'{pss:.3g}'} particle-steps/s   {field}   [{self.state_text()}]")
        names = FIELDS if self.dim >= 2 else self.fields1d()
        line2 = (f"1-{len(names)} {'·'.join(names)}   space pause   s/→ step   +/− wheel zoom   arrows drag pan   "
                 f"0 home   r refit colours   {'[ ] slice z   ' if self.dim == 3 else ''}p screenshot   q quit")
        draw.text((6, 3), line1, font=_font(fs), fill=(235, 235, 235))
        draw.text((6, fs + 9), line2, font=_font(fs), fill=(150, 150, 150))
        return np.asarray(pil)

    # ---- view ------------------------------------------------------------------------------
    def zoom(self, factor: float, about=None) -> None:
        """Zoom in by ``factor`` (< 1 zooms out) about the world point ``about`` (default: centre)."""
        if self.dim >= 2:
            x0, x1, y0, y1 = self.view
            cx, cy = about if about is not None else (0.5 * (x0 + x1), 0.5 * (y0 + y1))
            self.view = (cx + (x0 - cx) / factor, cx + (x1 - cx) / factor,
                         cy + (y0 - cy) / factor, cy + (y1 - cy) / factor)
        else:
            x0, x1 = self._view1d()
            c = 0.5 * (x0 + x1) if about is None else about[0]
            self.view = (c + (x0 - c) / factor, c + (x1 - c) / factor)

    def pan(self, fx: float, fy: float) -> None:
        """Move the view by (fx, fy) times its width and height."""
        if self.dim >= 2:
            x0, x1, y0, y1 = self.view
            dx, dy = fx * (x1 - x0), fy * (y1 - y0)
            self.view = (x0 + dx, x1 + dx, y0 + dy, y1 + dy)
        else:
            x0, x1 = self._view1d()
            dx = fx * (x1 - x0)
            self.view = (x0 + dx, x1 + dx)

    def home_view(self) -> None:
        self.view = self.home if self.dim >= 2 else None

    def _world(self, pos):
        """World point under the cursor (``pos`` in [0, 1]², y up), or None outside the view."""
        if self.dim < 2:
            return None
        win_w, win_h = window_size(self.width, self.height)
        col, row = pos[0] * win_w, (1.0 - pos[1]) * win_h
        vw = self.frames2d.panel_width
        if not (0 <= col < vw * self.frames2d.panels and 0 <= row < self.height):
            return None
        col = col % vw  # the 3D frame's two panels show the same (x, y) view
        x0, x1, y0, y1 = self.view
        return x0 + col / vw * (x1 - x0), y1 - row / self.height * (y1 - y0)

    def _drag_to(self, pos) -> None:
        start, view = self.drag
        win_w, win_h = window_size(self.width, self.height)
        if self.dim >= 2:
            fx = (pos[0] - start[0]) * win_w / self.frames2d.panel_width
            fy = (pos[1] - start[1]) * win_h / self.height
        else:  # roughly one panel's width per panel column
            npanels = 1 if self.field is not None else len(self.fields1d())
            fx, fy = (pos[0] - start[0]) * min(3, npanels), 0.0
        self.view = view
        self.pan(-fx, -fy)

    def fields1d(self):
        """The 1D panel names in key order (keys 1..4, 5 with a tangential velocity)."""
        return FIELDS_1D if self.sim.vdim > 1 else FIELDS_1D[:4]

    def select(self, index: int) -> None:
        if self.dim >= 2:
            self.field = FIELDS[index]
        else:
            names = self.fields1d()
            if index < len(names):
                self.field = None if self.field == names[index] else names[index]

    def move_slice(self, steps: int) -> None:
        """Move the 3D slice plane by ``steps`` × 1/20 of the box's z extent, within the box."""
        z0, z1 = self.sim.box[2]
        fr = self.frames2d
        fr.slice_z = float(min(max(fr.slice_z + steps * (z1 - z0) / 20.0, z0), z1))

    def refit(self) -> None:
        """Colour range of the current 2D field from the current frame's data."""
        if self.dim >= 2:
            rnd = self.renderer(self.field)
            rnd.vmin = rnd.vmax = None

    def screenshot(self) -> Path:
        """Save the window content as PNG in the current directory; returns the path."""
        base = f"{self.scene.name}_step{self.image_step:06d}"  # the step the image shows
        path, k = Path.cwd() / f"{base}.png", 1
        while path.exists():
            path, k = Path.cwd() / f"{base}_{k}.png", k + 1
        self._save(path)
        return path

    def _save(self, path: Path) -> bool:
        try:
            save_png(path, self.image)
        except OSError as err:
            print(f"error: cannot write the screenshot {path}: {err.strerror or err}", file=sys.stderr)
            return False
        print(f"screenshot: {path}", flush=True)
        return True

    # ---- events and the loop ---------------------------------------------------------------
    def handle_events(self, gui) -> bool:
        """Apply pending key and mouse events; True when the frame must be redrawn."""
        dirty = False
        for e in gui.get_events():
            key = e.key
            if key == gui.WHEEL:  # a MOTION event with delta (0, ±120) per notch
                if e.delta[1] != 0:
                    self.zoom(ZOOM ** (e.delta[1] / 120.0), about=self._world(e.pos))
                    dirty = True
            elif e.type == gui.PRESS:
                shift = gui.is_pressed(gui.SHIFT)
                if key in (gui.ESCAPE, gui.EXIT, "q"):
                    self.quit = True
                elif key == gui.SPACE:
                    self.paused = not self.paused
                    dirty = True
                elif key == "s" or (key == gui.RIGHT and self.paused and not shift):
                    self.paused = True
                    if not self.finished and self.failed is None:
                        self.advance(self.t_end, max_steps=1)
                    dirty = True
                elif key in ("1", "2", "3", "4", "5"):
                    self.select(int(key) - 1)
                    dirty = True
                elif key == "0":
                    self.home_view()
                    dirty = True
                elif key in ("=", "+", "plus", "KP_Add"):
                    self.zoom(ZOOM)
                    dirty = True
                elif key in ("-", "_", "minus", "KP_Subtract"):
                    self.zoom(1.0 / ZOOM)
                    dirty = True
                elif key in (gui.LEFT, gui.RIGHT, gui.UP, gui.DOWN):
                    fx = {gui.LEFT: -PAN, gui.RIGHT: PAN}.get(key, 0.0)
                    fy = {gui.DOWN: -PAN, gui.UP: PAN}.get(key, 0.0)
                    self.pan(fx, fy)
                    dirty = True
                elif key == "r":
                    self.refit()
                    dirty = True
                elif key in ("[", "]", "bracketleft", "bracketright") and self.dim == 3:
                    self.move_slice(-1 if key in ("[", "bracketleft") else 1)
                    dirty = True
                elif key == "p":
                    if self.image is not None:
                        self.screenshot()
                elif key == gui.LMB:
                    self.drag = (e.pos, self.view if self.view is not None else self._view1d())
            elif e.type == gui.RELEASE and key == gui.LMB:
                self.drag = None
            elif e.type == gui.MOTION and self.drag is not None:
                self._drag_to(e.pos)
                dirty = True
        return dirty

    def run(self, gui, frames: int | None = None, screenshot: Path | None = None) -> int:
        """The event loop: interactive, or ``frames`` frames then return (scripted)."""
        self.draw()
        _show(gui, self.image)
        done, last_draw = 0, _time.perf_counter()
        while gui.running and not self.quit:
            dirty = self.handle_events(gui)
            if self.quit:
                break
            if frames is not None:
                if done >= frames or self.finished or self.failed is not None:
                    break
                self.advance(self._target())
                done += 1
                dirty = True
            elif not (self.paused or self.finished or self.failed is not None):
                if self.advance(self._target(), budget=STEP_BUDGET):
                    dirty = True
                    if self.finished:
                        print(f"{self.scene.name}: t_end = {self.t_end:g} reached after {self.sim.step_count} "
                              "steps; close the window or press q to quit", file=sys.stderr)
                elif _time.perf_counter() - last_draw > REDRAW_AFTER:
                    dirty = True
            if dirty:
                self.draw()
                last_draw = _time.perf_counter()
            _show(gui, self.image)
        if screenshot is not None and not self._save(screenshot):
            return 1
        if frames is not None:
            pss = self.particle_steps_per_second()
            print(f"{self.scene.name}: {done} frames, t = {self.sim.time:.6g}, {self.sim.step_count} steps, "
                  f"{self.n_fluid} particles, max γ = {self.max_lorentz:.5g}, "
                  f"{'-' if pss is None else f'{pss:.3g}'} particle-steps/s", file=sys.stderr)
        return 1 if self.failed is not None else 0
