"""Any registered pair solver over NumPy arrays of states (the host-side entry of the Taichi
solvers: :func:`taichi_srsph.riemann.solve`, the tests and the solver benchmarks)."""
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
