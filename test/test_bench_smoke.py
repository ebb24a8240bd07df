# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Smoke test of the model benchmark script (``uvms_benchmark --quick``): it runs and reports.

No timing assertions (speed is measured by the benchmark scripts, not by tests): only that the
tables, every joint model, the MuJoCo comparison (or the hint to install it) and the JSON
figures are there. Also the node benchmark's per-thread CPU reading.
"""

import ctypes
import json
import math
import os
from pathlib import Path
import subprocess
import sys
import threading
import time

from uvms_sim_ros.bench.node_bench import dds_cpu_seconds

REPO = Path(__file__).resolve().parents[1]


def test_benchmark_quick_prints_the_table(tmp_path):
    out = tmp_path / 'bench.json'
    code = ('import sys; from uvms_sim_ros.bench.model_bench import main; '
            f'sys.exit(main(["--quick", "--json", {str(out)!r}]))')
    # generous timeout: on a cold numba cache the first call compiles the kernels
    proc = subprocess.run([sys.executable, '-c', code], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr[-2000:]
    text = proc.stdout
    assert 'Right-hand side, us per evaluation' in text
    assert 'RK4 step at dt = 0.5 ms' in text
    assert 'machine: ' in text and 'numba ' in text
    rows = {line.split()[0]: line.split() for line in text.splitlines() if line.strip()}
    for joint in ('rigid', 'torsional', 'hysteretic'):
        assert joint in rows, text
    try:
        import mujoco  # noqa: F401
        have_mujoco = True
    except ImportError:
        have_mujoco = False
    if have_mujoco:
        assert 'MuJoCo' in rows and 'target ' in text, text
    else:
        assert 'mujoco not installed: pip install .[bench]' in text
    data = json.loads(out.read_text(encoding='utf-8'))
    for joint in ('rigid', 'torsional', 'hysteretic'):
        for case in ('rhs_api', 'rhs_kernel', 'rhs_inloop', 'step_n', 'step'):
            value = data['us_wall'][f'{joint}/{case}']
            assert math.isfinite(value) and value > 0.0, (joint, case, value)
    assert ('mujoco/mj_step_n' in data['us_wall']) == have_mujoco


def test_node_bench_counts_the_cpu_of_the_threads_named_dds():
    """A thread that names itself dds.* and burns 0.3 s of CPU is counted; others are not."""
    libc = ctypes.CDLL(None, use_errno=True)
    burned = [threading.Event(), threading.Event()]
    stop = threading.Event()

    def burn(name, seconds, done):
        libc.prctl(15, name, 0, 0, 0)  # PR_SET_NAME: the name in /proc/<pid>/task/<tid>/stat
        end = time.thread_time() + seconds
        while time.thread_time() < end:
            pass
        done.set()
        stop.wait()  # alive (and named) while the test reads /proc

    before = dds_cpu_seconds(os.getpid())
    threads = [threading.Thread(target=burn, args=(b'dds.probe', 0.3, burned[0])),
               threading.Thread(target=burn, args=(b'other.probe', 0.3, burned[1]))]
    for t in threads:
        t.start()
    assert all(done.wait(60.0) for done in burned)
    got = dds_cpu_seconds(os.getpid()) - before
    stop.set()
    for t in threads:
        t.join()
    assert 0.25 <= got <= 0.5, got
