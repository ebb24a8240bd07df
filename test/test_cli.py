# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Every console script answers --help quickly, without starting anything."""

from pathlib import Path
import re
import shutil
import subprocess
import sys
import time

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = re.findall(r"'(uvms_\w+) = (uvms_sim_ros[\w.]+):main'",
                     (ROOT / 'setup.py').read_text(encoding='utf-8'))


def test_all_nine_console_scripts_are_declared():
    assert len(SCRIPTS) == 9


@pytest.mark.parametrize('name, module', SCRIPTS, ids=[n for n, _ in SCRIPTS])
def test_help_answers_in_under_five_seconds(name, module):
    """``NAME --help`` prints its usage and exits 0 within 5 s (no node, no DDS, no compile)."""
    exe = shutil.which(name)
    cmd = [exe, '--help'] if exe else [sys.executable, '-m', module, '--help']
    t0 = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=30, check=False)
    elapsed = time.monotonic() - t0
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.startswith(f'usage: {name}'), proc.stdout[:200]
    assert elapsed < 5.0, f'{name} --help took {elapsed:.1f} s'
    assert not re.search(r'\bissue\b', proc.stdout, re.I)


def test_simulator_help_names_ros_arguments_and_the_parameter_docs():
    exe = shutil.which('uvms_sim')
    cmd = [exe, '-h'] if exe else [sys.executable, '-m', 'uvms_sim_ros.ros.node', '-h']
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=30, check=True).stdout
    for needle in ('--ros-args', '--params-file', 'docs/PARAMETERS.md', 'node.record_path'):
        assert needle in out
