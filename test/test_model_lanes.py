# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The batch's lane kernel: rk4_n's states to rounding, for every switch it takes.

A lane's states depend on its own system only: not on the other systems of its group or of
the batch, not on the number of threads, not on a neighbour that diverges.
"""

import numpy as np
import pytest
from test_model_batch import assert_same_states
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model import load_params, UVMSModel
from uvms_sim_ros.model.batch import BatchModel
from uvms_sim_ros.model.lanes import LANES, lanes_supported

#: configurations the lane kernel takes: every switch it handles, on and off
TAKEN = (
    {},
    {'joint': 'torsional'},
    {'hydrodynamics': False},
    {'quadratic_drag': False},
    {'viv_hull': False, 'viv_links': True},
    {'friction': False},
    {'gear': 'paper'},
    {'bw_variant': 'paper_abs'},
    {'vehicle_buoyancy': 'geometric', 'link_buoyancy': 'geometric',
     'hull_added_mass_coriolis': False},
    {'coupling': 'none'},
    {'coupling': 'km'},
    {'coupling': 'km', 'joint': 'torsional', 'friction': False},
    {'coupling': 'none', 'hydrodynamics': False},
    {'coupling': 'fixed_base'},
    {'coupling': 'fixed_base', 'joint': 'torsional', 'viv_links': True},
)
#: configurations it leaves to rk4_n
LEFT = (
    {'joint': 'rigid'},
    {'rotor': 'full'},
    {'coupling': 'fixed_base', 'joint': 'rigid'},
    {'coupling': 'fixed_base', 'rotor': 'full'},
    {'coupling': 'none', 'rotor': 'full'},
    {'viv_formula': 'paper'},
    {'current_profile': 'profile.yaml'},
)


def _moving(b, seed=0):
    """B states away from rest (speeds, angles, hysteresis, VIV phases) and held inputs."""
    rng = np.random.default_rng(seed)
    x = np.tile(UVMSModel(load_params()).initial_state(), (b, 1))
    x[:, L.X_NU:L.X_NU + 6] += rng.normal(0.0, 0.2, (b, 6))
    x[:, L.X_ALPHA:L.X_ALPHA + 2] += rng.normal(0.0, 0.3, (b, 2))
    x[:, L.X_BETA:L.X_BETA + 2] += rng.normal(0.0, 0.3, (b, 2))
    x[:, L.X_ALPHA_DOT:L.X_ALPHA_DOT + 4] += rng.normal(0.0, 0.5, (b, 4))
    x[:, L.X_ZH:L.X_ZH + 2] += rng.normal(0.0, 0.1, (b, 2))
    x[:, L.X_PHASE:L.X_PHASE + 3] += rng.uniform(0.0, 6.0, (b, 3))
    u = np.zeros((b, L.NU_INPUT))
    u[:, :6] = rng.normal(0.0, 20.0, (b, 6))
    u[:, 6:8] = rng.normal(0.0, 0.1, (b, 2))
    u[:, 8:11] = rng.normal(0.0, 0.3, (b, 3))
    return x, u


@pytest.mark.parametrize('over', TAKEN, ids=[str(o) or 'default' for o in TAKEN])
def test_the_lane_kernel_gives_rk4_n_states_to_rounding(over):
    p = load_params(overrides=over)
    assert lanes_supported(UVMSModel(p).kp.iw), over
    b = LANES + 3  # a full group and one that is not
    x0, u = _moving(b)
    with BatchModel([p] * b, threads=1) as batch:
        assert batch.in_lanes.all()
        x, status = batch.step_n(x0, u, 0.0, n=300)
    assert status.ok().all()
    model = UVMSModel(p)
    for k in range(b):
        want = model.step_n(x0[k], u[k], 0.0, n=300)
        assert not np.array_equal(want, x0[k])
        assert_same_states(x[k], want, True, f'{over} system {k}')


@pytest.mark.parametrize('over', LEFT, ids=[str(o) for o in LEFT])
def test_other_configurations_are_left_to_rk4_n_bit_for_bit(over, tmp_path):
    if 'current_profile' in over:
        (tmp_path / 'profile.yaml').write_text('[[-10.0, 0.0, 0.0, 0.0], [0.0, 0.2, 0.0, 0.0]]\n')
        over = {'current_model': 'profile', 'current_profile': str(tmp_path / 'profile.yaml')}
    p = load_params(overrides=over)
    x0, u = _moving(3)
    with BatchModel([p] * 3, threads=1) as batch:
        assert not batch.in_lanes.any(), over
        x, status = batch.step_n(x0, u, 0.0, n=50)
    model = UVMSModel(p)
    for k in range(3):
        if status.ok()[k]:
            assert np.array_equal(x[k], model.step_n(x0[k], u[k], 0.0, n=50))


def test_a_lane_does_not_depend_on_the_other_systems_or_the_threads():
    p = load_params()
    x0, u = _moving(2 * LANES + 5, seed=3)
    with BatchModel([p], threads=1) as alone:
        want, _ = alone.step_n(x0[:1], u[:1], 0.0, n=200)
    others = [load_params(overrides={'k_l': 0.02 + 0.01 * k}) for k in range(2 * LANES + 4)]
    others[LANES + 1] = load_params(overrides={'joint': 'rigid'})  # a single among them
    for threads in (1, 2, 3):
        for pos in (0, LANES - 1, LANES + 2):
            systems = list(others)
            systems.insert(pos, p)
            xs = np.roll(x0, pos, axis=0)
            xs[pos] = x0[0]
            us = np.roll(u, pos, axis=0)
            us[pos] = u[0]
            with BatchModel(systems, threads=threads) as batch:
                got, status = batch.step_n(xs, us, 0.0, n=200)
            assert status.ok().all()
            assert np.array_equal(got[pos], want[0]), (threads, pos)


@pytest.mark.parametrize('size, bad', [(LANES, 3), (3, 2)], ids=['full group', 'last of 3'])
def test_a_diverging_neighbour_leaves_the_other_lanes_as_they_were(size, bad):
    """Also when the failed system is the one the unused lanes of its group repeat."""
    p = load_params()
    x0, u = _moving(size)
    with BatchModel([p] * size, threads=1) as batch:
        calm, _ = batch.step_n(x0, u, 0.0, n=400)
        calm2, _ = batch.step_n(calm, u, 1.0, n=10)
    torque = u.copy()
    torque[bad, 6] = 1e12  # an absurd motor torque: system bad diverges
    with BatchModel([p] * size, threads=1) as batch:
        got, status = batch.step_n(x0, torque, 0.0, n=400)
        assert status.ok().tolist() == [k != bad for k in range(size)]
        assert 'diverged' in status.describe(bad)
        assert not batch.in_lanes[bad] and batch.in_lanes.sum() == size - 1
        # the error is the one the model alone raises, at the same time
        with pytest.raises(Exception) as info:
            UVMSModel(p).step_n(x0[bad], torque[bad], 0.0, n=400)
        assert str(status.error(bad, got)) == str(info.value)
        later, _ = batch.step_n(got, u, 1.0, n=10)
        assert np.array_equal(later[bad], got[bad]), 'a failed system is skipped'
    for k in range(size):
        if k != bad:
            assert np.array_equal(got[k], calm[k]), k
            assert np.array_equal(later[k], calm2[k]), (k, 'the call after')


def test_a_current_rate_sends_only_its_own_system_to_rk4_n():
    p = load_params()
    x0, u = _moving(LANES)
    rows = np.repeat(u[:, None, :], 5, axis=1)
    with BatchModel([p] * LANES, threads=1) as batch:
        calm, _ = batch.step_n(x0, rows, 0.0, n=5)
        rows[2, :, L.IU_CURRENT_RATE] = 0.3  # system 2's water accelerates
        got, status = batch.step_n(x0, rows, 0.0, n=5)
    assert status.ok().all()
    model = UVMSModel(p)
    assert np.array_equal(got[2], model.step_seq(x0[2], rows[2], 0.0)), 'rk4_n, bit for bit'
    for k in range(LANES):
        if k != 2:
            assert np.array_equal(got[k], calm[k]), k
