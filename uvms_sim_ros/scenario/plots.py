# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""One PNG per scenario, drawn the way the paper draws the figure (matplotlib, Agg backend).

Time-series panels of the plotted quantities (one line style per variant, as in the paper:
dashed, dash-dot, solid, dotted, ...), a legend, axis labels with units; for Fig 5 also the
Gamma-delta hysteresis loops of both joints.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from uvms_sim_ros.scenario.schema import QUANTITIES  # noqa: E402

ANGLES = ('phi', 'theta', 'psi')

#: line styles in variant order (the paper's dashed / dash-dot / solid / dotted)
STYLES = ('--', '-.', '-', ':', (0, (5, 1, 1, 1, 1, 1)), (0, (1, 3)))
COLORS = ('tab:blue', 'tab:orange', 'tab:green', 'tab:red', 'tab:purple', 'tab:brown')


def _grid(n: int) -> tuple:
    """(rows, cols) for n panels: 3 columns for 3, 6 and 9 panels, else 2."""
    cols = 3 if n % 3 == 0 and n >= 3 else (1 if n == 1 else 2)
    return int(math.ceil(n / cols)), cols


def plot_run(run, path: Path) -> Path:
    """Draw the figure of ``run`` (a ScenarioRun) into the PNG ``path``; return the path."""
    sc = run.scenario
    quantities = list(sc.plot.quantities)
    panels = [('q', q) for q in quantities]
    if sc.plot.hysteresis:
        panels += [('loop', 1), ('loop', 2)]
    rows, cols = _grid(len(panels))
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.1 * rows), squeeze=False)
    shown = [r for r in run.results.values() if r.plot]
    for ax, (kind, what) in zip(axes.flat, panels):
        for i, res in enumerate(shown):
            style = {'linestyle': STYLES[i % len(STYLES)] if len(shown) > 1 else '-',
                     'color': COLORS[i % len(COLORS)], 'linewidth': 1.4, 'label': res.label}
            if kind == 'q':
                y = res[what]
                if what in ANGLES:
                    y = np.unwrap(y)    # psi grows without bound in Fig 8f: no 2 pi jumps
                ax.plot(res.t, y, **style)
            else:
                ax.plot(res[f'delta{what}'], res[f'gamma{what}'], **style)
        if kind == 'q':
            label, unit = QUANTITIES[what]
            ax.set_xlabel('t (s)')
            ax.set_ylabel(f'{label} ({unit})')
        else:
            ax.set_xlabel(rf'$\delta_{what}$ (rad)')
            ax.set_ylabel(rf'$\Gamma_{what}$ (N m)')
            ax.set_title(f'joint {what}: hysteresis loop', fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis='y', style='sci', scilimits=(-3, 4), useOffset=False)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    height = fig.get_figheight()
    top = 1.0 - 0.7 / height           # fixed 0.7 in band for the title and the legend
    fig.suptitle(sc.title, y=1.0 - 0.08 / height, va='top', fontsize=11)
    fig.legend(handles, labels, loc='upper center', ncol=min(len(labels), 4), frameon=False,
               bbox_to_anchor=(0.5, 1.0 - 0.32 / height), fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, top))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, bbox_inches='tight')
    plt.close(fig)
    return path
