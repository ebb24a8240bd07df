# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""One command for the whole demo: run the simulator, drive it, record a bag, plot the bag.

``python -m uvms_sim_ros.ros.demo_run --out out/demo`` (suggested console script
``uvms_demo``):

1. starts ``uvms_sim`` as a process recording to ``<out>/bag`` (MCAP), with ROS on localhost;
2. ``--mode commander`` (default): starts ``uvms_demo_commander``, which drives the simulator
   over DDS like any other node would (10 s of surge force, motor torques and a current), and
   stops the simulator with SIGINT when the commander is done; ``--mode node``: the
   simulator's own demo (``node.demo``) with ``node.duration``, no second process;
3. reads the bag back (:func:`uvms_sim_ros.bag.reader.open_bag`) and draws ``<out>/demo.png``:
   vehicle position, attitude, joint and motor angles, end-effector position and the applied
   inputs against simulation time; prints a short summary; with ``--video gif|mp4`` also
   ``<out>/demo.gif`` or ``.mp4``, the vehicle and the arm in 3D (``uvms_bag_plot``).

Exit code 0 when everything worked; the output of both processes is in ``<out>/*.log``.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time
from typing import Any

from uvms_sim_ros.bag.plot import render_video, skeleton
from uvms_sim_ros.bag.reader import open_bag

__all__ = ['main', 'plot_demo_bag']

DEMO_TIME = 10.0  # s, the 'default' demo


def _script(name: str) -> list[str]:
    local = Path(sys.executable).parent / name
    found = str(local) if local.exists() else shutil.which(name)
    if found:
        return [found]
    module = {'uvms_sim': 'uvms_sim_ros.ros.node',
              'uvms_demo_commander': 'uvms_sim_ros.ros.demo_commander'}[name]
    return [sys.executable, '-m', module]


def plot_demo_bag(bag: Path, png: Path) -> dict[str, Any]:
    """Draw the demo figure of ``bag`` into ``png``; return a few summary numbers."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np

    data = open_bag(bag)
    odom, js, ee = data.odom, data.joint_states, data.ee_pose
    applied = data.applied_input
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    t = odom.stamp
    ax = axes[0, 0]
    for i, name in enumerate('xyz'):
        ax.plot(t, odom['position'][:, i], label=name)
    ax.set_ylabel('vehicle position (m, world ENU)')
    ax = axes[0, 1]
    for i, name in enumerate(('roll', 'pitch', 'yaw')):
        ax.plot(t, np.degrees(np.unwrap(odom['euler'][:, i])), label=name)
    ax.set_ylabel('vehicle attitude (deg)')
    ax = axes[1, 0]
    for i in range(2):
        ax.plot(js.stamp, js['alpha'][:, i], label=f'joint{i + 1} alpha')
        ax.plot(js.stamp, js['motor_position'][:, i], '--', label=f'motor{i + 1} beta/N')
    ax.set_ylabel('arm angles (rad)')
    ax = axes[1, 1]
    for i, name in enumerate(('x_e', 'y_e', 'z_e')):
        ax.plot(ee.stamp, ee['position'][:, i], label=name)
    ax.set_ylabel('end effector (m, world)')
    u = np.asarray(applied['u'], dtype=float)
    steps = np.asarray(applied['step'], dtype=float)
    ta = steps * data.require_run_info().dt
    t_end = float(t[-1]) if len(t) else float(ta[-1])
    ta_ext = np.append(ta, t_end)
    ax = axes[2, 0]
    for k, name in ((0, 'f_u (N)'), (5, 'tau_r (N m)')):
        ax.step(ta_ext, np.append(u[:, k], u[-1, k]), where='post', label=name)
    ax.set_ylabel('body wrench')
    ax = axes[2, 1]
    for k, name in ((6, 'tau_beta1 (N m)'), (7, 'tau_beta2 (N m)'), (9, 'current_y (m/s)')):
        ax.step(ta_ext, np.append(u[:, k], u[-1, k]), where='post', label=name)
    ax.set_ylabel('motor torques, current')
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc='best')
    for ax in axes[-1]:
        ax.set_xlabel('simulation time (s)')
    fig.suptitle(f'uvms_sim demo: {bag}')
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return {'sim_time': t_end, 'odom_messages': len(odom),
            'final_position': odom['position'][-1].tolist(),
            'applied_inputs': len(applied), 'storage': data.storage}


def _env(domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


def _stop(proc: subprocess.Popen[bytes], timeout: float = 30.0) -> int:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait(timeout=10)


def main(argv: list[str] | None = None) -> int:
    """Console entry point (see the module docstring)."""
    ap = argparse.ArgumentParser(prog='uvms_demo', description=__doc__.split('\n')[0])
    ap.add_argument('--out', type=Path, default=Path('out/demo'),
                    help='output folder (bag, demo.png, logs); replaced if it exists')
    ap.add_argument('--mode', choices=('commander', 'node'), default='commander',
                    help='commander: a second process drives the simulator over DDS; '
                         "node: the simulator's built-in demo")
    ap.add_argument('--rtf', type=float, default=1.0,
                    help='real_time_factor of the simulator (node mode; default 1)')
    ap.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    ap.add_argument('--domain', type=int,
                    default=int(os.environ.get('ROS_DOMAIN_ID', '43') or 43),
                    help='ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID or 43)')
    ap.add_argument('--video', choices=('none', 'gif', 'mp4'), default='none',
                    help='also render demo.gif or demo.mp4 with uvms_bag_plot (3D vehicle and '
                         'arm, 10 fps; about a minute of rendering)')
    args = ap.parse_args(argv)

    out: Path = args.out
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    bag = out / 'bag'
    env = _env(args.domain)
    sim_args = ['--ros-args', '-p', f'node.record_path:={bag}',
                '-p', f'node.record_storage:={args.storage}']
    if args.mode == 'node':
        sim_args += ['-p', 'node.demo:=default', '-p', f'node.duration:={DEMO_TIME + 1.0}',
                     '-p', f'node.real_time_factor:={args.rtf}']
    sim_log = open(out / 'uvms_sim.log', 'wb')
    print(f'[uvms_demo] starting uvms_sim ({args.mode} mode, ROS_DOMAIN_ID={args.domain}), '
          f'recording to {bag}', flush=True)
    t0 = time.monotonic()
    sim = subprocess.Popen(_script('uvms_sim') + sim_args, env=env, stdout=sim_log,
                           stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    rc_cmd = 0
    try:
        if args.mode == 'commander':
            with open(out / 'uvms_demo_commander.log', 'wb') as cmd_log:
                print('[uvms_demo] uvms_demo_commander drives it for 10 s ...', flush=True)
                rc_cmd = subprocess.run(_script('uvms_demo_commander') + [
                    '--ros-args', '-p', 'wait_for_sim:=60.0'], env=env, stdout=cmd_log,
                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, timeout=120).returncode
            time.sleep(0.5)  # let the last outputs of the zero command be recorded
            rc_sim = _stop(sim)
        else:
            rc_sim = sim.wait(timeout=DEMO_TIME / max(args.rtf, 0.05) + 120.0)
    except (KeyboardInterrupt, subprocess.TimeoutExpired):
        _stop(sim)
        print('[uvms_demo] interrupted', file=sys.stderr)
        return 130
    finally:
        sim_log.close()
    wall = time.monotonic() - t0
    if rc_cmd != 0 or rc_sim != 0:
        print(f'[uvms_demo] failed: uvms_sim exit {rc_sim}, commander exit {rc_cmd}; see '
              f'{out}/*.log', file=sys.stderr)
        return 1
    png = out / 'demo.png'
    summary = plot_demo_bag(bag, png)
    pos = ', '.join(f'{v:.3f}' for v in summary['final_position'])
    print(f'[uvms_demo] done in {wall:.1f} s wall: {summary["sim_time"]:.2f} s simulated, '
          f'{summary["odom_messages"]} odom messages, {summary["applied_inputs"]} input '
          f'changes; final vehicle position ({pos}) m')
    print(f'[uvms_demo] bag: {bag} ({summary["storage"]}), plot: {png}')
    if args.video != 'none':
        video = out / f'demo.{args.video}'
        frames = render_video(skeleton(open_bag(bag)), video, fps=10.0)
        print(f'[uvms_demo] video: {video} ({frames} frames)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
