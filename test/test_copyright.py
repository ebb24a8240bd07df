# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Copyright / license header check (stand-in for ament_copyright).

ament_copyright has no PyPI wheel, so this test does the same job for this package: every
non-empty ``.py`` file under ``uvms_sim_ros/`` and ``test/`` (and ``setup.py``) must start,
after an optional shebang / encoding line, with::

    # Copyright 2026 uvms_sim_ros contributors
    # SPDX-License-Identifier: Apache-2.0

The license line may instead be the Apache-2.0 boilerplate ("Licensed under the Apache
License, Version 2.0 ..."), as ament_copyright writes it. Any year or year range is accepted.
"""

from pathlib import Path
import re

import pytest

REPO = Path(__file__).resolve().parents[1]
SKIP_PARTS = {'__pycache__', 'build', 'install', 'log', '.venv'}

COPYRIGHT_RE = re.compile(r'^# Copyright (\d{4})(-\d{4})? uvms_sim_ros contributors\s*$')
LICENSE_RES = (
    re.compile(r'^# SPDX-License-Identifier: Apache-2\.0\s*$'),
    re.compile(r'^# Licensed under the Apache License, Version 2\.0'),
)


def header_problem(text):
    """Return why ``text`` (a file's content) lacks the header, or None if it is fine."""
    lines = text.splitlines()
    i = 0
    if i < len(lines) and lines[i].startswith('#!'):
        i += 1
    if i < len(lines) and re.match(r'^#.*coding[:=]', lines[i]):
        i += 1
    if i >= len(lines) or not COPYRIGHT_RE.match(lines[i]):
        found = lines[i] if i < len(lines) else '<end of file>'
        return f'line {i + 1} must be "# Copyright 2026 uvms_sim_ros contributors", ' \
               f'found {found!r}'
    comment_block = []
    for line in lines[i + 1:]:
        if not line.startswith('#'):
            break
        comment_block.append(line)
    if not any(r.match(line) for line in comment_block for r in LICENSE_RES):
        return 'no Apache-2.0 license line ("# SPDX-License-Identifier: Apache-2.0") in the ' \
               'comment block after the copyright line'
    return None


def python_files():
    """Every .py file this check covers."""
    files = [REPO / 'setup.py']
    for top in ('uvms_sim_ros', 'test'):
        files += [p for p in sorted((REPO / top).rglob('*.py'))
                  if not SKIP_PARTS & set(p.relative_to(REPO).parts)]
    return files


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    files = python_files()
    assert len(files) >= 3, f'expected the package sources, found {files}'
    problems = []
    for path in files:
        text = path.read_text(encoding='utf-8')
        if not text.strip():
            continue  # empty files (like ament_copyright, no header needed)
        problem = header_problem(text)
        if problem:
            problems.append(f'{path.relative_to(REPO)}: {problem}')
    assert not problems, 'Missing or malformed copyright headers:\n' + '\n'.join(problems)


def test_header_check_rejects_and_accepts():
    good = '# Copyright 2026 uvms_sim_ros contributors\n# SPDX-License-Identifier: Apache-2.0\n'
    assert header_problem(good + '"""Doc."""\n') is None
    assert header_problem('#!/usr/bin/env python3\n' + good) is None
    boilerplate = ('# Copyright 2026 uvms_sim_ros contributors\n#\n'
                   '# Licensed under the Apache License, Version 2.0 (the "License");\n')
    assert header_problem(boilerplate) is None
    assert header_problem('"""Doc."""\n' + good) is not None
    assert header_problem('# Copyright 2026 someone else\n'
                          '# SPDX-License-Identifier: Apache-2.0\n') is not None
    assert header_problem('# Copyright 2026 uvms_sim_ros contributors\n"""Doc."""\n') \
        is not None
    assert header_problem('# Copyright 2026 uvms_sim_ros contributors\n'
                          '# SPDX-License-Identifier: MIT\n') is not None
