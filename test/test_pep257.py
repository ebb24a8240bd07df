# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""ament_pep257 (pydocstyle, ROS 2 "ament" convention) on the package and tests.

The ament convention checks every pydocstyle code except D100-D107 (missing docstrings),
D203, D212 and D404. This project additionally ignores four layout codes that conflict with
its docstring style (PEP 257 summary on the first line, Google-style ``Args:`` / ``Raises:``
/ ``Attributes:`` sections):

* D213 (summary on the second line; PEP 257 allows either line),
* D406 / D407 (numpy-style section underlines; they contradict D416, "Args:" needs a colon),
* D413 (blank line after the last section).

Imported inside the test: a missing linter fails this test (it is never skipped).
"""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PROJECT_IGNORES = ['D213', 'D406', 'D407', 'D413']


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    from ament_pep257.main import main

    paths = [str(REPO / 'uvms_sim_ros'), str(REPO / 'test'), str(REPO / 'setup.py')]
    rc = main(argv=[*paths, '--add-ignore', *PROJECT_IGNORES])
    assert rc == 0, 'Found code style errors / warnings (see the captured output above)'
