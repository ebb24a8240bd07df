# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Joint elements (docs/MODEL.md §4, §9.4-5): friction and Bouc-Wen passivity, rigid limit."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from uvms_sim_ros.model import forces as K
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model import load_params, UVMSModel


def test_stribeck_friction_is_passive_and_odd():
    model = UVMSModel(load_params())
    w = np.concatenate([-np.logspace(3, -8, 400), [0.0], np.logspace(-8, 3, 400)])
    f = np.array([K.friction_torque(model.kp.pf, v) for v in w])
    assert np.all(f * w >= 0.0)
    assert np.allclose(f, -f[::-1])
    p = model.params
    # slope at zero tends to (F_C + F_S) lambda / 2; Coulomb level at high speed
    # (the approach is very slow with the 0.1 exponent: 0.0038 at 1e-3 rad/s, docs/MODEL.md §4.4)
    assert K.friction_torque(model.kp.pf, 1e-3) / 1e-3 == pytest.approx(0.0038, abs=1e-4)
    assert K.friction_torque(model.kp.pf, 1e-30) / 1e-30 == pytest.approx(
        (p.F_C + p.F_S) * p.lambda_f / 2, rel=1e-2)
    assert K.friction_torque(model.kp.pf, 1e30) == pytest.approx(p.F_C, rel=1e-12)


def _bw_cycle(variant, amplitude, cycles=2):
    """Drive delta = A sin t; return (work in, change of storage, integrated dissipation)."""
    model = UVMSModel(load_params(overrides={'c_j': 0.0, 'bw_variant': variant}))
    pf, iw, p = model.kp.pf, model.kp.iw, model.params

    def f(t, y):
        d, dd = amplitude * math.sin(t), amplitude * math.cos(t)
        tau, zd = K.joint_torque(pf, iw, d, dd, y[0])
        z = y[0]
        diss = ((1 - p.bw_sigma) * p.k_l / p.bw_A * abs(z) ** p.bw_n
                * (p.bw_a * abs(dd) * abs(z) + p.bw_b * dd * z))
        return [zd, tau * dd, diss]
    T = 2 * math.pi * cycles
    s = solve_ivp(f, (0, T), [0.0, 0.0, 0.0], method='DOP853', rtol=1e-12, atol=1e-14)
    z, work, diss = s.y[:, -1]
    d_end = amplitude * math.sin(T)
    storage = (0.5 * p.bw_sigma * p.k_l * d_end ** 2
               + (1 - p.bw_sigma) * p.k_l * z ** 2 / (2 * p.bw_A))
    return work, storage, diss


@pytest.mark.parametrize('amplitude', [0.01, 0.1, 1.0])
def test_bouc_wen_is_passive_and_its_energy_balance_closes(amplitude):
    work, storage, diss = _bw_cycle('standard', amplitude)
    assert work - storage >= 0.0
    assert diss >= 0.0
    assert work - storage == pytest.approx(diss, abs=1e-8)


def test_paper_abs_z_variant_generates_energy_regression_guard():
    """Eq 19 as printed (|z_h|) is not passive: it must keep failing (docs/MODEL.md §4.3, §9.4)."""
    for amplitude in (0.1, 1.0):
        work, storage, _ = _bw_cycle('paper_abs', amplitude)
        assert work - storage < -1e-4


def test_bouc_wen_state_saturates_at_z_u():
    model = UVMSModel(load_params())
    p, pf, iw = model.params, model.kp.pf, model.kp.iw
    z_u = (p.bw_A / (p.bw_a + p.bw_b)) ** (1 / p.bw_n)
    assert z_u == pytest.approx(0.0889, abs=1e-4)
    s = solve_ivp(lambda t, y: [K.joint_torque(pf, iw, t, 1.0, y[0])[1]], (0, 5), [0.0],
                  rtol=1e-10, atol=1e-12)
    assert s.y[0, -1] == pytest.approx(z_u, rel=1e-6)


def _ee_run(joint, k_l):
    p = load_params(overrides={'coupling': 'fixed_base', 'joint': joint, 'k_l': k_l})
    model = UVMSModel(p)
    x = model.initial_state()
    ee = []
    for k in range(100):  # 10 s, EE sampled at 10 Hz, tau_beta = 0.01 sin 0.5 t
        u = np.zeros(L.NU_INPUT)
        t = k * 0.1
        u[6] = u[7] = 0.01 * math.sin(0.5 * t)
        x = model.step_n(x, u, t, None, 200)
        ee.append(model.outputs(t + 0.1, x, u).ee_position)
    return np.array(ee)


def test_rigid_joint_is_the_limit_of_a_stiff_torsional_joint():
    rigid = _ee_run('rigid', 0.6)
    rms = []
    for k_l in (10.0, 100.0):
        diff = np.linalg.norm(_ee_run('torsional', k_l) - rigid, axis=1)
        rms.append(float(np.sqrt(np.mean(diff ** 2))))
    assert rms[1] < rms[0] / 5.0
    assert rms[1] < 2e-5
    assert np.ptp(rigid[:, 0]) > 1e-3  # the arm really moved


def test_rigid_joint_reflects_rotor_inertia_n_squared():
    p = load_params(overrides={'coupling': 'fixed_base', 'joint': 'rigid', 'N': 10.0,
                               'hydrodynamics': False})
    model = UVMSModel(p)
    xa = model.initial_state()
    u = np.zeros(L.NU_INPUT)
    u[7] = 0.01  # motor 2 torque
    xd = model.rhs(0.0, xa, u)
    M = model.mass_matrix(xa)
    # reduced: (M_aa + N^2 J_a) alpha_dd = N tau_beta (at rest, no bias)
    Mr = M[6:8, 6:8] + np.diag(np.array(p.J_a) * p.N ** 2)
    expected = np.linalg.solve(Mr, [0.0, p.N * 0.01])
    assert xd[17:19] == pytest.approx(expected, rel=1e-10)
    assert xd[19:21] == pytest.approx(p.N * expected, rel=1e-10)
