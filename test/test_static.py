# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Static analysis: ruff on the package and tests, mypy on the model (config: pyproject.toml).

Both tools run as ``python -m`` in the test interpreter, so a missing tool fails the test
(it is never skipped).
"""

from pathlib import Path
import subprocess
import sys

import pytest

REPO = Path(__file__).resolve().parents[1]


def run_tool(*args, timeout=600):
    """Run ``python -m <args>`` in the repository root; return the completed process."""
    return subprocess.run([sys.executable, '-m', *args], cwd=REPO, capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL)


@pytest.mark.linter
def test_ruff():
    proc = run_tool('ruff', 'check', '--no-fix', '--output-format', 'concise',
                    'uvms_sim_ros', 'test')
    assert proc.returncode == 0, \
        f'ruff check failed (fix most with `ruff check --fix uvms_sim_ros test`):\n' \
        f'{proc.stdout}{proc.stderr}'


@pytest.mark.linter
def test_mypy_model():
    model = REPO / 'uvms_sim_ros' / 'model'
    assert model.is_dir(), f'{model} does not exist'
    proc = run_tool('mypy', '--config-file', str(REPO / 'pyproject.toml'),
                    'uvms_sim_ros/model')
    assert proc.returncode == 0, f'mypy uvms_sim_ros/model failed:\n{proc.stdout}{proc.stderr}'
