# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Fixed-layout CDR templates: serialize a message whose strings never change in 1-2 us.

The node publishes four messages per control period whose only variable parts are numbers
(stamps, poses, joint values); their frame ids and joint names are fixed at start-up. A
:class:`CdrTemplate` lays such a message out once, the way ROS 2 serializes it (XCDR1, little
endian: the 4-byte encapsulation header ``00 01 00 00``, then every primitive aligned to its
size relative to the end of that header; a string as a uint32 length including the NUL, the
bytes and the NUL; a sequence as a uint32 count and the elements), and then only packs the
numbers into a copy of the constant bytes. ``rclpy.serialization.serialize_message`` of the
same message gives identical bytes (``test/test_wire.py`` checks every output message);
it takes ~5-15 us per message here, most of it converting the Python message object.

No rclpy import: this module is plain ``struct``.
"""

from __future__ import annotations

import struct
from typing import Any

__all__ = ['CdrTemplate', 'clock_cdr']

_HEADER = b'\x00\x01\x00\x00'
#: rosgraph_msgs/msg/Clock: the header, int32 sec, uint32 nanosec (no strings, no padding)
_CLOCK = struct.Struct('<4siI')


def clock_cdr(t_ns: int) -> bytes:
    """Return the serialized ``rosgraph_msgs/msg/Clock`` holding ``t_ns`` (int ns).

    For the node's /clock publisher and the bag writer's ``write_clock``.
    """
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return _CLOCK.pack(_HEADER, sec, nsec)


class CdrTemplate:
    """Build the byte layout of one message field by field, then :meth:`pack` its numbers.

    Fields are added in declaration order of the message definition. ``time`` and ``doubles``
    are variable: :meth:`pack` takes their values in the order they were added;
    ``uint32``, ``string`` and ``zeros`` are constants. Example, ``geometry_msgs/PoseStamped``
    in frame 'world': ``t = CdrTemplate(); t.time(); t.string('world'); t.doubles(7)``, then
    ``t.pack(sec, nanosec, x, y, z, qx, qy, qz, qw)``.
    """

    def __init__(self) -> None:
        """Start an empty message (just the encapsulation header)."""
        self._buf = bytearray(_HEADER)
        #: runs of variable fields: [offset in the message, struct format]; zero bytes
        #: (alignment, constant zeros) between two variable fields stay inside one run
        self._runs: list[list[Any]] = []
        self._open = False
        self._packers: list[tuple[int, struct.Struct, int]] | None = None

    def _align(self, size: int) -> None:
        pad = -(len(self._buf) - len(_HEADER)) % size
        if pad:
            self._buf.extend(b'\x00' * pad)
            if self._open:
                self._runs[-1][1] += f'{pad}x'

    def _var(self, code: str, size: int, count: int = 1) -> None:
        self._align(size)
        if not self._open:
            self._runs.append([len(self._buf), '<'])
            self._open = True
        self._runs[-1][1] += f'{count}{code}'
        self._buf.extend(b'\x00' * (size * count))
        self._packers = None

    def time(self) -> None:
        """Add a ``builtin_interfaces/Time`` (int32 sec, uint32 nanosec), variable."""
        self._var('i', 4)
        self._var('I', 4)

    def doubles(self, count: int) -> None:
        """Add ``count`` variable float64 values (a fixed array or consecutive fields)."""
        self._var('d', 8, count)

    def zeros(self, count: int) -> None:
        """Add ``count`` constant float64 zero values, e.g. a covariance that is always 0."""
        self._align(8)
        self._buf.extend(b'\x00' * (8 * count))
        if self._open:
            self._runs[-1][1] += f'{8 * count}x'

    def uint32(self, value: int) -> None:
        """Add a constant unsigned 32-bit integer, e.g. a sequence length."""
        self._align(4)
        self._open = False
        self._buf.extend(struct.pack('<I', value))

    def string(self, text: str) -> None:
        """Add a constant UTF-8 text field."""
        data = text.encode('utf-8') + b'\x00'
        self.uint32(len(data))
        self._buf.extend(data)

    @property
    def size(self) -> int:
        """Return the serialized size in bytes, header included."""
        return len(self._buf)

    def pack(self, *values: float) -> bytes:
        """Return the serialized message with the variable fields set to ``values``.

        Raises struct.error for a wrong number of values or a value out of its type's range.
        """
        packers = self._packers
        if packers is None:
            packers = []
            for off, fmt in self._runs:
                st = struct.Struct(fmt)
                packers.append((off, st, len(st.unpack(bytes(st.size)))))
            self._packers = packers
        buf = bytearray(self._buf)
        k = 0
        for off, st, n in packers:
            st.pack_into(buf, off, *values[k:k + n])
            k += n
        if k != len(values):
            raise struct.error(f'CDR template takes {k} values, got {len(values)}')
        return bytes(buf)
