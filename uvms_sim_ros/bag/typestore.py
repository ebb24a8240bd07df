# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The rosbags typestore of uvms_sim_ros bags: Jazzy's types plus ``AppliedInput``."""

from __future__ import annotations

import functools

from rosbags.typesys import get_types_from_msg, get_typestore, Stores
from rosbags.typesys.store import Typestore
from uvms_sim_ros.wire.topics import APPLIED_INPUT_MSGDEF, APPLIED_INPUT_TYPE

__all__ = ['typestore']


@functools.lru_cache(maxsize=1)
def typestore() -> Typestore:
    """Rosbags typestore with the Jazzy types plus ``uvms_sim_ros/msg/AppliedInput``.

    The typestore is cached: treat it as read-only.
    """
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg(APPLIED_INPUT_MSGDEF, APPLIED_INPUT_TYPE))
    return store
