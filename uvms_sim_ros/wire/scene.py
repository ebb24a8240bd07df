# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The 3D scene on the wire: /tf, /tf_static, robot_description and the markers (no ROS import).

Frames (docs/MODEL.md §1; the URDF of :mod:`uvms_sim_ros.model.urdf`):

* ``/tf`` (tf2_msgs/TFMessage), every output tick: ``world -> base_link`` (the ``odom``
  pose), ``base_link -> link1`` (translation O1, rotation R_y(alpha1)) and
  ``link1 -> link2`` (translation (l1, 0, 0), rotation R_y(alpha2));
* ``/tf_static``, once: ``link2 -> end_effector`` (translation (l2, 0, 0), identity);

so world -> end_effector composes to the ``end_effector/pose`` the node publishes (to
rounding). :class:`TfEncoder` packs both from fixed-layout templates
(:class:`~uvms_sim_ros.wire.cdr.CdrTemplate`, ~2 us a tick).

Markers (visualization_msgs/MarkerArray, all in the world frame so that they show without
TF): the sea current as an arrow above the vehicle (1 m per m/s), the commanded thrust force
as an arrow from the vehicle origin (:data:`FORCE_SCALE` m per N) and the end-effector trail
(a line strip). :func:`marker_array_cdr` serializes them with :class:`CdrWriter`, a plain
XCDR1 writer for messages of variable length (not hot: the node sends markers at
``node.marker_rate``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
import struct

from uvms_sim_ros.model.layout import O_ALPHA, O_POS, O_QUAT
from uvms_sim_ros.model.urdf import UrdfFrames
from uvms_sim_ros.wire.cdr import CdrTemplate

__all__ = ['ARROW', 'CURRENT_SCALE', 'CdrWriter', 'FORCE_SCALE', 'LINE_STRIP', 'Marker',
           'TfEncoder', 'marker_array_cdr', 'rotate', 'string_cdr']

#: visualization_msgs/Marker types used here
ARROW = 0
LINE_STRIP = 4
#: arrow lengths: m per N of commanded force, m per m/s of current
FORCE_SCALE = 0.02
CURRENT_SCALE = 1.0


def string_cdr(text: str) -> bytes:
    """Return the serialized ``std_msgs/msg/String`` holding ``text``."""
    t = CdrTemplate()
    t.string(text)
    return t.pack()


def rotate(q_xyzw: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    """Rotate the vector ``v`` by the unit quaternion ``q`` (x, y, z, w): R(q) v."""
    x, y, z, w = q_xyzw
    vx, vy, vz = v
    # t = 2 q_v x v; v' = v + w t + q_v x t
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (vx + w * tx + (y * tz - z * ty),
            vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx))


class TfEncoder:
    """CDR bytes of the node's /tf and /tf_static messages (module docstring).

    Args:
        world_frame: the world frame id (not prefixed).
        frames: the URDF's link frame ids (prefix included).
        joint1_origin: O1 = (s_u, s_v, s_w) in base_link (m).
        link_lengths: (l1, l2) (m).

    """

    def __init__(self, world_frame: str, frames: UrdfFrames,
                 joint1_origin: Sequence[float], link_lengths: Sequence[float]) -> None:
        """Lay out the two TFMessage templates."""
        self.frames = frames
        self._o1 = tuple(float(v) for v in joint1_origin)
        self._l1, self._l2 = (float(v) for v in link_lengths)
        self._tf = CdrTemplate()
        self._tf.uint32(3)
        for parent, child in ((world_frame, frames.base), (frames.base, frames.link1),
                              (frames.link1, frames.link2)):
            self._tf.time()
            self._tf.string(parent)
            self._tf.string(child)
            self._tf.doubles(7)   # translation, rotation (x, y, z, w)
        self._static = CdrTemplate()
        self._static.uint32(1)
        self._static.time()
        self._static.string(frames.link2)
        self._static.string(frames.end_effector)
        self._static.doubles(7)

    def dynamic(self, row: Sequence[float], t_ns: int) -> bytes:
        """Return /tf at ``t_ns`` for one output row (OUTPUT_COLUMNS order, best a list)."""
        sec, nsec = divmod(int(t_ns), 1_000_000_000)
        h1 = 0.5 * row[O_ALPHA]
        h2 = 0.5 * row[O_ALPHA + 1]
        return self._tf.pack(sec, nsec, *row[O_POS:O_POS + 3], *row[O_QUAT:O_QUAT + 4],
                             sec, nsec, *self._o1, 0.0, math.sin(h1), 0.0, math.cos(h1),
                             sec, nsec, self._l1, 0.0, 0.0, 0.0, math.sin(h2), 0.0,
                             math.cos(h2))

    def static(self, t_ns: int) -> bytes:
        """Return the static transform link2 -> end_effector stamped ``t_ns``."""
        sec, nsec = divmod(int(t_ns), 1_000_000_000)
        return self._static.pack(sec, nsec, self._l2, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)


class CdrWriter:
    """Write an XCDR1 little-endian message field by field (alignment as ROS 2 does)."""

    def __init__(self) -> None:
        """Start with the encapsulation header."""
        self.buf = bytearray(b'\x00\x01\x00\x00')

    def _put(self, fmt: str, size: int, *values: float) -> None:
        pad = -(len(self.buf) - 4) % size
        self.buf.extend(b'\x00' * pad)
        self.buf.extend(struct.pack('<' + fmt, *values))

    def int32(self, v: int) -> None:
        """Add one signed 32-bit integer."""
        self._put('i', 4, v)

    def uint32(self, v: int) -> None:
        """Add one unsigned 32-bit integer (also sequence lengths)."""
        self._put('I', 4, v)

    def boolean(self, v: bool) -> None:
        """Add one bool (one byte)."""
        self.buf.append(1 if v else 0)

    def float32s(self, *v: float) -> None:
        """Add single-precision values."""
        self._put(f'{len(v)}f', 4, *v)

    def float64s(self, *v: float) -> None:
        """Add double-precision values."""
        if v:
            self._put(f'{len(v)}d', 8, *v)

    def string(self, text: str) -> None:
        """Add one text field (length with the NUL, bytes, NUL)."""
        data = text.encode('utf-8') + b'\x00'
        self.uint32(len(data))
        self.buf.extend(data)

    def header(self, sec: int, nsec: int, frame_id: str) -> None:
        """Add one std_msgs/Header."""
        self.int32(sec)
        self.uint32(nsec)
        self.string(frame_id)

    def data(self) -> bytes:
        """Return the serialized message."""
        return bytes(self.buf)


@dataclass(frozen=True)
class Marker:
    """One visualization_msgs/Marker as the node fills it (pose identity, ADD, no lifetime).

    ``marker_id``, ``kind``: the Marker's ``id`` and ``type``; ``points``: flat (x0, y0, z0,
    x1, ...) in ``frame_id`` (m); ``scale`` as the marker type reads it (arrow from points:
    shaft diameter, head diameter, head length); ``color`` r, g, b, a in [0, 1].
    """

    ns: str
    marker_id: int
    kind: int
    points: tuple[float, ...]
    scale: tuple[float, float, float]
    color: tuple[float, float, float, float]


def marker_array_cdr(markers: Sequence[Marker], frame_id: str, t_ns: int) -> bytes:
    """Return the serialized ``visualization_msgs/msg/MarkerArray`` of ``markers``."""
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    w = CdrWriter()
    w.uint32(len(markers))
    for m in markers:
        w.header(sec, nsec, frame_id)
        w.string(m.ns)
        w.int32(m.marker_id)
        w.int32(m.kind)
        w.int32(0)                                   # action ADD
        w.float64s(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)  # pose: identity
        w.float64s(*m.scale)
        w.float32s(*m.color)
        w.int32(0)                                   # lifetime: forever
        w.uint32(0)
        w.boolean(False)                                # frame_locked
        w.uint32(len(m.points) // 3)
        w.float64s(*m.points)
        w.uint32(0)                                  # colors
        w.string('')                                 # texture_resource
        w.header(0, 0, '')                           # texture: CompressedImage
        w.string('')
        w.uint32(0)
        w.uint32(0)                                  # uv_coordinates
        w.string('')                                 # text
        w.string('')                                 # mesh_resource
        w.string('')                                 # mesh_file.filename
        w.uint32(0)                                  # mesh_file.data
        w.boolean(False)                                # mesh_use_embedded_materials
    return w.data()
