# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Reading bags that were never finalized (process killed: no ``metadata.yaml``).

* MCAP: the file has its header and the complete records up to the last flush, but no
  summary and no footer. :func:`repair_mcap` copies the complete records and appends a
  ``DataEnd`` record and a footer without summary (MCAP spec, "Footer": summary_start = 0),
  which rosbags (and any MCAP reader) then reads by scanning.
* sqlite3: the ``.db3`` holds every committed transaction (the recorder commits at each
  flush); a hot ``-journal`` of the killed transaction is rolled back by opening a copy with
  sqlite3.

Each repair returns a :class:`Recovery` saying what was kept and what was lost;
``uvms_bag_repair`` (:mod:`uvms_sim_ros.bag.repair`) turns such a bag into a complete one.
"""

from __future__ import annotations

from pathlib import Path
import shutil
import sqlite3
import struct
from typing import NamedTuple

from uvms_sim_ros.errors import BagError

__all__ = ['MCAP_MAGIC', 'Recovery', 'repair_mcap', 'repair_sqlite3', 'storage_file']

MCAP_MAGIC = b'\x89MCAP0\r\n'
_OP_HEADER, _OP_FOOTER, _OP_CHUNK, _OP_DATA_END = 0x01, 0x02, 0x06, 0x0F
_RECORD = struct.Struct('<BQ')
_CHUNK_TIMES = struct.Struct('<QQ')


class Recovery(NamedTuple):
    """What the repair of an unfinalized storage file kept and dropped.

    Attributes:
        storage: ``'mcap'`` or ``'sqlite3'``.
        total_bytes: size of the storage file as found.
        kept_bytes: bytes of complete records kept (sqlite3: the whole file).
        lost_start_ns, lost_end_ns: simulation-time span (ns) of the messages of an incomplete
            MCAP chunk at the end of the file, when its header survived; else None. Messages
            still in the recorder's memory at the kill are not in the file at all.

    """

    storage: str
    total_bytes: int
    kept_bytes: int
    lost_start_ns: int | None = None
    lost_end_ns: int | None = None

    @property
    def dropped_bytes(self) -> int:
        """Return the bytes of incomplete records dropped at the end of the file."""
        return self.total_bytes - self.kept_bytes

    def describe(self) -> str:
        """Say in one sentence what was dropped."""
        text = f'{self.dropped_bytes} bytes of incomplete records at the end dropped'
        if self.lost_start_ns is not None and self.lost_end_ns is not None:
            text += (f' (an incomplete chunk of messages from t = {self.lost_start_ns * 1e-9:.6f}'
                     f' to {self.lost_end_ns * 1e-9:.6f} s)')
        return text


def storage_file(bag: Path) -> Path:
    """Return the single ``.mcap`` or ``.db3`` storage file of a bag directory."""
    files = sorted(p for p in bag.iterdir() if p.suffix in ('.mcap', '.db3'))
    if not files:
        raise BagError(f'{bag}: not a bag: no .mcap or .db3 storage file in it',
                       path=bag)
    if len(files) > 1:
        raise BagError(f'{bag}: has no metadata.yaml and several storage files '
                       f'{[p.name for p in files]}: cannot tell which to read', path=bag)
    return files[0]


def repair_mcap(src: Path, dst: Path) -> Recovery:
    """Write to ``dst`` the complete records of the unfinalized MCAP file ``src`` plus an end.

    Returns:
        What was kept (the complete records) and dropped.

    Raises:
        BagError: ``src`` is not an MCAP file (bad magic or header).

    """
    data = src.read_bytes()
    if len(data) < len(MCAP_MAGIC) + _RECORD.size or not data.startswith(MCAP_MAGIC):
        raise BagError(f'{src}: not an MCAP file (no MCAP magic at its start)', path=src)
    pos = len(MCAP_MAGIC)
    if data[pos] != _OP_HEADER:
        raise BagError(f'{src}: corrupt MCAP file: the first record is not a header', path=src)
    end = len(data)
    lost: tuple[int, int] | tuple[None, None] = (None, None)
    while pos + _RECORD.size <= end:
        opcode, length = _RECORD.unpack_from(data, pos)
        if opcode in (_OP_FOOTER, _OP_DATA_END):
            break
        stop = pos + _RECORD.size + length
        if stop > end:
            if opcode == _OP_CHUNK and pos + _RECORD.size + _CHUNK_TIMES.size <= end:
                lost = _CHUNK_TIMES.unpack_from(data, pos + _RECORD.size)
            break
        pos = stop
    footer = (_RECORD.pack(_OP_DATA_END, 4) + b'\x00' * 4
              + _RECORD.pack(_OP_FOOTER, 20) + struct.pack('<QQI', 0, 0, 0) + MCAP_MAGIC)
    with dst.open('wb') as out:
        out.write(memoryview(data)[:pos])
        out.write(footer)
    return Recovery('mcap', end, pos, *lost)


def repair_sqlite3(src: Path, dst: Path) -> Recovery:
    """Copy ``src`` (and its hot journal, if any) to ``dst`` and roll back the open transaction.

    Returns:
        What was kept: the committed transactions (the rolled-back one is not measurable).

    Raises:
        BagError: ``src`` is not a readable sqlite3 database.

    """
    shutil.copyfile(src, dst)
    for suffix in ('-journal', '-wal'):
        side = src.with_name(src.name + suffix)
        if side.exists():
            shutil.copyfile(side, dst.with_name(dst.name + suffix))
    try:
        conn = sqlite3.connect(dst)
        try:
            conn.execute('SELECT count(*) FROM messages').fetchone()
        finally:
            conn.close()
    except sqlite3.Error as exc:
        raise BagError(f'{src}: corrupt sqlite3 bag: {exc}', path=src) from exc
    size = src.stat().st_size
    return Recovery('sqlite3', size, size)
