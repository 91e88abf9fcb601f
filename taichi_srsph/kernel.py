"""Gaussian SPH kernel (KIS25 §2.1), dimension-generic.

W(x, h) = (h√π)^{-d} exp(-x²/h²)   and   ∇W = -(2x/h²) W.

``h`` is the 1/e width, not the support radius.  The paper's force kernel is W(r, √2 h)
(product of two Gaussians, KIS25 §2.2); cut-offs per pass are in :data:`CUTOFF`:
density sums at 3h (e^-9 ≈ 1.2e-4), the C_smooth sum at 3·C_smooth·h, forces at 3√2·h.
"""
import math

import taichi as ti

from . import fmath

SQRT_PI = math.sqrt(math.pi)
SQRT2 = math.sqrt(2.0)

#: cut-off radius of each pass, in units of the kernel width used by that pass (docs/method.md §2.1)
CUTOFF = {"density": 3.0, "force": 3.0 * SQRT2}


@ti.func
def w(r2, h, dim: ti.template()):
    """W(r, h) from r² (KIS25 §2.1)."""
    norm = 1.0 / (h * SQRT_PI) ** dim
    return norm * fmath.exp(-r2 / (h * h))


@ti.func
def grad_w(r, h, dim: ti.template()):
    """∇ᵢW(xᵢ − xⱼ, h) for r = xᵢ − xⱼ (a dim-vector): −(2r/h²) W."""
    return (-2.0 / (h * h)) * w(r.dot(r), h, dim) * r


@ti.func
def force_weight(r2, h, dim: ti.template()):
    """W(r, √2 h)/h²: one half of K_ij (docs/method.md §2.5); W(r,√2h) = (2πh²)^{-d/2} e^{-r²/2h²}."""
    hh = h * h
    norm = 0.0
    if ti.static(fmath.own()):  # no fractional powers in SPIR-V f64: (2πh²)^{d/2} from sqrt
        q = 2.0 * math.pi * hh
        den = q ** (dim // 2)
        if ti.static(dim % 2 == 1):
            den *= ti.sqrt(q)
        norm = 1.0 / den
    else:
        norm = 1.0 / (2.0 * math.pi * hh) ** (dim * 0.5)
    return norm * fmath.exp(-0.5 * r2 / hh) / hh
