# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""CPU pinning of the node's threads while its loop runs at real-time priority.

Every message published on a reliable writer wakes Fast DDS's event thread (its
NACK-suppression and heartbeat timers, ``dds.ev.*``). Left to the scheduler, that thread
wakes on the core the loop is not using, idle at the time, several times per tick; waking an
idle core costs tens of microseconds of CPU on a virtual machine, more than the work itself.
With the loop and every other thread of the process on one CPU, the loop at SCHED_FIFO and
the others just below it (:meth:`~uvms_sim_ros.sim.loop.SimulationLoop._set_priority`), those
threads cannot preempt a tick: they run in the loop's idle time right after it, without a
second core being woken (docs/BENCHMARKS.md "One core for the node").

``node.pin_cpu`` turns this on. The CPU is chosen within the process's affinity mask (so
``taskset -c N`` chooses it) by :func:`choose_cpu`: the one with the fewest other processes
that have a real-time thread pinned to it, so that several simulators on one machine spread
over its cores; of those, the CPU the loop runs on. Linux only: elsewhere nothing is pinned.
No ROS import.
"""

from __future__ import annotations

import os

__all__ = ['Pinning', 'choose_cpu', 'realtime_pins', 'thread_cpu']

_REALTIME = tuple(getattr(os, name) for name in ('SCHED_FIFO', 'SCHED_RR') if hasattr(os, name))


def thread_cpu(tid: int) -> int:
    """Return the CPU thread ``tid`` of this process last ran on (Linux /proc), or -1."""
    try:
        with open(f'/proc/self/task/{tid}/stat', encoding='ascii', errors='replace') as f:
            fields = f.read().rsplit(')', 1)[1].split()
        return int(fields[36])  # field 39 of proc(5), 'processor'
    except (OSError, IndexError, ValueError):
        return -1


def realtime_pins() -> dict[int, int]:
    """Return ``{cpu: n}``: n other processes have a real-time thread pinned to that CPU.

    A real-time thread is one at SCHED_FIFO or SCHED_RR; pinned, one whose affinity is a
    single CPU. This process is left out, and so is whatever cannot be read (a process that
    ends in between, another user's thread where the system hides it). One pass over
    ``/proc``: about 1 ms for 120 threads.
    """
    me = os.getpid()
    counts: dict[int, int] = {}
    try:
        pids = [int(p) for p in os.listdir('/proc') if p.isdigit() and int(p) != me]
    except OSError:
        return counts
    for pid in pids:
        try:
            tids = [int(t) for t in os.listdir(f'/proc/{pid}/task')]
        except OSError:
            continue
        cpus = set()
        for tid in tids:
            try:
                if os.sched_getscheduler(tid) in _REALTIME:
                    mask = os.sched_getaffinity(tid)
                    if len(mask) == 1:
                        cpus |= mask
            except OSError:
                continue
        for cpu in cpus:
            counts[cpu] = counts.get(cpu, 0) + 1
    return counts


def choose_cpu(allowed: set[int], current: int, pins: dict[int, int]) -> int:
    """Return the CPU of ``allowed`` with the fewest ``pins`` (-1 if ``allowed`` is empty).

    Of several with as few, ``current`` (the CPU the loop runs on), else the lowest.
    """
    if not allowed:
        return -1
    return min(allowed, key=lambda cpu: (pins.get(cpu, 0), cpu != current, cpu))


class Pinning:
    """The threads pinned to one CPU and the masks they had before (:meth:`restore`)."""

    def __init__(self) -> None:
        """Nothing pinned."""
        #: the CPU the threads are pinned to, or None
        self.cpu: int | None = None
        self._saved: dict[int, set[int]] = {}
        self._default: set[int] = set()

    def pin(self, tids: list[int], cpu: int) -> bool:
        """Pin the threads ``tids`` (native ids, this process) to ``cpu``; False if impossible.

        A thread that has ended in between is skipped. Nothing is pinned when ``cpu`` is not
        in the first thread's mask or the platform has no affinity calls.
        """
        if self.cpu is not None or not tids or cpu < 0 or not hasattr(os, 'sched_setaffinity'):
            return False
        try:
            first = os.sched_getaffinity(tids[0])
        except OSError:
            return False
        if cpu not in first:
            return False
        self._default = first
        for tid in tids:
            try:
                self._saved[tid] = os.sched_getaffinity(tid)
                os.sched_setaffinity(tid, {cpu})
            except OSError:
                self._saved.pop(tid, None)
        self.cpu = cpu
        return True

    def restore(self, tids: list[int]) -> None:
        """Give the threads ``tids`` their masks back (one started since: the first's mask)."""
        if self.cpu is None:
            return
        for tid in tids:
            try:
                os.sched_setaffinity(tid, self._saved.get(tid, self._default))
            except OSError:
                pass
        self._saved = {}
        self.cpu = None
