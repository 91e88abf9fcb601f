"""The particle state's reordering and fault backup: exact permutations, and a backup that keeps
only what a restore cannot recompute."""
import numpy as np
import taichi as ti

from taichi_srsph.state import CARRIED, FLUID, FROZEN, RESTORED, ParticleState


def _random_state(m, rng):
    arrays = {}
    for name, kind in CARRIED.items():
        shape = {"pos": (m, 2), "vel": (m, 3)}.get(kind, (m,))
        arrays[name] = rng.standard_normal(shape)
    arrays["pid"] = rng.permutation(m)
    arrays["kind"] = np.where(rng.random(m) < 0.3, FROZEN, FLUID)
    return arrays


def test_permute_moves_every_carried_field_exactly(ti_f64):
    rng = np.random.default_rng(3)
    m = 300
    s = ParticleState(2, 3, m)
    a = _random_state(m, rng)
    s.load(a)
    order = rng.permutation(m).astype(np.int32)
    f = ti.field(ti.i32, shape=m)
    f.from_numpy(order)
    s.permute(f, m)
    got = s.raw()
    for name in CARRIED:
        assert np.array_equal(got[name], np.asarray(a[name]).astype(got[name].dtype)[order]), name


def test_restore_backup_puts_saved_fields_back_and_carries_frozen_primitives(ti_f64):
    """After a backup and a reordering, restore_backup gives back the RESTORED fields in the saved
    slot order, and the derived fields of frozen particles travel with them (fluid ones are
    recovered again by the caller)."""
    rng = np.random.default_rng(4)
    m = 300
    s = ParticleState(2, 3, m)
    s.load(_random_state(m, rng))
    s.backup()
    want = s.raw()
    order = rng.permutation(m).astype(np.int32)
    f = ti.field(ti.i32, shape=m)
    f.from_numpy(order)
    s.permute(f, m)
    for name in RESTORED:  # what a step changes after the backup
        if name not in ("pid", "kind", "nu"):
            field = getattr(s, name)
            field.from_numpy(field.to_numpy() + 1.0)
    s.restore_backup()
    got = s.raw()
    for name in RESTORED:
        assert np.array_equal(got[name], want[name]), name
    frozen = want["kind"] == FROZEN
    for name in set(CARRIED) - set(RESTORED):
        assert np.array_equal(got[name][frozen], want[name][frozen]), name
