"""Renderer (device splatting), frame composition, MP4 writer and 1D profile plots."""
import imageio.v2 as imageio
import numpy as np
import pytest
import taichi as ti

from taichi_srsph import render

# 100 x 80 pixels over [0, 1] x [0, 0.8]: square pixels of 0.01
W, H, EXTENT = 100, 80, (0.0, 1.0, 0.0, 0.8)
DX = 0.01


def _fields(pos, val, h, dtype=ti.f64):
    """Taichi fields holding the particles (created inside the test, after ti.init)."""
    pos, val, h = (np.asarray(a, dtype=np.float64) for a in (pos, val, h))
    n = len(val)
    p = ti.Vector.field(2, dtype, shape=n)
    v = ti.field(dtype, shape=n)
    r = ti.field(dtype, shape=n)
    p.from_numpy(pos.reshape(n, 2))
    v.from_numpy(val)
    r.from_numpy(h)
    return p, v, r, n


def _centre(row, col):
    """World coordinates of the centre of pixel (row, col): y up, row 0 on top."""
    return EXTENT[0] + (col + 0.5) * DX, EXTENT[3] - (row + 0.5) * DX


def _lut_rgb(index, alpha, background=(0.0, 0.0, 0.0), cmap="viridis"):
    c = alpha * render.colormap_lut(cmap)[index] + (1 - alpha) * np.asarray(background)
    return _to8(c).astype(int)


def _to8(c):
    """The renderer's 0..1 -> 0..255 rounding (half up)."""
    return np.floor(np.asarray(c, np.float32) * 255 + 0.5).astype(np.uint8)


def test_particles_light_the_right_pixels(ti_f64):
    """Point-like particles (h << pixel: clamped to one pixel) colour their own pixel only."""
    bg = (0.2, 0.3, 0.4)
    spots = [(10, 20, 0.0), (70, 20, 0.5), (40, 80, 1.0)]  # (row, col, value)
    pos = [_centre(r, c) for r, c, _ in spots] + [(0.5, 0.4)]
    val = [v for *_, v in spots] + [np.nan]  # a NaN particle is skipped, not drawn
    p, v, h, n = _fields(pos, val, [1e-4] * 4)
    rnd = render.Renderer(W, H, extent=EXTENT, vmin=0.0, vmax=1.0, background=bg)
    img = rnd.render(p, v, h, n)
    assert img.shape == (H, W, 3) and img.dtype == np.uint8
    # centre pixel: weight 1, alpha = 1 - exp(-OPACITY); colour = LUT entry blended on bg
    alpha = 1 - np.exp(-render.OPACITY)
    for (row, col, value) in spots:
        want = _lut_rgb(int(value * 255 + 0.5), alpha, bg)
        assert np.abs(img[row, col].astype(int) - want).max() <= 1, (row, col)
    # the low-y particle (row 70) is near the bottom: y points up
    assert img[70, 20].tolist() != img[H - 1 - 70, 20].tolist()
    # vacuum: everything farther than the 2-pixel support is exactly the background
    rows, cols = np.mgrid[0:H, 0:W]
    support, core = np.zeros((H, W), bool), np.zeros((H, W), bool)
    for (row, col, _) in spots:
        d2 = (rows - row) ** 2 + (cols - col) ** 2
        support |= d2 <= 4  # the rim (distance 2 = support) is in or out by rounding
        core |= d2 <= 1  # weight >= e^{-1}: clearly coloured
    bg8 = _to8(bg)
    assert (img[~support] == bg8).all()
    assert not (img[core] == bg8).all(axis=-1).any()


@pytest.mark.parametrize("packed", [True, False], ids=["i64-packed", "two-i32"])
def test_fluid_is_opaque_and_smooth(ti_f64, packed):
    """A uniform lattice (h = spacing, as eta = 1) gives the LUT colour inside, bg outside.

    Both accumulator layouts run on CPU (two-i32 is what Vulkan uses)."""
    sp = 0.02  # two pixels
    xs = np.arange(0.2, 0.6, sp) + sp / 2
    ys = np.arange(0.2, 0.6, sp) + sp / 2
    X, Y = np.meshgrid(xs, ys)
    n = X.size
    p, v, h, n = _fields(np.column_stack([X.ravel(), Y.ravel()]), np.full(n, 0.25),
                         np.full(n, sp))
    rnd = render.Renderer(W, H, extent=EXTENT, vmin=0.0, vmax=1.0, packed=packed)
    img = rnd.render(p, v, h, n)
    want = _lut_rgb(64, 1.0)  # 0.25 * 255 + 0.5 -> entry 64; alpha = 1 - e^{-2 pi} ~ 1
    inner = img[H - 1 - 50:H - 1 - 30, 30:50].reshape(-1, 3).astype(int)  # y, x in [0.3, 0.5]
    assert np.abs(inner - want).max() <= 1
    assert (img[:, :10] == 0).all() and (img[:10] == 0).all()  # far from the fluid: vacuum


def test_log_scale_and_auto_range(ti_f32):
    """Log mapping puts 1 halfway between 1e-2 and 1e2; auto range fixed by the first frame."""
    pos = [_centre(40, 20), _centre(40, 50), _centre(40, 80), _centre(10, 10)]
    val = [1e-2, 1.0, 1e2, -5.0]  # a non-positive value is ignored by the log auto range
    p, v, h, n = _fields(pos, val, [1e-4] * 4, dtype=ti.f32)
    rnd = render.Renderer(W, H, extent=EXTENT, log=True)
    img = rnd.render(p, v, h, n)
    assert rnd.vmin == pytest.approx(1e-2, rel=1e-5) and rnd.vmax == pytest.approx(1e2, rel=1e-5)
    alpha = 1 - np.exp(-render.OPACITY)
    for col, index in ((20, 0), (50, 128), (80, 255)):
        assert np.abs(img[40, col].astype(int) - _lut_rgb(index, alpha)).max() <= 1
    assert np.abs(img[10, 10].astype(int) - _lut_rgb(0, alpha)).max() <= 1  # <= 0: lowest colour
    # linear scale would put 1.0 near the bottom of [1e-2, 1e2]
    lin = render.Renderer(W, H, extent=EXTENT, vmin=1e-2, vmax=1e2).render(p, v, h, n)
    assert np.abs(lin[40, 50].astype(int) - _lut_rgb(3, alpha)).max() <= 1  # 0.0099 * 255
    # the range stays fixed on later frames
    v.from_numpy(np.array([1e3, 1e4, 1e5, 1.0], np.float32))
    rnd.render(p, v, h, n)
    assert rnd.vmin == pytest.approx(1e-2, rel=1e-5) and rnd.vmax == pytest.approx(1e2, rel=1e-5)
    with pytest.raises(ValueError, match="vmin > 0"):
        render.Renderer(W, H, log=True, vmin=0.0)


def test_compose_frame_adds_bar_label_and_walls(ti_f64):
    img = np.zeros((H, W, 3), np.uint8)
    wall = np.array([[0.0, 0.4], [1.0, 0.4]])  # horizontal wall at mid height
    out = render.compose_frame(img, time=0.123, label="n", vmin=0.5, vmax=2.0, cmap="viridis",
                               log=False, walls=[wall], extent=EXTENT)
    assert out.shape == (H, W + render.bar_width(H), 3) and out.dtype == np.uint8
    assert not img.any()  # input untouched
    assert (out[H // 2 - 1:H // 2 + 1, 10:90] == 255).all(axis=-1).any(axis=0).all()  # wall
    assert out[:12, :60].any()  # time label, top left
    assert out[:, W:].std() > 10  # a colour bar with ticks
    logbar = render.compose_frame(img, time=0.0, label="n", vmin=1e-2, vmax=1e2,
                                  cmap="magma", log=True, extent=EXTENT)
    assert logbar.shape == out.shape


def _read_movie(path):
    with imageio.get_reader(path) as reader:  # (list(reader) would trust its infinite len())
        return [frame for frame in reader]


def test_movie_writer(tmp_path, ti_f64):
    path = tmp_path / "movie.mp4"
    with render.MovieWriter(path, fps=10) as mw:
        for i in range(10):
            frame = np.zeros((240, 320, 3), np.uint8)
            frame[:, : 32 * (i + 1)] = (200, 100, 50)
            (mw.write if i % 2 else mw.append)(frame)  # append: imageio's name, same method
        assert not path.exists()  # written under a temporary name until closed
    assert mw.frames_written == 10 and path.stat().st_size > 0
    assert [p.name for p in tmp_path.iterdir()] == ["movie.mp4"]
    frames = _read_movie(path)
    assert len(frames) == 10 and frames[0].shape == (240, 320, 3)
    assert abs(int(frames[-1][120, 300, 0]) - 200) < 20  # last frame: filled to the right


def test_movie_writer_odd_size_and_interrupt(tmp_path):
    path = tmp_path / "odd.mp4"
    with pytest.raises(KeyboardInterrupt):
        with render.MovieWriter(path, fps=5) as mw:
            for _ in range(3):
                mw.write(np.full((121, 161, 3), 128, np.uint8))
            raise KeyboardInterrupt
    frames = _read_movie(path)  # closed by __exit__: still a playable file
    assert len(frames) == 3 and frames[0].shape == (122, 162, 3)  # padded to even
    with pytest.raises(ValueError, match="differs"):
        with render.MovieWriter(tmp_path / "bad.mp4") as mw:
            mw.write(np.zeros((64, 64, 3), np.uint8))
            mw.write(np.zeros((32, 64, 3), np.uint8))


def test_profile_frame_and_png(tmp_path):
    x = np.linspace(0, 1, 200)
    fields = {"n": 1 + x, "P": x**2, "v_x": 0.5 * x, "v_t": 0 * x, "lorentz": 1 + 0.1 * x}
    xe = np.linspace(0, 1, 1000)
    exact = {"x": xe, "n": 1 + xe, "P": xe**2}
    for size in ((480, 270), (333, 201)):
        img = render.profile_frame(x, fields, exact, 0.1, size)
        assert img.shape == (size[1], size[0], 3) and img.dtype == np.uint8 and img.std() > 5
    again = render.profile_frame(x, fields, None, 0.2, (480, 270))  # cached figure, new data
    assert again.shape == (270, 480, 3)
    png = render.save_profiles(tmp_path / "profiles.png", x, fields, exact, 0.4, "sod")
    assert imageio.imread(png).shape[:2] == (810, 1440)


def test_flat_splat_equals_the_scatter(ti_f64):
    """The splat Vulkan uses (one thread per particle and pixel, tests/device/test_gpu.py) deposits the
    same sums as the per-particle scatter: the same pixels, the same fixed-point weights up to
    the last unit (the scatter's Gaussian recurrence against a direct exp)."""
    rng = np.random.default_rng(2)
    n = 3000
    p, v, h, n = _fields(rng.uniform(0.0, 1.0, (n, 2)), rng.uniform(0.0, 1.0, n),
                         10 ** rng.uniform(-3.0, -1.3, n))
    sums = []
    for flat in (False, True):
        rnd = render.Renderer(W, H, extent=EXTENT, vmin=0.0, vmax=1.0, packed=False, flat=flat)
        img = rnd.render(p, v, h, n)
        sums.append((rnd.wsum.to_numpy().astype(np.int64), rnd.tsum.to_numpy().astype(np.int64), img))
    (w0, t0, i0), (w1, t1, i1) = sums
    assert w0.sum() > 0 and np.array_equal(w0 > 0, w1 > 0)
    # each particle's weight is rounded to a whole unit (of 1/16384) either way, and the two
    # compute it differently in f32: a few units per pixel (measured ≤ 2 of up to 1.5×10⁵)
    assert np.abs(w0 - w1).max() <= 8 and np.abs(t0 - t1).max() <= 8
    assert np.abs(i0.astype(int) - i1.astype(int)).max() <= 1


@pytest.mark.parametrize("flat", [False, True], ids=["scatter", "flat"])
def test_slice_weights_scale_each_footprint(ti_f64, flat):
    """A 3D slice: two particles at the same (x, y) with different values, one on the plane
    z = 0 and one 3h off it; the slice weight exp(−(z/h)²) leaves the pixel the colour of the
    first alone (the second has e^−9 ≈ 1e-4 of its weight); the projection (no weight) mixes
    both."""
    pos = np.array([[0.5, 0.4, 0.0], [0.5, 0.4, 0.06]])
    n = 2
    p = ti.Vector.field(3, ti.f64, shape=n)
    v, h, w = (ti.field(ti.f64, shape=n) for _ in range(3))
    p.from_numpy(pos)
    v.from_numpy(np.array([0.0, 1.0]))
    h.from_numpy(np.full(n, 0.02))
    render._slice_weights(p, h, w, 0.0, n)
    assert w.to_numpy() == pytest.approx([1.0, np.exp(-9.0)], rel=1e-6)
    rnd = render.Renderer(W, H, extent=EXTENT, vmin=0.0, vmax=1.0, flat=flat)
    cut = rnd.render(p, v, h, n, weight=w).astype(int)
    alone = rnd.render(p, v, h, 1).astype(int)  # the particle on the plane only
    proj = rnd.render(p, v, h, n).astype(int)
    assert np.abs(cut - alone).max() <= 1
    assert np.abs(proj[40, 50] - alone[40, 50]).max() > 10  # the projection mixes in the second
