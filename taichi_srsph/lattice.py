"""Initial particle lattices: uniform 1D rows, 2D triangular (hexagonal) and 3D rectangular lattices.

A triangular lattice of spacing dx has rows dy = dx√3/2 apart, alternate rows shifted by dx/2;
every particle has six neighbours at distance dx, so a uniform state on it is quiet (the pair
forces cancel by symmetry to round-off) and needs no relaxation.  The area per particle is
dx·dy, which sets ν = N·dx·dy for a lab density N.

In 3D the lattice is rectangular (cubic up to the fit of each side): cell-centred, it is its
own mirror image across every face of the box it fills, so at a reflecting wall the ghosts
continue the lattice and a uniform state stays exactly uniform up to the walls, edges and
corners (a close-packed lattice is not mirror-symmetric across a plane between its layers).
The volume per particle dx·dy·dz sets ν.
"""
import math

import numpy as np


def triangular_box(x0, x1, y0, y1, dx, periodic_y: bool = False):
    """Points of a triangular lattice filling [x0,x1)×[y0,y1) (cell-centred).

    With ``periodic_y`` the number of rows is made even and dy adjusted so that the lattice
    tiles the y-period exactly.  Returns (points (M,2), dx, dy)."""
    dy = dx * math.sqrt(3.0) / 2.0
    ny = max(1, int(round((y1 - y0) / dy)))
    if periodic_y and ny % 2:
        ny += 1
    dy = (y1 - y0) / ny
    nx = max(1, int(round((x1 - x0) / dx)))
    dxx = (x1 - x0) / nx
    pts = []
    for j in range(ny):
        y = y0 + (j + 0.5) * dy
        off = 0.25 * dxx if j % 2 == 0 else 0.75 * dxx
        xs = x0 + off + np.arange(nx) * dxx
        pts.append(np.column_stack([xs, np.full(nx, y)]))
    return np.concatenate(pts), dxx, dy


def spacing_for_count(area: float, count: int) -> float:
    """Triangular-lattice spacing that puts ``count`` particles in ``area``: dx²√3/2 = area/count."""
    return math.sqrt(2.0 * area / (math.sqrt(3.0) * count))


def cubic_box(lo, hi, dx):
    """Cell-centred rectangular lattice filling the box [lo, hi) (any dimension), each side
    divided into round(side/dx) ≥ 1 cells.  Returns (points (M, d), spacings (d,))."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    counts = np.maximum(1, np.round((hi - lo) / dx)).astype(int)
    steps = (hi - lo) / counts
    axes = [lo[a] + (np.arange(counts[a]) + 0.5) * steps[a] for a in range(len(lo))]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([g.ravel() for g in grid]), steps


def cubic_spacing_for_count(volume: float, count: int) -> float:
    """Cubic-lattice spacing that puts ``count`` particles in ``volume``: dx³ = volume/count."""
    return (volume / count) ** (1.0 / 3.0)
