# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Speed benchmark of the model (``uvms_benchmark``; a script, not a test).

For each joint model (rigid, torsional, hysteretic) on the default preset (full coupling,
friction, all hydrodynamics) with a constant current :data:`CURRENT` and the nonzero inputs
:data:`INPUTS`, at the default step ``params.dt``, it prints:

* microseconds per right-hand side: through ``UVMSModel.rhs`` (the Python API: validation and
  allocation), through ``kernels.rhs_eval`` called from a Python loop (numba dispatch plus a
  fresh workspace), and inside the compiled loop (``kernels.rk4_n`` over many steps / 4);
  plus the numba call overhead alone (a no-op ``@njit`` with the same 13 arguments);
* microseconds per RK4 step (a) the node's way, one ``step_n(x, u, t, dt, n)`` per control
  period (``--control-period``, default the node's 10 ms: n = 20), (b) one ``step()`` call
  per step, and (c) inside the compiled loop;
* the offline real-time factor (simulated seconds per wall second) of (a) and (b);
* the ratio to MuJoCo's RK4 ``mj_step`` of the rigid stand-in built from the same parameters
  (:mod:`uvms_sim_ros.bench.mujoco_standin`), measured in the same run with the same calling
  pattern (``mj_step(m, d, nstep=n)`` per control period, and one ``mj_step`` per step), and
  whether the requirement (<= 10 us per step) and the target (<= 1/4 of MuJoCo) are met;
* start-up in subprocesses: cold (fresh ``NUMBA_CACHE_DIR``: import + first step, <= 15 s),
  warm (same cache dir, < 1 s), and a read-only install (a copy of the package made read-only,
  ``NUMBA_CACHE_DIR`` unset, ``HOME`` a temp dir: numba must fall back to its user-wide cache).

Every figure is the best of ``--repeats`` repeats, taken round-robin over all cases so that a
burst of load from other jobs hits them alike; each is given as wall time
(``time.perf_counter``) and CPU time of this process (``time.process_time``).  Example:
``uvms_benchmark`` (about 2 minutes, most of it the two cold compiles), ``uvms_benchmark
--quick`` (a few seconds, no start-up checks), ``--json out.json``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
import hashlib
import json
import math
import os
from pathlib import Path
import platform
import shutil
import stat
import subprocess
import sys
import tempfile
import time
from typing import Any

import numpy as np
import uvms_sim_ros
from uvms_sim_ros.bench.current_bench import current_lines, run_currents
from uvms_sim_ros.bench.mujoco_standin import apply_inputs, make_standin, mujoco_version
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model import kernels, load_params, UVMSModel
from uvms_sim_ros.model.drive import steps_per_period
from uvms_sim_ros.paths import config_dir
from uvms_sim_ros.sim.config import load_node_defaults

__all__ = ['CURRENT', 'INPUTS', 'JOINTS', 'main', 'run_speed', 'run_startup']

JOINTS = ('rigid', 'torsional', 'hysteretic')
#: sea current, m/s world ENU (also the model parameter ``current``)
CURRENT = (0.05, 0.03, 0.0)
#: held inputs: body wrench (N, N m), motor torques (N m), current (m/s) and its rate (0)
INPUTS = np.array([5.0, 2.0, -1.0, 0.1, -0.2, 0.3, 0.005, -0.003, *CURRENT, 0.0, 0.0, 0.0])
REQUIRED_US = 10.0      # requirement: at most 10 us per RK4 step
TARGET_RATIO = 0.25     # target: at most a quarter of MuJoCo's RK4 mj_step
COLD_LIMIT_S = 15.0     # limit: cold first call at most 15 s
WARM_LIMIT_S = 1.0      # limit: warm start under 1 s
NO_MUJOCO = 'mujoco not installed: pip install .[bench]'


@dataclass(frozen=True)
class Sizes:
    """Loop lengths of one repeat (number of calls / steps) and the number of repeats."""

    repeats: int
    rhs_calls: int
    step_calls: int
    periods: int
    inloop_steps: int


#: many short repeats (each timed call a few ms): on a shared, loaded machine a short window
#: has a fair chance to run without being preempted, so the best of many is close to the cost
FULL = Sizes(repeats=41, rhs_calls=400, step_calls=200, periods=5, inloop_steps=400)
QUICK = Sizes(repeats=3, rhs_calls=100, step_calls=50, periods=2, inloop_steps=100)


# ---- timing ------------------------------------------------------------------------------

class Best:
    """Best (smallest) wall and CPU time per call of each case over the repeats (us)."""

    def __init__(self) -> None:
        """Start with no measurements."""
        self.wall: dict[str, float] = {}
        self.cpu: dict[str, float] = {}

    def measure(self, key: str, fn: Callable[[], Any], count: int) -> None:
        """Run ``fn`` once; record its time divided by ``count`` if it is the best so far."""
        c0 = time.process_time()
        t0 = time.perf_counter()
        fn()
        t1 = time.perf_counter()
        c1 = time.process_time()
        w = (t1 - t0) / count * 1e6
        c = (c1 - c0) / count * 1e6
        self.wall[key] = min(self.wall.get(key, math.inf), w)
        self.cpu[key] = min(self.cpu.get(key, math.inf), c)

    def cell(self, key: str, scale: float = 1.0) -> str:
        """'wall (cpu)' of ``key`` in us, or 'n/a'."""
        if key not in self.wall:
            return 'n/a'
        return f'{self.wall[key] * scale:.2f} ({self.cpu[key] * scale:.2f})'


def _noop_kernel() -> Callable[..., int]:
    """Compile a no-op with rhs_eval's 13 arguments (the cost of a numba call from Python)."""
    from numba import njit

    @njit
    def noop(pf, iw, inert, jr, hs, hsl, t, x, u, xd, mass, aux, work):
        return 0

    return noop


Cases = dict[str, tuple[Callable[[], Any], int]]


def _model_cases(joint: str, sizes: Sizes, period: float,
                 noop: Callable[..., int] | None) -> tuple[Cases, float]:
    """Build the timed closures (callable, count) of one joint model; return (cases, dt)."""
    params = load_params(overrides={'joint': joint, 'current': list(CURRENT)})
    model = UVMSModel(params)
    dt = params.dt
    n_per = steps_per_period(dt, period, f'--control-period {period:g} s')
    u = INPUTS.copy()
    x0 = model.initial_state()
    # a state with motion, deflection and hysteresis for the right-hand-side loops
    xm = model.step_n(x0, u, 0.0, dt, int(0.1 / dt))
    kp = tuple(model.kp)
    xd = np.empty_like(x0)
    mass = np.empty((10, 10))
    aux = np.empty(12)
    out = np.empty_like(x0)
    work = np.empty(kernels.N_WORK)
    rhs_eval, rk4_n = kernels.rhs_eval, kernels.rk4_n
    t_m = 0.1

    def rhs_api() -> None:
        f = model.rhs
        for _ in range(sizes.rhs_calls):
            f(t_m, xm, u)

    def rhs_kernel() -> None:
        for _ in range(sizes.rhs_calls):
            rhs_eval(*kp, t_m, xm, u, xd, mass, aux, work)

    def rhs_noop() -> None:
        assert noop is not None
        for _ in range(sizes.rhs_calls):
            noop(*kp, t_m, xm, u, xd, mass, aux, work)

    def inloop() -> None:
        status = rk4_n(*kp, x0, u.reshape(1, -1), 0.0, dt, sizes.inloop_steps, out,
                       work)[0]
        if status != 0:
            raise RuntimeError(f'{joint}: rk4_n status {status} in the benchmark run')

    def step_n() -> None:
        x, t = x0, 0.0
        f = model.step_n
        for k in range(sizes.periods):
            x = f(x, u, t, dt, n_per)
            t = (k + 1) * period

    def step() -> None:
        x = x0
        f = model.step
        for k in range(sizes.step_calls):
            x = f(x, u, k * dt, dt)

    cases = {
        'rhs_api': (rhs_api, sizes.rhs_calls),
        'rhs_kernel': (rhs_kernel, sizes.rhs_calls),
        'rhs_inloop': (inloop, 4 * sizes.inloop_steps),
        'step_n': (step_n, sizes.periods * n_per),
        'step': (step, sizes.step_calls),
    }
    if noop is not None:
        cases['noop'] = (rhs_noop, sizes.rhs_calls)
    return cases, dt


def _mujoco_cases(sizes: Sizes, period: float) -> Cases:
    """Build the timed closures of the MuJoCo stand-in (each starts from the keyframe)."""
    import mujoco

    params = load_params(overrides={'joint': 'rigid', 'current': list(CURRENT)})
    m, d = make_standin(params, INPUTS)
    n_per = steps_per_period(params.dt, period, f'--control-period {period:g} s')

    def reset() -> None:
        mujoco.mj_resetDataKeyframe(m, d, 0)
        apply_inputs(m, d, INPUTS, params.N)

    def nstep() -> None:
        reset()
        for _ in range(sizes.periods):
            mujoco.mj_step(m, d, n_per)

    def single() -> None:
        reset()
        for _ in range(sizes.step_calls):
            mujoco.mj_step(m, d)

    def inloop() -> None:
        reset()
        mujoco.mj_step(m, d, sizes.inloop_steps)
        if not np.all(np.isfinite(d.qpos)):
            raise RuntimeError('MuJoCo stand-in diverged in the benchmark run')

    # the keyframe reset (a few us) is inside each timed call
    return {'mj_step_n': (nstep, sizes.periods * n_per), 'mj_step': (single, sizes.step_calls),
            'mj_inloop': (inloop, sizes.inloop_steps)}


def run_speed(sizes: Sizes, period: float, log: Callable[[str], None]) -> dict[str, Any]:
    """Measure every case round-robin; return {'joints': {joint: {case: (wall, cpu)}}, ...}."""
    t0 = time.perf_counter()
    noop = _noop_kernel()
    all_cases: Cases = {}
    dt = math.nan
    for joint in JOINTS:
        cases, dt = _model_cases(joint, sizes, period, noop if joint == JOINTS[0] else None)
        all_cases.update({f'{joint}/{k}': v for k, v in cases.items()})
    mj_error = ''
    try:
        all_cases.update({f'mujoco/{k}': v for k, v in _mujoco_cases(sizes, period).items()})
    except ImportError:
        mj_error = NO_MUJOCO
    for fn, _ in all_cases.values():  # compile or load the numba cache, warm the caches
        fn()
    log(f'(first calls, including numba compile or cache load: '
        f'{time.perf_counter() - t0:.1f} s)')
    best = Best()
    for _ in range(sizes.repeats):
        for key, (fn, count) in all_cases.items():
            best.measure(key, fn, count)
    return {'best': best, 'dt': dt, 'mujoco_error': mj_error}


# ---- start-up in subprocesses --------------------------------------------------------------

_CHILD = r"""
import json, os, sys, time
c0 = time.process_time(); t0 = time.perf_counter()
import numpy as np
from uvms_sim_ros.model import UVMSModel, load_params
t1 = time.perf_counter()
model = UVMSModel(load_params(overrides={'current': %(current)r}))
x = model.initial_state()
u = np.array(%(inputs)r)
t2 = time.perf_counter()
x = model.step(x, u, 0.0)
t3 = time.perf_counter(); c3 = time.process_time()
model.outputs(0.0005, x, u)
t4 = time.perf_counter()
x = model.step_n(x, u, 0.0005, None, 40)
import uvms_sim_ros
pkg = os.path.dirname(uvms_sim_ros.__file__)
try:
    open(os.path.join(pkg, '.write_probe'), 'w').close()
    os.remove(os.path.join(pkg, '.write_probe'))
    writable = True
except OSError:
    writable = False
print(json.dumps(dict(import_s=t1 - t0, model_s=t2 - t1, step_s=t3 - t2, outputs_s=t4 - t3,
                      first_cpu_s=c3 - c0, cpu_s=time.process_time() - c0, package=pkg,
                      package_writable=writable,
                      finite=bool(np.all(np.isfinite(x))))))
"""


def _child_code() -> str:
    return _CHILD % {'current': list(CURRENT), 'inputs': [float(v) for v in INPUTS]}


def _run_child(env: dict[str, str], cwd: str, prefix: list[str] | None = None,
               timeout: float = 300.0) -> dict[str, Any]:
    """Run the start-up probe; return its JSON plus 'wall_s' (whole process) or 'error'."""
    cmd = [*(prefix or []), sys.executable, '-c', _child_code()]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True,
                              timeout=timeout, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return {'error': f'timed out after {timeout:g} s'}
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        return {'error': f'exit {proc.returncode}: ' + ' | '.join(tail), 'wall_s': wall}
    try:
        res = json.loads(proc.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return {'error': f'no result: {proc.stdout[-200:]!r}', 'wall_s': wall}
    res['wall_s'] = wall
    res['first_s'] = res['import_s'] + res['model_s'] + res['step_s']
    return res


def _base_env() -> dict[str, str]:
    env = dict(os.environ)
    for key in ('NUMBA_CACHE_DIR', 'NUMBA_DISABLE_JIT', 'XDG_CACHE_HOME'):
        env.pop(key, None)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def _drop_root_prefix() -> tuple[list[str] | None, str]:
    """Command prefix under which file permissions bind (root ignores chmod a-w)."""
    if os.geteuid() != 0:
        return [], ''
    setpriv = shutil.which('setpriv')
    if setpriv is None:
        return None, 'running as root and setpriv is missing: chmod a-w does not bind root'
    caps = '-dac_override,-dac_read_search'
    return [setpriv, f'--bounding-set={caps}', f'--inh-caps={caps}'], \
        'root: run under setpriv without CAP_DAC_OVERRIDE so that a-w binds'


def _count_cache_files(root: Path) -> int:
    return sum(1 for _ in root.rglob('*.nbi')) if root.exists() else 0


def _readonly_check(tmp: Path) -> dict[str, Any]:

    prefix, note = _drop_root_prefix()
    if prefix is None:
        return {'error': note}
    site = tmp / 'site'
    home = tmp / 'home'
    home.mkdir()
    pkg_src = Path(uvms_sim_ros.__file__).resolve().parent
    shutil.copytree(pkg_src, site / 'uvms_sim_ros',
                    ignore=shutil.ignore_patterns('__pycache__', '*.nbi', '*.nbc', '*.pyc'))
    shutil.copytree(config_dir(), site / 'msg_configs')
    for path in [site, *site.rglob('*')]:
        mode = path.stat().st_mode
        path.chmod(mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
    env = _base_env()
    env['HOME'] = str(home)
    env['PYTHONPATH'] = str(site)
    first = _run_child(env, str(tmp), prefix)
    second = _run_child(env, str(tmp), prefix)
    return {'first': first, 'second': second, 'note': note,
            'user_cache_files': _count_cache_files(home / '.cache' / 'numba'),
            'package_cache_files': _count_cache_files(site),
            'expected_package': str(site / 'uvms_sim_ros')}


def _make_writable(root: Path) -> None:
    for path in [root, *root.rglob('*')]:
        if not path.is_symlink():
            path.chmod(path.stat().st_mode | stat.S_IWUSR)


def run_startup(readonly: bool, log: Callable[[str], None]) -> dict[str, Any]:
    """Cold, warm and (optionally) read-only start-up probes in fresh subprocesses."""
    tmp = Path(tempfile.mkdtemp(prefix='uvms_bench_'))
    try:
        cache = tmp / 'numba_cache'
        env = _base_env()
        env['NUMBA_CACHE_DIR'] = str(cache)
        log('start-up: cold compile in a subprocess (fresh NUMBA_CACHE_DIR) ...')
        cold = _run_child(env, str(tmp))
        warm = _run_child(env, str(tmp))
        res: dict[str, Any] = {'cold': cold, 'warm': warm}
        if readonly:
            log('start-up: read-only install copy (a second cold compile) ...')
            res['readonly'] = _readonly_check(tmp)
        return res
    finally:
        _make_writable(tmp)
        shutil.rmtree(tmp, ignore_errors=True)


# ---- report ----------------------------------------------------------------------------------

def machine_line() -> str:
    """Return a line with the CPU model, core count, load and library versions."""
    import numba
    cpu = platform.processor() or '?'
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as f:
            for line in f:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count() or 0
    load = ' '.join(f'{v:.2f}' for v in os.getloadavg())
    mj = mujoco_version() or 'not installed'
    digest = hashlib.sha1(Path(kernels.__file__).read_bytes()).hexdigest()[:12]
    return (f'machine: {cpu}, {os.cpu_count()} logical cores ({usable} usable), load average '
            f'{load}; Python {platform.python_version()}, numpy {np.__version__}, numba '
            f'{numba.__version__}, mujoco {mj}; model kernels.py sha1 {digest}')


def _verdict(ok: bool) -> str:
    return 'met' if ok else 'NOT met'


def _speed_lines(speed: dict[str, Any], period: float) -> list[str]:
    best: Best = speed['best']
    dt = speed['dt']
    n_per = steps_per_period(dt, period, f'--control-period {period:g} s')
    have_mj = 'mujoco/mj_step_n' in best.wall
    lines = [
        '',
        'Right-hand side, us per evaluation: wall (cpu)',
        f'{"joint":<11} {"model.rhs":>16} {"kernels.rhs_eval":>17} {"in-loop rk4_n/4":>16}',
    ]
    for j in JOINTS:
        lines.append(f'{j:<11} {best.cell(j + "/rhs_api"):>16} '
                     f'{best.cell(j + "/rhs_kernel"):>17} {best.cell(j + "/rhs_inloop"):>16}')
    lines.append(f'numba call overhead from Python (no-op @njit with the same 13 arguments): '
                 f'{best.cell(JOINTS[0] + "/noop")} us')
    j = 'hysteretic'
    api = best.wall[j + '/rhs_api'] - best.wall[j + '/rhs_kernel']
    ker = best.wall[j + '/rhs_kernel'] - best.wall[j + '/rhs_inloop']
    lines.append(f'{j} (default), wall: model.rhs adds {api:.2f} us over kernels.rhs_eval '
                 f'(checks, allocation); rhs_eval adds {ker:.2f} us over the in-loop estimate '
                 '(dispatch, workspace, M and aux copies; the in-loop figure also carries the '
                 'RK4 update / 4)')
    lines += [
        '',
        f'RK4 step at dt = {dt * 1e3:g} ms, us per step: wall (cpu); (a) step_n(n={n_per}) once '
        f'per {period * 1e3:g} ms control period (the node), (b) one step() per step, (c) '
        'inside rk4_n; RTF = simulated s per wall s; ratio = ours / MuJoCo, same calling '
        'pattern',
        f'{"joint":<11} {"(a) step_n":>15} {"(b) step":>15} {"(c) in-loop":>15} '
        f'{"RTF (a)":>8} {"RTF (b)":>8} {"ratio (a)":>9} {"ratio (b)":>9}',
    ]
    for j in JOINTS:
        a, b = best.wall[j + '/step_n'], best.wall[j + '/step']
        ra = rb = 'n/a'
        if have_mj:
            ra = f'{a / best.wall["mujoco/mj_step_n"]:.2f}'
            rb = f'{b / best.wall["mujoco/mj_step"]:.2f}'
        lines.append(f'{j:<11} {best.cell(j + "/step_n"):>15} {best.cell(j + "/step"):>15} '
                     f'{best.cell(j + "/rhs_inloop", 4.0):>15} {dt * 1e6 / a:>8.1f} '
                     f'{dt * 1e6 / b:>8.1f} {ra:>9} {rb:>9}')
    if have_mj:
        lines.append(f'{"MuJoCo":<11} {best.cell("mujoco/mj_step_n"):>15} '
                     f'{best.cell("mujoco/mj_step"):>15} {best.cell("mujoco/mj_inloop"):>15} '
                     f'{dt * 1e6 / best.wall["mujoco/mj_step_n"]:>8.1f} '
                     f'{dt * 1e6 / best.wall["mujoco/mj_step"]:>8.1f}')
        lines.append('MuJoCo: RK4 mj_step of the rigid stand-in (uvms_sim_ros/bench/'
                     'mujoco_standin.py): (a) mj_step(m, d, nstep=n) per control period, (b) '
                     'mj_step(m, d) per step, (c) one call for all steps')
    else:
        lines.append(speed['mujoco_error'])
    lines += ['', f'Checks on (a), the node calling pattern, by wall time (and cpu time): '
              f'requirement <= {REQUIRED_US:g} us per RK4 step, target <= {TARGET_RATIO:g} x '
              'MuJoCo (a):']
    for j in JOINTS:
        a, ac = best.wall[j + '/step_n'], best.cpu[j + '/step_n']
        text = (f'  {j:<11} requirement {_verdict(a <= REQUIRED_US)} ({a:.2f} us; on cpu '
                f'time {ac:.2f} us: {_verdict(ac <= REQUIRED_US)})')
        if have_mj:
            ratio = a / best.wall['mujoco/mj_step_n']
            rc = ac / best.cpu['mujoco/mj_step_n']
            text += (f'; target {_verdict(ratio <= TARGET_RATIO)} (ratio {ratio:.2f}; on cpu '
                     f'time {rc:.2f}: {_verdict(rc <= TARGET_RATIO)})')
        else:
            text += f'; target not checked ({NO_MUJOCO})'
        lines.append(text)
    return lines


def _probe_text(res: dict[str, Any]) -> str:
    if 'error' in res:
        return f'FAILED ({res["error"]})'
    return (f'import {res["import_s"]:.2f} s + model {res["model_s"]:.2f} s + first step '
            f'{res["step_s"]:.2f} s = {res["first_s"]:.2f} s (cpu {res["first_cpu_s"]:.2f} s); '
            f'then first outputs() +{res["outputs_s"]:.2f} s; whole subprocess wall '
            f'{res["wall_s"]:.2f} s')


def _limit(res: dict[str, Any], ok: Callable[[float], bool]) -> str:
    if 'error' in res:
        return 'NOT met (the probe failed)'
    return (f'{_verdict(ok(res["first_s"]))} by wall time, '
            f'{_verdict(ok(res["first_cpu_s"]))} by cpu time')


def _startup_lines(st: dict[str, Any]) -> list[str]:
    cold, warm = st['cold'], st['warm']
    lines = ['', 'Start-up (subprocesses; wall time and, in parentheses, their cpu time):']
    lines.append(f'  cold, fresh NUMBA_CACHE_DIR: {_probe_text(cold)}')
    lines.append(f'  warm, same cache dir:        {_probe_text(warm)}')
    lines.append(f'  requirement import + first step: cold <= {COLD_LIMIT_S:g} s '
                 f'{_limit(cold, lambda v: v <= COLD_LIMIT_S)}; warm < {WARM_LIMIT_S:g} s '
                 f'{_limit(warm, lambda v: v < WARM_LIMIT_S)}')
    ro = st.get('readonly')
    if ro is None:
        lines.append('  read-only install: skipped (--no-readonly)')
        return lines
    if 'error' in ro:
        lines.append(f'  read-only install: not checked ({ro["error"]})')
        return lines
    first, second = ro['first'], ro['second']
    works = ('error' not in first and 'error' not in second and first['finite']
             and not first['package_writable']
             and first['package'] == ro['expected_package'])
    lines.append(
        f'  read-only install (copy, chmod -R a-w, NUMBA_CACHE_DIR unset, HOME=temp; '
        f'{ro["note"] or "non-root"}): {"works" if works else "FAILED"}; package writable: '
        f'{first.get("package_writable")}; numba index files in ~/.cache/numba: '
        f'{ro["user_cache_files"]}, in the package: {ro["package_cache_files"]}')
    lines.append(f'    first run:  {_probe_text(first)}')
    lines.append(f'    second run: {_probe_text(second)}')
    return lines


def _jsonable(speed: dict[str, Any] | None, startup: dict[str, Any] | None,
              machine: str) -> dict[str, Any]:
    out: dict[str, Any] = {'machine': machine, 'current': list(CURRENT),
                           'inputs': INPUTS.tolist()}
    if speed is not None:
        best: Best = speed['best']
        out['dt'] = speed['dt']
        out['us_wall'] = best.wall
        out['us_cpu'] = best.cpu
        out['mujoco_error'] = speed['mujoco_error']
    if startup is not None:
        out['startup'] = startup
    return out


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``uvms_benchmark``."""
    ap = argparse.ArgumentParser(prog='uvms_benchmark', description=__doc__.split('\n')[0])
    ap.add_argument('--quick', action='store_true',
                    help='short loops, 3 repeats, no start-up checks (a smoke run)')
    ap.add_argument('--repeats', type=int, default=None, help='repeats (best of; default 41)')
    ap.add_argument('--control-period', type=float, default=None,
                    help="s between step_n calls, the node-like case (default: the node's "
                         'control period, 1 / node.publish_rate of msg_configs, 0.01 s)')
    ap.add_argument('--no-startup', action='store_true', help='skip the start-up subprocesses')
    ap.add_argument('--no-readonly', action='store_true',
                    help='skip the read-only install check (saves one cold compile)')
    ap.add_argument('--json', type=Path, default=None, help='also write the figures as JSON')
    args = ap.parse_args(argv)
    sizes = QUICK if args.quick else FULL
    if args.repeats is not None:
        if args.repeats < 1:
            ap.error('--repeats must be >= 1')
        sizes = Sizes(args.repeats, sizes.rhs_calls, sizes.step_calls, sizes.periods,
                      sizes.inloop_steps)
    if args.control_period is None:
        args.control_period = 1.0 / load_node_defaults().publish_rate
    if not args.control_period > 0.0:
        ap.error('--control-period must be positive')
    try:
        steps_per_period(load_params().dt, args.control_period,
                         f'--control-period {args.control_period:g} s')
    except ConfigError as exc:
        ap.error(str(exc))

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    machine = machine_line()
    speed = run_speed(sizes, args.control_period, log)
    startup = None
    if not (args.quick or args.no_startup):
        startup = run_startup(not args.no_readonly, log)
    lines = [
        'uvms_benchmark: UVMS model speed, default preset (coupling full, friction, all '
        f'hydrodynamics), joint model varied, current {list(CURRENT)} m/s, inputs '
        f'{INPUTS[:8].tolist()}',
        machine,
        f'timing: best of {sizes.repeats} repeats, round-robin over all cases; wall = '
        'time.perf_counter, (cpu) = time.process_time of this process. The machine is shared '
        "with other engineers' jobs: wall includes preemption by them, cpu does not (neither "
        'excludes their cache and memory traffic).',
    ]
    lines += _speed_lines(speed, args.control_period)
    lines += current_lines(run_currents(INPUTS, list(CURRENT), repeats=min(sizes.repeats, 11),
                                        steps=200 if args.quick else 2000))
    if startup is not None:
        lines += _startup_lines(startup)
    lines.append(f'\n(benchmark took {time.perf_counter() - t0:.0f} s)')
    print('\n'.join(lines), flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(_jsonable(speed, startup, machine), indent=2,
                                        default=str) + '\n', encoding='utf-8')
    return 0


if __name__ == '__main__':
    sys.exit(main())
