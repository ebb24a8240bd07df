# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Run the runs of a sweep in lockstep with the batch kernel (``uvms_sweep --batch``).

Every variant of every run in a chunk is one system of a
:class:`~uvms_sim_ros.model.batch.BatchModel`; systems with the same step, output period and
number of samples advance together, one output period per call, over all cores. The sampling
is that of the scenario runner (:mod:`uvms_sim_ros.scenario.runner`): inputs held over each
physics step at their value at its start, u_k = u(k dt), output row i at t_i = i n dt from
``model.outputs(t_i, x_i, u(t_i))``. The states are those of ``UVMSModel.step_n``: bit for
bit for the systems the batch steps with rk4_n, so that the table is the same as with the
process pool (``test/test_sweep.py`` checks that, diverging runs included), and to rounding
(10^-11 of the state at most) for the ones its lane kernel steps (flexible joints with Spong
rotors in a constant current; :mod:`uvms_sim_ros.model.batch`).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
import math

import numpy as np
from uvms_sim_ros.errors import DivergenceError
from uvms_sim_ros.model import INPUT_NAMES, OUTPUT_COLUMNS, UVMSModel
from uvms_sim_ros.model.batch import BatchModel
from uvms_sim_ros.scenario.results import VariantResult
from uvms_sim_ros.scenario.runner import (
    initial_state,
    input_rows,
    steps_per_sample,
    variant_params,
    variant_profiles,
)
from uvms_sim_ros.sweep.execute import row_of, RunTask, task_scenario

__all__ = ['CHUNK_SYSTEMS', 'run_batched']

#: systems stepped together at most (their sampled outputs are held in memory until the end)
CHUNK_SYSTEMS = 256


class _System:
    """One variant of one run: its model, sampling and the rows sampled so far."""

    def __init__(self, task_pos: int, scenario, variant) -> None:
        self.task_pos = task_pos
        self.scenario = scenario
        self.variant = variant
        self.params = variant_params(scenario, variant)
        self.model = UVMSModel(self.params)
        self.dt = float(scenario.dt if scenario.dt is not None else self.model.dt_default)
        self.n = steps_per_sample(self.dt, scenario.output_rate, scenario.source)
        self.n_samples = int(math.floor(scenario.duration * scenario.output_rate + 1e-9)) + 1
        self.profiles = variant_profiles(self.model, variant)
        const = all(p.constant_over(0.0, scenario.duration) for p in self.profiles)
        self.u_const = input_rows(self.profiles, np.zeros(1), self.dt)[0] if const else None
        self.x0 = initial_state(self.model, self.params, variant)
        self.rows = np.empty((self.n_samples, len(OUTPUT_COLUMNS)))
        self.error: DivergenceError | None = None

    def key(self) -> tuple:
        return (self.dt, self.n, self.n_samples)

    def u_at(self, t: float) -> np.ndarray:
        """Return u(t) (the runner's output input)."""
        if self.u_const is not None:
            return self.u_const
        return input_rows(self.profiles, np.array([t]), self.dt)[0]

    def block(self, step0: int) -> np.ndarray:
        """Return the (n, NU) inputs of steps step0 .. step0 + n - 1 (held at each start)."""
        if self.u_const is not None:
            return np.broadcast_to(self.u_const, (self.n, len(self.u_const)))
        return input_rows(self.profiles, (step0 + np.arange(self.n)) * self.dt, self.dt)

    def fail(self, exc: DivergenceError) -> None:
        """Record the runner's error for this variant."""
        self.error = DivergenceError(f'scenario {self.scenario.name!r} variant '
                                     f'{self.variant.name!r}: {exc}', exc.state_name, exc.time,
                                     exc.value)


def _lockstep(systems: Sequence[_System], threads: int | None) -> None:
    """Advance ``systems`` (same dt, n and sample count) together, sampling their outputs."""
    first = systems[0]
    dt, n = first.dt, first.n
    with BatchModel([s.model for s in systems], threads=threads) as batch:
        x = np.stack([s.x0 for s in systems])
        us = np.zeros((len(systems), n, len(INPUT_NAMES)))
        alive = [True] * len(systems)
        for i in range(first.n_samples):
            step0 = i * n
            t_i = step0 * dt
            last = i == first.n_samples - 1
            for b, s in enumerate(systems):
                if not alive[b]:
                    continue
                try:
                    s.rows[i] = s.model.outputs(t_i, x[b], s.u_at(t_i)).as_row()
                except DivergenceError as exc:  # the runner does not wrap this one
                    s.error, alive[b] = exc, False
                    continue
                if not last:
                    us[b] = s.block(step0)
            if last or not any(alive):
                break
            x_new, status = batch.step_n(x, us, t_i, dt, n)
            for b, s in enumerate(systems):
                if alive[b] and status.status[b] != 0:
                    err = status.error(b, x_new)
                    if not isinstance(err, DivergenceError):
                        raise err if err is not None else RuntimeError('batch status: a bug')
                    s.fail(err)
                    alive[b] = False
            x = x_new


def _chunks(tasks: Sequence[RunTask]) -> Iterator[list[tuple[RunTask, object]]]:
    """Yield lists of (task, scenario) with at most CHUNK_SYSTEMS variants in all."""
    chunk: list[tuple[RunTask, object]] = []
    size = 0
    for task in tasks:
        scenario = task_scenario(task)
        if chunk and size + len(scenario.variants) > CHUNK_SYSTEMS:
            yield chunk
            chunk, size = [], 0
        chunk.append((task, scenario))
        size += len(scenario.variants)
    if chunk:
        yield chunk


def run_batched(tasks: Sequence[RunTask], threads: int | None = None) -> Iterator[dict]:
    """Yield the row of every task, running them chunk by chunk in lockstep (module docstring).

    ``threads``: the batch kernel's threads (default: the usable cores).
    """
    for chunk in _chunks(tasks):
        systems = [_System(pos, scn, v) for pos, (_, scn) in enumerate(chunk)
                   for v in scn.variants]
        groups: dict[tuple, list[_System]] = {}
        for s in systems:
            groups.setdefault(s.key(), []).append(s)
        for group in groups.values():
            _lockstep(group, threads)
        for pos, (task, scn) in enumerate(chunk):
            mine = [s for s in systems if s.task_pos == pos]
            failed = next((s.error for s in mine if s.error is not None), None)
            if failed is not None:
                yield row_of(task, scn, failed)
                continue
            results = {s.variant.name: VariantResult(
                name=s.variant.name, label=s.variant.label, columns=tuple(OUTPUT_COLUMNS),
                data=s.rows, params=s.params, plot=s.variant.plot,
                steps=s.n * (s.n_samples - 1)) for s in mine}
            yield row_of(task, scn, results)
