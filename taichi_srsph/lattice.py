"""Initial particle lattices: uniform 1D rows and 2D triangular (hexagonal) lattices.

A triangular lattice of spacing dx has rows dy = dx√3/2 apart, alternate rows shifted by dx/2;
every particle has six neighbours at distance dx, so a uniform state on it is quiet (the pair
forces cancel by symmetry to round-off) and needs no relaxation.  The area per particle is
dx·dy, which sets ν = N·dx·dy for a lab density N.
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
