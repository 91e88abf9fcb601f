"""The f64 special functions of :mod:`taichi_srsph.fmath` (the ones Vulkan f64 runs use), run on
cpu with ``FORCE_OWN``, against NumPy; and the native binding everywhere else."""
import numpy as np
import pytest

import device_checks as dc
from taichi_srsph import fmath

REFERENCE = {"exp": np.exp, "log": np.log, "tanh": np.tanh, "expm1": np.expm1, "cbrt": np.cbrt}


@pytest.fixture
def own(ti_f64):
    """Compile the kernels of this test with the project's own f64 functions."""
    assert not fmath.own()  # cpu uses the native ones
    fmath.FORCE_OWN = True
    yield
    fmath.FORCE_OWN = False


def _ulps(y, ref):
    """|y − ref| in units of 2⁻⁵²·|ref| (np.spacing flushes tiny values to zero under Taichi's
    flush-to-zero)."""
    with np.errstate(all="ignore"):
        err = np.where(y == ref, 0.0, np.abs(y / ref - 1.0) / 2.0 ** -52)
    return np.where(np.isfinite(ref), err, np.where(y == ref, 0.0, np.inf))


@pytest.mark.parametrize("name", list(REFERENCE))
def test_within_a_few_ulp_over_the_whole_range(own, name):
    """10⁶ points over each function's range (dc.fmath_points), extremes included: exp to
    709.78 and down to the smallest normal results, log over all normal doubles, tanh to ±25
    (±1 beyond 22); the kernels' arguments (ln p within ±600, rapidities within ±40, γ up to
    10⁶) lie well inside.  The bound of 4 units of 2⁻⁵² relative leaves room over what the
    polynomials and range reductions give (docs/backends.md lists the measured values)."""
    x = dc.fmath_points()[name]
    y = np.zeros_like(x)
    dc.apply_fmath(x, y, name)
    assert np.max(_ulps(y, REFERENCE[name](x))) <= 4.0


def test_special_values(own):
    x = np.array([np.inf, -np.inf, np.nan, 0.0, -1.0, 800.0, -800.0, 1e-310])
    out = {}
    for name in ("exp", "log", "tanh"):
        y = np.zeros_like(x)
        dc.apply_fmath(x, y, name)
        out[name] = y
    e, lg, th = out["exp"], out["log"], out["tanh"]
    assert e[0] == np.inf and e[1] == 0.0 and np.isnan(e[2]) and e[3] == 1.0 and e[5] == np.inf and e[6] == 0.0
    assert lg[0] == np.inf and np.isnan(lg[2]) and lg[3] == -np.inf and np.isnan(lg[4])
    assert th[0] == 1.0 and th[1] == -1.0 and np.isnan(th[2]) and th[3] == 0.0


def test_tanh_is_odd_bit_for_bit(own):
    """The pair solvers rely on tanh(−y) = −tanh(y) exactly (antisymmetric pair terms)."""
    x = np.random.default_rng(0).uniform(-30, 30, 100_000)
    y, z = np.zeros_like(x), np.zeros_like(x)
    dc.apply_fmath(x, y, "tanh")
    dc.apply_fmath(-x, z, "tanh")
    assert np.array_equal(y, -z)
