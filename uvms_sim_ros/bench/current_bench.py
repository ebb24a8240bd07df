# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Per-step cost of each current model (docs/MODEL.md §3.4-§3.6), a section of uvms_benchmark.

Default preset, hysteretic joints, the benchmark's inputs; for each model:

* **in-kernel**: ``kernels.rk4_n`` over prepared input rows, one per step (the kernels' own
  cost: a ramping current adds the fluid-acceleration terms, a profile its depth lookups);
* **model API**: ``UVMSModel.step_n(x, u[:8], t, n)`` once per control period with the model's
  own current (a changing current builds one row per step in Python: its cost is here).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
import tempfile
import time
from typing import Any

import numpy as np
from uvms_sim_ros.model import kernels, load_params, UVMSModel
from uvms_sim_ros.model import layout as L

__all__ = ['MODELS', 'current_lines', 'run_currents']

#: label -> parameter overrides (the profile and table files are written to a temp dir)
MODELS = {
    'constant': {},
    'ramp (rate != 0)': {},
    'gauss_markov': {'current_model': 'gauss_markov', 'current_gm_sigma_speed': 0.02,
                     'current_gm_sigma_direction': 0.2, 'current_gm_tau': 5.0},
    'table': {'current_model': 'table'},
    'profile': {'current_model': 'profile', 'position0': [0.0, 0.0, -1.0]},
}


def _files(tmp: Path) -> dict[str, str]:
    (tmp / 'table.csv').write_text('t,U,V,W\n0,0.05,0.03,0\n5,0.1,0,0\n10,0.02,0.05,0\n')
    (tmp / 'profile.csv').write_text('z,U,V,W\n-3,0,0,0\n-1,0.05,0.03,0\n0,0.1,0.05,0\n')
    return {'current_table': str(tmp / 'table.csv'), 'current_profile': str(tmp / 'profile.csv')}


def _time(fn: Callable[[], Any], count: int, repeats: int) -> float:
    """Return the best wall time per unit of ``count`` (us) over ``repeats`` calls."""
    fn()
    best = float('inf')
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best / count * 1e6


def run_currents(inputs: np.ndarray, current: list, repeats: int = 11,
                 steps: int = 2000, period_steps: int = 20) -> dict[str, tuple[float, float]]:
    """Return {model: (in-kernel us per step, model-API us per step)}."""
    out = {}
    with tempfile.TemporaryDirectory() as d:
        files = _files(Path(d))
        for label, over in MODELS.items():
            params = load_params(overrides={'joint': 'hysteretic', 'current': current,
                                            **over, **files})
            model = UVMSModel(params)
            dt = params.dt
            x0 = model.initial_state()
            rows = model.current.rows(np.tile(inputs[:L.NU_ACTUATOR], (steps, 1)), 0.0, dt)
            if label.startswith('ramp'):
                rows[:, L.U_CURRENT_RATE] = [0.01, -0.005, 0.0]
            kp = tuple(model.kp)
            res = np.empty_like(x0)
            work = np.empty(kernels.N_WORK)
            rows = np.ascontiguousarray(rows)

            def inkernel(kp=kp, x0=x0, rows=rows, res=res, work=work, dt=dt) -> None:
                if kernels.rk4_n(*kp, x0, rows, 0.0, dt, rows.shape[0], res, work)[0] != 0:
                    raise RuntimeError('rk4_n failed in the current benchmark')

            act = np.ascontiguousarray(inputs[:L.NU_ACTUATOR])

            def api(model=model, x0=x0, act=act, dt=dt, periods=steps // period_steps) -> None:
                x = x0
                for k in range(periods):
                    x = model.step_n(x, act, k * period_steps * dt, dt, period_steps)

            out[label] = (_time(inkernel, steps, repeats),
                          _time(api, steps // period_steps * period_steps, repeats))
    return out


def current_lines(res: dict[str, tuple[float, float]]) -> list[str]:
    """Return the benchmark's text section of :func:`run_currents`'s figures."""
    base = res['constant']
    lines = ['', 'Current models, us per RK4 step (wall), hysteretic joints: in-kernel rk4_n '
             'over one row per step; model API step_n(u[:8], n=20) per control period with '
             "the model's own current (rows built in Python when it changes)",
             f'{"current model":<18} {"in-kernel":>10} {"x const":>8} {"model API":>10} '
             f'{"x const":>8}']
    for label, (k, a) in res.items():
        lines.append(f'{label:<18} {k:>10.2f} {k / base[0]:>8.2f} {a:>10.2f} '
                     f'{a / base[1]:>8.2f}')
    return lines
