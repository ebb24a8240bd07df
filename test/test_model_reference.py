# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The SciPy reference integration keeps the quaternion on the unit sphere (docs/MODEL.md §9)."""

import numpy as np
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model import load_params, UVMSModel
from uvms_sim_ros.model.reference import integrate_reference


def test_reference_states_have_unit_quaternions():
    """Guards the renormalisation: at loose tolerances the raw norm drifts by ~1e-12 in 20 s."""
    model = UVMSModel(load_params(overrides={'viv_hull': False}))
    x0 = model.initial_state()
    x0[L.NU] = [0.05, -0.03, 0.02, 0.1, -0.08, 0.12]
    x0[L.ALPHA_DOT] = [0.4, -0.6]
    xs = integrate_reference(model, x0, np.linspace(0.0, 20.0, 5), np.zeros(L.NU_INPUT),
                             rtol=1e-5, atol=1e-7)
    norms = np.linalg.norm(xs[:, L.Q], axis=1)
    assert np.max(np.abs(norms - 1.0)) <= 4e-16, norms - 1.0
    # the attitude still moved: the check is not trivially satisfied by a frozen quaternion
    assert np.max(np.abs(xs[-1, L.Q] - xs[0, L.Q])) > 0.1
