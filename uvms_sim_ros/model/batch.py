# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Step many independent systems in one compiled call per thread: :class:`BatchModel`.

Each of the B systems has its own parameter set (its own :class:`KernelArgs`), its own state
and its own input rows; all advance together by the same number of RK4 steps of the same
``dt``. Two steppers share the work (docs/MODEL.md §9, 'The batch'):

* the lane kernel (:mod:`uvms_sim_ros.model.lanes`) steps groups of LANES systems of one
  configuration together, one per SIMD lane, for the configurations it takes (flexible
  joints with Spong rotors in a constant current: the default preset and the paper's
  flexible-joint figures). Its states
  are rk4_n's to rounding, and bit for bit the same whatever the other systems, the threads
  or a diverging neighbour (a system that fails leaves its group; its neighbours stay);
* ``kernels.rk4_n``, the model's one stepper, steps the others one at a time: bit for bit
  the states ``UVMSModel.step_n`` gives them alone. So does a lane-group member for a call
  whose rows carry a current rate.

How the cores are used: the calling thread and the worker threads of a
:class:`~uvms_sim_ros.model.crew.Crew` each run :func:`rk4_batch` with the GIL released
(every kernel is compiled ``nogil``), claiming work items (a lane group, or CHUNK systems for
rk4_n) from one atomic counter until none is left. Between calls the workers spin on an
atomic for about half a millisecond before they sleep, so that back-to-back calls (a sweep,
a controller in the loop) pay no thread wake-up, which on a virtual machine cost some 50 µs
per call; and whichever thread is free takes the next item. Not numba's ``parallel=True``:
its default threading layer on a machine without TBB or OpenMP (workqueue) aborts when two
threads launch parallel kernels at once, which a Dask worker's threads or a node's executor
may do. Threads need no threading layer.

Shapes that differ between parameter sets: ``pf``, ``iw``, ``inert``, ``jr`` and ``hsl`` have
the same shape for every preset and joint model (rigid, torsional, hysteretic); ``hs`` has 2
rows (hull weight and buoyancy) with coupling ``full`` / ``fixed_base`` and 6 with ``none`` /
``km`` (the frozen payload's points). The batch stores ``hs`` flat, padded to the longest,
with each system's row count, and hands every system a C-contiguous view of its own rows.

Divergence does not stop the batch: a system whose step fails keeps its status, index and
time (the codes of ``rk4_n``: 1 non-finite or absurd state, 2 mass matrix not positive
definite), its row of the result is the state rk4_n stopped at, and later calls skip it
(its row passes through unchanged); the others go on.
"""

from __future__ import annotations

from collections.abc import Sequence
import math
import os
from typing import Any, NamedTuple
import weakref

from numba.core.registry import CPUDispatcher
import numpy as np
from uvms_sim_ros.errors import DivergenceError
from uvms_sim_ros.model import kernels as K
from uvms_sim_ros.model import lanes
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model.crew import atomic_add, atomic_store, C_ACK, C_JOB, C_NEXT, Crew
from uvms_sim_ros.model.jit import drop_stale_cache, jit, KERNEL_SOURCES
from uvms_sim_ros.model.kernel_data import KernelArgs
from uvms_sim_ros.model.model import UVMSModel
from uvms_sim_ros.model.params import UVMSParams

__all__ = ['BatchArgs', 'BatchModel', 'BatchStatus', 'lane_groups', 'rk4_batch',
           'stack_kernel_args']

#: rk4_batch status of a system that has not failed
OK = 0
#: systems a thread steps one after another: threads claim chunks, so that two threads
#: rarely write the same cache line of the result (a 26-float state row is not a whole
#: number of 64-byte lines), and a chunk is short enough to keep the threads balanced
CHUNK = 16
#: below this many system-steps per call the batch runs on the calling thread alone: the
#: hand-off to a worker costs a few µs while it spins, some 50 us when it sleeps
MIN_THREADED_STEPS = 200


class BatchArgs(NamedTuple):
    """The kernel arrays of B systems, stacked along a first axis of length B."""

    pf: np.ndarray      # (B, N_PF)
    iw: np.ndarray      # (B, N_IW) int64
    inert: np.ndarray   # (B, 2, 5, 6, 6)
    jr: np.ndarray      # (B, 5, 3)
    hs: np.ndarray      # (B, 4 H): hs rows flattened, padded to the longest H
    nhs: np.ndarray     # (B,) intp: rows of hs per system
    hsl: np.ndarray     # (B, 4, 4)


def stack_kernel_args(kps: Sequence[KernelArgs]) -> BatchArgs:
    """Stack the kernel arrays of several models (``UVMSModel.kp``) into :class:`BatchArgs`.

    Raises ValueError for an empty list or arrays whose shapes differ where they may not
    (every array but ``hs``).
    """
    if len(kps) == 0:
        raise ValueError('a batch needs at least one system, got none')
    first = kps[0]
    for k, kp in enumerate(kps):
        for name in ('pf', 'iw', 'inert', 'jr', 'hsl'):
            a, b = getattr(kp, name), getattr(first, name)
            if a.shape != b.shape:
                raise ValueError(f'system {k}: {name} has shape {a.shape}, expected {b.shape} '
                                 'as system 0')
        if kp.hs.ndim != 2 or kp.hs.shape[1] != 4:
            raise ValueError(f'system {k}: hs has shape {kp.hs.shape}, expected (n, 4)')
    nhs = np.array([kp.hs.shape[0] for kp in kps], dtype=np.intp)
    hs = np.zeros((len(kps), 4 * int(nhs.max())))
    for k, kp in enumerate(kps):
        hs[k, :kp.hs.size] = kp.hs.ravel()

    def stack(name: str, dtype: type) -> np.ndarray:
        return np.ascontiguousarray(np.stack([getattr(kp, name) for kp in kps]), dtype=dtype)

    return BatchArgs(stack('pf', np.float64), stack('iw', np.int64), stack('inert', np.float64),
                     stack('jr', np.float64), hs, nhs, stack('hsl', np.float64))


@jit
def _rk4_system(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray,
                hs: np.ndarray, nhs: np.ndarray, hsl: np.ndarray, x: np.ndarray, us: np.ndarray,
                t0: float, dt: float, n: int, out: np.ndarray, status: np.ndarray,
                index: np.ndarray, times: np.ndarray, work: np.ndarray, b: int) -> None:
    """Step system b alone with ``kernels.rk4_n`` (a failed one passes its row through)."""
    if status[b] != OK:
        for k in range(x.shape[1]):
            out[b, k] = x[b, k]
        return
    rows = nhs[b]
    st, idx, tf = K.rk4_n(pf[b], iw[b], inert[b], jr[b], hs[b, :4 * rows].reshape((rows, 4)),
                          hsl[b], x[b], us[b], t0, dt, n, out[b], work)
    status[b] = st
    index[b] = idx
    times[b] = tf


@jit
def _has_rates(us: np.ndarray, b: int) -> bool:
    """Tell whether an input row of system b has a current rate (the lane kernel takes none)."""
    for j in range(us.shape[1]):
        for k in range(L.IU_CURRENT_RATE, L.IU_CURRENT_RATE + 3):
            if us[b, j, k] != 0.0:
                return True
    return False


@jit
def _step_group(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray,
                hs: np.ndarray, nhs: np.ndarray, hsl: np.ndarray, x: np.ndarray,
                us: np.ndarray, t0: float, dt: float, n: int, out: np.ndarray,
                status: np.ndarray, index: np.ndarray, times: np.ndarray, work: np.ndarray,
                members: np.ndarray, active: np.ndarray, call: np.ndarray,
                g: np.ndarray) -> int:
    """Step one lane group; return the number of its active members.

    A member whose rows carry a current rate is stepped by rk4_n for this call; the others
    (``call``) by the lane kernel. When a lane fails, those are stepped by rk4_n, which
    gives a failing one its status; a member that failed leaves the group for good (its lane
    takes another member's data, inactive), and the lane kernel steps the others again: a
    member's states never depend on the others'.
    """
    count = 0
    lanes_left = 0
    for ln in range(members.shape[0]):
        call[ln] = active[ln]
        if active[ln] == 0:
            continue
        count += 1
        if _has_rates(us, members[ln]):
            call[ln] = 0
            _rk4_system(pf, iw, inert, jr, hs, nhs, hsl, x, us, t0, dt, n, out, status, index,
                        times, work, members[ln])
        else:
            lanes_left += 1
    if lanes_left == 0:
        return count
    t_end = t0 + n * dt if n > 0 else t0
    b_iw = iw[members[0]]
    if not lanes.rk4_lanes(g, b_iw, x, us, members, call, dt, n, out):
        keep = -1
        for ln in range(members.shape[0]):
            if call[ln] != 0:
                _rk4_system(pf, iw, inert, jr, hs, nhs, hsl, x, us, t0, dt, n, out, status,
                            index, times, work, members[ln])
                if status[members[ln]] == OK and keep < 0:
                    keep = ln
        for ln in range(members.shape[0]):  # the failed, and the padding lanes copying them
            if status[members[ln]] != OK:
                active[ln] = call[ln] = 0
                if keep >= 0:
                    members[ln] = members[keep]
                    lanes.copy_lane(g, keep, ln)
        if keep < 0 or not lanes.rk4_lanes(g, b_iw, x, us, members, call, dt, n, out):
            return count  # the healthy members keep rk4_n's states for this call
    for ln in range(members.shape[0]):
        if call[ln] != 0:
            index[members[ln]] = -1
            times[members[ln]] = t_end
    return count


@jit
def rk4_batch(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray,
              hs: np.ndarray, nhs: np.ndarray, hsl: np.ndarray, x: np.ndarray, us: np.ndarray,
              t0: float, dt: float, n: int, out: np.ndarray, status: np.ndarray,
              index: np.ndarray, times: np.ndarray, work: np.ndarray, ctl: np.ndarray,
              announce: int, groups: np.ndarray, active: np.ndarray, call: np.ndarray,
              garr: np.ndarray, singles: np.ndarray) -> int:
    """Advance the systems of the work items this caller claims by n RK4 steps.

    x, out: (B, NX) states before and after; us: (B, m, NU_INPUT) input rows per system (step
    k holds row min(k, m - 1), as rk4_n); status, index, times: (B,) per system, in and out:
    a system whose status is not 0 is skipped (its ``out`` row is its ``x`` row), one that
    fails now gets rk4_n's (status, index, time). work: (N_WORK,) scratch of this caller.
    The items: the G lane groups ``groups`` (G, LANES) system indices, each lane active
    (``active``, 1) or repeating a member (0), ``call`` the same shape of scratch, each group
    with its array ``garr[g]``
    (:mod:`~uvms_sim_ros.model.lanes`; :func:`_step_group`); then ``singles``, the other
    systems, in chunks of CHUNK stepped by ``rk4_n``. ctl: the int64 control array of a
    :class:`~uvms_sim_ros.model.crew.Crew` (or any with ctl[C_NEXT] = 0 for a caller alone):
    items are claimed from its counter until none is left, by every thread of the call;
    ``announce`` > 0 is first stored into ctl[C_JOB] (the call's number,
    :meth:`Crew.run`). Returns the number of systems stepped, or -1 if an array's first axis
    is not B.
    """
    if announce > 0:
        atomic_store(ctl, C_JOB, announce)
    nsys = pf.shape[0]
    if (x.shape[0] != nsys or out.shape[0] != nsys or us.shape[0] != nsys
            or status.shape[0] != nsys or index.shape[0] != nsys or times.shape[0] != nsys
            or iw.shape[0] != nsys or inert.shape[0] != nsys or jr.shape[0] != nsys
            or hs.shape[0] != nsys or nhs.shape[0] != nsys or hsl.shape[0] != nsys):
        return -1
    stepped = 0
    ngroups = groups.shape[0]
    items = ngroups + (singles.shape[0] + CHUNK - 1) // CHUNK
    while True:
        c = atomic_add(ctl, C_NEXT, 1)
        if c >= items:
            break
        if c < ngroups:
            stepped += _step_group(pf, iw, inert, jr, hs, nhs, hsl, x, us, t0, dt, n, out,
                                   status, index, times, work, groups[c], active[c], call[c],
                                   garr[c])
            continue
        s0 = (c - ngroups) * CHUNK
        for k in range(s0, min(s0 + CHUNK, singles.shape[0])):
            _rk4_system(pf, iw, inert, jr, hs, nhs, hsl, x, us, t0, dt, n, out, status, index,
                        times, work, singles[k])
            stepped += 1
    return stepped


def lane_groups(models: Sequence[UVMSModel]) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                      np.ndarray]:
    """Split B systems into lane groups and singles: (groups, active, garr, singles).

    A system joins a lane group when its configuration is one the lane kernel steps
    (``lanes.lanes_supported``) in a constant current; groups hold up to LANES systems with
    the same switches ``iw``, in index order (the last lanes of a group that is not full
    repeat its last member, inactive). The others are singles, stepped by rk4_n.
    """
    classes: dict[tuple[int, ...], list[int]] = {}
    singles: list[int] = []
    for b, m in enumerate(models):
        iw = m.kp.iw
        if (m.current.constant and lanes.lanes_supported(iw)
                and m.kp.hs.shape[0] <= lanes.HULL_ROWS):
            classes.setdefault(tuple(int(v) for v in iw), []).append(b)
        else:
            singles.append(b)
    chunks = [ids[k:k + lanes.LANES] for ids in classes.values()
              for k in range(0, len(ids), lanes.LANES)]
    groups = np.zeros((len(chunks), lanes.LANES), dtype=np.intp)
    active = np.zeros((len(chunks), lanes.LANES), dtype=np.int64)
    garr = np.zeros((len(chunks), lanes.N_LANE_GROUP))
    for g, ids in enumerate(chunks):
        groups[g] = ids + [ids[-1]] * (lanes.LANES - len(ids))
        active[g, :len(ids)] = 1
        lanes.lane_params([models[b].kp for b in ids], garr[g])
    return groups, active, garr, np.array(singles, dtype=np.intp)


class _Job(NamedTuple):
    """The arrays and numbers of one call, and each thread's count of systems stepped."""

    x: np.ndarray
    us: np.ndarray
    t: float
    dt: float
    n: int
    out: np.ndarray
    counts: list[int]
    ctl: np.ndarray


class BatchStatus(NamedTuple):
    """Per system: rk4_n's status (0 ok), the bad state index (or -1) and the failure time."""

    status: np.ndarray   # (B,) int64
    state_index: np.ndarray  # (B,) int64
    time: np.ndarray     # (B,) s

    def ok(self) -> np.ndarray:
        """Return a (B,) bool mask of the systems that have not failed."""
        return self.status == OK

    def error(self, k: int, x: np.ndarray) -> Exception | None:
        """Return the exception ``UVMSModel.step_n`` raises for system k's failure, or None.

        x: the (B, NX) states the failing call returned (the bad value is read from them).
        """
        st = int(self.status[k])
        t = float(self.time[k])
        if st == OK:
            return None
        if st == 1:
            idx = int(self.state_index[k])
            return DivergenceError(state_name=L.STATE_NAMES[idx], time=t, value=float(x[k, idx]))
        if st == 2:
            return DivergenceError(state_name='M(alpha)', time=t,
                                   message=f'mass matrix not positive definite at t = {t:g} s')
        return RuntimeError('a model kernel refused its arrays (wrong size): a bug')

    def describe(self, k: int) -> str:
        """Return what went wrong with system k in words ('' if nothing did)."""
        st = int(self.status[k])
        if st == OK:
            return ''
        t = float(self.time[k])
        if st == 1:
            return f'state {L.STATE_NAMES[int(self.state_index[k])]} diverged at t = {t:g} s'
        if st == 2:
            return f'mass matrix not positive definite at t = {t:g} s'
        return f'kernel refused its arrays (status {st}): a bug'


def default_threads() -> int:
    """Return the number of threads a batch uses by default: the usable cores."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class BatchModel:
    """B independent UVMS models stepped together (module docstring).

    ``systems``: UVMSParams or UVMSModel, one per system. The status of every system persists
    across calls (:attr:`status`); :meth:`reset_status` clears it.
    """

    def __init__(self, systems: Sequence[UVMSParams | UVMSModel], threads: int | None = None):
        """Stack the kernel data of ``systems``; ``threads`` (default: the usable cores)."""
        self.models = [s if isinstance(s, UVMSModel) else UVMSModel(s) for s in systems]
        self.args = stack_kernel_args([m.kp for m in self.models])
        self.size = len(self.models)
        nthreads = default_threads() if threads is None else int(threads)
        if nthreads < 1:
            raise ValueError(f'threads = {threads!r} must be >= 1')
        self.threads = min(nthreads, self.size)
        self.dt_default = self.models[0].dt_default
        #: every system in a constant current: a held actuator row is one full row
        self._constant_currents = all(m.current.constant for m in self.models)
        self._work = np.empty((self.threads, K.N_WORK))
        #: the lane groups (lanes.rk4_lanes) and the systems stepped alone (rk4_n)
        self._groups, self._active, self._garr, self._singles = lane_groups(self.models)
        #: the lanes of each group the lane kernel steps in a call (scratch of rk4_batch)
        self._call = np.zeros_like(self._active)
        #: the control array of a call on the calling thread alone
        self._solo = np.zeros(C_ACK, dtype=np.int64)
        self._crew = Crew(self.threads - 1, _share(self)) if self.threads > 1 else None
        if self._crew is not None:  # stop the threads when the batch is garbage collected
            weakref.finalize(self, self._crew.close)
        self.status = BatchStatus(np.zeros(self.size, dtype=np.int64),
                                  np.full(self.size, -1, dtype=np.int64), np.zeros(self.size))

    @property
    def in_lanes(self) -> np.ndarray:
        """(B,) bool: the systems the lane kernel steps (the others: rk4_n, one at a time)."""
        mask = np.zeros(self.size, dtype=bool)
        mask[self._groups[self._active != 0]] = True
        return mask

    def close(self) -> None:
        """Stop the worker threads (also done when the model is garbage collected)."""
        if self._crew is not None:
            self._crew.close()
            self._crew = None

    def __enter__(self) -> BatchModel:
        """Return self (``with BatchModel(...) as batch``)."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Stop the worker threads."""
        self.close()

    def initial_states(self) -> np.ndarray:
        """Return the (B, NX) initial states, one per system (``UVMSModel.initial_state``)."""
        return np.stack([m.initial_state() for m in self.models])

    def reset_status(self) -> None:
        """Mark every system as not failed (and back in its lane group)."""
        self._groups, self._active, self._garr, self._singles = lane_groups(self.models)
        self._call = np.zeros_like(self._active)
        self.status.status[:] = OK
        self.status.state_index[:] = -1
        self.status.time[:] = 0.0

    def _actuator_rows(self, u: np.ndarray, t: float, h: float, n: int) -> np.ndarray | None:
        """Return actuator-only inputs completed with each system's own current, else None.

        (8,) or (B, 8) held over the n steps, or (B, m, 8) one row per step, as
        ``UVMSModel.step_n`` and ``step_seq`` complete them (docs/MODEL.md §3.3): a held
        row in a constant current is one row, in a current that changes one row per step.
        One Python call per system: the full rows of ``INPUT_NAMES`` are the fast form.
        """
        na = L.NU_ACTUATOR
        if u.shape == (na,):
            u = np.broadcast_to(u, (self.size, na))
        if u.shape == (self.size, na):
            held = self._constant_currents or n < 1
            u = u.reshape(self.size, 1, na) if held else np.repeat(u[:, None, :], n, axis=1)
        elif not (u.ndim == 3 and u.shape[0] == self.size and u.shape[2] == na
                  and u.shape[1] > 0):
            return None
        self._check_finite(u)
        return np.stack([m.current.rows(u[b], t, h) for b, m in enumerate(self.models)])

    @staticmethod
    def _check_finite(u: np.ndarray) -> None:
        if np.isfinite(u).all():
            return
        b, k, j = (int(v) for v in np.argwhere(~np.isfinite(u))[0])
        raise ValueError(f'input {L.INPUT_NAMES[j]} of system {b} at row {k} = '
                         f'{u[b, k, j]!r} is not finite')

    def _inputs(self, u: np.ndarray, t: float, h: float, n: int) -> np.ndarray:
        """Return u as a C-contiguous (B, m, NU_INPUT) array, checking shape and finiteness."""
        u = np.asarray(u, dtype=float)
        nu = L.NU_INPUT
        if u.shape[-1:] == (L.NU_ACTUATOR,):
            rows = self._actuator_rows(u, t, h, n)
            if rows is not None:
                return rows
        if u.shape == (nu,):
            u = np.broadcast_to(u, (self.size, 1, nu))
        elif u.shape == (self.size, nu):
            u = u.reshape(self.size, 1, nu)
        elif not (u.ndim == 3 and u.shape[0] == self.size and u.shape[2] == nu
                  and u.shape[1] > 0):
            raise ValueError(f'inputs must have shape ({nu},), ({self.size}, {nu}) or '
                             f'({self.size}, m, {nu}) {tuple(L.INPUT_NAMES)}, or the same '
                             f'with the {L.NU_ACTUATOR} actuators only, got {u.shape}')
        self._check_finite(u)
        return np.ascontiguousarray(u)

    def step_n(self, x: np.ndarray, u: np.ndarray, t: float, dt: float | None = None,
               n: int = 1) -> tuple[np.ndarray, BatchStatus]:
        """Advance every system not failed by n RK4 steps of ``dt``; return (new x, status).

        x: (B, NX). u: (NU_INPUT,) for all, (B, NU_INPUT) per system, or (B, m, NU_INPUT)
        input rows per system (step k holds row min(k, m - 1)); or the same shapes with the
        NU_ACTUATOR = 8 actuators only, which each system completes with its own current as
        ``UVMSModel.step_n`` does (a few µs of Python per system and call). Failed systems
        keep their state and status; nothing raises for a diverging system (see
        :attr:`status`).
        """
        x = np.ascontiguousarray(x, dtype=float)
        if x.shape != (self.size, L.NX):
            raise ValueError(f'states must have shape ({self.size}, {L.NX}), got {x.shape}')
        h = self.dt_default if dt is None else float(dt)
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f'step dt = {dt!r} s must be positive and finite')
        if n < 0:
            raise ValueError(f'number of steps n = {n} must be >= 0')
        us = self._inputs(u, float(t), h, int(n))
        out = np.empty_like(x)
        failed = self.status.status != OK  # their rows pass through (a lane group skips them)
        crew = self._crew
        if crew is None or self.size * n < MIN_THREADED_STEPS:
            job = _Job(x, us, float(t), h, int(n), out, [0], self._solo)
            self._solo[C_NEXT] = 0
            self._step(0, job)
        else:  # every thread claims chunks until none is left (balanced, failed or not)
            job = _Job(x, us, float(t), h, int(n), out, [0] * self.threads, crew.ctl)
            crew.run(job, lambda number: self._step(0, job, number))
        if min(job.counts) < 0:
            raise RuntimeError('rk4_batch refused its arrays (first axis not B): a bug')
        out[failed] = x[failed]
        return out, self.status

    def _step(self, thread: int, job: _Job, announce: int = 0) -> None:
        """Step the chunks ``thread`` claims for ``job`` (0: the calling thread)."""
        a, s = self.args, self.status
        job.counts[thread] = rk4_batch(a.pf, a.iw, a.inert, a.jr, a.hs, a.nhs, a.hsl, job.x,
                                       job.us, job.t, job.dt, job.n, job.out, s.status,
                                       s.state_index, s.time, self._work[thread], job.ctl,
                                       announce, self._groups, self._active,
                                       self._call, self._garr, self._singles)


def _share(batch: BatchModel) -> Any:
    """Return the workers' part of a call: ``share(worker, job)``, holding ``batch`` weakly.

    (A strong reference from the worker threads would keep the batch alive, and its threads
    with it, after its last user let go.)
    """
    ref = weakref.ref(batch)

    def share(worker: int, job: _Job) -> None:
        owner = ref()
        if owner is not None:
            owner._step(worker, job)
    return share


#: the files whose compiled code ends up in :func:`rk4_batch`: the model kernels, the lane
#: kernel and this one (every compiled function of this module is emptied with it)
BATCH_SOURCES = KERNEL_SOURCES + ('lanes.py', 'batch.py', 'crew.py')
drop_stale_cache([obj for obj in list(globals().values()) if isinstance(obj, CPUDispatcher)
                  and obj.py_func.__module__ == __name__],
                 'uvms_sim_ros.batch_sources.sha256', BATCH_SOURCES)
