# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The zero-order-hold driver, the stepper, the period check and the kernel cache guard."""

from types import SimpleNamespace

import numpy as np
import pytest
from uvms_sim_ros.errors import ConfigError, DivergenceError
from uvms_sim_ros.model import jit, load_params, UVMSModel
from uvms_sim_ros.model import kernels as K
from uvms_sim_ros.model.drive import advance, HeldInput, steps_per_period
from uvms_sim_ros.model.layout import NU_INPUT, U_CURRENT_RATE


def test_steps_per_period_accepts_whole_multiples_only():
    assert steps_per_period(0.0005, 0.01) == 20
    assert steps_per_period(0.0005, 1.0 / 2000.0) == 1
    assert steps_per_period(0.001, 0.001 * 3) == 3  # 0.003 / 0.001 is 2.9999999999999996
    with pytest.raises(ConfigError, match=r"x: the period of 3\.33333 ms .* 'model\.dt' = "
                                          r'0\.5 ms .*periods that work: 3 ms'):
        steps_per_period(0.0005, 1.0 / 300.0, 'x')
    with pytest.raises(ConfigError, match='whole multiple'):
        steps_per_period(0.0005, 0.00025)
    with pytest.raises(ConfigError, match='finite'):
        steps_per_period(0.0005, float('nan'))


def test_held_input_holds_each_record_until_the_next():
    held = HeldInput([0, 5, 5, 9], np.arange(44.0).reshape(4, 11))
    assert held.at(0)[0] == 0.0 and held.at(4)[0] == 0.0
    assert held.at(5)[0] == 22.0, 'of two records at one step the last wins'
    assert held.at(100)[0] == 33.0
    block = held.block(3, 11)
    assert block[:, 0].tolist() == [0.0, 0.0, 22.0, 22.0, 22.0, 22.0, 33.0, 33.0]
    assert not HeldInput([2], np.ones((1, 11))).at(1).any(), 'zero before the first record'
    compressed = HeldInput.from_block(10, np.repeat(np.eye(11)[:2], 3, axis=0))
    assert compressed.steps.tolist() == [10, 13]
    with pytest.raises(ValueError, match='non-decreasing'):
        HeldInput([3, 1], np.zeros((2, 11)))
    with pytest.raises(ValueError, match='not finite'):
        HeldInput([0], np.full((1, 11), np.nan))


def test_advance_equals_stepping_segment_by_segment():
    """One compiled call under a piecewise input gives the segment-by-segment states exactly."""
    model = UVMSModel(load_params())
    x0 = model.initial_state()
    u1, u2 = np.zeros(NU_INPUT), np.zeros(NU_INPUT)
    u1[0], u2[6] = 10.0, 0.05
    held = HeldInput([0, 7], np.stack([u1, u2]))
    dt = model.dt_default
    x = advance(model, x0, held, 0, 20, 0.0, dt)
    expected = model.step_n(model.step_n(x0, u1, 0.0, dt, 7), u2, 7 * dt, dt, 13)
    np.testing.assert_array_equal(x, expected)
    np.testing.assert_array_equal(advance(model, x0, held, 3, 3, 0.0, dt), x0)


def test_stale_kernel_caches_are_emptied_when_a_source_changes(tmp_path, monkeypatch):
    """Numba keys a cache on one file; the guard flushes every kernel cache on any change."""
    flushed = []
    fake = [SimpleNamespace(_cache=SimpleNamespace(_cache_path=str(tmp_path),
                                                   flush=lambda k=k: flushed.append(k)))
            for k in range(3)]
    monkeypatch.setattr(jit, 'sources_digest', lambda folder=None, sources=(): 'a')
    assert jit.drop_stale_cache(fake) and flushed == [0, 1, 2]
    assert not jit.drop_stale_cache(fake) and flushed == [0, 1, 2], 'unchanged: kept'
    monkeypatch.setattr(jit, 'sources_digest', lambda folder=None, sources=(): 'b')
    assert jit.drop_stale_cache(fake) and flushed == [0, 1, 2, 0, 1, 2]


def test_the_digest_covers_every_kernel_source(tmp_path):
    src = tmp_path / 'model'
    src.mkdir()
    real = jit.sources_digest()
    for name in jit.KERNEL_SOURCES:
        (src / name).write_bytes((jit.Path(jit.__file__).parent / name).read_bytes())
    assert jit.sources_digest(src) == real
    for name in jit.KERNEL_SOURCES:
        path = src / name
        original = path.read_bytes()
        path.write_bytes(original + b'\n')
        assert jit.sources_digest(src) != real, name
        path.write_bytes(original)


def test_stepper_gives_the_bits_of_the_checking_model_methods():
    """Stepper.step_n, rhs and output_row equal UVMSModel's, on full rows and on fallbacks."""
    model = UVMSModel(load_params(overrides={'current': [0.05, 0.0, 0.0]}))
    stepper = model.stepper()
    x = model.initial_state()
    u = model.full_input(np.array([8.0, 0.0, 2.0, 0.0, 0.3, 0.0, 0.05, -0.02]))
    u[U_CURRENT_RATE] = [0.01, 0.0, 0.0]
    for k in range(3):  # the workspace is reused: each call from the same scratch
        got = stepper.step_n(x, u, 0.01 * k, 0.0005, 20)
        np.testing.assert_array_equal(got, model.step_n(x, u, 0.01 * k, 0.0005, 20))
        assert got is not x
        x = got
    np.testing.assert_array_equal(stepper.rhs(0.3, x, u), model.rhs(0.3, x, u))
    np.testing.assert_array_equal(stepper.output_row(0.3, x, u), model.output_row(0.3, x, u))
    # not a plain full row: handed to the checking methods (an actuator row, a list)
    act = u[:8].copy()
    np.testing.assert_array_equal(stepper.step_n(x, act, 0.0, 0.0005, 5),
                                  model.step_n(x, act, 0.0, 0.0005, 5))
    np.testing.assert_array_equal(stepper.rhs(0.0, x.tolist(), act), model.rhs(0.0, x, act))
    with pytest.raises(ValueError, match='state must have shape'):
        stepper.step_n(x[:5], u, 0.0, 0.0005, 1)
    # integer times and numpy step counts reuse the compiled kernel (no second signature)
    signatures = len(K.rk4_n.signatures)
    stepper.step_n(x, u, 0, 0.0005, np.int32(2))
    assert len(K.rk4_n.signatures) == signatures


def test_stepper_raises_divergence_with_the_bad_state_for_a_nonfinite_input():
    """A NaN the stepper does not check for still ends as a DivergenceError, never a NaN state."""
    model = UVMSModel(load_params())
    u = np.zeros(NU_INPUT)
    u[0] = float('nan')
    with pytest.raises(DivergenceError) as info:  # NaN forces: M(alpha) fails its pivot
        model.stepper().step_n(model.initial_state(), u, 0.0, 0.0005, 3)
    assert info.value.state_name and info.value.time == 0.0
