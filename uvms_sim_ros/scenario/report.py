# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Markdown report of a set of scenario runs: every figure, its claim, the numbers, pass/fail."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import os
from pathlib import Path


@dataclass(frozen=True)
class ScenarioOutcome:
    """What the report needs about one scenario run."""

    run: object          # ScenarioRun
    checks: tuple        # CheckResults
    png: Path
    csvs: tuple
    wall_time: float

    @property
    def passed(self) -> bool:
        """Return whether every check passed; a scenario without checks passes."""
        return all(c.passed for c in self.checks)


def _num(x: object) -> str:
    if isinstance(x, float):
        return f'{x:.4g}'
    return str(x)


def write_report(outcomes: Sequence[ScenarioOutcome], path: Path) -> Path:
    """Write ``report.md`` with a summary table and one section per figure; return the path."""
    path = Path(path)
    root = path.parent
    n_pass = sum(o.passed for o in outcomes)
    lines = ['# uvms_sim_ros: paper figures reproduced', '',
             'Shah, Karkoub, Kerimoglu & Wang, *Robotica* 2021, Section 3; model and settings: '
             "docs/MODEL.md §8. Each check is the figure's claim as a property of the simulated "
             'outputs.', '',
             f'**{n_pass} of {len(outcomes)} figures pass their checks.**', '',
             '| Figure | Scenario | Duration (s) | Checks | Result | Wall time (s) |',
             '|---|---|---|---|---|---|']
    for o in outcomes:
        sc = o.run.scenario
        names = ', '.join(c.name for c in o.checks) or '-'
        lines.append(f'| {sc.figure} | [{sc.name}](#{sc.name}) | {o.run.duration:g} | {names} '
                     f'| {"PASS" if o.passed else "FAIL"} | {o.wall_time:.1f} |')
    lines.append('')
    for o in outcomes:
        sc = o.run.scenario
        lines += [f'<a id="{sc.name}"></a>', f'## {sc.title}', '',
                  f'**Claim.** {sc.claim}', '',
                  f'![{sc.name}]({os.path.relpath(o.png, root)})', '',
                  'Variants: ' + ', '.join(f'`{r.name}` ({r.label})'
                                           for r in o.run.results.values()), '']
        for c in o.checks:
            lines.append(f'- **{"PASS" if c.passed else "FAIL"}** `{c.name}`: {c.text}')
            nums = ', '.join(f'{k} = {_num(v)}' for k, v in c.numbers.items())
            if nums:
                lines.append(f'  - numbers: {nums}')
        if not o.checks:
            lines.append('- no check')
        csv_links = ', '.join(f'[{Path(p).name}]({os.path.relpath(p, root)})' for p in o.csvs)
        lines += ['', 'CSV: ' + csv_links, '']
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    return path
