# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameter schema and YAML loading: validation errors name key, value, unit, range, file."""

import dataclasses
import math

import pytest
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model import load_params, PARAM_SCHEMA, UVMSParams
from uvms_sim_ros.paths import config_file
import yaml


def test_defaults_are_table_one_and_model_md_section_seven():
    p = load_params()
    assert p.m_v == 53.97 and p.J_G == (0.34, 3.71, 3.71) and p.r_b == (0.0, 0.0, 0.015)
    assert p.m_link == (1.5708, 1.5708) and p.C_d == 1.25 and p.C_l == 1.15 and p.St == 2.0
    assert (p.bw_a, p.bw_b, p.bw_n, p.bw_sigma) == (161.0, 0.1, 2.1, 0.5)
    assert p.s_w == -0.125 and p.J_a == (1e-4, 1e-4) and p.m_a == (0.2, 0.2)
    assert p.alpha0 == pytest.approx((math.pi / 2, 0.0))
    assert (p.coupling, p.joint, p.gear, p.hull_added_mass_coriolis) == (
        'full', 'hysteretic', 'consistent', True)
    assert p.dt == 0.0005


def test_schema_and_dataclass_list_the_same_parameters():
    assert [s.name for s in PARAM_SCHEMA] == [f.name for f in dataclasses.fields(UVMSParams)]
    for s in PARAM_SCHEMA:
        assert s.description and (s.kind in ('bool', 'str') or s.unit)


def test_paper_preset_switches():
    p = load_params(preset='paper')
    assert p.coupling == 'none' and p.hull_added_mass_coriolis is False


def test_bad_value_names_key_value_unit_and_range():
    with pytest.raises(ConfigError) as info:
        load_params(overrides={'k_l': -1.0})
    msg = str(info.value)
    assert "'k_l'" in msg and '-1.0' in msg and 'N m/rad' in msg and '(0, 1e+06]' in msg
    with pytest.raises(ConfigError, match="'coupling'.*one of"):
        load_params(overrides={'coupling': 'tight'})
    with pytest.raises(ConfigError, match="'current'.*3 numbers"):
        load_params(overrides={'current': [0.1, 0.2]})
    with pytest.raises(ConfigError, match="'rho'"):
        load_params(overrides={'rho': float('nan')})
    with pytest.raises(ConfigError, match="'friction'"):
        load_params(overrides={'friction': 'yes'})


def test_unknown_key_is_rejected_by_name_with_a_hint():
    with pytest.raises(ConfigError, match="unknown model parameter 'K_L'.*did you mean 'k_l'"):
        load_params(overrides={'K_L': 0.1})


def test_replace_validates():
    p = load_params()
    assert p.replace(k_l=0.02).k_l == 0.02
    with pytest.raises(ConfigError):
        p.replace(c_j=-0.1)
    with pytest.raises(ConfigError, match='unknown'):
        p.replace(stiffness=1.0)
    with pytest.raises(ConfigError, match='passive'):
        p.replace(bw_a=0.05, bw_b=0.1)


def test_yaml_file_errors_name_file_and_line(tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text('k_l: 0.02\nc_j: 0.1\nstifness: 3\n')
    with pytest.raises(ConfigError, match=r"p\.yaml:3: unknown model parameter 'stifness'"):
        load_params(f)
    f.write_text('k_l: 0.02\nc_j: -5\n')
    with pytest.raises(ConfigError, match=r"p\.yaml:2: parameter 'c_j' = -5"):
        load_params(f)
    f.write_text('k_l: [0.02\n')
    with pytest.raises(ConfigError, match=r'p\.yaml:\d+: broken YAML'):
        load_params(f)
    with pytest.raises(ConfigError, match='cannot read'):
        load_params(tmp_path / 'missing.yaml')
    f.write_text('k_l: 0.02\n')
    assert load_params(f).k_l == 0.02  # a partial plain mapping overrides the defaults


def test_shipped_parameter_file_is_a_valid_ros_parameter_file():
    data = yaml.safe_load(config_file('uvms_sim.params.yaml').read_text())
    rp = data['/**']['ros__parameters']
    assert set(rp['model']) == {s.name for s in PARAM_SCHEMA}
