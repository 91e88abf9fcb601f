"""Special functions for Taichi kernels: ``exp``, ``expm1``, ``log``, ``tanh``, ``root``.

Every kernel of the project calls these instead of ``ti.exp`` & co.  On cpu and cuda, and in f32
on every arch, each is the native Taichi function (``root`` the native power), bound at compile
time with ``ti.static``, so those runs compile exactly the code they would without this module.
In f64 on Vulkan the SPIR-V extended instruction set (GLSL.std.450) has no 64-bit Exp, Log, Pow,
Tanh, Sin, ... — the kernels would not compile — and the functions here are built from f64
arithmetic, ``sqrt`` (which SPIR-V has in 64 bits) and integer operations on the bits of the
double (so they need 64-bit integers on the device):

* ``exp(x)``: x = k ln2 + r with |r| ≤ ln2/2 (Cody–Waite: ln2 split into a 32-bit head, so that
  k·ln2_hi is exact, and a tail), e^r − 1 by its Taylor polynomial to r¹³ (truncation below
  2⁻⁵⁶ of the result), and the factor 2ᵏ as two doubles built from their exponent bits (so that
  overflow gives +inf and underflow the correctly scaled subnormal or 0).
* ``expm1(x)``: the same polynomial for |x| ≤ ln2/2 (full relative precision near 0), else
  exp(x) − 1.
* ``log(x)``: x = 2ᵉ m with m ∈ [√½, √2) from the bits (subnormals scaled by 2⁵⁴ first),
  log m = 2 atanh s, s = (m − 1)/(m + 1), |s| ≤ 0.1716, by its odd series to s¹⁹ (truncation
  below 2⁻⁵⁶), plus e·ln2 (head and tail).  log 0 = −inf, log of a negative number or NaN = NaN.
* ``tanh(x)``: q/(q + 2) with q = expm1(2|x|), the sign of x restored (odd bit for bit); ±1 for
  |x| > 22.
* ``root(x, d)``: x^{1/d} for the dimension d: x, √x or the cube root (of the mantissa scaled
  into [1, 8): exp(log(b)/3) refined by one Newton step, times the exact power of 2).

Accuracy of the f64 versions (``tests/unit/test_fmath.py``, 10⁶ points against NumPy): within a few
ulp over exp ∈ [−745, 709.78], log over the whole positive double range, tanh over ±25, root
over normal doubles (the ranges the kernels use are far narrower: ln p within ±600, rapidities within
±40, γ up to 10⁶).  ``FORCE_OWN = True`` before the first kernel compiles selects them on every
arch (used by the tests on cpu).
"""
import math

import taichi as ti
from taichi.lang import impl

FORCE_OWN = False

_LN2_HI = 6.93147180369123816490e-01  # ln 2 to 32 bits (k·_LN2_HI exact for |k| < 2²¹)
_LN2_LO = 1.90821492927058770002e-10  # ln 2 − _LN2_HI
_INV_LN2 = 1.0 / math.log(2.0)
_SQRT2 = math.sqrt(2.0)
_EXP_MAX = 709.782712893384  # largest x with finite e^x
_EXP_MIN = -745.1332191019412  # below: e^x rounds to 0
_EXPM1_TERMS = tuple(1.0 / math.factorial(k) for k in range(1, 14))  # r, r²/2!, …, r¹³/13!
_ATANH_TERMS = tuple(1.0 / (2 * k + 1) for k in range(10))  # 1, 1/3, …, 1/19
_MANT = 0x000FFFFFFFFFFFFF
_ONE_BITS = 0x3FF0000000000000
_INF_BITS = 0x7FF0000000000000
_NAN_BITS = 0x7FF8000000000000


def own() -> bool:
    """Whether kernels compiled now use this module's f64 functions (Vulkan f64, or forced)."""
    if FORCE_OWN:
        return True
    cfg = impl.current_cfg()
    return cfg.arch == ti.vulkan and impl.get_runtime().default_fp == ti.f64


@ti.func
def _bits_to_f64(b):
    return ti.bit_cast(b, ti.f64)


@ti.func
def _pow2(k):
    """2ᵏ for an integer k ∈ [−1100, 1100] as a product of two normal doubles."""
    k1 = k // 2
    k2 = k - k1
    a = _bits_to_f64(ti.cast(k1 + 1023, ti.i64) << 52)
    b = _bits_to_f64(ti.cast(k2 + 1023, ti.i64) << 52)
    return a, b


@ti.func
def _expm1_poly(r):
    """e^r − 1 for |r| ≤ ln2/2: Taylor polynomial to r¹³ in Horner form."""
    acc = ti.cast(0.0, ti.f64)
    for i in ti.static(range(len(_EXPM1_TERMS))):
        acc = (acc + ti.static(_EXPM1_TERMS[len(_EXPM1_TERMS) - 1 - i])) * r
    return acc


@ti.func
def _exp64(x):
    out = ti.cast(0.0, ti.f64)
    if not (x == x):
        out = x
    elif x > _EXP_MAX:
        out = _bits_to_f64(ti.i64(_INF_BITS))
    elif x >= _EXP_MIN:
        k = ti.round(x * _INV_LN2)
        r = (x - k * _LN2_HI) - k * _LN2_LO
        a, b = _pow2(ti.cast(k, ti.i32))
        out = ((1.0 + _expm1_poly(r)) * a) * b
    return out


@ti.func
def _expm1_64(x):
    out = ti.cast(0.0, ti.f64)
    if ti.abs(x) <= 0.5 * _LN2_HI:
        out = _expm1_poly(x)
    else:
        out = _exp64(x) - 1.0
    return out


@ti.func
def _log64(x):
    out = ti.cast(0.0, ti.f64)
    if not (x == x) or x < 0.0:
        out = _bits_to_f64(ti.i64(_NAN_BITS))
    elif x == 0.0:
        out = -_bits_to_f64(ti.i64(_INF_BITS))
    elif x > 1.7976931348623157e308:
        out = x
    else:
        y = x
        shift = 0
        if y < 2.2250738585072014e-308:  # subnormal: scale into the normal range
            y = y * 18014398509481984.0  # 2⁵⁴
            shift = 54
        bits = ti.bit_cast(y, ti.i64)
        e = ti.cast((bits >> 52) & ti.i64(0x7FF), ti.i32) - 1023 - shift
        m = _bits_to_f64((bits & ti.i64(_MANT)) | ti.i64(_ONE_BITS))  # m ∈ [1, 2)
        if m > _SQRT2:
            m = 0.5 * m
            e += 1
        f = m - 1.0  # exact (Sterbenz)
        s = f / (m + 1.0)
        s2 = s * s
        acc = ti.cast(0.0, ti.f64)
        for i in ti.static(range(len(_ATANH_TERMS))):
            acc = acc * s2 + ti.static(_ATANH_TERMS[len(_ATANH_TERMS) - 1 - i])
        ef = ti.cast(e, ti.f64)
        out = ef * _LN2_HI + (ef * _LN2_LO + 2.0 * s * acc)
    return out


@ti.func
def _tanh64(x):
    a = ti.abs(x)
    t = ti.cast(1.0, ti.f64)
    if not (x == x):
        t = x
    elif a <= 22.0:
        q = _expm1_64(2.0 * a)
        t = q / (q + 2.0)
    return t if x >= 0.0 else -t


@ti.func
def _cbrt64(x):
    """∛x: x = b·2^{3q} with b ∈ [1, 8) from the exponent bits, ∛b = exp(log(b)/3) refined by
    one Newton step, times 2^q (exact).  Scaling first keeps the Newton residual b − y³ normal
    (a tiny x would give a subnormal residual, flushed to zero on some devices)."""
    a = ti.abs(x)
    y = ti.cast(0.0, ti.f64)
    if a > 0.0 and a <= 1.7976931348623157e308:
        bits = ti.bit_cast(a, ti.i64)
        e = ti.cast((bits >> 52) & ti.i64(0x7FF), ti.i32) - 1023
        q = e // 3
        b = _bits_to_f64((bits & ti.i64(_MANT)) | (ti.cast(e - 3 * q + 1023, ti.i64) << 52))  # [1, 8)
        y = _exp64(_log64(b) / 3.0)
        y = y - (y * y * y - b) / (3.0 * y * y)
        f1, f2 = _pow2(q)
        y = (y * f1) * f2
    elif a > 0.0:
        y = a
    return y if x >= 0.0 else -y


@ti.func
def exp(x):
    """eˣ."""
    out = x
    if ti.static(own()):
        out = _exp64(x)
    else:
        out = ti.exp(x)
    return out


@ti.func
def log(x):
    """ln x."""
    out = x
    if ti.static(own()):
        out = _log64(x)
    else:
        out = ti.log(x)
    return out


@ti.func
def tanh(x):
    """tanh x."""
    out = x
    if ti.static(own()):
        out = _tanh64(x)
    else:
        out = ti.tanh(x)
    return out


@ti.func
def expm1(x):
    """eˣ − 1 to full relative precision for small |x|: natively 2t/(1 − t) with t = tanh(x/2),
    exact in exact arithmetic, which keeps the relative precision of tanh."""
    out = x
    if ti.static(own()):
        out = _expm1_64(x)
    else:
        t = ti.tanh(0.5 * x)
        out = 2.0 * t / (1.0 - t)
    return out


@ti.func
def root(x, dim: ti.template()):
    """x^{1/dim} for dim = 1, 2, 3 (natively the power ``x ** (1/dim)``)."""
    out = x
    if ti.static(own()):
        if ti.static(dim == 2):
            out = ti.sqrt(x)
        elif ti.static(dim == 3):
            out = _cbrt64(x)
    else:
        out = x ** (1.0 / dim)
    return out
