# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The ``run_info`` record: everything needed to rebuild the model and re-run a bag.

Stored as YAML in a ``std_msgs/msg/String`` on topic ``run_info`` (written once at the start
of the recording) and mirrored in the bag's ``metadata.yaml`` ``custom_data`` under
:data:`CUSTOM_DATA_KEY` when the bag is closed cleanly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
import math
from typing import Any

from uvms_sim_ros import __version__
import yaml

__all__ = ['CUSTOM_DATA_KEY', 'RunInfo', 'package_version']

CUSTOM_DATA_KEY = 'uvms_sim_ros.run_info'
FORMAT_VERSION = 1


def package_version() -> str:
    """Installed version of uvms_sim_ros, else ``uvms_sim_ros.__version__`` of the source tree."""
    try:
        from importlib.metadata import version
        return version('uvms_sim_ros')
    except Exception:  # noqa: BLE001 - not installed: the source tree is still usable
        pass
    try:
        return str(__version__)
    except ImportError:
        return '0+unknown'


def _plain(value: Any) -> Any:
    """Convert numpy scalars/arrays and tuples into plain YAML-safe Python values."""
    if hasattr(value, 'tolist'):
        return value.tolist()
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


@dataclass(frozen=True)
class RunInfo:
    """Run description written once at the start of a bag.

    Attributes:
        params: model parameters, ``UVMSParams.to_dict()`` (plain Python values).
        initial_state: state vector x(t0) in ``STATE_NAMES`` order (SI units).
        dt: physics step (s), > 0.
        steps_per_control: physics steps per control period (>= 1).
        t0: simulation time of step 0 (s); step k is at ``t0 + k * dt``.
        namespace: node namespace the relative topics were resolved under.
        source: who wrote the bag: ``'node'`` or ``'scenario'`` (or another tool name).
        version: uvms_sim_ros package version.
        extra: free-form additional facts (scenario name, node parameters, ...).
        current_tables: the tables a ``table`` or ``profile`` current read from its file
            ({'current_table' or 'current_profile': rows of 4 numbers},
            ``UVMSModel.current_tables``), so that the bag re-simulates without the file.

    """

    params: Mapping[str, Any]
    initial_state: tuple[float, ...]
    dt: float
    steps_per_control: int = 1
    t0: float = 0.0
    namespace: str = '/'
    source: str = 'node'
    version: str = field(default_factory=package_version)
    extra: Mapping[str, Any] = field(default_factory=dict)
    current_tables: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Validate and normalize the fields (ValueError names the field and the value)."""
        object.__setattr__(self, 'params', _plain(dict(self.params)))
        object.__setattr__(self, 'extra', _plain(dict(self.extra)))
        object.__setattr__(self, 'current_tables', _plain(dict(self.current_tables)))
        state = tuple(float(v) for v in _plain(self.initial_state))
        if not all(math.isfinite(v) for v in state):
            raise ValueError(f'RunInfo.initial_state must be finite, got {state}')
        object.__setattr__(self, 'initial_state', state)
        dt = float(self.dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'RunInfo.dt = {self.dt!r} s: expected a finite value > 0')
        object.__setattr__(self, 'dt', dt)
        if int(self.steps_per_control) != self.steps_per_control or self.steps_per_control < 1:
            raise ValueError(f'RunInfo.steps_per_control = {self.steps_per_control!r}: '
                             'expected an integer >= 1')
        object.__setattr__(self, 'steps_per_control', int(self.steps_per_control))
        t0 = float(self.t0)
        if not math.isfinite(t0):
            raise ValueError(f'RunInfo.t0 = {self.t0!r} s: expected a finite value')
        object.__setattr__(self, 't0', t0)

    def to_dict(self) -> dict[str, Any]:
        """Plain dictionary (the YAML document)."""
        return {
            'format': FORMAT_VERSION,
            'version': self.version,
            'source': self.source,
            'namespace': self.namespace,
            'dt': self.dt,
            'steps_per_control': self.steps_per_control,
            't0': self.t0,
            'initial_state': list(self.initial_state),
            'params': dict(self.params),
            'extra': dict(self.extra),
            **({'current_tables': dict(self.current_tables)} if self.current_tables else {}),
        }

    def to_yaml(self) -> str:
        """YAML text (floats keep full precision: ``repr`` round-trips)."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RunInfo:
        """Inverse of :meth:`to_dict`; raises ValueError naming a missing or bad key."""
        if not isinstance(data, Mapping):
            raise ValueError(f'run_info must be a YAML mapping, got {type(data).__name__}')
        missing = [k for k in ('params', 'initial_state', 'dt') if k not in data]
        if missing:
            raise ValueError(f'run_info lacks the key(s) {missing}')
        try:
            return cls(params=data['params'], initial_state=data['initial_state'],
                       dt=data['dt'], steps_per_control=data.get('steps_per_control', 1),
                       t0=data.get('t0', 0.0), namespace=data.get('namespace', '/'),
                       source=data.get('source', 'node'),
                       version=str(data.get('version', '0+unknown')),
                       extra=data.get('extra') or {},
                       current_tables=data.get('current_tables') or {})
        except TypeError as exc:
            raise ValueError(f'run_info has a value of the wrong type: {exc}') from exc

    @classmethod
    def from_yaml(cls, text: str) -> RunInfo:
        """Parse the YAML written by :meth:`to_yaml`."""
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            mark = getattr(exc, 'problem_mark', None)
            where = f' at line {mark.line + 1}' if mark is not None else ''
            problem = getattr(exc, 'problem', None) or 'broken YAML'
            raise ValueError(f'run_info is not valid YAML{where}: {problem}') from exc
        return cls.from_dict(data)
