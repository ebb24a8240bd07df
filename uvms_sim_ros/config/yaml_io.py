# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""YAML loading that keeps line numbers, so configuration errors can name file and line."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from uvms_sim_ros.errors import ConfigError
import yaml


class LineDict(dict):  # type: ignore[type-arg]
    """A dict from YAML that remembers the 1-based line of each key in ``lines``."""

    lines: dict[Any, int]
    source: str


class _LineLoader(yaml.SafeLoader):
    """SafeLoader whose mappings are :class:`LineDict` with key line numbers."""


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> LineDict:
    loader.flatten_mapping(node)
    out = LineDict()
    out.lines = {}
    out.source = str(getattr(loader, 'source_name', '<string>'))
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError as exc:
            raise ConfigError(
                f'{out.source}:{key_node.start_mark.line + 1}: unhashable mapping key {key!r}'
            ) from exc
        if key in out:
            raise ConfigError(
                f'{out.source}:{key_node.start_mark.line + 1}: duplicate key {key!r}'
            )
        out[key] = loader.construct_object(value_node, deep=True)
        out.lines[key] = key_node.start_mark.line + 1
    return out


_LineLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping  # type: ignore[arg-type]
)


def load_yaml(path: str | Path) -> Any:
    """Load a YAML file; mappings come back as :class:`LineDict`.

    Raises ConfigError naming the file (and line) for a missing file or broken YAML.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding='utf-8')
    except OSError as exc:
        raise ConfigError(f'{p}: cannot read YAML file ({exc.strerror or exc})') from exc
    return loads_yaml(text, str(p))


def loads_yaml(text: str, source: str = '<string>') -> Any:
    """Parse YAML text; ``source`` names it in error messages."""
    loader = _LineLoader(text)
    loader.source_name = source  # type: ignore[attr-defined]
    try:
        return loader.get_single_data()
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f'{source}:{mark.line + 1}' if mark is not None else source
        problem = getattr(exc, 'problem', None) or str(exc)
        raise ConfigError(f'{where}: broken YAML: {problem}') from exc
    finally:
        loader.dispose()


def where(mapping: Any, key: Any) -> str:
    """Return ``'file:line'`` for ``key`` of a LineDict, or ``''`` if unknown."""
    if isinstance(mapping, LineDict) and key in mapping.lines:
        return f'{mapping.source}:{mapping.lines[key]}'
    return ''
