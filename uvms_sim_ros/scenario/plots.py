# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""One PNG per scenario, drawn the way the paper draws the figure (matplotlib, Agg backend).

Time-series panels of the plotted quantities (the line style each variant names, as the
paper names its curves, else dashed, dash-dot, solid, dotted in variant order), a legend,
axis labels with units; for Fig 5 also the Gamma-delta hysteresis loops of both joints. A
panel whose signal stays at round-off level is drawn flat with the label "≡ 0 (max |·| =
...)" instead of autoscaled noise.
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
#: the styles a variant may name (schema.LINE_STYLES)
NAMED_STYLES = {'dashed': (0, (5, 2)), 'dashdot': (0, (6, 2, 1.5, 2)), 'solid': '-',
                'dotted': (0, (1, 1.5))}
#: a signal whose change stays below this (in its unit) is round-off, not a response
ROUND_OFF = 1e-9
COLORS = ('tab:blue', 'tab:orange', 'tab:green', 'tab:red', 'tab:purple', 'tab:brown')


def _grid(n: int) -> tuple:
    """(rows, cols) for n panels: 3 columns for 3, 6 and 9 panels, else 2."""
    cols = 3 if n % 3 == 0 and n >= 3 else (1 if n == 1 else 2)
    return int(math.ceil(n / cols)), cols


def _style(run, res, i: int, n_shown: int):
    """Return the matplotlib linestyle of variant result ``res`` (the i-th of those shown)."""
    try:
        named = run.scenario.variant(res.name).style
    except Exception:  # noqa: BLE001 - a result without its variant: positional style
        named = ''
    if named:
        return NAMED_STYLES[named]
    return STYLES[i % len(STYLES)] if n_shown > 1 else '-'


def _round_off(ys: list) -> tuple:
    """Return (is_round_off, max |y|, max |y - y(0)|) over the signals ``ys``."""
    peak = max(float(np.max(np.abs(y))) for y in ys)
    change = max(float(np.max(np.abs(y - y[0]))) for y in ys)
    return change <= ROUND_OFF * max(1.0, peak), peak, change


def _draw_round_off(ax, t_end: float, peak: float, change: float) -> None:
    """Mark a panel whose signal is constant to round-off (no autoscaled noise)."""
    if peak <= ROUND_OFF:
        eq = r'$\equiv$'     # mathtext: the text font has no glyph for U+2261
        text = f'{eq} 0 (exactly)' if peak == 0.0 else f'{eq} 0 (max |·| = {peak:.0e})'
        level = 0.0
    else:
        text, level = f'constant (max |Δ| = {change:.0e})', None
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha='center', va='center', fontsize=10,
            bbox={'boxstyle': 'round', 'facecolor': 'white', 'edgecolor': '0.7'})
    if level is not None:
        ax.set_ylim(-1.0, 1.0)
        ax.set_yticks([0.0])
    ax.set_xlim(0.0, t_end)


def _pad_rows(panels: list, cols: int) -> list:
    """Start every per-variant row and the overlaid panels after them on a new row."""
    out = []
    for p in panels:
        if p[2] is None and len(out) % cols and out and out[-1][2] is not None:
            out += [('none', None, None)] * (cols - len(out) % cols)
        out.append(p)
    return out


def plot_run(run, path: Path) -> Path:
    """Draw the figure of ``run`` (a ScenarioRun) into the PNG ``path``; return the path."""
    sc = run.scenario
    shown = [r for r in run.results.values() if r.plot]
    separate = tuple(getattr(sc.plot, 'separate', ()))
    panels = []
    for q in sc.plot.quantities:
        if q in separate:
            panels += [('q', q, i) for i in range(len(shown))]
        else:
            panels.append(('q', q, None))
    if sc.plot.hysteresis:
        panels += [('loop', 1, None), ('loop', 2, None)]
    if separate:
        cols = len(shown)
        rows = len(separate) + int(math.ceil((len(panels) - cols * len(separate)) / cols))
        panels = _pad_rows(panels, cols)
    else:
        rows, cols = _grid(len(panels))
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.1 * rows), squeeze=False)
    for ax, (kind, what, only) in zip(axes.flat, panels):
        if kind == 'none':
            ax.set_visible(False)
            continue
        ys = []
        for i, res in enumerate(shown):
            if only is not None and i != only:
                continue
            style = {'linestyle': _style(run, res, i, len(shown)),
                     'color': COLORS[i % len(COLORS)], 'linewidth': 1.4, 'label': res.label}
            if kind == 'q':
                y = res[what]
                if what in ANGLES:
                    y = np.unwrap(y)    # psi grows without bound in Fig 8f: no 2 pi jumps
                ys.append(y)
                ax.plot(res.t, np.where(_round_off([y])[0], y[0], y), **style)
            else:
                ax.plot(res[f'delta{what}'], res[f'gamma{what}'], **style)
        if kind == 'q' and ys:
            flat, peak, change = _round_off(ys)
            if flat:
                _draw_round_off(ax, float(shown[0].t[-1]), peak, change)
        if kind == 'q':
            label, unit = QUANTITIES[what]
            ax.set_xlabel('t (s)')
            ax.set_ylabel(f'{label} ({unit})')
            if only is not None:
                ax.set_title(shown[only].label, fontsize=9)
        else:
            ax.set_xlabel(rf'$\delta_{what}$ (rad)')
            ax.set_ylabel(rf'$\Gamma_{what}$ (N m)')
            ax.set_title(f'joint {what}: hysteresis loop', fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis='y', style='sci', scilimits=(-3, 4), useOffset=False)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    handles, labels = [], []
    for ax in axes.flat:     # every variant once, from whichever panels draw it
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.tight_layout()
    # title and legend above the panels in a band of fixed height (inches), then the figure
    # grows by that band: no blank band whatever the number of rows
    band = 0.62
    height = fig.get_figheight()
    fig.set_figheight(height + band)
    scale = height / (height + band)
    fig.subplots_adjust(top=1.0 - (1.0 - fig.subplotpars.top) * scale - band / (height + band),
                        bottom=fig.subplotpars.bottom * scale)
    total = height + band
    fig.suptitle(sc.title, y=1.0 - 0.06 / total, va='top', fontsize=11)
    fig.legend(handles, labels, loc='upper center', ncol=min(len(labels), 4), frameon=False,
               bbox_to_anchor=(0.5, 1.0 - 0.30 / total), fontsize=9,
               handlelength=3.0)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, bbox_inches='tight')
    plt.close(fig)
    return path
