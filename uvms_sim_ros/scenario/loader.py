# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Find and load scenario YAML files (``msg_configs/scenarios/*.yaml``)."""

from __future__ import annotations

from collections.abc import Mapping
import functools
from pathlib import Path

from uvms_sim_ros.config.yaml_io import load_yaml, loads_yaml
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model import load_params
from uvms_sim_ros.paths import config_dir
from uvms_sim_ros.scenario import current_checks  # noqa: F401 - registers its checks
from uvms_sim_ros.scenario.checks import CHECKS
from uvms_sim_ros.scenario.schema import INPUT_CHANNELS, Scenario, scenario_from_mapping


def scenarios_dir() -> Path:
    """Return the directory of the shipped scenario files."""
    return Path(config_dir()) / 'scenarios'


def available() -> list:
    """Return the names (file stems) of the shipped scenarios, in figure order."""
    return sorted((p.stem for p in scenarios_dir().glob('*.yaml')), key=_figure_key)


def _figure_key(stem: str) -> tuple:
    """Sort 'fig4a' < 'fig5a' < 'fig10' (numeric figure, then letter)."""
    digits = ''.join(c for c in stem if c.isdigit())
    return (int(digits) if digits else 10**6, stem)


@functools.lru_cache(maxsize=8)
def _base_params(preset: str, stamp: tuple):
    """Return the parameters of ``preset`` (cached; ``stamp`` = file mtimes, for freshness)."""
    return load_params(preset=preset)


def _stamp(preset: str) -> tuple:
    files = [Path(config_dir()) / 'uvms_sim.params.yaml']
    if preset != 'default':
        files.append(Path(config_dir()) / 'presets' / f'{preset}.yaml')
    return tuple(f.stat().st_mtime_ns if f.exists() else 0 for f in files)


def _validate_overrides(preset: str, overrides: Mapping) -> None:
    """Raise ConfigError if ``overrides`` are not valid model parameters for ``preset``.

    Unknown names and bad values are rejected by the model's schema (UVMSParams.replace).
    """
    _base_params(preset, _stamp(preset)).replace(**dict(overrides))


def resolve(name_or_path: str | Path) -> Path:
    """Return the scenario file for a shipped scenario name or a path to a YAML file."""
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        if not p.is_file():
            raise ConfigError(f'{p}: scenario file not found')
        return p
    candidate = scenarios_dir() / f'{name_or_path}.yaml'
    if candidate.is_file():
        return candidate
    raise ConfigError(f'scenario {str(name_or_path)!r} not found: not a file and not one of '
                      f'the shipped scenarios {available()} in {scenarios_dir()}')


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load and validate a scenario by shipped name (e.g. ``fig4a``) or by file path."""
    path = resolve(name_or_path)
    raw = load_yaml(path)
    return scenario_from_mapping(raw, source=str(path), default_name=path.stem,
                                 channels=INPUT_CHANNELS,
                                 validate_overrides=_validate_overrides, check_registry=CHECKS)


def loads_scenario(text: str, source: str = '<string>', default_name: str = 'scenario') \
        -> Scenario:
    """Load and validate a scenario from YAML text (tests, ad-hoc runs)."""
    raw = loads_yaml(text, source)
    return scenario_from_mapping(raw, source=source, default_name=default_name,
                                 channels=INPUT_CHANNELS,
                                 validate_overrides=_validate_overrides, check_registry=CHECKS)


def load_all() -> list:
    """Load every shipped scenario, in figure order."""
    return [load_scenario(n) for n in available()]
