# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The batch kernel: B systems in one call give what B separate models give.

Bit for bit where the batch steps a system with rk4_n; to rounding (and bit for bit the
same whatever the other systems and threads) where its lane kernel steps it.
"""

import numpy as np
import pytest
from uvms_sim_ros.errors import DivergenceError
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model import load_params, UVMSModel
from uvms_sim_ros.model.batch import BatchModel, stack_kernel_args
from uvms_sim_ros.model.lanes import ROUNDING_TOL

# every joint model, both presets, and every coupling mode (the decoupled ones carry 6 rows of
# hydrostatic points instead of 2: the one array whose shape differs)
MIXED = (
    ('default', {}),
    ('default', {'joint': 'rigid'}),
    ('default', {'joint': 'torsional', 'k_l': 0.05}),
    ('paper', {}),
    ('paper', {'joint': 'hysteretic', 'friction': True}),
    ('default', {'coupling': 'none'}),
    ('default', {'coupling': 'km'}),
    ('default', {'coupling': 'fixed_base', 'rotor': 'full'}),
)


#: which of MIXED the lane kernel steps (flexible joints, a floating base, Spong rotors)
MIXED_IN_LANES = [True, False, True, True, True, True, True, False]


def _params():
    return [load_params(preset=preset, overrides=over) for preset, over in MIXED]


def assert_same_states(got, want, lane, what):
    """Bit for bit (rk4_n), or within ROUNDING_TOL of the state's size (the lane kernel)."""
    if not lane:
        assert np.array_equal(got, want), what
        return
    err = float(np.max(np.abs(got - want)))
    assert err <= ROUNDING_TOL * max(1.0, float(np.max(np.abs(want)))), f'{what}: {err:.3g}'


def _inputs(b):
    u = np.zeros((b, L.NU_INPUT))
    u[:, 0] = np.linspace(-20.0, 20.0, b)   # surge force, N
    u[:, 6] = 0.1                           # motor torques, N m
    u[:, 7] = np.linspace(0.0, 0.08, b)
    u[:, 8] = 0.05                          # current x, m/s
    return u


def test_shapes_that_differ_between_presets_are_only_the_hydrostatic_points():
    kps = [UVMSModel(p).kp for p in _params()]
    for name in ('pf', 'iw', 'inert', 'jr', 'hsl'):
        assert len({getattr(kp, name).shape for kp in kps}) == 1, name
    assert sorted({kp.hs.shape for kp in kps}) == [(2, 4), (6, 4)]
    args = stack_kernel_args(kps)
    assert args.hs.shape == (len(kps), 24)
    assert sorted(set(args.nhs.tolist())) == [2, 6]


@pytest.mark.parametrize('threads', [1, 2, 3])
def test_mixed_batch_is_bit_for_bit_the_separate_models(threads):
    params = _params()
    u = _inputs(len(params))
    with BatchModel(params, threads=threads) as batch:
        x = batch.initial_states()
        t = 0.0
        for _ in range(3):  # three control periods of 40 steps
            x, status = batch.step_n(x, u, t, n=40)
            t += 40 * batch.dt_default
        assert status.ok().all()
        assert batch.in_lanes.tolist() == MIXED_IN_LANES
    for k, p in enumerate(params):
        model = UVMSModel(p)
        xs, t = model.initial_state(), 0.0
        for _ in range(3):
            xs = model.step_n(xs, u[k], t, n=40)
            t += 40 * model.dt_default
        assert_same_states(x[k], xs, MIXED_IN_LANES[k], f'system {k} {MIXED[k]}')


def test_input_rows_per_step_match_step_seq():
    params = _params()[:4]
    rng = np.random.default_rng(7)
    us = rng.normal(0.0, 0.05, size=(len(params), 30, L.NU_INPUT))
    with BatchModel(params, threads=2) as batch:
        x, status = batch.step_n(batch.initial_states(), us, 0.25, n=30)
    assert status.ok().all()
    assert batch.in_lanes[0], 'the default preset is in a lane group'
    for k, p in enumerate(params):
        model = UVMSModel(p)
        # every row has current rates: a lane group hands such a call to rk4_n, bit for bit
        assert np.array_equal(model.step_seq(model.initial_state(), us[k], 0.25), x[k])


def test_a_diverging_system_is_reported_and_the_others_go_on():
    params = _params()[:5]
    u = _inputs(len(params))
    u[1, 6] = 1e12  # absurd motor torque: system 1 diverges
    u[3, 6] = 1e12
    with BatchModel(params, threads=2) as batch:
        x0 = batch.initial_states()
        x1, status = batch.step_n(x0, u, 0.0, n=2000)
        failed = status.status.copy()
        x2, status = batch.step_n(x1, u, 1.0, n=10)
        assert np.array_equal(status.status, failed), 'a failed system stays failed'
        assert np.array_equal(x2[1], x1[1]) and np.array_equal(x2[3], x1[3]), 'skipped'
    assert failed.tolist() == [0, 1, 0, 1, 0]
    for k in (1, 3):
        with pytest.raises(DivergenceError) as info:
            UVMSModel(params[k]).step_n(x0[k], u[k], 0.0, n=2000)
        assert info.value.state_name == L.STATE_NAMES[status.state_index[k]]
        assert info.value.time == status.time[k]
        assert info.value.state_name in status.describe(k)
    for k in (0, 2, 4):
        model = UVMSModel(params[k])
        xs = model.step_n(model.step_n(x0[k], u[k], 0.0, n=2000), u[k], 1.0, n=10)
        assert_same_states(x2[k], xs, MIXED_IN_LANES[k], f'system {k}')
        assert status.describe(k) == ''


def test_reset_status_lets_a_failed_system_step_again():
    p = load_params()
    u = np.zeros(L.NU_INPUT)
    with BatchModel([p, p], threads=1) as batch:
        x0 = batch.initial_states()
        bad = np.tile(u, (2, 1))
        bad[0, 6] = 1e12
        batch.step_n(x0, bad, 0.0, n=2000)
        assert batch.status.ok().tolist() == [False, True]
        assert batch.in_lanes.tolist() == [False, True], 'the failed system left its group'
        batch.reset_status()
        assert batch.in_lanes.tolist() == [True, True]
        x, status = batch.step_n(x0, u, 0.0, n=5)
        assert status.ok().all()
        assert_same_states(x[0], UVMSModel(p).step_n(x0[0], u, 0.0, n=5), True, 'system 0')


def test_actuator_only_inputs_take_each_systems_own_current_as_step_n_does():
    """(8,), (B, 8) and (B, m, 8) inputs: each system's current completes them, bit for bit."""
    params = [load_params(overrides={'current': [0.05, 0.0, 0.0]}),
              load_params(overrides={'current_model': 'gauss_markov', 'current': [0.2, 0.0, 0.0],
                                     'current_seed': 3, 'current_gm_tau': 0.5,
                                     'current_gm_sigma_speed': 0.1,
                                     'current_gm_period': 0.005}),
              load_params(overrides={'current': [0.0, -0.1, 0.0]})]
    models = [UVMSModel(p) for p in params]
    act = _inputs(3)[:, :L.NU_ACTUATOR]
    with BatchModel(params, threads=2) as batch:
        lane = batch.in_lanes.tolist()
        assert lane == [True, False, True], 'a current that changes: rk4_n'
        x0 = batch.initial_states()
        got, status = batch.step_n(x0, act, 0.1, None, 20)
        assert status.ok().all()
        for b, model in enumerate(models):
            assert_same_states(got[b], model.step_n(x0[b], act[b], 0.1, None, 20), lane[b], b)
        assert not np.array_equal(got[0], got[2]), 'each system ran in its own current'
        got, _ = batch.step_n(x0, act[0], 0.0, None, 7)   # one row for all
        for b, model in enumerate(models):
            assert_same_states(got[b], model.step_n(x0[b], act[0], 0.0, None, 7), lane[b], b)
        seq = np.repeat(act[:, None, :], 12, axis=1)
        seq[:, :, 7] = np.sin(np.arange(12) * 0.3) * 0.02          # one row per step
        got, _ = batch.step_n(x0, seq, 0.2, None, 12)
        for b, model in enumerate(models):
            assert_same_states(got[b], model.step_seq(x0[b], seq[b], 0.2), lane[b], b)
        bad = act.copy()
        bad[2, 3] = np.inf
        with pytest.raises(ValueError, match=f'input {L.INPUT_NAMES[3]} of system 2'):
            batch.step_n(x0, bad, 0.0)


def test_bad_arguments_are_rejected_by_name():
    p = load_params()
    with BatchModel([p, p], threads=2) as batch:
        x = batch.initial_states()
        with pytest.raises(ValueError, match='states must have shape'):
            batch.step_n(x[:1], np.zeros(L.NU_INPUT), 0.0)
        with pytest.raises(ValueError, match='inputs must have shape'):
            batch.step_n(x, np.zeros((3, L.NU_INPUT)), 0.0)
        u = np.zeros((2, L.NU_INPUT))
        u[1, 4] = np.nan
        with pytest.raises(ValueError, match=f'input {L.INPUT_NAMES[4]} of system 1'):
            batch.step_n(x, u, 0.0)
        with pytest.raises(ValueError, match='dt'):
            batch.step_n(x, np.zeros(L.NU_INPUT), 0.0, dt=-1.0)
    with pytest.raises(ValueError, match='at least one system'):
        stack_kernel_args([])


def test_the_error_of_a_failed_system_is_the_one_the_single_model_raises():
    p = load_params()
    u = np.zeros((2, L.NU_INPUT))
    u[1, 6] = 1e12
    with BatchModel([p, p], threads=1) as batch:
        x, status = batch.step_n(batch.initial_states(), u, 0.0, n=2000)
    assert status.error(0, x) is None
    with pytest.raises(DivergenceError) as info:
        UVMSModel(p).step_n(UVMSModel(p).initial_state(), u[1], 0.0, n=2000)
    err = status.error(1, x)
    assert isinstance(err, DivergenceError) and str(err) == str(info.value)
    assert (err.state_name, err.time) == (info.value.state_name, info.value.time)
