# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""ament_flake8 (flake8 with the ROS 2 configuration and plugins) on the package and tests.

Imported inside the test: a missing linter fails this test (it is never skipped) without
breaking the collection of the rest of the suite.
"""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    from ament_flake8.main import main_with_errors

    paths = [str(REPO / 'uvms_sim_ros'), str(REPO / 'test'), str(REPO / 'setup.py'),
             str(REPO / 'launch')]
    rc, errors = main_with_errors(argv=paths)
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
