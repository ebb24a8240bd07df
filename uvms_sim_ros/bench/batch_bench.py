# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Speed of the batch kernel (``python -m uvms_sim_ros.bench.batch_bench``; a script, not a test).

B systems of the default preset (hysteretic joints, coupling full, friction, all
hydrodynamics, the current and held inputs of :mod:`uvms_sim_ros.bench.model_bench`, each
system with its own motor torques) advance together, one control period of n RK4 steps per
call. It prints, for n = 20 (the node's 10 ms period) and n = 1 (a controller at the physics
rate):

* system-steps per second of ``BatchModel.step_n`` over all cores and over one thread;
* the same systems one by one, one ``UVMSModel.step_n(x, u, t, dt, n)`` per system per
  period, in the same run: the ratio batch / one by one is the speed-up of a sweep that
  steps its runs together instead of one after another (both advance one control period per
  call, both from Python);
* MuJoCo's batched rollout (``mujoco.rollout.Rollout``, the same number of threads) of B
  rigid stand-ins (:mod:`uvms_sim_ros.bench.mujoco_standin`), ``nstep = n`` per call from
  the states of the previous call, when mujoco is installed.

It also checks that the batch ends in the states of the one-by-one runs to rounding (the lane
kernel, :mod:`uvms_sim_ros.model.lanes`, does not fuse multiply-adds as the single stepper
does; ``ROUNDING_TOL`` of the state's size) and bit for bit in the same states on all
threads as on one.
Every figure is the best of ``--repeats`` repeats taken round-robin over the cases (the
:class:`~uvms_sim_ros.bench.model_bench.Best` of ``uvms_benchmark``); wall time, and the CPU
time of the process in parentheses (over both cores it is up to twice the wall time).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import json
from pathlib import Path
import sys
import time
from typing import Any

import numpy as np
from uvms_sim_ros.bench.model_bench import Best, CURRENT, INPUTS, machine_line, NO_MUJOCO
from uvms_sim_ros.bench.mujoco_standin import make_standin
from uvms_sim_ros.model import load_params
from uvms_sim_ros.model.batch import BatchModel, default_threads
from uvms_sim_ros.model.lanes import ROUNDING_TOL

__all__ = ['TARGET_RATIO', 'TARGET_RATE', 'main', 'run']

TARGET_RATE = 5.0e5   # target: system-steps per second of the default preset over both cores
TARGET_RATIO = 4.0    # target: batch against the same systems one by one through step_n

Cases = dict[str, tuple[Callable[[], Any], int]]


def _inputs(nsys: int) -> np.ndarray:
    """Return (B, NU) held inputs: INPUTS with motor torques spread over the systems."""
    u = np.tile(INPUTS, (nsys, 1))
    u[:, 6] = INPUTS[6] * np.linspace(0.5, 1.5, nsys)
    u[:, 7] = INPUTS[7] * np.linspace(1.5, 0.5, nsys)
    return u


def _model_cases(nsys: int, n: int, periods: int, threads: int, check: list[str],
                 diffs: dict[int, float]) -> tuple[Cases, list[BatchModel]]:
    """Build the timed closures of the batch (all threads, one thread) and of one by one."""
    params = load_params(overrides={'current': list(CURRENT)})
    u = _inputs(nsys)
    batches = [BatchModel([params] * nsys, threads=threads), BatchModel([params] * nsys, 1)]
    models = batches[0].models
    x0 = batches[0].initial_states()
    dt = params.dt
    final: dict[str, np.ndarray] = {}

    def batch_run(batch: BatchModel, key: str) -> Callable[[], None]:
        def run() -> None:
            x, t = x0, 0.0
            for _ in range(periods):
                x, status = batch.step_n(x, u, t, dt, n)
                t += n * dt
            if not status.ok().all():
                raise RuntimeError(f'batch benchmark: a system failed: {status.describe(0)}')
            final[key] = x
        return run

    def one_by_one() -> None:
        xs = [x0[k] for k in range(nsys)]
        t = 0.0
        for _ in range(periods):
            for k, model in enumerate(models):
                xs[k] = model.step_n(xs[k], u[k], t, dt, n)
            t += n * dt
        final['single'] = np.stack(xs)

    def compare() -> None:
        ref = final['single']
        err = float(np.max(np.abs(final['batch'] - ref))) / max(1.0, float(np.max(np.abs(ref))))
        diffs[n] = max(diffs.get(n, 0.0), err)
        found = []
        if err > ROUNDING_TOL:
            found.append(f'n = {n}: batch differs from one by one by {err:.2g} of the state')
        if not np.array_equal(final['batch'], final['batch1']):
            found.append(f'n = {n}: batch with {threads} threads differs from 1 thread')
        check.extend(f for f in found if f not in check)

    steps = nsys * n * periods
    return ({f'batch/{n}': (batch_run(batches[0], 'batch'), steps),
             f'batch1/{n}': (batch_run(batches[1], 'batch1'), steps),
             f'single/{n}': (one_by_one, steps), f'compare/{n}': (compare, 1)}, batches)


def _mujoco_cases(nsys: int, n: int, periods: int, threads: int) -> tuple[Cases, Any]:
    """Build the timed closure of MuJoCo's rollout of B rigid stand-ins (ImportError without)."""
    import mujoco
    from mujoco import rollout

    params = load_params(overrides={'joint': 'rigid', 'current': list(CURRENT)})
    m, d = make_standin(params, INPUTS)
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    spec = mujoco.mjtState.mjSTATE_QFRC_APPLIED | mujoco.mjtState.mjSTATE_XFRC_APPLIED
    s0 = np.empty(mujoco.mj_stateSize(m, full))
    mujoco.mj_getState(m, d, s0, full)
    c0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, c0, spec)
    state0 = np.tile(s0, (nsys, 1))
    control = np.tile(c0, (nsys, 1, 1))
    datas = [mujoco.MjData(m) for _ in range(threads)]
    pool = rollout.Rollout(nthread=threads)
    out = np.empty((nsys, n, s0.size))

    def run() -> None:
        s = state0
        for _ in range(periods):
            pool.rollout(m, datas, s, control, control_spec=spec, nstep=n, state=out)
            s = out[:, -1, :]
        if not np.isfinite(s).all():
            raise RuntimeError('MuJoCo rollout diverged in the benchmark run')

    return {f'mujoco/{n}': (run, nsys * n * periods)}, pool


def run(nsys: int, periods: int, repeats: int, threads: int, log: Callable[[str], None]) \
        -> dict[str, Any]:
    """Measure every case round-robin; return {'best': Best, 'mujoco_error', 'check', 'diffs'}.

    diffs: per n, the largest difference of batch and one by one, relative to the state's size.
    """
    check: list[str] = []
    diffs: dict[int, float] = {}
    cases: Cases = {}
    closers: list[Any] = []
    mj_error = ''
    t0 = time.perf_counter()
    for n in (20, 1):
        per = periods if n > 1 else periods * 20
        c, batches = _model_cases(nsys, n, per, threads, check, diffs)
        cases.update(c)
        closers += batches
        try:
            c, pool = _mujoco_cases(nsys, n, per, threads)
            cases.update(c)
            closers.append(pool)
        except ImportError:
            mj_error = NO_MUJOCO
    try:
        for fn, _ in cases.values():  # compile or load the numba cache
            fn()
        log(f'(first calls, including numba compile or cache load: '
            f'{time.perf_counter() - t0:.1f} s)')
        best = Best()
        for _ in range(repeats):
            for key, (fn, count) in cases.items():
                best.measure(key, fn, count)
    finally:
        for c in closers:
            c.close()
    return {'best': best, 'mujoco_error': mj_error, 'check': check, 'diffs': diffs}


def _rate(best: Best, key: str) -> str:
    """'system-steps/s wall (cpu)' of ``key``."""
    return f'{1e6 / best.wall[key]:.3g} ({1e6 / best.cpu[key]:.3g})'


def report(res: dict[str, Any], nsys: int, threads: int) -> list[str]:
    """Return the printed lines of a :func:`run` result."""
    best: Best = res['best']
    lines = [f'Batch of {nsys} systems, default preset, {threads} threads; system-steps per '
             'second, wall (cpu):',
             f'{"n per call":<11} {"batch":>20} {"batch, 1 thread":>20} {"one by one":>20} '
             f'{"MuJoCo rollout":>20} {"batch/one":>10} {"batch/MuJoCo":>13}']
    for n in (20, 1):
        b, s = best.wall[f'batch/{n}'], best.wall[f'single/{n}']
        mj = best.wall.get(f'mujoco/{n}')
        lines.append(f'{n:<11} {_rate(best, f"batch/{n}"):>20} {_rate(best, f"batch1/{n}"):>20} '
                     f'{_rate(best, f"single/{n}"):>20} '
                     f'{_rate(best, f"mujoco/{n}") if mj else "n/a":>20} {s / b:>10.2f} '
                     f'{(mj / b if mj else float("nan")):>13.2f}')
    if res['mujoco_error']:
        lines.append(res['mujoco_error'])
    b20, s20 = best.wall['batch/20'], best.wall['single/20']
    rate = 1e6 / b20
    lines += [
        '',
        f'target >= {TARGET_RATE:.0e} system-steps/s (n = 20, all threads): '
        f'{"met" if rate >= TARGET_RATE else "NOT met"} ({rate:.3g})',
        f'target batch >= {TARGET_RATIO:g} x one by one: n = 20 '
        f'{"met" if s20 / b20 >= TARGET_RATIO else "NOT met"} ({s20 / b20:.2f}), n = 1 '
        f'{"met" if best.wall["single/1"] / best.wall["batch/1"] >= TARGET_RATIO else "NOT met"}'
        f' ({best.wall["single/1"] / best.wall["batch/1"]:.2f})',
        f'batch against one by one: largest difference {max(res["diffs"].values()):.1e} of the '
        f'state (the lane kernel rounds otherwise; limit {ROUNDING_TOL:g}); all threads against '
        f'one: bit for bit: ' + ('yes' if not res['check'] else 'NO: ' + '; '.join(res['check'])),
    ]
    return lines


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m uvms_sim_ros.bench.batch_bench``."""
    ap = argparse.ArgumentParser(prog='batch_bench', description=__doc__.split('\n')[0])
    ap.add_argument('--systems', type=int, default=256, help='systems in the batch (256)')
    ap.add_argument('--periods', type=int, default=4,
                    help='control periods of 20 steps per timed call (4; 80 of 1 step)')
    ap.add_argument('--repeats', type=int, default=11, help='repeats (best of; 11)')
    ap.add_argument('--threads', type=int, default=None,
                    help='threads of the batch and of MuJoCo (default: the usable cores)')
    ap.add_argument('--quick', action='store_true', help='16 systems, 1 period, 2 repeats')
    ap.add_argument('--json', type=Path, default=None, help='also write the figures as JSON')
    args = ap.parse_args(argv)
    if args.quick:
        args.systems, args.periods, args.repeats = 16, 1, 2
    threads = default_threads() if args.threads is None else args.threads
    if min(args.systems, args.periods, args.repeats, threads) < 1:
        ap.error('--systems, --periods, --repeats and --threads must be >= 1')
    t0 = time.perf_counter()
    res = run(args.systems, args.periods, args.repeats, threads,
              lambda msg: print(msg, file=sys.stderr, flush=True))
    lines = ['batch_bench: the batch kernel (uvms_sim_ros.model.batch) against one by one and '
             'MuJoCo', machine_line()]
    lines += report(res, args.systems, threads)
    lines.append(f'\n(benchmark took {time.perf_counter() - t0:.0f} s)')
    print('\n'.join(lines), flush=True)
    if args.json is not None:
        best: Best = res['best']
        args.json.write_text(json.dumps({'us_wall': best.wall, 'us_cpu': best.cpu,
                                         'systems': args.systems, 'threads': threads,
                                         'check': res['check'],
                                         'diffs': res['diffs']}, indent=2) + '\n',
                             encoding='utf-8')
    return 0 if not res['check'] else 1


if __name__ == '__main__':
    sys.exit(main())
