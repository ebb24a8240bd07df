# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""CPU pinning of the node's threads (uvms_sim_ros/sim/affinity.py), on threads of this process.

The node's own use (every thread of a ``uvms_sim`` process on its loop's CPU while the loop
runs SCHED_FIFO) is tested on the console script in test_ros_process.py.
"""

import os
import threading

from uvms_sim_ros.sim.affinity import Pinning, thread_cpu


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
