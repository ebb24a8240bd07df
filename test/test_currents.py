# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Sea currents (docs/MODEL.md §3.2-§3.3): the current parameter, models, fluid acceleration."""

import numpy as np
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model import load_params, UVMSModel
from uvms_sim_ros.scenario.loader import loads_scenario
from uvms_sim_ros.scenario.runner import run_scenario

VC = [0.05, 0.0, 0.0]


def test_model_honours_the_current_parameter_with_actuator_inputs():
    """An actuator-only input takes the model's current: the vehicle drifts with it."""
    model = UVMSModel(load_params(overrides={'current': VC, 'viv_hull': False}))
    x = model.step_n(model.initial_state(), np.zeros(L.NU_ACTUATOR), 0.0, None, 4000)
    full = np.zeros(L.NU_INPUT)
    full[L.U_CURRENT] = VC
    ref = model.step_n(model.initial_state(), full, 0.0, None, 4000)
    np.testing.assert_array_equal(x, ref)
    assert x[L.X_NU] > 1e-3
    seq = model.step_seq(model.initial_state(), np.zeros((4000, L.NU_ACTUATOR)), 0.0)
    np.testing.assert_array_equal(seq, ref)
    row = model.output_row(0.0, x, np.zeros(L.NU_ACTUATOR))
    np.testing.assert_array_equal(row, model.output_row(0.0, x, full))


def test_scenario_override_current_moves_the_vehicle():
    """A scenario that sets ``current`` in its overrides runs in that current."""
    sc = loads_scenario("""
name: drift
title: drift
figure: t
claim: the current moves the vehicle
preset: paper
overrides: {coupling: none, viv_hull: false, current: [0.05, 0.0, 0.0]}
duration: 2.0
output_rate: 10.0
variants:
  - {name: a}
  - {name: b, inputs: {current_y: 0.05}}
check: []
""")
    run = run_scenario(sc)
    x = run['a']['x']
    assert x[-1] > 1e-3, 'the override current pushes the vehicle along +x'
    b = run['b']
    assert abs(b['x'][-1]) < 0.01 * x[-1] and b['y'][-1] > 1e-3, \
        'a variant that drives a current channel states the whole current'
