# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Sweep spec files: which scenario, which runs (:mod:`~uvms_sim_ros.sweep.runs`), which metrics.

:func:`load_sweep` reads a spec, plans its runs and builds and validates every run's scenario
before anything runs; a bad spec raises ConfigError naming the key and ``file:line``. The
format is documented in docs/SWEEPS.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import hashlib
import json
import math
from pathlib import Path
import re
from typing import Any

from uvms_sim_ros.config.spec import suggest
from uvms_sim_ros.config.yaml_io import load_yaml
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model import load_params
from uvms_sim_ros.scenario.checks import STATS
from uvms_sim_ros.scenario.loader import loads_scenario, resolve
from uvms_sim_ros.scenario.schema import at, check_keys, Scenario
from uvms_sim_ros.sweep.runs import plain, plan_runs, run_scenario_text
import yaml

__all__ = ['Metric', 'PlotRequest', 'SweepSpec', 'load_sweep']

TOP_KEYS = ('name', 'scenario', 'variants', 'apply_to', 'duration', 'seed', 'sweep', 'metrics',
            'checks', 'plots')
METRIC_KEYS = ('name', 'stat', 'quantity', 'rms_deviation', 'variant', 'reference')
PLOT_KEYS = ('metric', 'x', 'y', 'log')
_NAME_RE = re.compile(r'^[A-Za-z0-9_.=+-]+$')
#: the source name of a run's generated scenario text while it is validated
_RUN_SOURCE = '<sweep run>'


@dataclass(frozen=True)
class Metric:
    """One column of the table computed from a run (docs/SWEEPS.md, metrics)."""

    name: str
    kind: str           # 'stat' or 'rms_deviation'
    stat: str
    quantities: tuple
    variant: str
    reference: str


@dataclass(frozen=True)
class PlotRequest:
    """A summary plot: ``metric`` over axis ``x`` (line) or over ``x`` and ``y`` (heat map)."""

    metric: str
    x: str
    y: str
    log: tuple


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the scenario, the runs' YAML texts, the metrics and the plots."""

    name: str
    source: str
    scenario: Scenario          # the scenario as its file gives it
    mode: str
    axes: tuple
    runs: tuple                 # Run per run
    run_texts: tuple            # the scenario YAML of each run (what a worker runs)
    metrics: tuple
    checks: bool
    plots: tuple
    seed: int
    duration: float
    relative: tuple = ()        # keys sampled as factors of the scenario's value

    def digest(self) -> str:
        """Return the SHA-256 of everything that determines the table (runs and metrics)."""
        blob = json.dumps({'runs': [list(r.values) for r in self.runs],
                           'texts': list(self.run_texts),
                           'metrics': [m.__dict__ for m in self.metrics],
                           'checks': self.checks}, sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()


# ---- metrics and plots --------------------------------------------------------------------

def _metrics(raw: Any, source: str, variant_names: Sequence[str], default: str) -> tuple:
    """Parse ``metrics``.

    Each is {name, stat, quantity, variant} or {name, rms_deviation: [q..], variant,
    reference}.
    """
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise ConfigError(f'{source}: metrics: expected a list of mappings')
    out: list[Metric] = []
    for i, m in enumerate(raw):
        ctx = f'metrics[{i}]'
        if not isinstance(m, Mapping):
            raise ConfigError(f'{source}: {ctx}: expected a mapping with keys {list(METRIC_KEYS)}')
        check_keys(m, METRIC_KEYS, source, f'{ctx}: ')
        variant = str(m.get('variant', default))
        for key in ('variant', 'reference'):
            if key in m and str(m[key]) not in variant_names:
                raise ConfigError(f'{at(m, key, source)}{ctx}.{key} = {m[key]!r}: the scenario '
                                  f'has no such variant{suggest(str(m[key]), variant_names)}; '
                                  f'variants are {list(variant_names)}')
        if 'rms_deviation' in m:
            qs = m['rms_deviation']
            qs = qs if isinstance(qs, list) else [qs]
            if 'reference' not in m:
                raise ConfigError(f'{at(m, "rms_deviation", source)}{ctx}: rms_deviation needs '
                                  'a reference variant (reference: <name>)')
            name = str(m.get('name', f'rms_dev_{"_".join(map(str, qs))}'))
            out.append(Metric(name, 'rms_deviation', '', tuple(map(str, qs)), variant,
                              str(m['reference'])))
        elif 'stat' in m:
            stat = m['stat']
            if stat not in STATS:
                raise ConfigError(f'{at(m, "stat", source)}{ctx}.stat = {stat!r}'
                                  f'{suggest(str(stat), STATS)}: expected one of {list(STATS)}')
            if 'quantity' not in m:
                raise ConfigError(f'{at(m, "stat", source)}{ctx}: stat needs a quantity')
            q = str(m['quantity'])
            out.append(Metric(str(m.get('name', f'{stat}_{q}')), 'stat', str(stat), (q,),
                              variant, ''))
        else:
            raise ConfigError(f'{at(m, None, source)}{ctx}: expected stat + quantity or '
                              'rms_deviation + reference')
    names = [m.name for m in out]
    dup = [n for n in names if names.count(n) > 1]
    if dup:
        raise ConfigError(f'{source}: metrics: duplicate name {dup[0]!r}')
    return tuple(out)


def _plots(raw: Any, source: str, metric_names: Sequence[str], axis_keys: Sequence[str]) \
        -> tuple:
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise ConfigError(f'{source}: plots: expected a list of {{metric, x, y, log}}')
    out = []
    for i, p in enumerate(raw):
        ctx = f'plots[{i}]'
        if not isinstance(p, Mapping):
            raise ConfigError(f'{source}: {ctx}: expected a mapping with keys {list(PLOT_KEYS)}')
        check_keys(p, PLOT_KEYS, source, f'{ctx}: ')
        metric = str(p.get('metric', ''))
        if metric not in metric_names:
            raise ConfigError(f'{at(p, "metric", source)}{ctx}.metric = {metric!r}'
                              f'{suggest(metric, metric_names)}: expected one of '
                              f'{list(metric_names)}')
        for key in ('x', 'y'):
            if key in p and str(p[key]) not in axis_keys:
                raise ConfigError(f'{at(p, key, source)}{ctx}.{key} = {p[key]!r}'
                                  f'{suggest(str(p[key]), axis_keys)}: expected a sweep key, '
                                  f'one of {list(axis_keys)}')
        if 'y' in p and 'x' not in p:
            raise ConfigError(f'{at(p, "y", source)}{ctx}: y needs an x')
        log = p.get('log', [])
        log = log if isinstance(log, list) else [log]
        if any(v not in ('x', 'y') for v in log):
            raise ConfigError(f'{at(p, "log", source)}{ctx}.log = {log!r}: expected a list '
                              "of 'x', 'y'")
        out.append(PlotRequest(metric, str(p.get('x', '')), str(p.get('y', '')), tuple(log)))
    return tuple(out)


# ---- the spec -----------------------------------------------------------------------------

def _names(raw: Mapping, key: str, source: str, variant_names: Sequence[str]) -> list | None:
    if key not in raw:
        return None
    value = raw[key]
    value = value if isinstance(value, list) else [value]
    for v in value:
        if str(v) not in variant_names:
            raise ConfigError(f'{at(raw, key, source)}{key}: {v!r} is not a variant of the '
                              f'scenario{suggest(str(v), variant_names)}; variants are '
                              f'{list(variant_names)}')
    return [str(v) for v in value]


def load_sweep(path: str | Path, duration: float | None = None) -> SweepSpec:
    """Load and validate a sweep spec file; ``duration`` (s) shortens every run."""
    p = Path(path)
    raw = load_yaml(p)
    source = str(p)
    if not isinstance(raw, Mapping):
        raise ConfigError(f'{source}: expected a mapping with keys {list(TOP_KEYS)}')
    check_keys(raw, TOP_KEYS, source, '')
    for k in ('scenario', 'sweep'):
        if k not in raw:
            raise ConfigError(f'{source}: missing key {k!r}')
    scn_ref = str(raw['scenario'])
    local = p.parent / scn_ref
    try:
        scn_path = resolve(local if local.suffix in ('.yaml', '.yml') and local.is_file()
                           else scn_ref)
    except ConfigError as exc:
        raise ConfigError(f'{at(raw, "scenario", source)}scenario: {exc}') from exc
    raw_scn = load_yaml(scn_path)
    scenario = loads_scenario(yaml.safe_dump(plain(raw_scn), sort_keys=False),
                              source=str(scn_path), default_name=scn_path.stem)
    vnames = [v.name for v in scenario.variants]
    if isinstance(raw_scn, Mapping) and not raw_scn.get('variants'):
        vnames = ['base']
    seed = raw.get('seed', 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f'{at(raw, "seed", source)}seed = {seed!r}: expected an integer >= 0')
    if duration is None and 'duration' in raw:
        duration = raw['duration']
        if not isinstance(duration, (int, float)) or isinstance(duration, bool) \
                or not (math.isfinite(duration) and duration > 0):
            raise ConfigError(f'{at(raw, "duration", source)}duration = {duration!r}: '
                              'expected a number > 0 (s)')
    checks = raw.get('checks', False)
    if not isinstance(checks, bool):
        raise ConfigError(f'{at(raw, "checks", source)}checks = {checks!r}: expected true or '
                          'false')
    run_names = _names(raw, 'variants', source, vnames)
    apply_to = _names(raw, 'apply_to', source, vnames)
    default_variant = (run_names or vnames)[0]
    metrics = _metrics(raw.get('metrics'), source, vnames, default_variant)
    if not metrics and not checks:
        raise ConfigError(f'{source}: metrics: a sweep needs at least one metric or checks: true')
    needed = list(run_names or ([default_variant] if not checks else vnames))
    if checks:
        needed = list(vnames)
    for m in metrics:
        for v in (m.variant, m.reference):
            if v and v not in needed:
                needed.append(v)
    keep = [v for v in vnames if v in needed]
    apply_to = apply_to or keep
    name = str(raw.get('name', p.stem))
    if not _NAME_RE.match(name):
        raise ConfigError(f'{at(raw, "name", source)}name = {name!r}: expected letters, digits '
                          'and _ . = + - (it names the output directory)')
    mode, axes, runs, relative = plan_runs(raw['sweep'], source, seed)
    plots = _plots(raw.get('plots'), source, [m.name for m in metrics], [a.key for a in axes])
    base_params = load_params(preset=scenario.preset,
                              overrides=plain(raw_scn.get('overrides') or {}))
    texts = []
    for run in runs:
        try:
            text = run_scenario_text(raw_scn, run, axes, keep, apply_to, relative,
                                     f'{name}.{run.index}', duration, checks, base_params)
            loads_scenario(text, source=_RUN_SOURCE)
        except ConfigError as exc:
            values = ', '.join(f'{k} = {v!r}' for k, v in run.values)
            why = str(exc)
            if why.startswith(_RUN_SOURCE):  # a line of the generated text means nothing here
                why = why.split(': ', 1)[-1]
            raise ConfigError(f'{at(raw, "sweep", source)}sweep: run {run.index} ({values}) '
                              f'is not a valid scenario: {why}') from exc
        texts.append(text)
    return SweepSpec(name=name, source=source, scenario=scenario, mode=mode, axes=axes,
                     runs=runs, run_texts=tuple(texts), metrics=metrics, checks=checks,
                     plots=plots, seed=seed,
                     duration=float(duration if duration is not None else scenario.duration),
                     relative=tuple(relative))
