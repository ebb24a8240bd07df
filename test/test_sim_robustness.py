# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Messages that never mislead: limits printed with enough digits, saturated percentiles."""

import re

import pytest
from uvms_sim_ros.sim.commands import check_current, check_motor_torque, check_wrench
from uvms_sim_ros.sim.pacing import histogram_percentile, LatenessStats, ms_text


@pytest.mark.parametrize('value', [1000.000000001, 1000.0 + 2 ** -42, 1e3 * (1 + 1e-15)])
def test_value_just_over_a_limit_never_prints_equal_to_it(value):
    assert value > 1000.0
    texts = [check_wrench('', (value, 0, 0, 0, 0, 0), 'base_link', 1000.0, 1000.0).text,
             check_wrench('', (0, 0, 0, 0, 0, value), 'base_link', 1000.0, 1000.0).text,
             check_motor_torque((value, 0.0), 1000.0).text,
             check_current('', (value, 0.0, 0.0), 'world', 1000.0).text]
    for text in texts:
        shown = re.findall(r'[-+0-9.e]+', text.split(' exceeds ')[0])[-1]
        assert float(shown) == value, text
        assert '= 1000 ' in text, text


def test_round_values_stay_short():
    text = check_wrench('', (1500.0, 0, 0, 0, 0, 0), 'base_link', 1000.0, 10.0).text
    assert 'force component 1500 N exceeds node.max_force = 1000 N' in text


def test_saturated_percentiles_say_so():
    stats = LatenessStats()
    for _ in range(98):
        stats.add(1e-4)
    stats.add(0.5)
    stats.add(2.0)
    assert ms_text(stats.percentile(50)) == '0.105'
    assert ms_text(stats.percentile(99)) == '>=100.000'
    top = LatenessStats.NBINS
    assert ms_text(histogram_percentile({10: 98, top: 2}, 99)) == '>=100.000'
    assert ms_text(histogram_percentile({10: 98, top - 1: 2}, 99)) == '99.995'
