# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Summary plots of a sweep table: a heat map over two axes, a line over one, a histogram.

Without ``plots`` in the spec every metric gets one: a heat map over the first two axes of a
grid, a line over the axis of a one-axis grid or list, a histogram over a random sample
(and a scatter over each sampled axis).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from uvms_sim_ros.sweep.spec import PlotRequest, SweepSpec  # noqa: E402

__all__ = ['default_plots', 'plot_all']


def default_plots(spec: SweepSpec) -> list[PlotRequest]:
    """Return the plots drawn when the spec lists none (module docstring)."""
    keys = [a.key for a in spec.axes]
    out = []
    for m in spec.metrics:
        if spec.mode == 'grid' and len(keys) >= 2:
            out.append(PlotRequest(m.name, keys[0], keys[1], ()))
        elif spec.mode != 'random':
            out.append(PlotRequest(m.name, keys[0], '', ()))
        else:
            out.append(PlotRequest(m.name, '', '', ()))
            out += [PlotRequest(m.name, k, '', ()) for k in keys]
    return out


def _number(text: str) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def _axis_label(spec: SweepSpec, key: str) -> str:
    """Return the label of axis ``key`` (a relative axis holds factors of the scenario value)."""
    return f'{key} (factor of the scenario value)' if key in spec.relative else key


def _text(value: str) -> str:
    """Return a table cell shortened for a legend (numbers to 4 significant digits)."""
    v = _number(value)
    return f'{v:.4g}' if math.isfinite(v) else str(value)


def _heat(ax, spec: SweepSpec, rows: Sequence[Mapping], req: PlotRequest) -> None:
    xs = sorted({_number(r[req.x]) for r in rows})
    ys = sorted({_number(r[req.y]) for r in rows})
    grid = np.full((len(ys), len(xs)), np.nan)
    count = np.zeros_like(grid)
    for r in rows:
        i, j = ys.index(_number(r[req.y])), xs.index(_number(r[req.x]))
        v = _number(r[req.metric])
        if math.isfinite(v):
            grid[i, j] = v if count[i, j] == 0 else grid[i, j] + v
            count[i, j] += 1
    grid = np.where(count > 0, grid / np.maximum(count, 1), np.nan)
    mesh = ax.pcolormesh(np.arange(len(xs) + 1), np.arange(len(ys) + 1), grid, shading='flat')
    ax.set_xticks(np.arange(len(xs)) + 0.5, [f'{v:.3g}' for v in xs], rotation=45)
    ax.set_yticks(np.arange(len(ys)) + 0.5, [f'{v:.3g}' for v in ys])
    for i in range(len(ys)):
        for j in range(len(xs)):
            if math.isfinite(grid[i, j]):
                ax.text(j + 0.5, i + 0.5, f'{grid[i, j]:.3g}', ha='center', va='center',
                        fontsize=7, color='w')
    ax.set_xlabel(_axis_label(spec, req.x))
    ax.set_ylabel(_axis_label(spec, req.y))
    plt.colorbar(mesh, ax=ax, label=req.metric)


def _line(ax, spec: SweepSpec, rows: Sequence[Mapping], req: PlotRequest) -> None:
    others = [a.key for a in spec.axes if a.key != req.x]
    if spec.mode == 'random':
        x = [_number(r[req.x]) for r in rows]
        y = [_number(r[req.metric]) for r in rows]
        ax.plot(x, y, 'o', ms=4)
    else:
        groups: dict[tuple, list] = {}
        for r in rows:
            groups.setdefault(tuple(r[k] for k in others), []).append(r)
        for key, members in groups.items():
            members = sorted(members, key=lambda r: _number(r[req.x]))
            label = ', '.join(f'{k} = {_text(v)}' for k, v in zip(others, key)) or None
            ax.plot([_number(r[req.x]) for r in members],
                    [_number(r[req.metric]) for r in members], 'o-', ms=4, label=label)
        if others and len(groups) <= 12:
            ax.legend(fontsize=7)
    ax.set_xlabel(_axis_label(spec, req.x))
    ax.set_ylabel(req.metric)
    ax.grid(True, alpha=0.3)


def _hist(ax, rows: Sequence[Mapping], req: PlotRequest) -> None:
    v = np.array([_number(r[req.metric]) for r in rows])
    v = v[np.isfinite(v)]
    ax.hist(v, bins=max(5, min(40, int(math.sqrt(max(len(v), 1))) * 2)))
    if len(v):
        ax.axvline(float(np.mean(v)), color='k', ls='--', lw=1,
                   label=f'mean {np.mean(v):.4g}, std {np.std(v):.3g} (n = {len(v)})')
        ax.legend(fontsize=8)
    ax.set_xlabel(req.metric)
    ax.set_ylabel('runs')


def plot_all(spec: SweepSpec, rows: Sequence[Mapping], out: Path) -> list[Path]:
    """Draw every requested (or default) plot of ``rows`` into ``out``; return the PNG paths."""
    paths = []
    ok = [r for r in rows if r.get('status') == 'ok']
    for req in spec.plots or default_plots(spec):
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        if req.y:
            _heat(ax, spec, ok, req)
            name = f'{req.metric}__{req.x}__{req.y}'
        elif req.x:
            _line(ax, spec, ok, req)
            name = f'{req.metric}__{req.x}'
        else:
            _hist(ax, ok, req)
            name = f'{req.metric}__hist'
        if 'x' in req.log and not req.y:
            ax.set_xscale('log')
        if 'y' in req.log and not req.y:
            ax.set_yscale('log')
        ax.set_title(f'{spec.name}: {req.metric} ({len(ok)} of {len(rows)} runs)', fontsize=10)
        fig.tight_layout()
        safe = ''.join(c if c.isalnum() or c in '._-' else '_' for c in name)
        path = Path(out) / f'{safe}.png'
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
