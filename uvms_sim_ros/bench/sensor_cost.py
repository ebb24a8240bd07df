# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""CPU cost of the sensors in the node's loop, without DDS (a script, not a test).

Builds the node's loop (:class:`~uvms_sim_ros.sim.loop.SimulationLoop` with the scene stream,
as ``uvms_sim`` runs it, nothing published, /tf and markers serialized as for a viewer) five
times (:data:`CASES`): sensors off, each period as one compiled call (``off``, the node's
path, :mod:`uvms_sim_ros.sim.period`) and step by step (``off-steps``); all four sensors on
at their default rates through the plain-float reference path (``reference``:
``SensorStream(..., compiled=False)``, every sample in Python, every message through
``SensorEncoder``), through the compiled sensor path step by step (``compiled``) and with the
period as one compiled call (``one-call``, the node's). It runs ``--ticks`` control periods
of each, round-robin over ``--repeats`` rounds so that load bursts hit every case alike, and
prints the thread CPU time per tick, median and range over the rounds:

* warm: ticks back to back, as at real_time_factor 0;
* cold: a 64 MB buffer is written between two ticks, so that each tick starts with the CPU
  caches full of other data, as after the 10 ms sleep of a real-time tick on a shared
  machine. On the 2-core VM of docs/BENCHMARKS.md this gives the loop's share of what the
  node costs at real_time_factor 1.

Usage: ``python -m uvms_sim_ros.bench.sensor_cost [--ticks N] [--repeats R] [--json FILE]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
from pathlib import Path
import sys
import time
from typing import Any

import numpy as np
from uvms_sim_ros.model import load_params, UVMSModel
from uvms_sim_ros.model.sensor_params import load_sensor_params, SENSORS
from uvms_sim_ros.sim.config import load_node_defaults
from uvms_sim_ros.sim.loop import SimulationLoop
from uvms_sim_ros.sim.scene import SceneStream
from uvms_sim_ros.sim.sensors import SensorStream

__all__ = ['CASES', 'main', 'measure']

#: case -> (sensor path: None off, False the plain-float reference, True compiled; the
#: period as one compiled call)
CASES: dict[str, tuple[bool | None, bool]] = {
    'off': (None, True), 'off-steps': (None, False), 'reference': (False, False),
    'compiled': (True, False), 'one-call': (True, True)}
#: bytes written between two cold ticks (more than the caches below the last level)
EVICT_BYTES = 64 * 1024 * 1024


def _loop(compiled: bool | None, one_call: bool = True) -> SimulationLoop:
    """Return the node's loop at the defaults with a wrench held; sensors per ``compiled``."""
    params = load_params()
    model = UVMSModel(params)
    cfg = dataclasses.replace(load_node_defaults(), real_time_factor=0.0, thread_priority=0,
                              command_timeout=0.0)
    loop = SimulationLoop(model, cfg, lambda level, text: None)
    loop.one_call = one_call
    loop.streams.append(SceneStream(params, cfg, tf=True))
    if compiled is not None:
        sensors = load_sensor_params().replace(**{f'{s}.enabled': True for s in SENSORS})
        loop.streams.append(SensorStream(model, sensors, loop.x0, compiled=compiled))
    loop.intake.submit_wrench('', (20.0, 0.0, 5.0, 0.0, 0.0, 1.0))
    return loop


def _round(loop: SimulationLoop, ticks: int, evict: np.ndarray | None) -> float:
    """Return the mean thread CPU time (us) of ``ticks`` ticks, evicting the caches or not."""
    total = 0
    with loop.sim_lock:
        for _ in range(ticks):
            if evict is not None:
                evict += 1.0
            t0 = time.thread_time_ns()
            loop.tick()
            total += time.thread_time_ns() - t0
    return total / ticks / 1e3


def measure(ticks: int = 200, repeats: int = 9) -> dict[str, Any]:
    """Return {case: {'warm': [us per tick per round], 'cold': [...]}} (module docstring)."""
    loops = {name: _loop(*case) for name, case in CASES.items()}
    evict = np.zeros(EVICT_BYTES // 8)
    for loop in loops.values():
        _round(loop, 20, None)  # compile, fill the caches of the sample steps
    out: dict[str, Any] = {name: {'warm': [], 'cold': []} for name in CASES}
    for _ in range(repeats):
        for mode in ('warm', 'cold'):
            for name, loop in loops.items():
                out[name][mode].append(_round(loop, ticks, evict if mode == 'cold' else None))
    return out


def _stats(values: list[float]) -> tuple[float, float, float]:
    v = sorted(values)
    return v[len(v) // 2], v[0], v[-1]


def _table(result: dict[str, Any], period: float) -> str:
    lines = ['Loop tick, thread CPU us per control period: median (min-max) over the rounds;',
             f'share of one core at {1.0 / period:g} Hz; increment over sensors off on the '
             'same path (one call or step by step)',
             f'{"case":<10} {"warm":>22} {"cold":>22} {"cold share":>10} {"cold +":>8}']
    for name, (_, one_call) in CASES.items():
        off_cold = _stats(result['off' if one_call else 'off-steps']['cold'])[0]
        cells = []
        for mode in ('warm', 'cold'):
            med, lo, hi = _stats(result[name][mode])
            cells.append(f'{med:7.1f} ({lo:6.1f}-{hi:6.1f})')
        cold = _stats(result[name]['cold'])[0]
        share = cold * 1e-6 / period
        lines.append(f'{name:<10} {cells[0]:>22} {cells[1]:>22} {100 * share:9.2f}% '
                     f'{cold - off_cold:8.1f}')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the cases and print the table (``--json FILE`` also writes the figures)."""
    ap = argparse.ArgumentParser(prog='python -m uvms_sim_ros.bench.sensor_cost',
                                 description=__doc__.split('\n')[0])
    ap.add_argument('--ticks', type=int, default=200, help='ticks per round (default 200)')
    ap.add_argument('--repeats', type=int, default=9, help='rounds (default 9)')
    ap.add_argument('--json', type=Path, help='also write the figures to this JSON file')
    args = ap.parse_args(argv)
    if args.ticks < 1 or args.repeats < 1:
        ap.error(f'--ticks {args.ticks} and --repeats {args.repeats} must be at least 1')
    result = measure(args.ticks, args.repeats)
    period = load_node_defaults().publish_rate
    print(_table(result, 1.0 / period))
    print(f'({os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f})')
    if args.json:
        args.json.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
