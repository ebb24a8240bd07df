# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Worker threads that wait for the next batch call by spinning: :class:`Crew`.

A batch call of :class:`~uvms_sim_ros.model.batch.BatchModel` is split over threads. Waking
a thread that sleeps on a condition variable takes tens of µs on a virtual machine (its
virtual CPU has halted and the host must schedule it again), which at one RK4 step per call
is a good part of the call. The workers of a :class:`Crew` therefore wait for the next call
by spinning on an atomic counter, without the GIL, for up to :data:`SPIN_LOADS` loads (a
fraction of a millisecond) after each call, and sleep on a condition variable only when no
call came; a call made then pays the wake-up once. The work itself is claimed in chunks from
an atomic counter (``ctl[C_NEXT]``, through :func:`atomic_add` in the compiled work), so the
calling thread takes more chunks while a worker is still waking: whoever is free takes the
next chunk.

The atomics are LLVM's (``atomicrmw add``, ``load atomic``, ``store atomic``, sequentially
consistent) through numba intrinsics, so the kernels that use them stay cacheable.
"""

from __future__ import annotations

from collections.abc import Callable
import threading
import time
from typing import Any

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
import numpy as np
from uvms_sim_ros.model.jit import without_runtime

__all__ = ['C_ACK', 'C_JOB', 'C_NEXT', 'Crew', 'SPIN_LOADS', 'atomic_add', 'atomic_load',
           'atomic_store']

#: ctl (int64): the next chunk to claim, the number of the current call, then one
#: acknowledgement per worker (the call number it finished)
C_NEXT, C_JOB, C_ACK = 0, 1, 2
#: atomic loads a worker spins for before it sleeps (about half a millisecond here)
SPIN_LOADS = 2_000_000

_kernel = njit(cache=True, nogil=True, **without_runtime())


def _item_pointer(context: Any, builder: Any, aryty: Any, ary_value: Any, idx: Any) -> Any:
    ary = context.make_array(aryty)(context, builder, ary_value)
    return cgutils.get_item_pointer(context, builder, aryty, ary, [idx])


def _int64_vector(arr: Any) -> bool:
    return isinstance(arr, types.Array) and arr.dtype == types.int64 and arr.ndim == 1


@intrinsic
def atomic_add(typingctx: Any, arr: Any, idx: Any, val: Any) -> Any:
    """arr[idx] += val atomically; return the value before (int64 arrays)."""
    if not _int64_vector(arr):
        return None
    sig = types.int64(arr, types.intp, types.int64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        ptr = _item_pointer(context, builder, signature.args[0], args[0], args[1])
        return builder.atomic_rmw('add', ptr, args[2], 'seq_cst')
    return sig, codegen


@intrinsic
def atomic_load(typingctx: Any, arr: Any, idx: Any) -> Any:
    """Return arr[idx], loaded atomically (int64 arrays)."""
    if not _int64_vector(arr):
        return None
    sig = types.int64(arr, types.intp)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        ptr = _item_pointer(context, builder, signature.args[0], args[0], args[1])
        return builder.load_atomic(ptr, 'seq_cst', 8)
    return sig, codegen


@intrinsic
def atomic_store(typingctx: Any, arr: Any, idx: Any, val: Any) -> Any:
    """arr[idx] = val, stored atomically (int64 arrays)."""
    if not _int64_vector(arr):
        return None
    sig = types.void(arr, types.intp, types.int64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        ptr = _item_pointer(context, builder, signature.args[0], args[0], args[1])
        builder.store_atomic(args[2], ptr, 'seq_cst', 8)
        return context.get_dummy_value()
    return sig, codegen


@_kernel
def _publish(ctl: np.ndarray, job: int) -> None:
    """Reset the chunk counter and announce call ``job`` (in that order)."""
    atomic_store(ctl, C_NEXT, 0)
    atomic_store(ctl, C_JOB, job)


@_kernel
def _await_job(ctl: np.ndarray, seen: int, loads: int) -> int:
    """Spin until ctl[C_JOB] differs from ``seen``: return it, or -1 after ``loads`` loads."""
    for _ in range(loads):
        job = atomic_load(ctl, C_JOB)
        if job != seen:
            return job
    return -1


@_kernel
def _acknowledge_and_await(ctl: np.ndarray, worker: int, job: int, loads: int) -> int:
    """Acknowledge ``job`` for ``worker`` (0-based), then :func:`_await_job` the next one.

    One call, so that the caller waiting for the acknowledgement finds the GIL free.
    """
    atomic_store(ctl, C_ACK + worker, job)
    return _await_job(ctl, job, loads)


@_kernel
def _await_acks(ctl: np.ndarray, workers: int, job: int, loads: int) -> bool:
    """Spin until every worker acknowledged ``job``; False after ``loads`` rounds."""
    for _ in range(loads):
        done = True
        for j in range(workers):
            if atomic_load(ctl, C_ACK + j) != job:
                done = False
                break
        if done:
            return True
    return False


class Crew:
    """``workers`` threads that run ``work(worker, job)`` for every call of :meth:`run`.

    ``work(worker, job)`` is called with the worker's number (1 .. workers; the calling thread
    is 0) and the job object of the call; it should claim its share from ``ctl[C_NEXT]`` of
    :attr:`ctl` with :func:`atomic_add` in a compiled ``nogil`` kernel (the GIL released
    while it works). Call
    :meth:`close` when done (a :class:`~uvms_sim_ros.model.batch.BatchModel` does it when
    closed or garbage collected); the threads are daemons.
    """

    def __init__(self, workers: int, work: Callable[[int, Any], Any]) -> None:
        """Start the threads (they spin briefly, then sleep until the first call)."""
        self.workers = int(workers)
        self.ctl = np.zeros(C_ACK + self.workers, dtype=np.int64)
        self._work = work
        self._job: Any = None
        self._seq = 0
        self._closed = False
        self._sleeping = 0
        self._cond = threading.Condition()
        self._failure: BaseException | None = None
        _await_acks(self.ctl, self.workers, 0, 1)  # compile (or load) before any call
        self._threads = [threading.Thread(target=self._loop, args=(j,), daemon=True,
                                          name=f'uvms-batch-{j}')
                         for j in range(1, self.workers + 1)]
        for t in self._threads:
            t.start()

    def run(self, job: Any, work: Callable[[int], Any]) -> None:
        """Run call ``job``: ``work(number)`` here, the workers' ``work`` beside it; wait.

        ``work(number)`` must first store ``number`` into ``ctl[C_JOB]`` (atomically) from
        compiled code that has released the GIL (``rk4_batch``'s ``announce``): a worker
        that sees the call then finds the GIL free and starts at once. Workers asleep are
        woken here. Re-raises the exception a worker's ``work`` raised.
        """
        if self._closed:
            raise RuntimeError('Crew.run after close()')
        self._job = job
        self._seq += 1
        seq = self._seq
        ctl = self.ctl
        ctl[C_NEXT] = 0  # before the announcement (its atomic store orders this one)
        if self._sleeping:
            _publish(ctl, seq)
            with self._cond:
                self._cond.notify_all()
        try:
            work(seq)
        finally:
            while not _await_acks(ctl, self.workers, seq, SPIN_LOADS // 4):
                with self._cond:  # a worker fell asleep just before the announcement
                    self._cond.notify_all()
                time.sleep(1e-4)
            self._job = None
        if self._failure is not None:
            failure, self._failure = self._failure, None
            raise failure

    def close(self) -> None:
        """Stop and join the threads (idempotent)."""
        if self._closed:
            return
        self._closed = True
        with self._cond:
            self._seq += 1
            _publish(self.ctl, self._seq)
            self._cond.notify_all()
        for t in self._threads:
            if t is not threading.current_thread():
                t.join(timeout=5.0)

    def _loop(self, worker: int) -> None:
        seen = 0
        ctl = self.ctl
        job = _await_job(ctl, seen, SPIN_LOADS)
        while True:
            if job < 0:  # no call came: sleep until one does
                with self._cond:
                    self._sleeping += 1
                    while int(ctl[C_JOB]) == seen and not self._closed:
                        self._cond.wait()
                    self._sleeping -= 1
                job = _await_job(ctl, seen, SPIN_LOADS)
                continue
            if self._closed:
                return
            seen = job
            try:
                self._work(worker, self._job)
            except BaseException as exc:  # noqa: BLE001 - handed to the caller of run()
                self._failure = exc
            job = _acknowledge_and_await(ctl, worker - 1, seen, SPIN_LOADS)
