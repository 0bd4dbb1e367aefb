"""The .npz files of cable/ (docs/results-format.md), written in one pass.

An .npz is a zip archive of .npy members. ``zipfile`` writes each member through a Python
file object: a header, the data (copied once more by ``numpy.lib.format.write_array``), a
seek back to rewrite the header with the CRC and sizes, and per member some 0.1 ms of Python,
about 1.4 ms a part of nine arrays. Here the sizes and CRCs are known before anything is
written, so the archive is laid out once: for each member the local header (``zipfile``'s own
``ZipInfo.FileHeader``), the .npy header (numpy's) and the array's own memory (no copy), then
the central directory and the end record, as ``zipfile`` packs them. The bytes are those of
``zipfile.ZipFile`` with ``ZIP_STORED``, ``force_zip64=True`` and a fixed timestamp
(tests/unit/test_npz.py compares them); an archive past zip's 32-bit limits is left to
``zipfile``.
"""

from __future__ import annotations

import io
import os
import struct
import zipfile
import zlib
from pathlib import Path

import numpy as np

#: the members' timestamp: the same arrays give the same bytes (a resumed run's files)
DATE_TIME = (1980, 1, 1, 0, 0, 0)
#: permissions zipfile gives a member written through ``ZipFile.open(..., "w")``
EXTERNAL_ATTR = 0o600 << 16


def npy_header(array: np.ndarray) -> bytes:
    """The .npy header ``numpy.lib.format.write_array`` writes before ``array``'s bytes: the
    format 1.0 it chooses for any header under 64 KiB (a few hundred dimensions)."""
    out = io.BytesIO()
    np.lib.format.write_array_header_1_0(out, np.lib.format.header_data_from_array_1_0(array))
    return out.getvalue()


def write_npz(path: Path, arrays: dict[str, np.ndarray], scratch: np.ndarray | None = None) -> None:
    """An .npz (``numpy.load`` reads it) with a fixed timestamp, written atomically (a
    temporary file, then ``os.replace``): the same arrays give the same bytes. ``scratch``:
    a float64 buffer the non-contiguous float arrays (views of the writer's tables) are
    copied into, while it has room, instead of into new arrays (whose first touch of each
    fresh page costs more than the copy)."""
    pieces: list[bytes | memoryview] = []
    members: list[zipfile.ZipInfo] = []
    offset = 0
    used = 0
    for name, value in arrays.items():
        array = np.asarray(value)
        if not array.flags.c_contiguous:  # a view of the chunk's tables: the same bytes
            room = 0 if scratch is None or array.dtype != scratch.dtype else scratch.size - used
            if array.size <= room:
                assert scratch is not None
                contiguous = scratch[used : used + array.size].reshape(array.shape)
                np.copyto(contiguous, array)
                used += array.size
                array = contiguous
            else:
                array = np.ascontiguousarray(array)
        header = npy_header(array)
        data = memoryview(array.reshape(-1)).cast("B") if array.size else memoryview(b"")
        member = zipfile.ZipInfo(f"{name}.npy", date_time=DATE_TIME)
        member.external_attr = EXTERNAL_ATTR
        member.file_size = member.compress_size = len(header) + len(data)
        member.CRC = zlib.crc32(data, zlib.crc32(header))
        member.header_offset = offset
        local = member.FileHeader(zip64=True)
        pieces += [local, header, data]
        offset += len(local) + member.file_size
        members.append(member)
    if offset > zipfile.ZIP64_LIMIT or len(members) > zipfile.ZIP_FILECOUNT_LIMIT:
        _write_npz_by_zipfile(path, arrays)  # zip64 records: zipfile's own
        return
    directory = b"".join(_central_entry(member) for member in members)
    end = struct.pack(
        zipfile.structEndArchive,
        zipfile.stringEndArchive,
        0,
        0,
        len(members),
        len(members),
        len(directory),
        offset,
        0,
    )
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as out:
        for piece in (*pieces, directory, end):
            out.write(piece)
    os.replace(tmp, path)


def _central_entry(member: zipfile.ZipInfo) -> bytes:
    """A member's central directory record, as ``ZipFile`` writes it when it closes (sizes
    and offset within 32 bits, no extra field: the zip64 extra is in the local header only)."""
    dosdate = (member.date_time[0] - 1980) << 9 | member.date_time[1] << 5 | member.date_time[2]
    dostime = member.date_time[3] << 11 | member.date_time[4] << 5 | member.date_time[5] // 2
    filename = member.filename.encode("ascii")  # cable/'s names: flag bit 11 (UTF-8) unset
    return (
        struct.pack(
            zipfile.structCentralDir,
            zipfile.stringCentralDir,
            member.create_version,
            member.create_system,
            member.extract_version,
            member.reserved,
            member.flag_bits,
            member.compress_type,
            dostime,
            dosdate,
            member.CRC,
            member.compress_size,
            member.file_size,
            len(filename),
            0,
            0,
            0,
            member.internal_attr,
            member.external_attr,
            member.header_offset,
        )
        + filename
    )


def _write_npz_by_zipfile(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """The same archive by ``zipfile`` (member by member; any size)."""
    tmp = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as archive:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=DATE_TIME)
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.ascontiguousarray(value), allow_pickle=False)
    os.replace(tmp, path)
