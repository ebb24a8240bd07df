# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""One test per figure of Section 3: the figure's claim (docs/MODEL.md §8) as a check on the model.

Durations are shortened where the claim is already decided (the CI budget for all figures
together is about 2-3 minutes on two cores); ``uvms_scenario all`` runs the full durations.
Each duration below still exercises its claim: e.g. Fig 5a keeps more than two excitation
periods for the loop areas, Figs 7a, 8a, 8d, 8e keep the full 60 s for the slow approach to
the current speed, the terminal speed and the static angle.
"""

import pytest
from uvms_sim_ros.scenario.checks import run_checks
from uvms_sim_ros.scenario.loader import available, load_scenario
from uvms_sim_ros.scenario.runner import run_scenario

#: figure scenario -> test duration (s)
DURATIONS = {
    'fig4a': 10.0, 'fig4b': 10.0, 'fig5a': 30.0, 'fig5b': 30.0, 'fig6': 30.0,
    'fig7a': 60.0, 'fig7b': 20.0, 'fig7c': 20.0,
    'fig8a': 60.0, 'fig8b': 30.0, 'fig8c': 30.0, 'fig8d': 60.0, 'fig8e': 60.0, 'fig8f': 30.0,
    'fig9': 20.0, 'fig10': 30.0, 'fig11': 30.0, 'fig12': 30.0,
    'fig13a': 30.0, 'fig13b': 30.0, 'fig13c': 30.0,
    'currents': 40.0,
}


def test_every_shipped_scenario_has_a_figure_test():
    assert sorted(DURATIONS) == sorted(available())


@pytest.mark.slow
@pytest.mark.parametrize('name', sorted(DURATIONS, key=lambda n: available().index(n)))
def test_figure_claim(name):
    sc = load_scenario(name)
    run = run_scenario(sc, duration=min(DURATIONS[name], sc.duration))
    results = run_checks(run)
    assert results, f'{name}: no check'
    failed = [f'{c.name} ({c.verdict}): {c.text} {dict(c.numbers)}'
              for c in results if not c.as_expected]
    assert not failed, f'Fig. {sc.figure} checks not as declared:\n' + '\n'.join(failed)
