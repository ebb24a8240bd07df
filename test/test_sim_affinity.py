# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""CPU pinning of the node's threads (uvms_sim_ros/sim/affinity.py), on threads of this process.

The node's own use (every thread of a ``uvms_sim`` process on one CPU while the loop runs
SCHED_FIFO, two simulators on two CPUs) is tested on the console script in
test_ros_process.py.
"""

import os
import subprocess
import sys
import threading

from uvms_sim_ros.sim.affinity import choose_cpu, Pinning, realtime_pins, thread_cpu


def _idle_thread():
    """Start a thread that waits until the returned event is set; return (tid, event, thread)."""
    ready, done = threading.Event(), threading.Event()
    tids = []

    def body():
        tids.append(threading.get_native_id())
        ready.set()
        done.wait(30.0)

    t = threading.Thread(target=body, daemon=True)
    t.start()
    assert ready.wait(10.0)
    return tids[0], done, t


def test_thread_cpu_is_a_cpu_this_thread_may_run_on():
    cpu = thread_cpu(threading.get_native_id())
    assert cpu in os.sched_getaffinity(0)
    assert thread_cpu(-5) == -1, 'no such thread: -1, not an error'


def test_pin_then_restore_gives_each_thread_its_mask_back():
    allowed = sorted(os.sched_getaffinity(0))
    cpu = allowed[-1]
    a, done_a, ta = _idle_thread()
    b, done_b, tb = _idle_thread()
    try:
        mask_b = {allowed[0], cpu} if len(allowed) > 1 else {cpu}
        os.sched_setaffinity(b, mask_b)  # a thread with a mask of its own
        before = {a: os.sched_getaffinity(a), b: os.sched_getaffinity(b)}
        pinning = Pinning()
        assert pinning.pin([a, b, 10 ** 9], cpu), 'a thread that has ended is skipped'
        assert pinning.cpu == cpu
        assert os.sched_getaffinity(a) == {cpu} and os.sched_getaffinity(b) == {cpu}
        assert not pinning.pin([a], cpu), 'pinned already'
        pinning.restore([a, b])
        assert {t: os.sched_getaffinity(t) for t in (a, b)} == before
        assert pinning.cpu is None
        pinning.restore([a, b])  # idempotent
        assert os.sched_getaffinity(a) == before[a]
    finally:
        done_a.set()
        done_b.set()
        ta.join(10.0)
        tb.join(10.0)


def test_a_thread_started_while_pinned_gets_the_first_threads_mask_back():
    allowed = os.sched_getaffinity(0)
    cpu = min(allowed)
    a, done_a, ta = _idle_thread()
    try:
        pinning = Pinning()
        assert pinning.pin([a], cpu)
        late, done_late, tl = _idle_thread()  # inherits this thread's mask, not a's
        os.sched_setaffinity(late, {cpu})     # as if started by a pinned thread
        pinning.restore([a, late])
        assert os.sched_getaffinity(late) == allowed == os.sched_getaffinity(a)
        done_late.set()
        tl.join(10.0)
    finally:
        done_a.set()
        ta.join(10.0)


def test_nothing_is_pinned_to_a_cpu_outside_the_mask():
    a, done, t = _idle_thread()
    try:
        mask = os.sched_getaffinity(a)
        outside = max(mask) + 1
        pinning = Pinning()
        assert not pinning.pin([a], outside)
        assert not pinning.pin([a], -1), 'an unknown CPU (thread_cpu gave -1)'
        assert not pinning.pin([], min(mask))
        assert pinning.cpu is None and os.sched_getaffinity(a) == mask
    finally:
        done.set()
        t.join(10.0)


def test_choose_cpu_prefers_a_cpu_no_other_realtime_process_is_pinned_to():
    assert choose_cpu({0, 1, 2, 3}, 2, {}) == 2, 'nothing pinned anywhere: where the loop runs'
    assert choose_cpu({0, 1, 2, 3}, 2, {2: 1}) == 0
    assert choose_cpu({0, 1, 2, 3}, 3, {2: 1}) == 3
    assert choose_cpu({0, 1}, 0, {0: 2, 1: 1}) == 1, 'fewest, not none'
    assert choose_cpu({1}, 0, {1: 5}) == 1, 'the mask decides first'
    assert choose_cpu(set(), 0, {}) == -1


_CHILD = """
import os, sys
os.sched_setaffinity(0, {int(sys.argv[1])})
try:
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
    print('fifo', flush=True)
except PermissionError:
    print('normal', flush=True)
sys.stdin.read()
"""


def test_realtime_pins_counts_another_process_pinned_at_realtime_priority():
    cpu = max(os.sched_getaffinity(0))
    before = realtime_pins()
    child = subprocess.Popen([sys.executable, '-c', _CHILD, str(cpu)], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    try:
        mode = child.stdout.readline().strip()
        after = realtime_pins()
    finally:
        child.stdin.close()
        child.wait(timeout=30)
    assert mode in ('fifo', 'normal')
    assert after.get(cpu, 0) == before.get(cpu, 0) + (1 if mode == 'fifo' else 0)
