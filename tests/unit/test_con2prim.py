"""Primitive recovery (KIS25 §4): round trips, conditioning limits, robustness, f32 limits.

How the tolerances are set
--------------------------
Conserved states are built from exact primitives in extended precision (np.longdouble) and rounded
once to the working precision, so the recovery sees inputs that are exact to ½ ulp.  The answer can
then be no better than the conditioning of (S, e) → (γ, v, n, P) allows: e² − S² (the rest-frame
part) is ~1/γ² of e², and e includes the rest mass, so one ulp of e moves H − 1 by
δh ≈ 2e²·ulp/Q'(h) (Q of con2prim's docstring).  ``_error_bounds`` propagates ½-ulp input errors
to first order; the solver adds at most about as much again (measured worst error/bound: 2.7), so
tolerances are ``max(target, 4 × bound)``.

Where that bound exceeds the target, the working precision itself cannot separate thermal from
kinetic and rest-mass energy.  Measured boundaries of the targets (random rounding; the boxes that
``test_f64_boundary_of_1e10`` and ``test_f32_range_accurate_to_1e5`` assert are the ones the
first-order bound guarantees with a 3× margin):

=====  ======================  =======================================  ===========================
prec   quantity, target        measured                                  asserted box
=====  ======================  =======================================  ===========================
f64    γ, n to 1e-10           γ ≤ 400 (Γ=4/3), 200 (Γ=5/3), any P/n     γ ≤ 150
f64    P to 1e-10              P/n ≳ 1e-6·γ² and γ ≲ 300 / 150           γ ≤ 100, P/n ≥ 1e-5·γ²
f64    v to 1e-10 (absolute)   everywhere (≤ 2e-15 up to γ = 1e6)        everywhere, 1e-14
f32    γ, n to 1e-5            γ ≤ 7 (4/3), 5 (5/3)                       γ ≤ 2.5
f32    P to 1e-5               P/n ≳ 3e-3·γ² and γ ≲ 5 / 3               γ ≤ 2, P/n ≥ 0.1·γ²
f32    v to 1e-5 (absolute)    γ ≤ 100 at least                          γ ≤ 100
=====  ======================  =======================================  ===========================

Beyond (f64: γ ≳ 1e3 at any temperature, or cold gas with P/n ≲ 1e-6·γ²; f32: γ ≳ 10) the
recovered state still reproduces its (S, e) to a few ulp and is finite and physical (asserted up to
γ = 1e6); cold ultra-relativistic states come back with H ≈ 1.
"""
import numpy as np
import pytest
import taichi as ti

from taichi_srsph import con2prim, eos

L = np.longdouble
U64 = 2.0**-53  # unit round-off, f64
U32 = 2.0**-24  # unit round-off, f32


# ----------------------------------------------------------------------------- helpers


def make_states(gamma_ad, lorentz, p_over_n, ncomp, seed=0):
    """Cartesian grid of (γ, P/n) states with random direction and n.

    Returns (truth, (S, e, N)): truth in f64 from exact primitives, conserved variables computed in
    longdouble and rounded once to f64.
    """
    rng = np.random.default_rng(seed)
    gam, pn = (a.ravel() for a in np.meshgrid(np.asarray(lorentz, float),
                                               np.asarray(p_over_n, float)))
    m = gam.size
    n = 10.0 ** rng.uniform(-2, 2, m)
    x = gamma_ad / (gamma_ad - 1.0)
    if ncomp == 1:
        dirn = np.where(rng.random(m) < 0.5, -1.0, 1.0)[:, None]
    else:
        dirn = rng.normal(size=(m, ncomp))
        dirn /= np.linalg.norm(dirn, axis=1, keepdims=True)
    g, h = L(gamma_ad), L(x) * pn.astype(L)  # exact h = X P/n of the f64 primitives
    glong = gam.astype(L)
    u = np.sqrt((glong - 1) * (glong + 1))  # γ|v|, exact for γ → 1
    H = 1 + h
    S = (H * u)[:, None] * dirn.astype(L)
    e = glong * H - h * (g - 1) / (g * glong)  # KIS25: e = γH − P/N
    N = glong * n.astype(L)
    v = (u / glong)[:, None] * dirn.astype(L)
    truth = dict(lorentz=gam, n=n, p=pn * n, h=np.asarray(h, float), v=np.asarray(v, float))
    conserved = (np.asarray(S if ncomp > 1 else S[:, 0], float), np.asarray(e, float),
                 np.asarray(N, float))
    return truth, conserved


def _error_bounds(gamma_ad, truth, S, e, unit):
    """First-order forward error of (h, γ, n, P, v) from ½-ulp rounding of S, e, N and of the
    outputs (see top)."""
    x2 = (gamma_ad / (gamma_ad - 1.0)) ** 2
    h = truth["h"]
    H = 1.0 + h
    S2 = np.sum(np.reshape(S, (S.shape[0], -1)) ** 2, axis=1)
    W2 = H * H + S2
    c = H * h / W2
    dq = 2.0 / gamma_ad * (1.0 + (2.0 - gamma_ad) * h) + 2.0 * c / x2 * (H + h - c * H)
    dS2 = 3.0 * unit * S2  # components rounded (2u) and summed (u)
    # δh = δQ/Q' with Q = A(h, S²) − (e² − 1 − S²)
    dh = (2.0 * e * e * unit + np.abs(1.0 - c * c / x2) * dS2) / dq
    dlor = dh * S2 / (H * W2) + 0.5 * dS2 / W2  # γ = W/H
    dn = dlor + unit  # n = N/γ
    dv = np.sqrt(S2 / W2) * (unit + (H * dh + 0.5 * dS2) / W2)  # v = S/W, absolute
    return dict(h=dh / h, lorentz=dlor + unit, n=dn + unit, p=dn + dh / h + unit, v=dv + unit)


def _errors(truth, n, v, p, lorentz):
    return dict(lorentz=np.abs(lorentz / truth["lorentz"] - 1.0), n=np.abs(n / truth["n"] - 1.0),
                p=np.abs(p / truth["p"] - 1.0),
                v=np.max(np.abs(np.reshape(v, (v.shape[0], -1)) - truth["v"]), axis=1))


GAMMAS_AD = (4.0 / 3.0, 5.0 / 3.0)
LORENTZ = np.concatenate([[1.0], np.logspace(0.05, 4, 40)])  # includes v = 0 exactly
P_OVER_N = np.logspace(-8, 8, 49)


# ----------------------------------------------------------------------------- f64 round trips


@pytest.mark.parametrize("ncomp", [1, 3])
@pytest.mark.parametrize("gamma_ad", GAMMAS_AD)
def test_round_trip_f64(ti_f64, gamma_ad, ncomp):
    truth, (S, e, N) = make_states(gamma_ad, LORENTZ, P_OVER_N, ncomp)
    n, v, p, lorentz = con2prim.recover(S, e, N, gamma_ad)
    assert v.shape == S.shape
    err = _errors(truth, n, v, p, lorentz)
    bound = _error_bounds(gamma_ad, truth, S, e, U64)
    for q, target in (("lorentz", 1e-10), ("n", 1e-10), ("p", 1e-10), ("v", 1e-10)):
        # 1e-10 wherever the input rounding allows it, else 4× the first-order bound (see top)
        tol = np.maximum(target, 4.0 * bound[q])
        worst = np.argmax(err[q] / tol)
        assert err[q][worst] <= tol[worst], (
            f"{q}: err {err[q][worst]:.3g} > tol {tol[worst]:.3g}"
            f" at gamma={truth['lorentz'][worst]:.4g} P/n={truth['p'][worst] / truth['n'][worst]:.3g}")
    # v = 0 exactly gives v = 0 and γ = 1 exactly (S = 0 ⇒ W = H)
    rest = truth["lorentz"] == 1.0
    assert np.all(v[rest] == 0.0) and np.all(lorentz[rest] == 1.0)


def test_f64_boundary_of_1e10(ti_f64):
    """The boxes of the table at the top where 1e-10 holds without the conditioning allowance."""
    for gamma_ad in GAMMAS_AD:
        truth, (S, e, N) = make_states(gamma_ad, LORENTZ, P_OVER_N, 3, seed=1)
        err = _errors(truth, *con2prim.recover(S, e, N, gamma_ad))
        gam, pn = truth["lorentz"], truth["p"] / truth["n"]
        box = gam <= 150.0  # γ and n: the γ²·ulp loss stays below 1e-10 at any P/n
        assert err["lorentz"][box].max() <= 1e-10 and err["n"][box].max() <= 1e-10
        box = (gam <= 100.0) & (pn >= 1e-5 * gam**2)  # P: rest mass and kinetic energy ulp ≪ P/n
        assert err["p"][box].max() <= 1e-10
        assert err["v"].max() <= 1e-14  # v = S/W is well conditioned everywhere


# ----------------------------------------------------------------------------- robustness


def _backward_errors(gamma_ad, S, e, n, v, p, lorentz):
    """Relative mismatch of (S, e) rebuilt in longdouble from the recovered primitives."""
    x = L(gamma_ad) / (L(gamma_ad) - 1)
    lor = lorentz.astype(L)
    h = x * p.astype(L) / n.astype(L)
    H = 1 + h
    S_rec = (lor * H)[:, None] * np.reshape(v, (v.shape[0], -1)).astype(L)
    e_rec = lor * H - h / (x * lor)
    S = np.reshape(S, (S.shape[0], -1)).astype(np.float64)
    dS = (np.linalg.norm(np.asarray(S_rec - S, float), axis=1)
          / np.maximum(np.linalg.norm(S, axis=1), 1e-300))
    return dS, np.abs(np.asarray(e_rec / e.astype(L) - 1, float))


def _assert_physical(S, n, v, p, lorentz):
    v2 = np.sum(np.reshape(v, (v.shape[0], -1)).astype(np.float64) ** 2, axis=1)
    for name, a in (("n", n), ("v", v), ("p", p), ("lorentz", lorentz)):
        assert np.all(np.isfinite(a)), f"non-finite {name}"
    assert np.all(v2 < 1.0) and np.all(lorentz >= 1.0) and np.all(p > 0.0) and np.all(n > 0.0)


EXTREME_LORENTZ = np.concatenate([[1.0], np.logspace(0.05, 6, 60)])
EXTREME_P_OVER_N = np.logspace(-12, 8, 41)


@pytest.mark.parametrize("gamma_ad", GAMMAS_AD)
def test_never_nan_and_backward_stable_f64(ti_f64, gamma_ad):
    truth, (S, e, N) = make_states(gamma_ad, EXTREME_LORENTZ, EXTREME_P_OVER_N, 3, seed=2)
    n, v, p, lorentz = con2prim.recover(S, e, N, gamma_ad)
    _assert_physical(S, n, v, p, lorentz)
    dS, de = _backward_errors(gamma_ad, S, e, n, v, p, lorentz)
    # the recovered state reproduces its input to a few ulp even where the forward error is
    # large; 60 ulp in e covers the H−1 floor (1e-14 ≈ 45 ulp of the rest mass) at P/n ~ 1e-12
    assert dS.max() <= 8 * U64 and de.max() <= 60 * U64
    # cold and ultra-relativistic: f64 cannot see the thermal energy, so H ≈ 1 (not NaN)
    cold = (truth["p"] / truth["n"] <= 1e-12) & (truth["lorentz"] >= 1e5)
    assert np.all(p[cold] / n[cold] <= 1e-4)


def test_unphysical_round_off_input_hits_floor(ti_f64):
    """e slightly below sqrt(1+S²) (no physical root) returns H−1 = floor, not NaN."""
    S = np.array([0.0, 1e3, 1e6])
    e = np.sqrt(1.0 + S * S) * (1.0 - 1e-15)
    r = con2prim.recover_all(S, e, np.ones(3), 5.0 / 3.0)
    assert np.all(np.isfinite(r.lorentz)) and np.all(np.abs(r.v) < 1.0)
    np.testing.assert_allclose(r.p / r.n, con2prim.H_FLOOR_F64 / 2.5, rtol=1e-12)  # P/n = floor/X


# ----------------------------------------------------------------------------- enthalpy formula


@ti.kernel
def _recover_one_kernel(S2: ti.types.ndarray(), e: ti.types.ndarray(), gamma_ad: ti.template(),
                        out: ti.types.ndarray()):
    for i in range(e.shape[0]):
        lorentz, H, vfac = con2prim.recover_one(S2[i], e[i], gamma_ad)
        out[i, 0], out[i, 1], out[i, 2] = lorentz, H, vfac


def test_enthalpy_formula_regression(ti_f64):
    """H = (Xeγ−1)/(Xγ²−1) (KIS25 §4); the published-elsewhere (Xeγ−1)/γ² must fail."""
    gamma_ad = 5.0 / 3.0
    x = gamma_ad / (gamma_ad - 1.0)
    truth, (S, e, N) = make_states(gamma_ad, np.logspace(0.1, 1.5, 8), np.logspace(-1, 1, 5), 3)
    S2 = np.sum(S * S, axis=1)
    out = np.zeros((S2.size, 3))
    _recover_one_kernel(S2, e, gamma_ad, out)
    lorentz, H, vfac = out.T
    H_true = 1.0 + truth["h"]
    np.testing.assert_allclose(H, H_true, rtol=1e-12)  # γ ≤ 32: conditioning ≤ 1e3 ulp
    np.testing.assert_allclose(lorentz, truth["lorentz"], rtol=1e-12)
    np.testing.assert_allclose(vfac[:, None] * S, truth["v"], rtol=0, atol=1e-15)
    H_right = (x * e * lorentz - 1.0) / (x * lorentz**2 - 1.0)
    H_wrong = (x * e * lorentz - 1.0) / lorentz**2
    np.testing.assert_allclose(H_right, H_true, rtol=1e-10)  # the spec's formula holds at the root
    assert np.all(np.abs(H_wrong / H_true - 1.0) > 0.1)  # the wrong variant is far off (≈ X×)


# ----------------------------------------------------------------------------- f32


F32_LORENTZ = np.concatenate([[1.0], np.logspace(0.02, 1, 15)])  # γ ≤ 10
F32_P_OVER_N = np.logspace(-3, 3, 25)


@pytest.mark.parametrize("ncomp", [1, 3])
@pytest.mark.parametrize("gamma_ad", GAMMAS_AD)
def test_round_trip_f32_moderate(ti_f32, gamma_ad, ncomp):
    truth, (S, e, N) = make_states(gamma_ad, F32_LORENTZ, F32_P_OVER_N, ncomp)
    n, v, p, lorentz = con2prim.recover(S, e, N, gamma_ad)
    assert n.dtype == np.float32
    err = _errors(truth, n, v, p, lorentz)
    bound = _error_bounds(gamma_ad, truth, S, e, U32)
    # stated f32 tolerances, 4× the first-order bound's maximum over the box (at γ=10, P/n=1e-3)
    for q, flat in (("lorentz", 3e-4), ("n", 3e-4), ("p", 4e-2), ("v", 4e-6)):
        assert err[q].max() <= flat, f"{q}: {err[q].max():.3g}"
        assert np.all(err[q] <= 4.0 * bound[q])  # and each state within its own conditioning


@pytest.mark.parametrize("gamma_ad", GAMMAS_AD)
def test_f32_range_accurate_to_1e5(ti_f32, gamma_ad):
    """Measured f32 range where γ, n, P are good to 1e-5 relative and v to 1e-5 absolute."""
    truth, (S, e, N) = make_states(gamma_ad, np.concatenate([[1.0], np.logspace(0.02, 2, 30)]),
                                   np.logspace(-4, 8, 37), 3, seed=3)
    err = _errors(truth, *con2prim.recover(S, e, N, gamma_ad))
    gam, pn = truth["lorentz"], truth["p"] / truth["n"]
    assert err["v"].max() <= 1e-5  # v to 1e-5 for every γ ≤ 100
    box = gam <= 2.5  # γ, n: the γ²·ulp loss stays below 1e-5 (table at the top)
    assert max(err["lorentz"][box].max(), err["n"][box].max()) <= 1e-5
    box = (gam <= 2.0) & (pn >= 0.1 * gam**2)  # P also needs rest-mass and kinetic ulp ≪ P/n
    assert err["p"][box].max() <= 1e-5


@pytest.mark.parametrize("gamma_ad", GAMMAS_AD)
def test_never_nan_f32(ti_f32, gamma_ad):
    truth, (S, e, N) = make_states(gamma_ad, EXTREME_LORENTZ, EXTREME_P_OVER_N, 3, seed=4)
    n, v, p, lorentz = con2prim.recover(S, e, N, gamma_ad)
    _assert_physical(S, n, v, p, lorentz)
    S32, e32 = S.astype(np.float32), e.astype(np.float32)  # what the f32 kernel saw
    dS, de = _backward_errors(gamma_ad, S32, e32, n, v, p, lorentz)
    assert dS.max() <= 8 * U32 and de.max() <= 8 * U32  # backward stable in f32 too


# ----------------------------------------------------------------------------- API


@ti.kernel
def _eos_kernel(n: ti.types.ndarray(), p: ti.types.ndarray(), v2: ti.types.ndarray(),
                gamma_ad: ti.template(), out: ti.types.ndarray()):
    for i in range(n.shape[0]):
        H = eos.enthalpy(n[i], p[i], gamma_ad)
        lorentz, _, e = eos.conserved(n[i], p[i], v2[i], gamma_ad)
        out[i, 0], out[i, 1] = H, eos.sound_speed(H, gamma_ad)
        out[i, 2] = eos.pressure(n[i], H, gamma_ad)
        out[i, 3], out[i, 4], out[i, 5] = eos.internal_energy(H, gamma_ad), lorentz, e


def test_eos_funcs_match_numpy(ti_f64):
    gamma_ad = 5.0 / 3.0
    n, p, v2 = np.array([0.5, 1.0, 3.0]), np.array([1e-3, 1.0, 1e3]), np.array([0.0, 0.25, 0.81])
    out = np.zeros((3, 6))
    _eos_kernel(n, p, v2, gamma_ad, out)
    H = eos.enthalpy_np(n, p, gamma_ad)
    lorentz, _, e = eos.conserved_np(n, p, v2, gamma_ad)
    want = np.stack([H, eos.sound_speed_np(H, gamma_ad), eos.pressure_np(n, H, gamma_ad),
                     eos.internal_energy_np(H, gamma_ad), lorentz, e], axis=1)
    np.testing.assert_allclose(out, want, rtol=1e-14)  # same formulas, a few ulp apart at most
    np.testing.assert_allclose(want[:, 2], p, rtol=1e-12)  # P(n, H(n, P)) = P
    # c_s² = ΓP/(nH), the paper's alternative form
    np.testing.assert_allclose(want[:, 1] ** 2, gamma_ad * p / (n * H), rtol=1e-13)
    np.testing.assert_allclose(lorentz, [1.0, 1 / np.sqrt(0.75), 1 / np.sqrt(0.19)], rtol=1e-15)


def test_to_conserved_matches_longdouble(ti_f64):
    gamma_ad = 4.0 / 3.0
    truth, (S, e, N) = make_states(gamma_ad, [1.0, 1.5, 3.0], [1e-3, 1.0, 1e3], 3)
    S2, e2, N2 = con2prim.to_conserved_np(truth["n"], truth["v"], truth["p"], gamma_ad)
    np.testing.assert_allclose(S2, S, rtol=1e-13)  # γ from 1−v² at γ ≤ 3: a few ulp
    np.testing.assert_allclose(e2, e, rtol=1e-13)
    np.testing.assert_allclose(N2, N, rtol=1e-13)
    S1, _, _ = con2prim.to_conserved_np(truth["n"], truth["v"][:, 0], truth["p"], gamma_ad)
    assert S1.shape == (9,)


def test_shape_and_value_errors(ti_f64):
    m = 4
    e, N = np.full(m, 2.0), np.ones(m)
    with pytest.raises(ValueError, match="shape"):
        con2prim.recover(np.zeros((m, 4)), e, N, 5 / 3)
    with pytest.raises(ValueError, match="shape"):
        con2prim.recover(np.zeros((m, 2, 2)), e, N, 5 / 3)
    with pytest.raises(ValueError, match="e must have shape"):
        con2prim.recover(np.zeros((m, 2)), e[:-1], N, 5 / 3)
    with pytest.raises(ValueError, match="N must have shape"):
        con2prim.recover(np.zeros(m), e, N[:, None], 5 / 3)
    with pytest.raises(ValueError, match="gamma_ad"):
        con2prim.recover(np.zeros(m), e, N, 2.5)
    with pytest.raises(ValueError, match="v"):
        con2prim.to_conserved_np([1.0], [[1.0, 0.0]], [1.0], 5 / 3)
    n, v, p, lorentz = con2prim.recover(np.zeros((0, 2)), np.zeros(0), np.zeros(0), 5 / 3)
    assert v.shape == (0, 2) and n.shape == (0,)
