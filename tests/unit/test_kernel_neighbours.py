"""Kernel normalisation and neighbour search against brute force."""
import math

import numpy as np
import pytest
import taichi as ti

from taichi_srsph import kernel
from taichi_srsph.neighbours import Grid


@ti.kernel
def _kernel_sums(dim: ti.template(), h: ti.f64, dx: ti.f64, m: ti.i32, out: ti.types.ndarray()):
    """Σ W dV, Σ ∇W dV (should vanish), Σ r_x ∂_x W dV (= −1) and Σ W(√2h) dV on a lattice."""
    for idx in ti.grouped(ti.ndrange(*[(-m, m + 1)] * dim)):
        r = ti.cast(idx, ti.f64) * dx + 0.1234 * dx  # offset: sums must not rely on symmetry
        dv = dx ** dim
        ti.atomic_add(out[0], kernel.w(r.dot(r), h, dim) * dv)
        g = kernel.grad_w(r, h, dim)
        ti.atomic_add(out[1], g[0] * dv)
        ti.atomic_add(out[2], r[0] * g[0] * dv)
        ti.atomic_add(out[3], kernel.force_weight(r.dot(r), h, dim) * h * h * dv)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_kernel_normalisation(ti_f64, dim):
    out = np.zeros(4)
    h, dx = 1.0, 0.25 if dim < 3 else 0.35
    _kernel_sums(dim, h, dx, int(8 * h / dx), out)
    # Gaussian on a lattice finer than h: Poisson-summation error ~exp(-π²h²/dx²) < 1e-12
    assert out[0] == pytest.approx(1.0, abs=1e-10)
    assert abs(out[1]) < 1e-10
    assert out[2] == pytest.approx(-1.0, abs=1e-10)  # ∫ x ∂_x W = −∫ W
    assert out[3] == pytest.approx(1.0, abs=1e-10)  # W(r, √2h) is a normalised Gaussian


@ti.kernel
def _neigh_count(grid: ti.template(), x: ti.template(), count: ti.i32, radius: ti.types.ndarray(),
                 out: ti.types.ndarray(), dim: ti.template()):
    for i in range(count):
        lo, hi = grid.stencil(x[i], radius[i])
        c_sum = 0
        idsum = 0
        for c in ti.grouped(ti.ndrange(*[(lo[d], hi[d] + 1) for d in ti.static(range(dim))])):
            a, b = grid.cell_range(c)
            for k in range(a, b):
                j = grid.order[k]
                r = x[i] - x[j]
                if r.dot(r) < radius[i] ** 2:
                    c_sum += 1
                    idsum += j
        out[i, 0] = c_sum
        out[i, 1] = idsum


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_neighbours_match_brute_force(ti_f64, dim):
    rng = np.random.default_rng(dim)
    m = 600
    pts = rng.random((m, dim)) * np.array([1.0, 0.3, 0.5][:dim])
    pts[: m // 3] *= 0.1  # clustered: very unequal occupancy
    radius = rng.uniform(0.02, 0.15, m)
    x = ti.Vector.field(dim, ti.f64, shape=m)
    x.from_numpy(pts)
    grid = Grid(dim, m, max_cells=50)  # few cells: the cell size must grow to fit the budget
    grid.build(x, m, cell_min=0.01)
    assert math.prod(grid.shape) <= 50
    out = np.zeros((m, 2), np.int64)
    _neigh_count(grid, x, m, radius, out, dim)
    d2 = ((pts[:, None, :] - pts[None, :, :]) ** 2).sum(-1)
    inside = d2 < radius[:, None] ** 2
    np.testing.assert_array_equal(out[:, 0], inside.sum(1))
    np.testing.assert_array_equal(out[:, 1], (inside * np.arange(m)[None, :]).sum(1))


def test_grid_order_is_deterministic_and_sorted_within_cells(ti_f64):
    rng = np.random.default_rng(0)
    m = 2000
    pts = rng.random((m, 2))
    x = ti.Vector.field(2, ti.f64, shape=m)
    x.from_numpy(pts)
    grid = Grid(2, m)
    grid.build(x, m, cell_min=0.05)
    first = grid.order.to_numpy()
    start = grid.start.to_numpy()
    grid.build(x, m, cell_min=0.05)
    np.testing.assert_array_equal(first, grid.order.to_numpy())
    for c in range(math.prod(grid.shape)):
        seg = first[start[c]:start[c + 1]]
        assert np.all(np.diff(seg) > 0)
    assert sorted(first.tolist()) == list(range(m))


def test_h_dilation_matches_brute_force(ti_f64):
    """grid.hnear[c] = max h over particles in cells within ±k of c along every axis."""
    rng = np.random.default_rng(3)
    m = 800
    pts = rng.random((m, 2)) * np.array([1.0, 0.6])
    hs = rng.uniform(0.005, 0.03, m)
    x = ti.Vector.field(2, ti.f64, shape=m)
    h = ti.field(ti.f64, shape=m)
    x.from_numpy(pts)
    h.from_numpy(hs)
    grid = Grid(2, m)
    grid.build(x, m, cell_min=0.02)
    grid.dilate_h(h, 3.0, hs.max())
    k = int(math.ceil(3.0 * hs.max() / grid.cell_size))
    nx, ny = grid.shape
    cell = grid.cell_of.to_numpy()[:m]
    cmax = np.zeros(nx * ny)
    np.maximum.at(cmax, cell, hs)
    cmax = cmax.reshape(nx, ny)
    want = np.zeros_like(cmax)
    for i in range(nx):
        for j in range(ny):
            want[i, j] = cmax[max(i - k, 0):i + k + 1, max(j - k, 0):j + k + 1].max()
    np.testing.assert_array_equal(grid.hnear.to_numpy()[: nx * ny].reshape(nx, ny), want)
