# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Model structure: mass matrix, textbook blocks, kinematics, frames (docs/MODEL.md §1-3, §9)."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model import load_params, UVMSModel
from uvms_sim_ros.model.kernel_data import geometry
from uvms_sim_ros.model.rotations import euler_to_quat, quat_to_rot, rot_to_euler


def _state(model, alpha, rng=None):
    x = model.initial_state()
    x[L.ALPHA] = alpha
    x[L.BETA] = np.asarray(alpha) * model.params.N
    return x


@pytest.mark.parametrize('rotor', ['spong', 'full'])
def test_mass_matrix_symmetric_positive_definite_for_any_alpha(rotor):
    model = UVMSModel(load_params(overrides={'rotor': rotor}))
    rng = np.random.default_rng(1)
    for _ in range(50):
        alpha = rng.uniform(-math.pi, math.pi, 2)
        M = model.mass_matrix(_state(model, alpha))
        assert np.allclose(M, M.T, atol=1e-12)
        assert np.linalg.eigvalsh(M).min() > 0.0


def test_fixed_base_block_is_the_textbook_two_link_form():
    p = load_params(overrides={'coupling': 'fixed_base', 'hydrodynamics': False})
    model = UVMSModel(p)
    m1, m2 = p.m_link
    l1 = p.l_link[0]
    lc1, lc2 = p.l_c
    I1, I2 = p.I_link
    for a2 in (0.0, 0.7, -2.1, math.pi):
        M = model.mass_matrix(_state(model, [0.3, a2]))
        c2 = math.cos(a2)
        m11 = (I1 + I2 + m1 * lc1 ** 2 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2)
               + p.J_a[1] + p.m_a[1] * l1 ** 2)
        m12 = I2 + m2 * (lc2 ** 2 + l1 * lc2 * c2)
        m22 = I2 + m2 * lc2 ** 2
        assert M[6, 6] == pytest.approx(m11, rel=1e-12)
        assert M[6, 7] == pytest.approx(m12, rel=1e-12)
        assert M[7, 7] == pytest.approx(m22, rel=1e-12)
        assert M[8, 8] == pytest.approx(p.J_a[0])
        assert M[9, 9] == pytest.approx(p.J_a[1])


def test_hull_block_is_rigid_body_plus_antonelli_added_mass():
    p = load_params(overrides={'coupling': 'none'})
    geo = geometry(p)
    assert geo.hull_volume == pytest.approx(0.05400, rel=1e-3)
    assert geo.weight == pytest.approx(529.4, abs=0.1)
    assert p.rho * p.g * geo.hull_volume == pytest.approx(529.7, abs=0.1)
    assert geo.hull_added_mass == pytest.approx((5.40, 54.0, 54.0, 0.0, 5.445, 5.445), rel=2e-3)
    assert geo.weight * p.r_b[2] == pytest.approx(7.94, abs=0.01)


def test_end_effector_at_initial_configuration():
    model = UVMSModel(load_params())
    x = model.initial_state()
    out = model.outputs(0.0, x, np.zeros(L.NU_INPUT))
    assert out.ee_position == pytest.approx([0.25, 0.0, -0.525], abs=1e-12)


def test_enu_flu_round_trip_is_identity():
    model = UVMSModel(load_params())
    rng = np.random.default_rng(2)
    for _ in range(200):
        e = rng.uniform([-math.pi, -1.5, -math.pi], [math.pi, 1.5, math.pi])
        q = euler_to_quat(*e)
        R = quat_to_rot(q)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
        # independent reference: R = Rz(psi) Ry(theta) Rx(phi), intrinsic ZYX (REP-103 RPY)
        ref = Rotation.from_euler('ZYX', [e[2], e[1], e[0]]).as_matrix()
        assert np.allclose(R, ref, atol=1e-12)
        assert np.allclose(rot_to_euler(R), e, atol=1e-9)
        x = model.initial_state()
        x[L.Q] = q
        out = model.outputs(0.0, x, np.zeros(L.NU_INPUT))
        assert np.allclose(out.euler, e, atol=1e-9)
        qx = out.quaternion  # ROS order (x, y, z, w), w >= 0
        assert qx[3] >= 0.0
        assert np.allclose(Rotation.from_quat(qx).as_matrix(), R, atol=1e-12)
    # R = Rz(psi) Ry(theta) Rx(phi): positive pitch turns the nose (i_v) down in ENU
    R = quat_to_rot(euler_to_quat(0.0, 0.3, 0.0))
    assert R[2, 0] == pytest.approx(-math.sin(0.3))


def test_reported_euler_follow_the_integrated_quaternion():
    model = UVMSModel(load_params(overrides={'coupling': 'none', 'viv_hull': False}))
    x = model.initial_state()
    u = np.zeros(L.NU_INPUT)
    u[5] = 1.0  # yaw torque
    x = model.step_n(x, u, 0.0, None, 2000)
    out = model.outputs(1.0, x, u)
    assert out.euler[2] > 0.05  # positive yaw about +k (up): nose toward +j
    q = out.quaternion
    assert np.allclose(rot_to_euler(quat_to_rot(np.array([q[3], *q[:3]]))), out.euler)
    # the hanging arm's product of inertia J_xz couples yaw into roll, but only weakly
    assert abs(out.euler[0]) < 0.2 * out.euler[2]
