"""The plateau noise figure: robust scatter (1.4826 × MAD / |exact|) on the trimmed star plateaus."""
import numpy as np

from taichi_srsph import diagnostics
from taichi_srsph.riemann import reference

# a star state with a shock on either side (Mignone & Bodo 2005 problem 1)
LEFT, RIGHT, GAMMA = (1.0, 1.0, 0.9, 0.0), (1.0, 10.0, 0.0, 0.0), 4.0 / 3.0


def _exact_at(xi):
    n, p, vx, _ = reference.sample(LEFT, RIGHT, GAMMA, xi)
    return {"n": n, "p": p, "vx": vx}


def _profile(sigma, rng, m=200_000, outer=None):
    """ξ uniform over the whole fan; fields = exact × (1 + σ·N(0,1)), optionally with extra noise
    ``outer`` in the ξ ranges outside the 20 %-trimmed plateaus."""
    star = reference.star_state(LEFT, RIGHT, GAMMA)
    xi = np.linspace(star.xi_l[0] - 0.1, star.xi_r[0] + 0.1, m)
    ex = _exact_at(xi)
    fields = {k: ex[k] * (1.0 + sigma * rng.standard_normal(m)) for k in ("n", "p", "vx")}
    if outer is not None:
        inside = np.zeros(m, bool)
        for lo, hi in diagnostics.plateau_windows(star, diagnostics.SCATTER_TRIM).values():
            inside |= (xi >= lo) & (xi <= hi)
        for k in fields:
            fields[k] = np.where(inside, fields[k], ex[k] * (1.0 + outer * rng.standard_normal(m)))
    return star, xi, fields


def _plateaus(star, xi, fields):
    return diagnostics.plateau_medians(xi, fields, diagnostics.plateau_windows(star), _exact_at,
                                       diagnostics.plateau_windows(star, diagnostics.SCATTER_TRIM))


def test_robust_scatter_recovers_gaussian_sigma():
    rng = np.random.default_rng(3)
    f = 7.0 * (1.0 + 0.02 * rng.standard_normal(100_000))
    assert abs(diagnostics.robust_scatter(f, 7.0) / 0.02 - 1.0) < 0.02
    # a few wild outliers move the standard deviation, not the robust scatter
    g = f.copy()
    g[:500] = 70.0
    assert np.std(g) / 7.0 > 0.5
    assert abs(diagnostics.robust_scatter(g, 7.0) / 0.02 - 1.0) < 0.03
    assert diagnostics.robust_scatter([], 1.0) is None and diagnostics.robust_scatter([1.0], 0.0) is None


def test_plateau_scatter_of_a_synthetic_profile():
    """A profile with 1 % Gaussian noise on every field: each plateau reports 1 % (to sampling
    error), with the medians unbiased."""
    star, xi, fields = _profile(0.01, np.random.default_rng(5))
    out = _plateaus(star, xi, fields)
    assert set(out) == {"left", "right"}
    for side, entry in out.items():
        assert entry["scatter_particles"] > 5000
        for k in ("n", "p", "vx"):
            assert abs(entry[k + "_scatter"] / 0.01 - 1.0) < 0.05, (side, k, entry[k + "_scatter"])
            assert entry[k + "_relerr"] < 1e-3
        assert abs(entry["vx_scatter_abs"] / (0.01 * abs(entry["vx_exact"])) - 1.0) < 0.05


def test_scatter_window_is_trimmed_by_a_fifth():
    """Noise confined to the outer 20 % of each plateau (and beyond) is not counted; the window
    is the central 60 % of the exact plateau in ξ."""
    star, xi, fields = _profile(0.0, np.random.default_rng(7), outer=0.1)
    out = _plateaus(star, xi, fields)
    for side, (lo, hi) in (("left", (star.xi_l[1], star.v_star)), ("right", (star.v_star, star.xi_r[1]))):
        entry = out[side]
        w = hi - lo
        assert np.allclose(entry["scatter_xi_range"], [lo + 0.2 * w, hi - 0.2 * w])
        for k in ("n", "p", "vx"):
            assert entry[k + "_scatter"] == 0.0, (side, k)
    # the same noise spread over the whole tube is seen
    star, xi, fields = _profile(0.1, np.random.default_rng(7))
    assert all(abs(e["n_scatter"] / 0.1 - 1.0) < 0.05 for e in _plateaus(star, xi, fields).values())


def test_detrended_scatter_removes_a_smooth_profile_but_keeps_waves_and_noise():
    """A ramp and bend across the window (a shell not yet at its self-similar state) raise the
    robust scatter but not the scatter about a quadratic trend; a sound wave of a third of the
    window, or white noise, is seen by both."""
    xi = np.linspace(0.3, 0.4, 300)
    u = (xi - 0.35) / 0.05
    ramp = 4.0 * (1.0 + 0.05 * u + 0.02 * u ** 2)
    assert diagnostics.robust_scatter(ramp, 4.0) > 0.03
    assert diagnostics.detrended_scatter(xi, ramp, 4.0) < 1e-12
    for waves, kept in ((3, (0.85, 1.0)), (6, (0.95, 1.0))):  # wavelengths across the window
        wave = 4.0 * (1.0 + 0.01 * np.sin(np.pi * waves * u + 0.3))
        ratio = diagnostics.detrended_scatter(xi, wave, 4.0) / diagnostics.robust_scatter(wave, 4.0)
        assert kept[0] < ratio < kept[1], (waves, ratio)
    noisy = ramp + 4.0 * 0.01 * np.random.default_rng(9).standard_normal(xi.size)
    assert abs(diagnostics.detrended_scatter(xi, noisy, 4.0) / 0.01 - 1.0) < 0.15
    assert diagnostics.detrended_scatter(xi[:4], ramp[:4], 4.0) is None
    # a tenth of the window at a fifth of the value (a smeared contact) does not bend the trend
    edge = noisy.copy()
    edge[:30] = 0.8
    assert abs(diagnostics.detrended_scatter(xi, edge, 4.0) / 0.01 - 1.0) < 0.15


def test_plateaus_report_the_detrended_scatter():
    star, xi, fields = _profile(0.01, np.random.default_rng(5))
    for entry in _plateaus(star, xi, fields).values():
        for k in ("n", "p", "vx"):
            assert abs(entry[k + "_detrended"] / 0.01 - 1.0) < 0.05, (k, entry[k + "_detrended"])
