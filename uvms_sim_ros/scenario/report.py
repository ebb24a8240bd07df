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
        """Return whether every check came out as its file declares (no check: True)."""
        return all(c.as_expected for c in self.checks)

    @property
    def verdict(self) -> str:
        """Return the figure's verdict: reproduces / reproduces in part / does not / FAIL."""
        if not self.passed:
            return 'FAIL'
        if all(c.expected for c in self.checks):
            return 'reproduces' + ('; see the note' if self.run.scenario.note else '')
        if any(c.expected for c in self.checks):
            return 'reproduces in part'
        return 'does not reproduce'


def _cell(text: str) -> str:
    return text.replace('|', '\\|').replace('\n', ' ')


def _num(x: object) -> str:
    if isinstance(x, float):
        return f'{x:.4g}'
    return str(x)


def write_report(outcomes: Sequence[ScenarioOutcome], path: Path) -> Path:
    """Write ``report.md`` with a summary table and one section per figure; return the path."""
    path = Path(path)
    root = path.parent
    n_pass = sum(o.passed for o in outcomes)
    lines = ['# uvms_sim_ros: the figures of the paper, which claims reproduce', '',
             'Shah, Karkoub, Kerimoglu & Wang, *Robotica* 2021, Section 3; model and settings: '
             "docs/MODEL.md §8. Each check is the figure's claim as a property of the simulated "
             'outputs.', '',
             f'**{n_pass} of {len(outcomes)} figures come out as their files declare.** A check '
             'declared `expect: fail` is a claim the model does not reproduce; its reason is '
             'printed with it.', '',
             '## Claims table', '',
             '| Fig | Claim (paper) | Check | Measured | Verdict |',
             '|---|---|---|---|---|']
    for o in outcomes:
        sc = o.run.scenario
        for i, c in enumerate(o.checks):
            claim = _cell(sc.claim) if i == 0 else ''
            verdict = c.verdict + (f': {c.because}' if c.because else '')
            lines.append(f'| {sc.figure if i == 0 else ""} | {claim} | `{c.name}` | '
                         f'{_cell(c.text)} | {_cell(verdict)} |')
        if sc.note:
            lines.append(f'| | | note | {_cell(sc.note)} | |')
    lines += ['', '| Figure | Scenario | Duration (s) | Verdict | Wall time (s) |',
              '|---|---|---|---|---|']
    for o in outcomes:
        sc = o.run.scenario
        lines.append(f'| {sc.figure} | [{sc.name}](#{sc.name}) | {o.run.duration:g} | '
                     f'{o.verdict} | {o.wall_time:.1f} |')
    lines.append('')
    for o in outcomes:
        sc = o.run.scenario
        lines += [f'<a id="{sc.name}"></a>', f'## {sc.title}', '',
                  f'**Claim.** {sc.claim}', '']
        if sc.note:
            lines += [f'**Note.** {sc.note}', '']
        lines += [
                  f'![{sc.name}]({os.path.relpath(o.png, root)})', '',
                  'Variants: ' + ', '.join(f'`{r.name}` ({r.label})'
                                           for r in o.run.results.values()), '']
        for c in o.checks:
            lines.append(f'- **{c.verdict}** `{c.name}`: {c.text}')
            if c.because:
                lines.append(f'  - why: {c.because}')
            nums = ', '.join(f'{k} = {_num(v)}' for k, v in c.numbers.items())
            if nums:
                lines.append(f'  - numbers: {nums}')
        if not o.checks:
            lines.append('- no check')
        csv_links = ', '.join(f'[{Path(p).name}]({os.path.relpath(p, root)})' for p in o.csvs)
        lines += ['', 'CSV: ' + csv_links, '']
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    return path
