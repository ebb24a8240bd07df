# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The sensors as an extra output stream of the node's loop (no ROS).

:class:`SensorStream` is an :class:`~uvms_sim_ros.sim.loop.OutputStream` that also samples:
the loop asks it for the physics steps of the coming tick at which a sensor samples
(:meth:`sample_steps`), advances the model in segments ending at those steps and hands it the
state at each (:meth:`sample`). The samples are serialized at once
(:class:`~uvms_sim_ros.wire.sensors.SensorEncoder`) and released by :meth:`messages` at the
first tick at or after their step plus the sensor's latency, stamped with the sample time.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from typing import Any

import numpy as np
from uvms_sim_ros.model import UVMSModel
from uvms_sim_ros.model.sensor_params import SensorParams
from uvms_sim_ros.model.sensors import SensorSuite
from uvms_sim_ros.wire.sensors import SENSOR_TOPICS, SensorEncoder

__all__ = ['SensorStream']


class SensorStream:
    """Every enabled sensor of the node: sampling, latency queue, CDR bytes.

    Args:
        model: the loop's model.
        sensors: the validated sensor parameters.
        x0: the initial state (step 0).
        frame_prefix: ``node.frame_prefix`` for the sensor frame ids.

    """

    def __init__(self, model: UVMSModel, sensors: SensorParams, x0: np.ndarray,
                 frame_prefix: str = '') -> None:
        """Build the suite and the encoder; ``topics`` lists the enabled sensors' topics."""
        self.suite = SensorSuite(model, sensors, x0)
        self.encoder = SensorEncoder(frame_prefix)
        self.dt = float(model.params.dt)
        self.topics = tuple(SENSOR_TOPICS[s] for s in self.suite.enabled)
        self._queue: deque[tuple[int, str, bytes]] = deque()
        self.samples = 0

    def sample_steps(self, k0: int, n: int) -> list[int]:
        """Return the steps in (k0, k0 + n] at which a sensor samples."""
        return self.suite.sample_steps(k0, k0 + n)

    def sample(self, k: int, x: np.ndarray, u: np.ndarray) -> None:
        """Measure at step k (state x, input u held during the step ending at k); queue it."""
        latency = self.suite.latency
        for s in self.suite.sample(k, x, u):
            topic, data = self.encoder.encode(s, self.dt)
            self._queue.append((k + latency[s.sensor], topic, data))
            self.samples += 1

    def messages(self, loop: Any, row: list[float], t_ns: int) -> Iterable[tuple[str, bytes]]:
        """Return the queued messages due at the loop's current step (in sample order)."""
        q = self._queue
        if not q:
            return ()
        step = loop.step
        if len(self.suite.enabled) > 1 and any(v for v in self.suite.latency.values()):
            due = [m for m in q if m[0] <= step]
            if due:
                rest = [m for m in q if m[0] > step]
                q.clear()
                q.extend(rest)
            return [(topic, data) for _, topic, data in due]
        out = []
        while q and q[0][0] <= step:
            _, topic, data = q.popleft()
            out.append((topic, data))
        return out
