# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Locate the ``msg_configs/`` folder (parameter file, presets, scenarios).

Search order of :func:`config_dir`:

1. ``<repo>/msg_configs`` next to the package directory: a source checkout, an editable
   ``pip install -e .`` or a colcon ``--symlink-install``;
2. ``<share>/msg_configs`` where ``<share>`` is
   ``ament_index_python.get_package_share_directory('uvms_sim_ros')``: a colcon / ROS install
   (needs ``AMENT_PREFIX_PATH``, as set by ``install/setup.bash``);
3. ``sys.prefix/share/uvms_sim_ros/msg_configs``: a plain ``pip install`` into a venv.

This module must not import rclpy (the model and the offline tools use it).
"""

from __future__ import annotations

from pathlib import Path
import sys

from uvms_sim_ros.errors import ConfigError

PACKAGE_NAME = 'uvms_sim_ros'
CONFIG_DIR_NAME = 'msg_configs'


def _source_tree_candidate() -> Path:
    """Return ``<repo>/msg_configs`` for the directory that holds this package."""
    return Path(__file__).resolve().parent.parent / CONFIG_DIR_NAME


def _ament_candidate() -> tuple[Path | None, str]:
    """Return (``<share>/msg_configs`` or None, description of what was tried)."""
    try:
        from ament_index_python.packages import get_package_share_directory
    except ImportError:
        return None, 'ament index: ament_index_python is not importable'
    try:
        share = Path(get_package_share_directory(PACKAGE_NAME))
    except Exception as exc:  # PackageNotFoundError, unset AMENT_PREFIX_PATH, ...
        reason = f'{type(exc).__name__}: {exc}'.strip()
        return None, f'ament index: package {PACKAGE_NAME!r} not found ({reason})'
    path = share / CONFIG_DIR_NAME
    return path, f'ament index: {path}'


def _prefix_candidate() -> Path:
    """Return ``sys.prefix/share/uvms_sim_ros/msg_configs``."""
    return Path(sys.prefix) / 'share' / PACKAGE_NAME / CONFIG_DIR_NAME


def config_dir() -> Path:
    """Return the ``msg_configs`` folder of the running uvms_sim_ros (see module docstring).

    Raises:
        ConfigError: if none of the places exists; the message lists every place tried.

    """
    tried: list[str] = []

    source = _source_tree_candidate()
    if source.is_dir():
        return source
    tried.append(f'source tree: {source}')

    ament, description = _ament_candidate()
    if ament is not None and ament.is_dir():
        return ament
    tried.append(description + ('' if ament is None else ' (missing)'))

    prefix = _prefix_candidate()
    if prefix.is_dir():
        return prefix
    tried.append(f'sys.prefix: {prefix}')

    raise ConfigError(
        f'cannot find the {CONFIG_DIR_NAME}/ folder of {PACKAGE_NAME}; tried: '
        + '; '.join(tried)
        + '. Run from the source tree, install the package (pip or colcon), or set '
          'AMENT_PREFIX_PATH (source install/setup.bash).')


def config_file(*parts: str, must_exist: bool = True) -> Path:
    """Return ``config_dir().joinpath(*parts)``.

    Example: ``config_file('presets', 'paper.yaml')``.

    Raises:
        ConfigError: if ``parts`` is empty or absolute or leaves the folder, or if
            ``must_exist`` and the file does not exist (the message names the path).

    """
    if not parts:
        raise ConfigError('config_file() needs at least one path component')
    base = config_dir()
    path = base.joinpath(*parts)
    try:
        path.resolve().relative_to(base.resolve())
    except ValueError:
        raise ConfigError(
            f'config path {"/".join(parts)!r} is outside {base}') from None
    if must_exist and not path.exists():
        raise ConfigError(f'config file not found: {path}')
    return path
