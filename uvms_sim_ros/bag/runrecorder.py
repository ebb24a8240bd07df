# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Recording an offline run (scenario runner, scripts) in the node's bag format.

:class:`RunRecorder` wraps :class:`~uvms_sim_ros.bag.writer.BagRecorder` with the model's
vocabulary: ``inputs(step, u, source)`` whenever the input changes and
``outputs(step, out, u)`` for every output sample. The messages are serialized by the node's
own encoder (:class:`uvms_sim_ros.wire.outputs.OutputEncoder`), so a node bag and an offline
bag differ only in their content, and ``uvms_bag_compare`` / ``uvms_bag_resim`` work on both.

Exact re-simulation contract (docs/BAGS.md): the input recorded at step k holds for steps
k, k+1, ... until the next record; the outputs at step k are ``model.outputs(t_k, x_k, u)``
with ``u`` the input held from step k on, or the one held during the step before k.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import os
from typing import Any

import numpy as np
from uvms_sim_ros.bag.writer import BagRecorder, to_ns
from uvms_sim_ros.model.currents import current_files
from uvms_sim_ros.model.layout import U_MOTOR
from uvms_sim_ros.wire.outputs import OutputEncoder
from uvms_sim_ros.wire.runinfo import RunInfo

__all__ = ['RunRecorder']


class RunRecorder:
    """Bag of an offline run: run_info, applied_input, outputs and ``/clock``.

    Args:
        path: bag directory to create.
        params: the ``UVMSParams`` of the run.
        initial_state: x(t0) (``STATE_NAMES`` order).
        dt: physics step (s).
        steps_per_control: physics steps per output sample (informational).
        t0: simulation time of step 0 (s).
        namespace: namespace the relative topic names are resolved under (default
            ``/uvms``; any namespace works with the tools, which read it from the bag).
        storage: ``'mcap'`` or ``'sqlite3'``.
        source: ``run_info.source`` (e.g. ``'scenario'``).
        extra: more facts for ``run_info.extra`` (scenario and variant names, ...).
        world_frame, base_frame_id: frame ids of the messages (as the node's defaults).

    """

    def __init__(self, path: str | os.PathLike[str], params: Any,
                 initial_state: Sequence[float], dt: float, *, steps_per_control: int = 1,
                 t0: float = 0.0, namespace: str | None = '/uvms', storage: str = 'mcap',
                 source: str = 'scenario', extra: Mapping[str, Any] | None = None,
                 world_frame: str = 'world', base_frame_id: str = 'base_link',
                 current_tables: Mapping[str, Any] | None = None) -> None:
        """Create the bag and write run_info.

        ``current_tables``: the model's ``current_tables`` (read from the parameters' current
        files when not given).
        """
        self.dt = float(dt)
        self.t0 = float(t0)
        info = RunInfo(params=params.to_dict(), initial_state=tuple(np.asarray(
            initial_state, dtype=float).tolist()), dt=self.dt,
            steps_per_control=steps_per_control, t0=self.t0, source=source,
            extra=dict(extra or {}, world_frame=world_frame, base_frame_id=base_frame_id),
            current_tables=(current_files(params) if current_tables is None
                            else current_tables))
        self.recorder = BagRecorder(path, storage, namespace=namespace, threaded=False)
        self.recorder.write_run_info(info)
        self._msgs = OutputEncoder(world_frame, base_frame_id, float(params.N))
        self._last_u: np.ndarray | None = None

    def t_ns(self, step: int) -> int:
        """Bag time of physics step ``step``: t0 + step dt, in ns."""
        return to_ns(self.t0 + step * self.dt)

    def inputs(self, step: int, u: Sequence[float], source: str = 'scenario',
               force: bool = False) -> bool:
        """Record that ``u`` holds from physics step ``step`` on (skipped if unchanged).

        Call it before the step that uses ``u``; returns True when a record was written.
        """
        values = np.array(u, dtype=float)
        if not force and self._last_u is not None and np.array_equal(values, self._last_u):
            return False
        self._last_u = values
        return self.recorder.write_applied_input(self.t_ns(step), step, self.dt, values,
                                                 source)

    def outputs(self, step: int, out: Any, u: Sequence[float]) -> None:
        """Record ``/clock``, ``joint_states``, ``odom``, ``end_effector/pose`` at ``step``.

        ``out`` is ``model.outputs(t0 + step dt, x, u)``.
        """
        t_ns = self.t_ns(step)
        clock, js, odom, ee = self._msgs.serialize(out.as_row().tolist(),
                                                   np.asarray(u, dtype=float)[U_MOTOR], t_ns)
        rec = self.recorder
        rec.write('/clock', clock, t_ns)
        rec.write('joint_states', js, t_ns)
        rec.write('odom', odom, t_ns)
        rec.write('end_effector/pose', ee, t_ns)

    def close(self) -> None:
        """Finalize the bag (idempotent)."""
        self.recorder.close()

    def __enter__(self) -> RunRecorder:
        """Return self."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the bag."""
        self.close()
