# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Smoke test of the batch benchmark script: it runs, reports every case, and its check holds.

No timing assertions (benchmarks are scripts): only that the table, the targets, the parity
check of batch against one by one and the JSON figures are there.
"""

import json
import math

from uvms_sim_ros.bench import batch_bench
from uvms_sim_ros.model.lanes import ROUNDING_TOL


def test_batch_bench_quick_prints_the_table_and_the_parity_check(tmp_path, capsys):
    out = tmp_path / 'batch.json'
    assert batch_bench.main(['--quick', '--threads', '2', '--json', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'system-steps per second' in text
    assert 'all threads against one: bit for bit: yes' in text
    assert 'batch against one by one: largest difference' in text
    assert 'target >= 5e+05 system-steps/s' in text and 'target batch >= 4 x' in text
    try:
        import mujoco  # noqa: F401
        have_mujoco = True
    except ImportError:
        have_mujoco = False
    assert ('mujoco not installed' in text) != have_mujoco
    data = json.loads(out.read_text(encoding='utf-8'))
    for case in ('batch/20', 'batch1/20', 'single/20', 'batch/1', 'single/1'):
        assert math.isfinite(data['us_wall'][case]) and data['us_wall'][case] > 0.0, case
    assert data['check'] == []
    assert 0.0 <= max(data['diffs'].values()) <= ROUNDING_TOL
