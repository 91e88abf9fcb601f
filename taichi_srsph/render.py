"""Off-screen rendering: particle splatting on the device, frame decoration, MP4 and 1D profiles.

Contract
--------
* :class:`Renderer` splats particles with one Taichi kernel (no per-particle Python) and returns
  an ``(H, W, 3)`` ``uint8`` NumPy image in display orientation: row 0 is the top edge
  (``y = ymax``), column 0 the left edge (``x = xmin``); pixel ``(row, col)`` has its centre at
  ``x = xmin + (col + 0.5) dx``, ``y = ymax - (row + 0.5) dy``.  So y points up on screen.
* Each particle ``j`` adds the weight ``w_j = exp(-|r - r_j|^2 / sigma_j^2)``,
  ``sigma_j = max(h_j, one pixel)`` per axis, cut off at ``support * sigma_j`` (and at
  ``max_radius_px``).  With ``V_j ~ h_j^d`` this is ``V_j W(r; h_j)`` up to a constant, so the
  pixel colour coordinate ``sum w_j t_j / sum w_j`` is the Shepard-normalised SPH interpolant of
  the particles' colour coordinates ``t_j`` (``val`` mapped linearly or by log to [0, 1] with
  ``vmin``/``vmax``, clamped to [0, 1]).  Opacity is ``1 - exp(-OPACITY sum w_j)``: ~1 inside
  the fluid, exactly 0 beyond every particle's support, so vacuum keeps the background colour.
  Particles with a non-finite value, position or h are not drawn; for ``log``, values <= 0
  take the lowest colour.  Sums are fixed point (unit 1/FIXED_ONE) and wrap beyond ~1.3e5 unit
  weights in one pixel (some 4e4 particles inside one pixel).
* ``pos`` may have more than 2 components (only x and y are used); any float dtype works for
  ``pos``/``val``/``radius`` (the splat runs in f32).  The kernels are compiled once per
  distinct set of fields passed.
* ``vmin``/``vmax`` left ``None`` are taken from the first rendered frame (min/max of ``val``;
  for ``log`` the smallest positive value; a one-value frame is widened by 10 %) and then kept
  fixed, so colours mean the same thing in every frame of a movie.  The chosen values are the
  attributes ``vmin``/``vmax``.  Give both when the range is known (e.g. n in [0.5, 2.5]).
* :func:`compose_frame` appends a colour-bar strip to the right (pre-rendered once per
  setting with matplotlib and cached) and draws the time label and wall polylines with PIL, so
  the output is ``(H, W + bar_width(H), 3)``.
* :class:`MovieWriter` streams frames to H.264 MP4 through imageio/imageio-ffmpeg, holds no
  frames in memory, pads odd sizes to even (edge pixels repeated) and writes to a hidden
  temporary name that is renamed onto ``path`` by ``close()`` (also run by ``__exit__`` on any
  exception or KeyboardInterrupt).  No frame written: no file.
* :func:`profile_frame` / :func:`save_profiles` draw 1D profiles (numerical as dots, exact as
  lines) with matplotlib's Agg canvas (no pyplot state).
* :class:`SimulationFrames` makes the decorated 2D frames of a running simulation (movie and
  interactive viewer share it); :func:`profile_fields` gives a 1D run's arrays for
  :func:`profile_frame`.
"""
import functools
import os
import sys
from pathlib import Path
from typing import Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import taichi as ti

from . import backend
from .scan import Scan

PathLike = Union[str, os.PathLike]

LUT_SIZE = 256
FIXED_ONE = 16384.0  # fixed-point unit of the splat sums (overflow beyond 2^17 unit weights)
OPACITY = 2.0  # alpha = 1 - exp(-OPACITY sum_j w_j)


def colormap_lut(cmap: str, n: int = LUT_SIZE) -> np.ndarray:
    """``(n, 3)`` float32 RGB samples of matplotlib colormap ``cmap`` on [0, 1]."""
    import matplotlib

    try:
        cm = matplotlib.colormaps[cmap]
    except KeyError:
        raise ValueError(f"unknown colormap {cmap!r} (any matplotlib colormap name)") from None
    return np.asarray(cm(np.linspace(0.0, 1.0, n))[:, :3], dtype=np.float32)


def _auto_range(lo: float, hi: float, log: bool) -> Tuple[float, float]:
    """Widen a degenerate (lo == hi) or empty range so that it can be mapped."""
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi < lo:
        return (1e-3, 1.0) if log else (0.0, 1.0)
    if hi > lo:
        return lo, hi
    if log:
        return lo / 1.25, hi * 1.25
    d = 0.1 * abs(lo) if lo != 0 else 1.0
    return lo - d, hi + d


@ti.func
def _finite(x):
    """Finite test on the bits (robust under fast_math, which may fold ``x == x``)."""
    return (ti.bit_cast(x, ti.u32) & ti.u32(0x7F800000)) != ti.u32(0x7F800000)


@ti.data_oriented
class Renderer:
    """Splat particles into a ``width`` x ``height`` image of the world rectangle ``extent``.

    ``extent = (xmin, xmax, ymin, ymax)`` may be reassigned between frames (pan/zoom).
    ``background`` is the RGB colour (0..1) of vacuum.  ``support`` is the footprint radius in
    units of sigma; ``max_radius_px`` caps it (huge-h particles are truncated).  ``packed``
    forces (True) or forbids (False) the single 64-bit accumulator; None picks it on cpu/cuda.
    ``flat`` forces (True) or forbids (False) the splat with one thread per (particle, pixel);
    None picks it on Vulkan.
    Fields are created here, so construct the renderer after :func:`backend.init` (it calls
    :func:`backend.ensure_init`).
    """

    def __init__(self, width: int, height: int, extent=(0.0, 1.0, 0.0, 1.0), cmap="viridis",
                 vmin=None, vmax=None, log=False, label="", background=(0.0, 0.0, 0.0),
                 support: float = 2.0, max_radius_px: int = 64, packed: Optional[bool] = None,
                 flat: Optional[bool] = None):
        backend.ensure_init()
        if sys.byteorder != "little":
            raise RuntimeError("Renderer packs RGB into little-endian u32 words")
        self.width, self.height = int(width), int(height)
        if self.width < 1 or self.height < 1:
            raise ValueError(f"image size must be positive, got {width}x{height}")
        self.extent = extent
        self.cmap, self.log, self.label = cmap, bool(log), label
        self.vmin, self.vmax = vmin, vmax
        if self.log and vmin is not None and vmin <= 0:
            raise ValueError(f"log scale needs vmin > 0, got {vmin}")
        if vmin is not None and vmax is not None and not vmax > vmin:
            raise ValueError(f"vmax must exceed vmin, got vmin={vmin}, vmax={vmax}")
        self.background = tuple(float(c) for c in background)
        self.support, self.max_radius_px = float(support), float(max_radius_px)
        shape = (self.height, self.width)  # image orientation: [row, col], row 0 on top
        # Sums sum_j w_j and sum_j w_j t_j in fixed point (FIXED_ONE = 1.0): integer atomics are
        # single instructions, float atomics compare-and-swap loops on CPUs.  On cpu/cuda both
        # sums share one i64 word (one atomic per pixel); elsewhere (Vulkan may lack 64-bit
        # atomics) they are two i32 fields.
        info = backend.current()
        self._packed = info.arch in ("cpu", "cuda") if packed is None else bool(packed)
        # one thread per (particle, pixel) on Vulkan (see _splat_flat), per particle elsewhere
        self._flat = info.spirv if flat is None else bool(flat)
        self.npix = self.pix0 = None
        if self._packed:
            self.acc = ti.field(ti.i64, shape=shape)  # (sum w) << 32 | sum w t
        else:
            self.wsum = ti.field(ti.i32, shape=shape)
            self.tsum = ti.field(ti.i32, shape=shape)
        self.rgb = ti.field(ti.u32, shape=shape)  # packed 0x00BBGGRR
        self.lut = ti.Vector.field(3, ti.f32, shape=LUT_SIZE)
        self.lut.from_numpy(colormap_lut(cmap))
        self._mm = ti.field(ti.f32, shape=2)

    @property
    def extent(self) -> Tuple[float, float, float, float]:
        return self._extent

    @extent.setter
    def extent(self, value) -> None:
        xmin, xmax, ymin, ymax = (float(v) for v in value)
        if not (xmax > xmin and ymax > ymin):
            raise ValueError(f"extent needs xmax > xmin and ymax > ymin, got {value!r}")
        self._extent = (xmin, xmax, ymin, ymax)

    # ------------------------------------------------------------------ kernels

    @ti.func
    def _clear(self, r, c):
        if ti.static(self._packed):
            self.acc[r, c] = 0
        else:
            self.wsum[r, c] = 0
            self.tsum[r, c] = 0

    @ti.func
    def _deposit(self, r, c, w, wt):
        """Add weight ``w`` and weighted colour coordinate ``wt`` (both in FIXED_ONE units)."""
        if ti.static(self._packed):
            word = (ti.cast(w + 0.5, ti.i64) << 32) + ti.cast(wt + 0.5, ti.i64)
            ti.atomic_add(self.acc[r, c], word)
        else:
            ti.atomic_add(self.wsum[r, c], ti.cast(w + 0.5, ti.i32))
            ti.atomic_add(self.tsum[r, c], ti.cast(wt + 0.5, ti.i32))

    @ti.func
    def _load(self, r, c):
        w = ti.f32(0.0)  # f32 whatever the run's precision (no 64-bit exp on Vulkan)
        wt = ti.f32(0.0)
        if ti.static(self._packed):
            word = self.acc[r, c]
            w = ti.cast(word >> 32, ti.f32)
            wt = ti.cast(word & ti.i64(0xFFFFFFFF), ti.f32)
        else:
            w = ti.cast(self.wsum[r, c], ti.f32)
            wt = ti.cast(self.tsum[r, c], ti.f32)
        return w, wt

    @ti.kernel
    def _minmax(self, val: ti.template(), count: ti.i32):
        self._mm[0] = 3.0e38
        self._mm[1] = -3.0e38
        for i in range(count):
            v = ti.cast(val[i], ti.f32)
            ok = _finite(v)
            if ti.static(self.log):
                ok = ok and v > 0.0
            if ok:
                ti.atomic_min(self._mm[0], v)
                ti.atomic_max(self._mm[1], v)

    @ti.func
    def _particle(self, pos, val, radius, weight: ti.template(), weighted: ti.template(), i, x0, y1, inv_dx,
                  inv_dy, t0, inv_span):
        """Footprint of particle i: (drawn, colour coordinate t, centre column and row in
        fractional pixels, 1/σ per axis in pixels, first and last row, first and last column of
        the bounding box of its circular support, peak amplitude in FIXED_ONE units: FIXED_ONE,
        times ``weight[i]`` when ``weighted``)."""
        f32 = ti.f32
        s2 = ti.static(self.support ** 2)
        max_rad = ti.static(self.max_radius_px)
        p = pos[i]
        x = ti.cast(p[0], f32)
        y = ti.cast(p[1], f32)
        h = ti.cast(radius[i], f32)
        v = ti.cast(val[i], f32)
        ok = _finite(x) and _finite(y) and _finite(h) and _finite(v)
        # colour coordinate of the particle, clamped so outliers saturate
        if ti.static(self.log):
            v = ti.log(ti.max(v, f32(1e-30)))
        t = ti.math.clamp((v - t0) * inv_span, f32(0.0), f32(1.0))
        # fractional pixel coordinates (pixel centres at integers), 1/sigma in pixels
        pc = (x - x0) * inv_dx - f32(0.5)
        pr = (y1 - y) * inv_dy - f32(0.5)
        ic = f32(1.0) / ti.max(h * inv_dx, f32(1.0))
        ir = f32(1.0) / ti.max(h * inv_dy, f32(1.0))
        half_r = ti.min(ti.sqrt(s2) / ir, max_rad)
        half_c = ti.min(ti.sqrt(s2) / ic, max_rad)
        r0 = ti.max(ti.ceil(pr - half_r), f32(0.0))
        r1 = ti.min(ti.floor(pr + half_r), f32(self.height - 1.0))
        c0 = ti.max(ti.ceil(pc - half_c), f32(0.0))
        c1 = ti.min(ti.floor(pc + half_c), f32(self.width - 1.0))
        ok = ok and r0 <= r1 and c0 <= c1
        amp = f32(FIXED_ONE)
        if ti.static(weighted):
            wf = ti.cast(weight[i], f32)
            ok = ok and _finite(wf) and wf > 0.0
            amp = amp * wf
        return ok, t, pc, pr, ic, ir, r0, r1, c0, c1, amp

    @ti.kernel
    def _splat(self, pos: ti.template(), val: ti.template(), radius: ti.template(), weight: ti.template(),
               weighted: ti.template(), count: ti.i32, x0: ti.f32, y1: ti.f32, inv_dx: ti.f32, inv_dy: ti.f32,
               t0: ti.f32, inv_span: ti.f32):
        """Scatter: one thread per particle, its rows and columns in loops."""
        for r, c in ti.ndrange(self.height, self.width):
            self._clear(r, c)
        f32 = ti.f32
        s2 = ti.static(self.support ** 2)
        max_rad = ti.static(self.max_radius_px)
        for i in range(count):
            ok, t, pc, pr, ic, ir, r0, r1, _, _, amp = self._particle(pos, val, radius, weight, weighted, i, x0,
                                                                       y1, inv_dx, inv_dy, t0, inv_span)
            if ok:
                b = ti.exp(-f32(2.0) * ic * ic)
                for row in range(ti.cast(r0, ti.i32), ti.cast(r1, ti.i32) + 1):
                    qr = (row - pr) * ir
                    rem = s2 - qr * qr
                    if rem > 0.0:
                        # columns inside the circular support on this row
                        half_c = ti.min(ti.sqrt(rem) / ic, max_rad)
                        c0 = ti.max(ti.ceil(pc - half_c), f32(0.0))
                        c1 = ti.min(ti.floor(pc + half_c), f32(self.width - 1.0))
                        if c0 <= c1:
                            col0 = ti.cast(c0, ti.i32)
                            qc = (col0 - pc) * ic
                            # Gaussian along the row by recurrence: g_{k+1} = g_k a_k,
                            # a_{k+1} = a_k b (two multiplications per pixel, no exp)
                            g = amp * ti.exp(-(qc * qc + qr * qr))
                            a = ti.exp(-ic * (f32(2.0) * qc + ic))
                            for col in range(col0, ti.cast(c1, ti.i32) + 1):
                                self._deposit(row, col, g, g * t)
                                g *= a
                                a *= b

    @ti.kernel
    def _count_pixels(self, pos: ti.template(), val: ti.template(), radius: ti.template(), weight: ti.template(),
                      weighted: ti.template(), count: ti.i32, x0: ti.f32, y1: ti.f32, inv_dx: ti.f32,
                      inv_dy: ti.f32, t0: ti.f32, inv_span: ti.f32):
        for i in range(count):
            ok, t, pc, pr, ic, ir, r0, r1, c0, c1, _ = self._particle(pos, val, radius, weight, weighted, i, x0,
                                                                      y1, inv_dx, inv_dy, t0, inv_span)
            n = 0
            if ok:
                n = (ti.cast(r1 - r0, ti.i32) + 1) * (ti.cast(c1 - c0, ti.i32) + 1)
            self.npix[i] = n

    @ti.kernel
    def _splat_flat(self, pos: ti.template(), val: ti.template(), radius: ti.template(), weight: ti.template(),
                    weighted: ti.template(), count: ti.i32, total: ti.i32, x0: ti.f32, y1: ti.f32,
                    inv_dx: ti.f32, inv_dy: ti.f32, t0: ti.f32, inv_span: ti.f32):
        """The same sums, one thread per (particle, pixel of its bounding box): particle i owns
        the entries ``pix0[i] … pix0[i+1]−1`` (a scan of the box sizes), found by bisection.
        Each thread deposits once, with no loop around its atomic add (Mesa's lavapipe drops
        atomic adds made in a loop inside a parallel task)."""
        for r, c in ti.ndrange(self.height, self.width):
            self._clear(r, c)
        s2 = ti.static(self.support ** 2)
        for q in range(total):
            lo, hi = 0, count  # the particle: the last i with pix0[i] <= q
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if self.pix0[mid] <= q:
                    lo = mid
                else:
                    hi = mid
            ok, t, pc, pr, ic, ir, r0, r1, c0, c1, amp = self._particle(pos, val, radius, weight, weighted, lo,
                                                                        x0, y1, inv_dx, inv_dy, t0, inv_span)
            ncol = ti.cast(c1 - c0, ti.i32) + 1
            k = q - self.pix0[lo]
            row = ti.cast(r0, ti.i32) + k // ncol
            col = ti.cast(c0, ti.i32) + k % ncol
            qr = (row - pr) * ir
            qc = (col - pc) * ic
            d2 = qr * qr + qc * qc
            if d2 < s2:
                g = amp * ti.exp(-d2)
                self._deposit(row, col, g, g * t)

    @ti.kernel
    def _shade(self):
        bg = ti.Vector(self.background, dt=ti.f32)
        for r, c in ti.ndrange(self.height, self.width):
            w, ts = self._load(r, c)
            colour = bg
            if w > 0.0:
                k = ti.math.clamp(ti.cast(ts / w * (LUT_SIZE - 1) + 0.5, ti.i32),
                                  0, LUT_SIZE - 1)
                # coverage: 1 - e^{-2 pi} ~ 1 inside a fluid with h = spacing, 0 in vacuum
                alpha = 1.0 - ti.exp(-ti.f32(OPACITY / FIXED_ONE) * w)  # in f32 (no 64-bit exp on Vulkan)
                colour = alpha * self.lut[k] + (1.0 - alpha) * bg
            rgb = ti.math.clamp(colour * 255.0 + 0.5, 0.0, 255.0)
            self.rgb[r, c] = (ti.cast(rgb[0], ti.u32) | (ti.cast(rgb[1], ti.u32) << 8)
                              | (ti.cast(rgb[2], ti.u32) << 16))

    # ------------------------------------------------------------------ Python API

    def _frame_range(self, val, count: int) -> Tuple[float, float]:
        """``(vmin, vmax)`` for this frame; fixes missing limits from the first frame with data."""
        if self.vmin is None or self.vmax is None:
            self._minmax(val, count)
            lo, hi = (float(v) for v in self._mm.to_numpy())
            if lo > hi:  # nothing finite to draw: keep waiting for a frame with data
                lo_, hi_ = _auto_range(np.nan, np.nan, self.log)
                return (self.vmin if self.vmin is not None else lo_,
                        self.vmax if self.vmax is not None else hi_)
            lo, hi = _auto_range(lo, hi, self.log)
            self.vmin = lo if self.vmin is None else self.vmin
            self.vmax = hi if self.vmax is None else self.vmax
            if self.vmax <= self.vmin:
                self.vmin, self.vmax = _auto_range(self.vmin, self.vmin, self.log)
        return self.vmin, self.vmax

    def splat(self, pos, val, radius, count: int, weight=None) -> None:
        """Accumulate particles ``0..count-1`` into the device buffers (no host transfer).
        ``weight`` (a scalar field, optional) scales each particle's footprint: a slice through
        3D gas weights each particle by its Gaussian's value at the slice plane."""
        count = int(count)
        weighted = weight is not None
        weight = weight if weighted else val
        for name, f in (("pos", pos), ("val", val), ("radius", radius), ("weight", weight)):
            if count > f.shape[0]:
                raise ValueError(f"count={count} exceeds the {name} field size {f.shape[0]}")
        if getattr(pos, "n", 1) < 2:
            raise ValueError("pos must be a vector field with at least 2 components")
        lo, hi = self._frame_range(val, count)
        if self.log:
            lo, hi = np.log(lo), np.log(hi)
        xmin, xmax, ymin, ymax = self.extent
        args = (xmin, ymax, self.width / (xmax - xmin), self.height / (ymax - ymin), lo, 1.0 / (hi - lo))
        if not self._flat:
            self._splat(pos, val, radius, weight, weighted, count, *args)
            return
        if self.npix is None or self.npix.shape[0] < count:
            self.npix = ti.field(ti.i32, shape=max(count, 1))
            self.pix0 = ti.field(ti.i32, shape=max(count, 1) + 1)
            self.pix_scan = Scan(max(count, 1))
        self._count_pixels(pos, val, radius, weight, weighted, count, *args)
        total = self.pix_scan.exclusive(self.npix, self.pix0, count, total=True)
        self._splat_flat(pos, val, radius, weight, weighted, count, total, *args)

    def shade(self) -> np.ndarray:
        """Colour the accumulated buffers; returns the ``(H, W, 3)`` uint8 image."""
        self._shade()
        rgba = self.rgb.to_numpy().view(np.uint8).reshape(self.height, self.width, 4)
        return np.ascontiguousarray(rgba[..., :3])

    def render(self, pos, val, radius, count: int, weight=None) -> np.ndarray:
        """Splat and shade one frame: ``pos`` vector field (its first two components are drawn),
        ``val``/``radius`` (and ``weight``, see :meth:`splat`) scalar fields."""
        self.splat(pos, val, radius, count, weight)
        return self.shade()

    def compose(self, image: np.ndarray, *, time: float, walls=None) -> np.ndarray:
        """:func:`compose_frame` with this renderer's colour settings and extent."""
        return compose_frame(image, time=time, label=self.label, vmin=self.vmin, vmax=self.vmax,
                             cmap=self.cmap, log=self.log, walls=walls, extent=self.extent,
                             background=self.background)


# ---------------------------------------------------------------------- frame decoration


def bar_width(height: int) -> int:
    """Width in pixels of the colour-bar strip that :func:`compose_frame` appends."""
    return max(96, int(height) // 5)


def _text_colour(background) -> Tuple[float, float, float]:
    lum = 0.299 * background[0] + 0.587 * background[1] + 0.114 * background[2]
    return (0.0, 0.0, 0.0) if lum > 0.5 else (1.0, 1.0, 1.0)


@functools.lru_cache(maxsize=16)
def _colorbar_strip(height: int, vmin: float, vmax: float, cmap: str, log: bool, label: str,
                    background: tuple) -> np.ndarray:
    """Pre-rendered ``(height, bar_width(height), 3)`` colour bar (cached per setting)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colorbar import ColorbarBase
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.figure import Figure

    width, dpi = bar_width(height), 100
    fg = _text_colour(background)
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi, facecolor=background)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0.08, 0.06, 0.16, 0.88])
    norm = LogNorm(vmin, vmax) if log else Normalize(vmin, vmax)
    fontsize = max(7.0, height / 70.0)
    cb = ColorbarBase(ax, cmap=cmap, norm=norm, orientation="vertical")
    cb.outline.set_edgecolor(fg)
    if log and vmax / vmin < 100:  # a narrow log range gets plain, readable ticks
        from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

        ticks = np.unique(np.round(np.geomspace(vmin, vmax, 6), 2))
        ax.yaxis.set_major_locator(FixedLocator(ticks))
        ax.yaxis.set_minor_locator(NullLocator())
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.tick_params(colors=fg, labelsize=fontsize)
    if label:
        cb.set_label(label, color=fg, fontsize=fontsize)
    fig.canvas.draw()
    strip = _canvas_rgb(fig, height, width)
    strip.flags.writeable = False  # shared by every frame through the cache
    return strip


def _canvas_rgb(fig, height: int, width: int) -> np.ndarray:
    """The Agg canvas as ``(height, width, 3)`` uint8, cropped/padded to exactly that size."""
    buf = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    out = np.empty((height, width, 3), np.uint8)
    out[...] = buf[-1:, -1:][0, 0]  # pad with the corner colour if the canvas rounded down
    h, w = min(height, buf.shape[0]), min(width, buf.shape[1])
    out[:h, :w] = buf[:h, :w]
    return out


@functools.lru_cache(maxsize=8)
def _font(size: int):
    import matplotlib
    from PIL import ImageFont

    path = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
    try:
        return ImageFont.truetype(str(path), size)
    except OSError:
        return ImageFont.load_default()


def compose_frame(image: np.ndarray, *, time: float, label: str, vmin: float, vmax: float,
                  cmap: str, log: bool, walls: Optional[Sequence[np.ndarray]] = None, extent,
                  background=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Decorate a rendered image: wall polylines, ``t = 0.123`` label, colour bar on the right.

    ``walls`` are ``(K, 2)`` arrays of world coordinates in ``extent``.  Returns a new
    ``(H, W + bar_width(H), 3)`` uint8 array; ``image`` is not modified.
    """
    from PIL import Image, ImageDraw

    image = np.asarray(image, dtype=np.uint8)
    height, width = image.shape[:2]
    bg = tuple(float(c) for c in background)
    fg = tuple(int(255 * c) for c in _text_colour(bg))
    if walls:
        image = _draw_walls(image, walls, extent)
    pil = Image.fromarray(image)
    draw = ImageDraw.Draw(pil)
    size = max(10, height // 30)
    draw.text((size // 2, size // 3), f"t = {time:.3f}", font=_font(size), fill=fg,
              stroke_width=max(1, size // 10), stroke_fill=tuple(255 - c for c in fg))
    bar = _colorbar_strip(height, float(vmin), float(vmax), cmap, bool(log), str(label), bg)
    return np.concatenate([np.asarray(pil), bar], axis=1)


# ---------------------------------------------------------------------- frames of a simulation

#: colour-bar labels of the fields a 2D frame can show
FIELD_LABELS = {"lorentz": "Lorentz factor γ", "n": "rest-frame density n", "N": "lab density N",
                "p": "pressure P", "vx": "v_x", "vy": "v_y"}


def frame_spec(scene_movie: Mapping, movie_field: str = "auto") -> dict:
    """Colour settings of a 2D frame: the scene's ``movie`` dict (``field``, ``log``, ``cmap``,
    ``vmin``, ``vmax``), or for ``movie_field`` other than ``auto`` (``n``, ``logn``, ...) that
    field with automatic range."""
    if movie_field == "auto":
        return dict(scene_movie)
    return {"field": movie_field.replace("log", "") or movie_field, "log": movie_field.startswith("log")}


def fit_extent(box, width: int, height: int) -> Tuple[float, float, float, float]:
    """World rectangle of a ``width`` x ``height`` image showing ``box = ((x0, x1), (y0, y1))``
    whole, centred, at the world aspect ratio (square pixels)."""
    (x0, x1), (y0, y1) = box
    s = max((x1 - x0) / width, (y1 - y0) / height)
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    return (cx - 0.5 * s * width, cx + 0.5 * s * width, cy - 0.5 * s * height, cy + 0.5 * s * height)


@ti.kernel
def _slice_weights(x: ti.template(), h: ti.template(), out: ti.template(), z0: ti.f32, count: ti.i32):
    """out[i] = exp(−((z_i − z0)/h_i)²): particle i's Gaussian at the plane z = z0, relative to
    its peak."""
    for i in range(count):
        d = (ti.cast(x[i][2], ti.f32) - z0) / ti.cast(h[i], ti.f32)
        out[i] = ti.exp(-d * d)


def _draw_walls(image: np.ndarray, walls, extent) -> np.ndarray:
    """``image`` with the wall polylines (world coordinates in ``extent``) drawn in white."""
    from PIL import Image, ImageDraw

    pil = Image.fromarray(np.asarray(image, dtype=np.uint8))
    draw = ImageDraw.Draw(pil)
    height, width = image.shape[:2]
    xmin, xmax, ymin, ymax = (float(v) for v in extent)
    sx, sy = width / (xmax - xmin), height / (ymax - ymin)
    lw = max(1, height // 360)
    for wall in walls:
        w = np.asarray(wall, dtype=np.float64).reshape(-1, 2)
        pts = np.column_stack(((w[:, 0] - xmin) * sx - 0.5, (ymax - w[:, 1]) * sy - 0.5))
        draw.line([tuple(p) for p in pts], fill=(255, 255, 255), width=lw)
    return np.asarray(pil)


def _caption(image: np.ndarray, text: str, background) -> np.ndarray:
    """``image`` with ``text`` at the top centre."""
    from PIL import Image, ImageDraw

    pil = Image.fromarray(np.asarray(image, dtype=np.uint8))
    draw = ImageDraw.Draw(pil)
    height, width = image.shape[:2]
    size = max(10, height // 30)
    fg = tuple(int(255 * c) for c in _text_colour(tuple(float(c) for c in background)))
    font = _font(size)
    tw = draw.textlength(text, font=font)
    draw.text((0.5 * (width - tw), size // 3), text, font=font, fill=fg, stroke_width=max(1, size // 10),
              stroke_fill=tuple(255 - c for c in fg))
    return np.asarray(pil)


class SimulationFrames:
    """Decorated frames of a running 2D or 3D :class:`~taichi_srsph.simulation.Simulation`.

    ``width`` x ``height`` is the whole frame, colour bar included; :meth:`renderer` makes a
    :class:`Renderer` for the world view beside the bar (``box`` fitted at the world aspect
    ratio), :meth:`frame` splats the real particles' ``field`` (``vx``/``vy`` are copied out of
    the velocity on the device) and decorates the result with the walls and the time.  Used by
    the movies and by the interactive viewer; create it after :func:`backend.init`.

    In 3D a frame is two panels of the (x, y) plane side by side: the slice z = ``slice_z``
    (each particle's footprint weighted by its Gaussian's value at the plane, so the colour is
    the kernel-weighted mean of the field there) and the projection along z (every particle at
    full weight: the line-of-sight integral of a 3D Gaussian is the 2D Gaussian of the same h,
    so the colour is the footprint-weighted mean along the line of sight).  The walls drawn are
    their cross-section at z = 0.
    """

    def __init__(self, sim, box, width: int, height: int, slice_z: float = 0.0):
        self.sim, self.box = sim, tuple(box)[:2]
        self.width, self.height = int(width), int(height)
        self.view_width = self.width - bar_width(self.height)  # the world view, bar excluded
        self.panels = 2 if sim.dim == 3 else 1
        self.panel_width = self.view_width // self.panels
        self.slice_z = float(slice_z)
        self._scratch = self._weights = None

    def renderer(self, spec: Mapping, **kw) -> Renderer:
        """A renderer of ``spec`` (:func:`frame_spec`) for one panel; ``kw`` go to :class:`Renderer`."""
        field = spec["field"]
        return Renderer(self.panel_width, self.height, extent=fit_extent(self.box, self.panel_width, self.height),
                        cmap=spec.get("cmap", "inferno"), vmin=spec.get("vmin"), vmax=spec.get("vmax"),
                        log=spec.get("log", False), label=FIELD_LABELS.get(field, field), **kw)

    def values(self, field: str):
        """The particle field holding ``field`` (a device-side copy for a velocity component)."""
        st = self.sim.state
        if field not in ("vx", "vy"):
            return getattr(st, field)
        if self._scratch is None:
            self._scratch = ti.field(st.real, shape=st.capacity)
        st.copy_component(st.vel, self._scratch, 0 if field == "vx" else 1, st.n_real)
        return self._scratch

    def walls(self):
        return [pl for b in self.sim.boundaries if hasattr(b, "polylines") for pl in b.polylines()]

    def frame(self, renderer: Renderer, field: str, time: float) -> np.ndarray:
        """Splat and decorate one ``(height, width, 3)`` frame (primitives as they are now)."""
        st = self.sim.state
        if self.panels == 1:
            img = renderer.render(st.x, self.values(field), st.h, st.n_real)
            return renderer.compose(img, time=time, walls=self.walls())
        if self._weights is None:
            self._weights = ti.field(st.real, shape=st.capacity)
        _slice_weights(st.x, st.h, self._weights, self.slice_z, st.n_real)
        vals = self.values(field)
        bg, walls, ext = renderer.background, self.walls(), renderer.extent
        cut = renderer.render(st.x, vals, st.h, st.n_real, weight=self._weights)
        cut = _caption(_draw_walls(cut, walls, ext), f"slice z = {self.slice_z:.3g}", bg)
        proj = renderer.render(st.x, vals, st.h, st.n_real)
        proj = _caption(_draw_walls(proj, walls, ext), "projection along z", bg)
        img = np.concatenate([cut, proj], axis=1)
        if img.shape[1] < self.view_width:  # an odd width: one background column
            pad = np.zeros((self.height, self.view_width - img.shape[1], 3), np.uint8)
            pad[:] = [int(255 * c) for c in bg]
            img = np.concatenate([img, pad], axis=1)
        return renderer.compose(img, time=time, walls=None)


def profile_fields(sim) -> Tuple[np.ndarray, dict]:
    """Host arrays of a 1D run's fluid particles for :func:`profile_frame`: ``x`` and
    ``{"n", "p", "vx", "lorentz"}`` (plus ``vt = |v_t|`` with a tangential velocity)."""
    from .state import FLUID

    a = sim.state.to_numpy(["x", "vel", "n", "p", "lorentz", "kind"])
    f = a["kind"] == FLUID
    fields = {"n": a["n"][f], "p": a["p"][f], "vx": a["vel"][f, 0], "lorentz": a["lorentz"][f]}
    if sim.vdim > 1:
        fields["vt"] = np.abs(a["vel"][f, 1])
    return a["x"][f, 0], fields


# ---------------------------------------------------------------------- MP4


class MovieWriter:
    """Stream RGB frames to an H.264 MP4 at ``path``; use as a context manager.

    Frames must all have the same ``(H, W, 3)`` shape (uint8; RGBA loses its alpha).
    ``frames_written`` counts frames sent to the encoder.
    """

    def __init__(self, path: PathLike, fps: float = 30, quality: float = 7.0):
        self.path = Path(path)
        self.fps, self.quality = fps, quality
        self.frames_written = 0
        self._tmp = self.path.parent / f".{self.path.stem}.{os.getpid()}.partial.mp4"
        self._writer = None
        self._shape: Optional[Tuple[int, int]] = None

    def __enter__(self) -> "MovieWriter":
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False

    def write(self, frame: np.ndarray) -> None:
        """Encode one frame (padded to even width/height for yuv420p)."""
        frame = np.asarray(frame)
        if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] not in (3, 4):
            raise ValueError(f"frames must be (H, W, 3) uint8, got {frame.shape} {frame.dtype}")
        frame = frame[..., :3]
        if self._shape is None:
            self._shape = frame.shape[:2]
        elif frame.shape[:2] != self._shape:
            raise ValueError(f"frame size {frame.shape[:2]} differs from the first {self._shape}")
        ph, pw = frame.shape[0] % 2, frame.shape[1] % 2
        if ph or pw:
            frame = np.pad(frame, ((0, ph), (0, pw), (0, 0)), mode="edge")
        if self._writer is None:
            import imageio.v2 as imageio

            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._writer = imageio.get_writer(
                self._tmp, format="FFMPEG", mode="I", fps=self.fps, codec="libx264",
                quality=self.quality, pixelformat="yuv420p", macro_block_size=1,
                ffmpeg_log_level="error", output_params=["-movflags", "+faststart"])
        self._writer.append_data(np.ascontiguousarray(frame))
        self.frames_written += 1

    append = write  # imageio's name for the same thing

    def close(self) -> None:
        """Finish the file and rename it onto ``path`` (idempotent)."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        try:
            writer.close()
        except BaseException:
            self._tmp.unlink(missing_ok=True)
            raise
        os.replace(self._tmp, self.path)


# ---------------------------------------------------------------------- 1D profiles

_LABELS = {"n": r"$n$", "N": r"$N$", "p": r"$P$", "P": r"$P$", "v_x": r"$v_x$",
           "vx": r"$v_x$", "v_t": r"$v_t$", "vt": r"$v_t$", "v_y": r"$v_y$", "lorentz": r"$\gamma$",
           "gamma": r"$\gamma$", "u": r"$u$", "e": r"$e$", "h": r"$h$"}


class _ProfilePlot:
    """Profile panels whose artists are created once; each frame only replaces the data.

    The layout is solved (constrained) on the first draw and then frozen, which makes a
    movie frame several times cheaper than building a figure each time.
    """

    def __init__(self, names: Sequence[str], exact_names: Sequence[str], figsize, dpi):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
        FigureCanvasAgg(self.fig)
        ncols = min(3, max(1, len(names)))
        nrows = max(1, -(-len(names) // ncols))
        axes = self.fig.subplots(nrows, ncols, squeeze=False).ravel()
        self.axes, self.dots, self.lines = {}, {}, {}
        for ax, name in zip(axes, names):
            self.axes[name] = ax
            self.dots[name], = ax.plot([], [], ".", ms=2.5, color="C0", label="SPH")
            if name in exact_names:  # exact on top of the dots, thin
                self.lines[name], = ax.plot([], [], "-", lw=1.0, color="k", zorder=3,
                                            label="exact")
            ax.set_ylabel(_LABELS.get(name, name))
            ax.set_xlabel(r"$x$")
            ax.grid(alpha=0.3)
        for ax in axes[len(names):]:
            ax.set_visible(False)
        if self.lines and names:
            axes[0].legend(fontsize="small", loc="best")
        self.title = self.fig.suptitle("")
        self._frozen = False

    def update(self, x, fields, exact, time: float, title: str) -> None:
        x = np.asarray(x, dtype=np.float64).reshape(-1)
        xe = None if not exact else np.asarray(exact.get("x", x), dtype=np.float64).reshape(-1)
        for name, ax in self.axes.items():
            self.dots[name].set_data(x, np.asarray(fields[name], dtype=np.float64).reshape(-1))
            if name in self.lines:
                self.lines[name].set_data(xe, np.asarray(exact[name], np.float64).reshape(-1))
            ax.relim()
            ax.autoscale_view()
        self.title.set_text(_title(title, time))

    def draw(self) -> None:
        self.fig.canvas.draw()
        if not self._frozen:  # keep the solved layout for the following frames
            self.fig.set_layout_engine("none")
            self._frozen = True


def _title(title: str, time: float) -> str:
    """``title  t = 0.123``; a title that already states the time is kept as given."""
    if "t =" in title:
        return title
    return f"{title}  t = {time:.3f}" if title else f"t = {time:.3f}"


_PLOTS: dict = {}


def profile_frame(x, fields: Mapping[str, np.ndarray], exact: Optional[Mapping[str, np.ndarray]],
                  time: float, size: Tuple[int, int] = (960, 540), title: str = "") -> np.ndarray:
    """Multi-panel profile plot (one panel per ``fields`` key) as an ``(H, W, 3)`` uint8 array.

    ``size = (width, height)`` in pixels.  ``exact`` maps the same names to exact-solution
    arrays, drawn as lines against ``exact["x"]`` when given, else against ``x``; names missing
    from ``exact`` get no line.  The title reads ``"{title}  t = {time:.3f}"`` unless ``title``
    already contains ``"t ="``.  The figure is cached per (size, panel names) so that
    consecutive movie frames reuse it (~90 ms a frame at 960x540 instead of ~280 ms).
    """
    width, height = (int(v) for v in size)
    names = tuple(fields)
    exact_names = tuple(k for k in names if exact and k in exact)
    key = (width, height, names, exact_names)
    plot = _PLOTS.get(key)
    if plot is None:
        if len(_PLOTS) >= 4:
            _PLOTS.pop(next(iter(_PLOTS)))
        plot = _PLOTS[key] = _ProfilePlot(names, exact_names, (width / 100, height / 100), 100)
    plot.update(x, fields, exact, time, title)
    plot.draw()
    return _canvas_rgb(plot.fig, height, width)


def save_profiles(path: PathLike, x, fields: Mapping[str, np.ndarray],
                  exact: Optional[Mapping[str, np.ndarray]], time: float, title: str = "") -> Path:
    """Write ``profiles.png`` (numerical dots against exact lines) atomically; returns the path."""
    from .io import atomic_path

    names = tuple(fields)
    plot = _ProfilePlot(names, [k for k in names if exact and k in exact], (12.0, 6.75), 120)
    plot.update(x, fields, exact, time, title)
    with atomic_path(path, ".png") as tmp:
        plot.fig.savefig(tmp, format="png")
    return Path(path)
