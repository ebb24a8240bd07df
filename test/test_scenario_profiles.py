# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Input profiles of scenarios: values, vectorisation, constancy and validation."""

import dataclasses
import math

import numpy as np
import pytest
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.scenario.profiles import Constant, profile_from_mapping, Ramp, Sine, Step, Table


def test_constant_scalar_and_vector():
    p = profile_from_mapping(0.1)
    assert isinstance(p, Constant)
    assert p.value(3.0) == 0.1
    assert isinstance(p.value(3.0), float)
    np.testing.assert_array_equal(p.value(np.array([0.0, 1.0])), [0.1, 0.1])
    assert p.constant_over(0.0, 100.0)


def test_step_switches_at_t0_inclusive():
    p = profile_from_mapping({'type': 'step', 't0': 1.0, 'before': 0.0, 'after': 2.0})
    np.testing.assert_array_equal(p.value(np.array([0.0, 0.999, 1.0, 5.0])), [0, 0, 2, 2])
    assert p.constant_over(0.0, 0.999)
    assert not p.constant_over(0.5, 1.0)
    assert p.constant_over(1.0, 3.0)


def test_ramp_interpolates_and_holds():
    p = profile_from_mapping({'type': 'ramp', 't0': 1.0, 't1': 3.0, 'from': 0.0, 'to': 4.0})
    np.testing.assert_allclose(p.value(np.array([0.0, 1.0, 2.0, 3.0, 9.0])), [0, 0, 2, 4, 4])
    assert p.constant_over(3.0, 10.0)
    assert p.constant_over(0.0, 1.0)
    assert not p.constant_over(2.0, 2.5)


def test_sine_value():
    p = profile_from_mapping({'type': 'sine', 'amplitude': 0.01, 'omega': 0.5})
    t = np.linspace(0.0, 10.0, 7)
    np.testing.assert_allclose(p.value(t), 0.01 * np.sin(0.5 * t))
    q = Sine(amplitude=2.0, omega=1.0, phase=math.pi / 2, offset=1.0)
    assert q.value(0.0) == pytest.approx(3.0)
    assert not q.constant_over(0.0, 0.1)


def test_table_piecewise_linear():
    p = profile_from_mapping({'type': 'table', 'points': [[0, 0], [1, 1], [3, 1], [4, 0]]})
    np.testing.assert_allclose(p.value(np.array([-1.0, 0.5, 2.0, 3.5, 10.0])),
                               [0, 0.5, 1, 0.5, 0])
    assert p.constant_over(1.0, 3.0)
    assert not p.constant_over(0.5, 2.0)
    assert isinstance(p, Table)


@pytest.mark.parametrize('spec, words', [
    ({'type': 'sinus', 'amplitude': 1}, "'sinus' unknown"),
    ({'amplitude': 1}, "needs 'type'"),
    ({'type': 'sine', 'amplitude': 1}, "missing key 'omega'"),
    ({'type': 'sine', 'amplitude': 1, 'omega': 1, 'freq': 2}, "unknown key 'freq'"),
    ({'type': 'sine', 'amplitude': 1, 'omega': -1}, "'omega' must be >= 0"),
    ({'type': 'step', 't0': 'soon', 'before': 0, 'after': 1}, "'t0' must be a number"),
    ({'type': 'ramp', 't0': 2, 't1': 1, 'from': 0, 'to': 1}, "'t1' (1.0 s) must be greater"),
    ({'type': 'table', 'points': []}, 'non-empty list'),
    ({'type': 'table', 'points': [[0, 1], [0, 2]]}, 'strictly increasing'),
    ({'type': 'table', 'points': [[0, 1, 2]]}, 'points[0] must be a [t, value] pair'),
    ({'type': 'constant', 'value': float('nan')}, 'must be finite'),
    ('0.1', 'must be a number or a mapping'),
    (True, 'must be a number or a mapping'),
])
def test_bad_profiles_rejected_by_name(spec, words):
    with pytest.raises(ConfigError) as info:
        profile_from_mapping(spec)
    assert words in str(info.value)


def test_profiles_are_frozen():
    p = Step(t0=1.0, before=0.0, after=1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.t0 = 2.0
    assert Ramp(0.0, 1.0, 0.0, 1.0).to_mapping()['to'] == 1.0
