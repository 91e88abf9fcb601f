"""The pair pass in blocks (numerics key ``pair_block``) gives the forces of one block bit for bit."""
import numpy as np
import pytest


def _steps(scene, sets, steps):
    from taichi_srsph import runner

    sim = runner.build(runner.prepare(scene, sets, out=None, movie=False))
    for _ in range(steps):
        sim.step()
    return sim, sim.state.raw()


@pytest.mark.parametrize("scene,sets", [
    ("sod", {"n_left": "200", "n_right": "25"}),  # frozen buffers at both ends
    ("jet2d", {"particles": "500"}),  # walls: ghost slots after the real ones
])
def test_blocks_give_the_one_block_forces_bitwise(scene, sets, ti_f64):
    one, want = _steps(scene, {**sets, "pair_block": "0"}, 3)
    many, got = _steps(scene, {**sets, "pair_block": "61"}, 3)
    pairs = many.hydro.pairs
    assert pairs.n_pairs == one.hydro.pairs.n_pairs
    # several windows, which overlap: some pairs are solved twice, and the list holds fewer
    assert -(-many.state.n_total // 61) >= 4
    assert pairs.n_solved > pairs.n_pairs
    assert one.hydro.pairs.n_window == pairs.n_pairs and pairs.n_window < pairs.n_pairs
    for k in want:
        assert np.array_equal(got[k], want[k]), k
    for k in ("dS", "de"):  # the last force pass itself
        a = getattr(one.state, k).to_numpy()[: one.state.n_real]
        b = getattr(many.state, k).to_numpy()[: many.state.n_real]
        assert np.array_equal(a, b), k
