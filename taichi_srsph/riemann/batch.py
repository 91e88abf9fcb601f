"""Any registered pair solver over NumPy arrays of states (the host-side entry of the Taichi
solvers: :func:`taichi_srsph.riemann.solve`, the tests and the solver benchmarks)."""
import numpy as np
import taichi as ti


@ti.kernel
def solve_batch(solver: ti.template(), n_l: ti.types.ndarray(), p_l: ti.types.ndarray(),
                vn_l: ti.types.ndarray(), vt_l: ti.types.ndarray(), n_r: ti.types.ndarray(),
                p_r: ti.types.ndarray(), vn_r: ti.types.ndarray(), vt_r: ti.types.ndarray(),
                gamma_ad: float, p_star: ti.types.ndarray(), v_star: ti.types.ndarray()):
    """Apply the pair solver ``solver`` (a registered ti.func) to 1-D arrays of states."""
    for i in range(n_l.shape[0]):
        p, v = solver(n_l[i], p_l[i], vn_l[i], vt_l[i], n_r[i], p_r[i], vn_r[i], vt_r[i], gamma_ad)
        p_star[i] = p
        v_star[i] = v


def pair_samples(rng, size):
    """The solver benchmarks' pair states: three samples of (n_l, p_l, vn_l, vt_l, n_r, p_r, vn_r,
    vt_r), ``size`` pairs each: ``random_vt0`` (independent random states, n in 10^[-2, 2], P in
    10^[-3, 3], |vⁿ| ≤ 0.95, vᵗ = 0), ``random_vt`` (the same with vᵗ up to 0.99 of what |v| < 1
    allows) and ``neighbour_1pct`` (a random state with vᵗ against one that differs by 1 % in n, P,
    vⁿ and vᵗ: the weak jumps between SPH neighbours)."""

    def states(with_vt):
        n = 10.0 ** rng.uniform(-2, 2, size)
        p = 10.0 ** rng.uniform(-3, 3, size)
        vn = rng.uniform(-0.95, 0.95, size)
        vt = rng.uniform(0.0, 0.99, size) * np.sqrt(1.0 - vn**2) if with_vt else np.zeros(size)
        return n, p, vn, vt

    out = {"random_vt0": states(False) + states(False), "random_vt": states(True) + states(True)}
    n, p, vn, vt = states(True)
    jump = lambda: 1.0 + 0.01 * rng.uniform(-1.0, 1.0, size)  # noqa: E731
    vn_r = vn + 0.01 * rng.uniform(-1, 1, size) * (1 - vn**2)
    vt_r = np.minimum(vt * jump(), 0.99 * np.sqrt(1.0 - vn_r**2))
    out["neighbour_1pct"] = (n, p, vn, vt, n * jump(), p * jump(), vn_r, vt_r)
    return out
