# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Rosbag2 recording, reading, comparison, re-simulation and replay of uvms_sim_ros runs.

Record with :class:`BagRecorder` (offline runs: :class:`RunRecorder`), read with
:func:`open_bag`; the command-line tools are
``uvms_bag_compare`` (:mod:`.compare`), ``uvms_bag_resim`` (:mod:`.resim`) and
``uvms_bag_replay`` (:mod:`.replay`). The bag layout is documented in README.md, section Bags.
"""

from uvms_sim_ros.bag.reader import BagData, open_bag, Series
from uvms_sim_ros.bag.runinfo import RunInfo
from uvms_sim_ros.bag.runrecorder import RunRecorder
from uvms_sim_ros.bag.writer import BagRecorder, close_on_signals, STORAGES, to_ns

__all__ = ['BagData', 'BagRecorder', 'RunInfo', 'RunRecorder', 'STORAGES', 'Series',
           'close_on_signals', 'open_bag', 'to_ns']
