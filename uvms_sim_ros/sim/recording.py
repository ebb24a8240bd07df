# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The node's recording: one bag, written from the loop and the command callbacks.

:class:`NodeRecording` owns the :class:`~uvms_sim_ros.bag.writer.BagRecorder` of a run: it
writes ``run_info`` at the start, then CDR bytes of every output and command message and an
``applied_input`` record whenever the input changes (docs/BAGS.md). A writer failure (disk
full, ...) stops the recording, keeps the reason for ``~/status`` and never stops the
simulation; :meth:`close` finalizes the bag (idempotent, also on Ctrl-C).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
import threading
from typing import Any

import numpy as np
from uvms_sim_ros.bag.writer import BagRecorder
from uvms_sim_ros.errors import BagError, ConfigError
from uvms_sim_ros.wire.runinfo import RunInfo

__all__ = ['NodeRecording']

Log = Callable[[str, str], None]


class NodeRecording:
    """Record a node run into the bag directory ``path`` (which must not exist).

    Args:
        path, storage: the bag (``node.record_path``, ``node.record_storage``).
        namespace: the node namespace (relative topics are resolved under it).
        info: the run description written first.
        log: ``log(level, text)`` for failures and the final summary.

    Raises:
        ConfigError: the bag cannot be created (names ``node.record_path``).

    """

    def __init__(self, path: str, storage: str, namespace: str, info: RunInfo,
                 log: Log) -> None:
        """Create the bag and write run_info."""
        self._log = log
        self._lock = threading.Lock()
        self.error = ''
        #: message types of topics beyond the uvms topic table (the loop's extra streams)
        self._types: dict[str, str] = {}
        try:
            self._rec: BagRecorder | None = BagRecorder(path, storage, namespace=namespace)
        except (BagError, ValueError) as exc:
            raise ConfigError(f"parameter 'node.record_path' = {path!r}: {exc}") from exc
        self.path = Path(path)
        self._write(lambda rec: rec.write_run_info(info))

    @staticmethod
    def run_info(params: Mapping[str, Any], x0: Sequence[float], dt: float, n_steps: int,
                 namespace: str, node_config: Mapping[str, Any], node_name: str,
                 current_tables: Mapping[str, Any] | None = None) -> RunInfo:
        """Return the node's run_info: parameters, x(0), dt, steps per period, settings.

        ``node.record_path`` is stored relative to nothing: only the bag's own name, so a bag
        holds no absolute path of the machine that wrote it.
        """
        node = dict(node_config)
        if node.get('record_path'):
            node['record_path'] = Path(str(node['record_path'])).name
        return RunInfo(params=params, initial_state=tuple(float(v) for v in x0), dt=dt,
                       steps_per_control=n_steps, t0=0.0, namespace=namespace, source='node',
                       extra={'node': node, 'node_name': node_name},
                       current_tables=current_tables or {})

    @property
    def active(self) -> bool:
        """Tell whether messages are still being recorded."""
        return self._rec is not None

    def counts(self) -> dict[str, str]:
        """``~/status`` entries: messages written and dropped (while recording)."""
        rec = self._rec
        if rec is None:
            return {}
        return {'record_messages': str(rec.messages_written), 'record_dropped': str(rec.dropped)}

    def set_custom_data(self, key: str, value: str) -> None:
        """Store ``key: value`` in the bag's metadata ``custom_data`` (written at close)."""
        self._write(lambda rec: rec.set_custom_data(key, value))

    def register_types(self, topics: Iterable[tuple[str, str]]) -> None:
        """Learn the ``(topic, msgtype)`` of topics that are not in the uvms topic table."""
        self._types.update(topics)

    def write(self, topic: str, cdr: bytes, t_ns: int, msgtype: str | None = None) -> None:
        """Record one serialized message at simulation time ``t_ns``."""
        kind = msgtype or self._types.get(topic)
        self._write(lambda rec: rec.write(topic, cdr, t_ns, kind))

    def write_many(self, items: Sequence[tuple[str, bytes]], t_ns: int) -> None:
        """Record several serialized messages ``(topic, cdr)`` at one time stamp."""
        types = self._types

        def go(rec: BagRecorder) -> None:
            for topic, cdr in items:
                rec.write(topic, cdr, t_ns, types.get(topic))
        self._write(go)

    def applied_input(self, t_ns: int, step: int, dt: float, u: np.ndarray,
                      source: str) -> None:
        """Record that ``u`` holds from physics step ``step`` on (cause ``source``)."""
        self._write(lambda rec: rec.write_applied_input(t_ns, step, dt, u, source))

    def _write(self, action: Callable[[BagRecorder], Any]) -> None:
        rec = self._rec
        if rec is None:
            return
        with self._lock:
            try:
                action(rec)
            except BagError as exc:
                self._failed(exc)

    def _failed(self, exc: BagError) -> None:
        """Stop recording after a writer failure; what was flushed before stays readable."""
        rec, self._rec = self._rec, None
        if rec is None:
            return
        self.error = str(exc)
        self._log('error', f'recording stopped: {exc}; the simulation continues without it')
        try:
            rec.close()
        except BagError as close_exc:
            self._log('error', f'bag not finalized cleanly: {close_exc}')

    def close(self) -> None:
        """Finalize the bag (idempotent)."""
        rec, self._rec = self._rec, None
        if rec is None:
            return
        with self._lock:
            try:
                rec.close()
                self._log('info', f'bag finalized: {rec.path} ({rec.messages_written} '
                                  'messages)')
            except BagError as exc:
                self._log('error', f'bag not finalized cleanly: {exc}')
