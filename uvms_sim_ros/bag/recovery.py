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
"""

from __future__ import annotations

from pathlib import Path
import shutil
import sqlite3
import struct

from uvms_sim_ros.errors import BagError

__all__ = ['MCAP_MAGIC', 'repair_mcap', 'repair_sqlite3', 'storage_file']

MCAP_MAGIC = b'\x89MCAP0\r\n'
_OP_HEADER, _OP_FOOTER, _OP_DATA_END = 0x01, 0x02, 0x0F
_RECORD = struct.Struct('<BQ')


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


def repair_mcap(src: Path, dst: Path) -> int:
    """Write to ``dst`` the complete records of the unfinalized MCAP file ``src`` plus an end.

    Returns:
        The number of bytes of ``src`` kept (its complete records).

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
    while pos + _RECORD.size <= end:
        opcode, length = _RECORD.unpack_from(data, pos)
        if opcode in (_OP_FOOTER, _OP_DATA_END):
            break
        stop = pos + _RECORD.size + length
        if stop > end:
            break
        pos = stop
    footer = (_RECORD.pack(_OP_DATA_END, 4) + b'\x00' * 4
              + _RECORD.pack(_OP_FOOTER, 20) + struct.pack('<QQI', 0, 0, 0) + MCAP_MAGIC)
    with dst.open('wb') as out:
        out.write(memoryview(data)[:pos])
        out.write(footer)
    return pos


def repair_sqlite3(src: Path, dst: Path) -> None:
    """Copy ``src`` (and its hot journal, if any) to ``dst`` and roll back the open transaction.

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
