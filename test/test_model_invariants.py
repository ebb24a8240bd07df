# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Physics invariants of docs/MODEL.md §9: energy, energy budget, momentum, Galilean invariance."""

import math

import numpy as np
import pytest
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model import load_params, UVMSModel
from uvms_sim_ros.model.reference import integrate_reference, integrate_rk4
from uvms_sim_ros.model.rotations import quat_to_rot

#: switches that remove every dissipative and active element (docs/MODEL.md §9.1)
CONSERVATIVE = {'hull_damping': [0.0] * 6, 'quadratic_drag': False, 'viv_hull': False,
                'viv_links': False, 'friction': False, 'c_j': 0.0, 'c_alpha': [0.0, 0.0],
                'c_beta': [0.0, 0.0], 'hull_added_mass_coriolis': True, 'joint': 'torsional'}


def _excited_state(model):
    """Return a state with every velocity nonzero and the joints deflected."""
    x = model.initial_state()
    x[L.NU] = [0.05, -0.03, 0.02, 0.1, -0.08, 0.12]
    x[L.ALPHA_DOT] = [0.4, -0.6]
    x[L.BETA_DOT] = [0.2, 0.5]
    x[L.BETA] += [0.05, -0.04]
    return x


@pytest.mark.parametrize('extra', [
    {},
    {'rotor': 'full'},
    {'N': 10.0},
    {'coupling': 'km', 'k_m': 0.1, 'hull_added_mass_coriolis': True},
    {'joint': 'hysteretic', 'bw_sigma': 1.0},
    {'link_buoyancy': 'geometric', 'vehicle_buoyancy': 'geometric'},
])
def test_energy_is_conserved_without_dissipation(extra):
    p = load_params(overrides={**CONSERVATIVE, **extra})
    model = UVMSModel(p)
    x0 = _excited_state(model)
    u = np.zeros(L.NU_INPUT)
    t = np.linspace(0.0, 10.0, 11)
    xs = integrate_reference(model, x0, t, u, method='DOP853', rtol=1e-12, atol=1e-12,
                             max_step=0.01)
    e = np.array([model.energy(xk) for xk in xs])
    assert np.max(np.abs(e - e[0])) <= 1e-8, e - e[0]


def test_energy_with_paper_gearing_is_not_conserved_for_n_not_1():
    """Regression guard for docs/MODEL.md §4.2: eq 16 without 1/N injects power for N != 1."""
    p = load_params(overrides={**CONSERVATIVE, 'N': 10.0, 'gear': 'paper'})
    model = UVMSModel(p)
    x0 = _excited_state(model)
    t = np.linspace(0.0, 2.0, 3)
    xs = integrate_reference(model, x0, t, np.zeros(L.NU_INPUT), method='DOP853', rtol=1e-11,
                             atol=1e-12, max_step=0.01)
    e = [model.energy(xk) for xk in xs]
    assert abs(e[-1] - e[0]) > 1e-4


def test_rk4_energy_drift_at_default_step_is_small():
    model = UVMSModel(load_params(overrides=CONSERVATIVE))
    x0 = _excited_state(model)
    _, xs = integrate_rk4(model, x0, 10.0, model.dt_default, np.zeros(L.NU_INPUT), every=2000)
    e = np.array([model.energy(xk) for xk in xs])
    assert np.max(np.abs(e - e[0])) <= 1e-8


@pytest.mark.parametrize('joint', ['hysteretic', 'torsional', 'rigid'])
def test_energy_budget_with_dissipation_never_exceeds_input_work(joint):
    """dE/dt <= input power (docs/MODEL.md §9.2): friction, hysteresis, damping, drag dissipate."""
    p = load_params(overrides={'joint': joint, 'viv_hull': False,
                               'hull_added_mass_coriolis': True})
    model = UVMSModel(p)
    dt = model.dt_default
    x = _excited_state(model)
    if joint == 'rigid':
        x[L.BETA] = x[L.ALPHA] * p.N
        x[L.BETA_DOT] = x[L.ALPHA_DOT] * p.N
    e0 = model.energy(x)
    work = 0.0
    budget = []
    for k in range(4000):
        t = k * dt
        u = np.zeros(L.NU_INPUT)
        u[0], u[4], u[5] = 2.0 * math.sin(3 * t), 0.5, -0.3
        u[6], u[7] = 0.05 * math.cos(2 * t), 0.03

        def power(xx, uu=u):
            return float(uu[0:3] @ xx[11:14] + uu[3:6] @ xx[14:17] + uu[6:8] @ xx[19:21])
        p0 = power(x)
        x = model.step(x, u, t, dt)
        work += 0.5 * dt * (p0 + power(x))
        if k % 200 == 199:
            budget.append(model.energy(x) - e0 - work)
    budget = np.array(budget)
    assert np.all(budget <= 1e-6), budget
    assert budget[-1] < -1e-3  # something was dissipated
    assert np.all(np.diff(budget) <= 1e-6)  # dissipation is monotone


def _momenta(model, x):
    """World linear momentum R p_v and angular momentum R p_w + p x R p_v (docs/MODEL.md §9.3)."""
    M = model.mass_matrix(x)
    pz = M @ x[L.ZETA]
    R = quat_to_rot(x[L.Q])
    lin = R @ pz[0:3]
    ang = R @ pz[3:6] + np.cross(x[L.P], lin)
    return lin, ang


@pytest.mark.parametrize('rotor', ['spong', 'full'])
def test_world_momentum_is_conserved_under_internal_torques(rotor):
    p = load_params(overrides={**CONSERVATIVE, 'g': 0.0, 'rotor': rotor,
                               'joint': 'hysteretic', 'c_j': 0.2, 'friction': True,
                               'c_alpha': [0.02, 0.02], 'c_beta': [0.02, 0.02]})
    model = UVMSModel(p)
    x0 = _excited_state(model)
    t = np.linspace(0.0, 5.0, 6)

    def u(tt):
        v = np.zeros(L.NU_INPUT)
        v[6], v[7] = 0.1 * math.sin(2 * tt), -0.05
        return v
    xs = integrate_reference(model, x0, t, u, method='DOP853', rtol=1e-12, atol=1e-13,
                             max_step=0.005)
    lin0, ang0 = _momenta(model, xs[0])
    assert np.linalg.norm(lin0) > 1.0 and np.linalg.norm(ang0) > 0.1
    for xk in xs[1:]:
        lin, ang = _momenta(model, xk)
        assert np.max(np.abs(lin - lin0)) <= 1e-9
        assert np.max(np.abs(ang - ang0)) <= 1e-9


def test_constant_current_is_a_galilean_frame_shift():
    """A uniform current equals still water seen from a frame moving with the water (§3.2)."""
    vc = np.array([0.05, -0.03, 0.02])
    base = {'viv_hull': False, 'hull_added_mass_coriolis': True}
    still = UVMSModel(load_params(overrides=base))
    moving = UVMSModel(load_params(overrides={**base, 'current': list(vc)}))
    xa = _excited_state(still)
    xb = xa.copy()
    xb[L.NU][0:3] = xa[L.NU][0:3] + quat_to_rot(xa[L.Q]).T @ vc
    ua = np.zeros(L.NU_INPUT)
    ua[0], ua[6] = 1.0, 0.05
    ub = ua.copy()
    ub[8:11] = vc
    T, n = 4.0, 8000
    xa = still.step_n(xa, ua, 0.0, None, n)
    xb = moving.step_n(xb, ub, 0.0, None, n)
    assert np.allclose(xb[L.P], xa[L.P] + vc * T, atol=1e-9)
    assert np.allclose(xb[L.Q], xa[L.Q], atol=1e-10)
    assert np.allclose(xb[7:11], xa[7:11], atol=1e-10)
    rel_b = xb[L.NU][0:3] - quat_to_rot(xb[L.Q]).T @ vc
    assert np.allclose(rel_b, xa[L.NU][0:3], atol=1e-10)


def test_free_neutral_vehicle_drifts_with_the_current():
    """The Galilean check of docs/MODEL.md §9.6: from rest, the vehicle speeds up to V_c."""
    vc = [0.05, 0.0, 0.0]
    model = UVMSModel(load_params(overrides={'current': vc, 'viv_hull': False}))
    x = model.initial_state()
    u = np.zeros(L.NU_INPUT)
    u[8:11] = vc
    speeds = []
    for _ in range(6):  # 6 x 10 s
        x = model.step_n(x, u, 0.0, None, 20000)
        speeds.append(x[11])
    # quadratic drag pulls the surge speed up to the current, from below, monotonically
    assert np.all(np.diff(speeds) > 0.0)
    assert 0.6 * vc[0] < speeds[-1] < vc[0]
    assert abs(x[12]) < 1e-9  # no sway by symmetry; the arm's drag pitches and heaves a little
    assert abs(x[13]) < 0.05 * vc[0]
