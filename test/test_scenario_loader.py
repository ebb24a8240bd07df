# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Scenario YAML validation: unknown keys and bad values rejected by name, file and line."""

import textwrap

import pytest
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.scenario.loader import available, load_scenario, loads_scenario
from uvms_sim_ros.scenario.profiles import Sine, Step

GOOD = """\
name: demo
title: Demo
figure: x
claim: a claim
preset: paper
overrides:
  coupling: fixed_base
inputs:
  tau_beta1: {type: sine, amplitude: 0.01, omega: 0.5}
duration: 2.0
output_rate: 20.0
variants:
  - {name: rigid, overrides: {joint: rigid}}
  - name: soft
    label: soft joint
    overrides: {joint: torsional, k_l: 0.02}
    inputs:
      tau_beta2: {type: step, t0: 1.0, before: 0.0, after: 0.1}
plot:
  quantities: [x_e, z_e]
check:
  - {name: deviation_order, reference: rigid, order: [soft]}
"""

#: every figure of Section 3 of the paper
FIGURES = ['4a', '4b', '5a', '5b', '6', '7a', '7b', '7c', '8a', '8b', '8c', '8d', '8e', '8f',
           '9', '10', '11', '12', '13a', '13b', '13c']


def _bad(text: str) -> str:
    with pytest.raises(ConfigError) as info:
        loads_scenario(textwrap.dedent(text), source='bad.yaml')
    return str(info.value)


def test_good_scenario_merges_variants():
    sc = loads_scenario(GOOD, source='good.yaml')
    assert sc.name == 'demo' and sc.preset == 'paper'
    rigid, soft = sc.variants
    assert rigid.label == 'rigid'
    assert dict(rigid.overrides) == {'coupling': 'fixed_base', 'joint': 'rigid'}
    assert dict(soft.overrides) == {'coupling': 'fixed_base', 'joint': 'torsional', 'k_l': 0.02}
    assert isinstance(soft.inputs['tau_beta1'], Sine)
    assert isinstance(soft.inputs['tau_beta2'], Step)
    assert 'tau_beta2' not in rigid.inputs
    profiles = rigid.input_profiles()
    assert len(profiles) == 11 and profiles[0].value(3.0) == 0.0  # the current's rate: derived
    assert sc.checks[0].name == 'deviation_order'


def test_every_figure_is_a_shipped_scenario():
    names = available()
    extra = {'currents'}  # scenarios of the product beyond the paper's figures
    figures = sorted(load_scenario(n).figure for n in names if n not in extra)
    assert figures == sorted(FIGURES) and extra <= set(names)
    for n in names:
        sc = load_scenario(n)
        assert sc.checks, f'{n} has no check'
        assert sc.claim and sc.title
        assert sc.preset == 'paper' or n in extra


def test_unknown_top_key_names_key_and_line():
    msg = _bad(GOOD.replace('duration: 2.0', 'duration: 2.0\ndurration: 3.0'))
    assert "unknown key 'durration'" in msg
    assert 'bad.yaml:11:' in msg


def test_unknown_parameter_rejected_by_model_schema_with_line():
    msg = _bad(GOOD.replace('  coupling: fixed_base', '  coupling: fixed_base\n  k_ll: 0.6'))
    assert 'bad.yaml:8:' in msg and "'k_ll'" in msg


def test_bad_parameter_value_names_range():
    msg = _bad(GOOD.replace('k_l: 0.02', 'k_l: -1.0'))
    assert "'k_l'" in msg and 'N m/rad' in msg and 'bad.yaml:16:' in msg


def test_bad_switch_value():
    msg = _bad(GOOD.replace('coupling: fixed_base', 'coupling: loose'))
    assert "'coupling'" in msg and 'fixed_base' in msg


def test_unknown_input_channel():
    msg = _bad(GOOD.replace('  tau_beta1: {type', '  tau_beta3: {type'))
    assert "unknown key 'tau_beta3'" in msg and 'bad.yaml:9:' in msg


def test_bad_profile_gets_file_and_line():
    msg = _bad(GOOD.replace('omega: 0.5', 'omega: -0.5'))
    assert 'bad.yaml:9:' in msg and "'omega' must be >= 0" in msg


def test_bad_profile_in_variant():
    msg = _bad(GOOD.replace('after: 0.1}', 'after: 0.1, slope: 2}'))
    assert "unknown key 'slope'" in msg and 'variants[1]' in msg and 'bad.yaml:18:' in msg


def test_unknown_variant_key():
    msg = _bad(GOOD.replace('    label: soft joint', '    lable: soft joint'))
    assert "unknown key 'lable'" in msg and 'bad.yaml:15:' in msg


@pytest.mark.parametrize('old, new, words', [
    ('duration: 2.0', 'duration: -2.0', 'duration = -2.0: expected a finite number > 0'),
    ('duration: 2.0', 'duration: soon', "duration = 'soon'"),
    ('output_rate: 20.0', 'output_rate: 0', 'output_rate = 0'),
    ('preset: paper', 'preset: fancy', "preset = 'fancy'"),
    ('output_rate: 20.0', 'output_rate: 20.0\ndt: 1e-4', 'YAML 1.1 reads 1e-4 as text'),
    ('output_rate: 20.0', 'output_rate: 20.0\ndt: 0.1', 'longer than the output period'),
    ('quantities: [x_e, z_e]', 'quantities: [x_e, height]', "'height' unknown"),
    ('name: demo', 'name: "de mo"', "name = 'de mo'"),
    ('{name: rigid, overrides', '{name: soft, overrides', "duplicate name 'soft'"),
])
def test_bad_values_rejected(old, new, words):
    assert words in _bad(GOOD.replace(old, new))


def test_missing_duration():
    assert "missing key 'duration'" in _bad(GOOD.replace('duration: 2.0\n', ''))


def test_duplicate_key_rejected_with_line():
    msg = _bad(GOOD.replace('figure: x', 'figure: x\ntitle: again'))
    assert 'duplicate key' in msg and 'bad.yaml:4' in msg


def test_broken_yaml_names_line():
    msg = _bad(GOOD.replace('plot:\n', 'plot: [\n'))
    assert 'broken YAML' in msg and 'bad.yaml:' in msg


@pytest.mark.parametrize('old, new, words', [
    ('{name: deviation_order,', '{name: deviation_ordr,', "check name 'deviation_ordr' unknown"),
    ('order: [soft]}', 'order: [soft], tolerance: 2}', "unknown parameter 'tolerance'"),
    ('reference: rigid, order: [soft]', 'order: [soft]', "missing parameter 'reference'"),
    ('order: [soft]}', 'order: [stiff]}', "names variant 'stiff'"),
])
def test_bad_check_rejected(old, new, words):
    msg = _bad(GOOD.replace(old, new))
    assert words in msg and 'bad.yaml:' in msg


def test_initial_state_validated():
    good = GOOD.replace('duration: 2.0', 'initial: {alpha: [1.0, 0.2], twist: [0, 0, 0, 0, 0, 0]}'
                        '\nduration: 2.0')
    sc = loads_scenario(good)
    assert sc.variants[0].initial['alpha'] == (1.0, 0.2)
    msg = _bad(GOOD.replace('duration: 2.0', 'initial: {alpha: [1.0]}\nduration: 2.0'))
    assert 'initial.alpha' in msg and 'expected 2 finite number(s) in rad' in msg
    msg = _bad(GOOD.replace('duration: 2.0', 'initial: {speed: 1.0}\nduration: 2.0'))
    assert "unknown key 'speed'" in msg


def test_unknown_scenario_name_lists_shipped():
    with pytest.raises(ConfigError) as info:
        load_scenario('fig99')
    assert 'fig4a' in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError) as info:
        load_scenario(tmp_path / 'nothere.yaml')
    assert 'nothere.yaml' in str(info.value)


def test_unknown_parameter_suggests_the_closest_name_with_line():
    msg = _bad(GOOD.replace('  coupling: fixed_base', '  coupling: fixed_base\n  bw_sigm: 0.5'))
    assert "did you mean 'bw_sigma'?" in msg and 'bad.yaml:8:' in msg
    assert 'PARAM_SCHEMA' not in msg
    msg = _bad(GOOD.replace('{joint: torsional, k_l: 0.02}', '{joint: torsional, kl: 0.02}'))
    assert "did you mean 'k_l'?" in msg and 'bad.yaml:16:' in msg


def test_unknown_key_and_check_names_suggest_the_closest():
    assert "did you mean 'duration'?" in _bad(GOOD.replace('duration: 2.0',
                                                           'duration: 2.0\ndurration: 3.0'))
    msg = _bad(GOOD.replace('name: deviation_order', 'name: deviation_ordre'))
    assert "did you mean 'deviation_order'?" in msg and 'bad.yaml:22:' in msg
    msg = _bad(GOOD.replace('order: [soft]}', 'ordr: [soft]}'))
    assert "did you mean 'order'?" in msg


def test_expect_fail_needs_a_reason():
    msg = _bad(GOOD.replace('order: [soft]}', 'order: [soft], expect: fail}'))
    assert "needs 'because'" in msg and 'bad.yaml:22:' in msg
    assert 'expected' in _bad(GOOD.replace('order: [soft]}', 'order: [soft], expect: maybe}'))
    sc = loads_scenario(GOOD.replace('order: [soft]}',
                                     'order: [soft], expect: fail, because: "a reason"}'))
    assert sc.checks[0].expect == 'fail' and sc.checks[0].because == 'a reason'
    assert 'expect' not in sc.checks[0].params


def test_variant_style_and_separate_panels():
    sc = loads_scenario(GOOD.replace('{name: rigid, overrides', '{name: rigid, style: dotted, '
                                     'overrides').replace('quantities: [x_e, z_e]',
                                                          'quantities: [x_e, z_e]\n'
                                                          '  separate: [x_e]'))
    assert sc.variants[0].style == 'dotted' and sc.variants[1].style == ''
    assert sc.plot.separate == ('x_e',)
    assert "expected one of ['dashed'" in _bad(GOOD.replace('{name: rigid, overrides',
                                                            '{name: rigid, style: wavy, '
                                                            'overrides'))
    assert 'plot.separate' in _bad(GOOD.replace('quantities: [x_e, z_e]',
                                                'quantities: [x_e, z_e]\n  separate: [y_e]'))


def test_shipped_styles_follow_the_paper():
    """The line style of every variant the paper describes, as its text names them."""
    want = {
        'fig4a': ['dashed', 'dashdot', 'solid'], 'fig4b': ['dashed', 'dotted', 'solid'],
        'fig5a': ['dashed', 'dotted', 'dashdot', 'solid'], 'fig5b': ['dashed', 'dashdot', 'solid'],
        'fig6': ['dashed', 'dashdot', 'solid', 'dotted'], 'fig7a': ['dashed', 'dashdot', 'solid'],
        'fig7b': ['dashed', 'dashdot', 'solid'], 'fig7c': ['dashed', 'dashdot', 'solid'],
        'fig10': ['solid', 'dashdot', 'dashed', 'dotted'], 'fig11': ['dashed', 'solid'],
        'fig12': ['dashed', 'solid'], 'fig13a': ['solid', 'dashed'],
        'fig13b': ['solid', 'dashed'], 'fig13c': ['solid', 'dashed'],
    }
    for name, styles in want.items():
        shown = [v.style for v in load_scenario(name).variants if v.plot]
        assert shown == styles, name
