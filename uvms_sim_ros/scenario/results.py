# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Sampled results of a scenario run: one table per variant, with derived joint quantities."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model import UVMSModel
from uvms_sim_ros.model.rotations import quat_xyzw_to_rot

#: columns computed from the sampled outputs and the parameters (not in OUTPUT_COLUMNS)
DERIVED = ('delta1', 'delta2', 'delta1_dot', 'delta2_dot', 'gamma1', 'gamma2',
           'x_eb', 'y_eb', 'z_eb')


@dataclass(frozen=True)
class VariantResult:
    """Samples of one variant: ``data[i, j]`` is column ``columns[j]`` at sample ``i``.

    ``params`` is the UVMSParams the variant ran with; ``wall_time`` the run time (s);
    ``steps`` the number of physics steps.
    """

    name: str
    label: str
    columns: tuple
    data: np.ndarray
    params: Any
    plot: bool = True
    wall_time: float = 0.0
    steps: int = 0

    @property
    def t(self) -> np.ndarray:
        """Sample times (s)."""
        return self['t']

    def __getitem__(self, column: str) -> np.ndarray:
        """Return one column (an OUTPUT_COLUMNS name or one of DERIVED) as a 1-D array."""
        if column in self.columns:
            return self.data[:, self.columns.index(column)]
        if column in DERIVED:
            return self._derived(column)
        raise ConfigError(f'result column {column!r} unknown; expected one of '
                          f'{list(self.columns) + list(DERIVED)}')

    def ee_body(self) -> np.ndarray:
        """End effector relative to O_v in body coordinates, R^T (p_e - p), shape (n, 3) (m)."""
        q = np.stack([self[c] for c in ('qx', 'qy', 'qz', 'qw')], axis=1)
        d = np.stack([self['x_e'] - self['x'], self['y_e'] - self['y'],
                      self['z_e'] - self['z']], axis=1)
        return np.einsum('nji,nj->ni', quat_xyzw_to_rot(q), d)

    def _derived(self, column: str) -> np.ndarray:
        """Joint deflection delta_n = beta_n/N - alpha_n, its rate, and the spring torque Gamma.

        Gamma_n is the model's own spring law (docs/MODEL.md §4.2-§4.3,
        :meth:`UVMSModel.restoring_torque`): hysteretic sigma K delta + (1 - sigma) K z_h with
        K = k_l (1 + kappa delta^2); torsional k_l delta; rigid 0.
        """
        if column in ('x_eb', 'y_eb', 'z_eb'):
            return self.ee_body()[:, 'xyz'.index(column[0])]
        n = column[-1]
        p = self.params
        if column.startswith('delta') and column.endswith('_dot'):
            n = column[5]
            return self[f'beta{n}_dot'] / p.N - self[f'alpha{n}_dot']
        delta = self[f'beta{n}'] / p.N - self[f'alpha{n}']
        if column.startswith('delta'):
            return delta
        return UVMSModel(p).restoring_torque(delta, self[f'z_h{n}'])

    def write_csv(self, path: Path) -> Path:
        """Write the samples as CSV with an OUTPUT_COLUMNS header; return the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savetxt(path, self.data, delimiter=',', header=','.join(self.columns),
                   comments='', fmt='%.15g')
        return path


@dataclass(frozen=True)
class ScenarioRun:
    """All variant results of one scenario run (``duration`` may be shortened)."""

    scenario: Any
    results: Mapping
    duration: float

    def __getitem__(self, name: str) -> VariantResult:
        """Return the result of variant ``name``."""
        try:
            return self.results[name]
        except KeyError:
            raise ConfigError(f'scenario {self.scenario.name!r}: no result for variant '
                              f'{name!r}; have {list(self.results)}') from None
