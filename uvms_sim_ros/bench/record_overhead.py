# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Recording overhead of the simulator node (a script, not a test).

Runs the node in-process as fast as possible (``node.real_time_factor`` 0) for ``--sim`` s of
simulation time without recording, with MCAP and with sqlite3 recording, ``--repeat`` times,
and prints the best (least disturbed) wall time and process CPU time per control period.
The difference is what recording costs the loop (caller-side serialization and queueing
plus the writer thread).

Usage: ``python -m uvms_sim_ros.bench.record_overhead [--sim S] [--repeat N]``
(DDS stays on localhost, domain 97 unless ROS_DOMAIN_ID is set).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import resource
import shutil
import tempfile
import threading
import time

from uvms_sim_ros.ros.node import UVMSSimNode


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def run_once(ctx: object, sim_s: float, storage: str | None, out: Path) -> tuple[float, float,
                                                                                 int]:
    """Return (wall s, cpu s, control periods) of one run; ``storage`` None = no recording."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    params = [Parameter('node.duration', value=sim_s),
              Parameter('node.real_time_factor', value=0.0)]
    if storage:
        path = out / f'bag_{storage}'
        shutil.rmtree(path, ignore_errors=True)
        params += [Parameter('node.record_path', value=str(path)),
                   Parameter('node.record_storage', value=storage)]
    sim = UVMSSimNode(context=ctx, parameter_overrides=params)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(sim)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    c0, t0 = _cpu(), time.perf_counter()
    sim.start()
    sim.loop.finished.wait(600.0)
    sim.stop()                           # includes the bag's finalization
    wall, cpu = time.perf_counter() - t0, _cpu() - c0
    ticks = sim.loop.published_ticks
    executor.shutdown(timeout_sec=2.0)
    spin.join(timeout=5.0)
    sim.destroy_node()
    return wall, cpu, ticks


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--sim', type=float, default=20.0, help='simulated seconds per run')
    parser.add_argument('--repeat', type=int, default=3, help='runs per configuration')
    args = parser.parse_args(argv)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get('ROS_DOMAIN_ID', '97')))
    out = Path(tempfile.mkdtemp(prefix='uvms_overhead_'))
    try:
        best = {}
        for _ in range(args.repeat):
            for storage in (None, 'mcap', 'sqlite3'):
                wall, cpu, ticks = run_once(ctx, args.sim, storage, out)
                key = storage or 'none'
                per = (wall / ticks * 1e6, cpu / ticks * 1e6)
                best[key] = min(best.get(key, per), per, key=lambda p: p[1])
        print(f'{"recording":10} {"wall us/period":>15} {"cpu us/period":>14} '
              f'{"cpu overhead us":>16}')
        for key, (wall_us, cpu_us) in best.items():
            print(f'{key:10} {wall_us:15.0f} {cpu_us:14.0f} '
                  f'{cpu_us - best["none"][1]:16.0f}')
    finally:
        rclpy.try_shutdown(context=ctx)
        shutil.rmtree(out, ignore_errors=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
