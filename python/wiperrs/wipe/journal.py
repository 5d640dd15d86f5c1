"""The file format under a wipe store: one file, a fixed head, then an append-only journal of
checksummed records. It survives a kill at any moment and names any damage it finds.

Why not HDF5: SIGKILLing an h5py-streamed wipe run left the file unopenable in 20 of 20 kills
(random moments of a 30 s run, h5py 3.16 / HDF5 2.0), with and without ``locking=False``:
"file is already open for write (may use h5clear)" — the superblock's status flag is set
while a writer has the file open, pip's h5py ships no h5clear, and HDF5 has no metadata
journal, so a kill during a metadata flush can damage the file beyond that flag (SWMR
would keep it readable but forbids changing attributes, i.e. the checkpoint). Here nothing
is ever rewritten in place except two checkpoint slots, and those alternate:

``head`` (4096 bytes)
    magic, format version, slot size, offset and length of the meta record; CRC32-checked,
    the rest zero.
``slot A``, ``slot B`` (``slot_size`` bytes each, preallocated)
    checkpoints: a record, then zeros. Each checkpoint goes to the older slot with the next
    sequence number; a reader takes the valid slot with the higher one. A kill during a slot
    write spoils only that slot: the other still holds the previous checkpoint. A clean close
    writes both (same state: ``closed`` "first", then "both") and then a close record
    naming the last sequence number, so a bad slot in a cleanly closed store is damage,
    reported, whichever slot it is (the close record was written after both). Without the
    close record one bad slot is a kill's (during the close, or during the first checkpoint
    after a resume, which cuts the record away): the other slot is read.
``meta`` record
    what defines the run (written once).
chunk records, appended
    the samples of one chunk (and the strokes it finished).
``close`` record (a cleanly closed store only)
    after the last chunk, at the checkpoint's ``data_end``: the sequence number of the last
    checkpoint. Not part of the data: a resume truncates it away with any partial chunk.

A record is a 56-byte header (magic, kind, payload length, sample rows and stroke rows it
holds, CRC32 of its directory, CRC32 of the header), a JSON directory and the array blobs the
directory lists, each with its own CRC32, codec, dtype and shape. Every byte of the file is
covered by a checksum or must be zero, and each is checked when it is read (the head, the
slots and the meta on open; record headers on the scan; blobs when an array reads them, and
every blob before a resume extends the run).

A checkpoint names ``data_end``, the end of the last chunk it covers; anything after it (a
chunk a kill cut short) is not part of the store and a resume truncates it away. The
checkpoint slots are preallocated, so a full disk can only stop a chunk append: the file is
truncated back to the last checkpoint and every finished chunk stays readable. Kills are
survived without fsync (the page cache outlives the process); a power cut may lose what the
OS had not written, which the checksums then report.
"""

from __future__ import annotations

import errno
import json
import os
import struct
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import StoreError

MAGIC = b"WIPERRS\x00JOURNAL\x00"
VERSION = 1
HEAD_SIZE = 4096
_HEAD = struct.Struct("<16sIQQQI")  # magic, version, slot size, meta offset, meta length, crc
_REC = struct.Struct("<4sIQQQQQII")  # magic, kind, length, row0, rows, stroke0, strokes, dcrc, hcrc
REC_MAGIC = b"WREC"
META, CHUNK, CHECKPOINT, CLOSE = 1, 2, 3, 4
HEADER_SIZE = _REC.size


def _crc(data: bytes | memoryview) -> int:
    return zlib.crc32(data) & 0xFFFFFFFF


# ------------------------------------------------------------------------------ codecs


def _blosc(cname: str) -> Any:
    from numcodecs import Blosc

    return Blosc(cname=cname, clevel=1 if cname == "zstd" else 5, shuffle=Blosc.SHUFFLE)


#: Lossless codecs for the sample blobs: byte shuffle (the float64 exponent bytes of smooth
#: signals line up) and a fast compressor, from numcodecs (zarr's codec library).
CODECS = ("none", "blosc-lz4", "blosc-zstd")
_CODEC_OBJECTS: dict[str, Any] = {}


def _codec(name: str) -> Any:
    if name not in _CODEC_OBJECTS:
        _CODEC_OBJECTS[name] = _blosc(name.split("-", 1)[1])
    return _CODEC_OBJECTS[name]


def encode_blob(arr: np.ndarray[Any, Any], codec: str) -> tuple[bytes, str]:
    """The blob's bytes and the codec used (tiny arrays are kept raw)."""
    data = np.ascontiguousarray(arr)
    if codec == "none" or data.nbytes < 256:
        return data.tobytes(), "none"
    return bytes(_codec(codec).encode(data)), codec


def decode_blob(raw: bytes, entry: Mapping[str, Any]) -> np.ndarray[Any, Any]:
    """The array a blob holds, as its directory entry describes it (codec, dtype, shape)."""
    dtype = np.dtype(entry["dtype"])
    shape = tuple(entry["shape"])
    count = int(np.prod(shape, dtype=np.int64))
    if entry["codec"] == "none":
        data = raw
    else:
        data = bytes(_codec(entry["codec"]).decode(raw))
    if len(data) != count * dtype.itemsize:
        raise ValueError(f"blob holds {len(data)} bytes, expected {count * dtype.itemsize}")
    return np.frombuffer(data, dtype=dtype).reshape(shape).copy()


# ------------------------------------------------------------------------------ records


@dataclass(frozen=True)
class Header:
    """A record's header: where it is and what rows it holds."""

    offset: int
    kind: int
    length: int  # payload bytes after the header
    row0: int
    rows: int
    stroke0: int
    strokes: int
    dir_crc: int

    @property
    def end(self) -> int:
        """Offset just past the record."""
        return self.offset + HEADER_SIZE + self.length


def encode_record(kind: int, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray[Any, Any]],
                  codec: str = "none", *, rows: tuple[int, int] = (0, 0),
                  strokes: tuple[int, int] = (0, 0)) -> bytes:
    """Header, JSON directory and blobs of one record."""
    blobs: list[bytes] = []
    entries: dict[str, Any] = {}
    offset = 0
    for name, arr in arrays.items():
        raw, used = encode_blob(arr, codec)
        entries[name] = {"dtype": np.asarray(arr).dtype.str, "shape": list(np.shape(arr)),
                         "codec": used, "offset": offset, "nbytes": len(raw), "crc": _crc(raw)}
        blobs.append(raw)
        offset += len(raw)
    directory = json.dumps({"meta": meta, "arrays": entries}, sort_keys=True).encode()
    body = struct.pack("<I", len(directory)) + directory
    length = len(body) + offset
    head = _REC.pack(REC_MAGIC, kind, length, rows[0], rows[1], strokes[0], strokes[1],
                     _crc(body), 0)
    head = head[:-4] + struct.pack("<I", _crc(head[:-4]))
    return b"".join([head, body, *blobs])


def parse_header(raw: bytes, offset: int) -> Header | None:
    """The header at ``offset`` (None: not a valid header there)."""
    if len(raw) < HEADER_SIZE:
        return None
    magic, kind, length, row0, rows, stroke0, strokes, dcrc, hcrc = _REC.unpack_from(raw)
    if magic != REC_MAGIC or _crc(raw[:HEADER_SIZE - 4]) != hcrc:
        return None
    return Header(offset, kind, length, row0, rows, stroke0, strokes, dcrc)


class Directory:
    """A record's parsed directory; reads and checks its blobs."""

    def __init__(self, path: Path, header: Header, meta: dict[str, Any],
                 arrays: dict[str, dict[str, Any]], blob_start: int) -> None:
        self.path = path
        self.header = header
        self.meta = meta
        self.arrays = arrays
        self.blob_start = blob_start

    def read(self, fd: int, name: str, raw: bytes | None = None) -> np.ndarray[Any, Any]:
        """Read one blob (from ``raw``, the record's bytes, when given), check its CRC32 and
        decode it."""
        entry = self.arrays.get(name)
        if entry is None:
            raise damaged(self.path, f"the record at byte {self.header.offset} lacks {name!r}")
        start = self.blob_start + int(entry["offset"])
        if raw is not None:
            blob = raw[start - self.header.offset:start - self.header.offset + entry["nbytes"]]
        else:
            blob = os.pread(fd, int(entry["nbytes"]), start)
        if len(blob) != entry["nbytes"] or _crc(blob) != entry["crc"]:
            raise damaged(self.path, f"array {name!r} of the record at byte "
                                     f"{self.header.offset} fails its CRC32 check")
        try:
            return decode_blob(blob, entry)
        except Exception as exc:
            raise damaged(self.path, f"array {name!r} of the record at byte "
                                     f"{self.header.offset} does not decode: {exc}") from None

    def verify(self, fd: int) -> None:
        """Check every blob's CRC32 (without decoding it): StoreError naming the first bad."""
        for name, entry in self.arrays.items():
            blob = os.pread(fd, int(entry["nbytes"]), self.blob_start + int(entry["offset"]))
            if len(blob) != entry["nbytes"] or _crc(blob) != entry["crc"]:
                raise damaged(self.path, f"array {name!r} of the record at byte "
                                         f"{self.header.offset} fails its CRC32 check")

    def read_all(self, fd: int, raw: bytes | None = None) -> dict[str, np.ndarray[Any, Any]]:
        """Every blob of the record, checked."""
        return {name: self.read(fd, name, raw) for name in self.arrays}


def damaged(path: Path, what: str) -> StoreError:
    """The StoreError for damage found in the store at ``path``."""
    return StoreError(f"store = {str(path)!r} is damaged: {what}")


def read_directory(path: Path, fd: int, header: Header, raw: bytes | None = None) -> Directory:
    """Parse and check the directory of the record with ``header`` (``raw``: the record's
    bytes when already read)."""
    where = f"the record at byte {header.offset}"
    if raw is None:
        first = os.pread(fd, min(header.length, 8192), header.offset + HEADER_SIZE)
    else:
        first = raw[HEADER_SIZE:]
    if len(first) < 4:
        raise damaged(path, f"{where} is cut short")
    (dlen,) = struct.unpack_from("<I", first)
    if 4 + dlen > header.length:
        raise damaged(path, f"{where} has a directory longer than the record")
    if len(first) < 4 + dlen:
        first = os.pread(fd, 4 + dlen, header.offset + HEADER_SIZE)
    body = first[:4 + dlen]
    if len(body) < 4 + dlen or _crc(body) != header.dir_crc:
        raise damaged(path, f"{where} fails its directory CRC32 check")
    try:
        doc = json.loads(body[4:])
        meta, arrays = doc["meta"], doc["arrays"]
        total = sum(int(e["nbytes"]) for e in arrays.values())
    except Exception as exc:
        raise damaged(path, f"{where} has an unreadable directory: {exc}") from None
    if 4 + dlen + total != header.length:
        raise damaged(path, f"{where} lists {total} blob bytes, its length says "
                            f"{header.length - 4 - dlen}")
    return Directory(path, header, meta, arrays, header.offset + HEADER_SIZE + 4 + dlen)


def read_record(path: Path, fd: int, offset: int, limit: int) -> tuple[Directory, bytes]:
    """Read, parse and fully check the record at ``offset`` ending at or before ``limit``."""
    head = os.pread(fd, HEADER_SIZE, offset)
    header = parse_header(head, offset)
    if header is None or header.end > limit:
        raise damaged(path, f"no valid record at byte {offset}")
    raw = os.pread(fd, HEADER_SIZE + header.length, offset)
    directory = read_directory(path, fd, header, raw)
    return directory, raw


# ------------------------------------------------------------------------------ head and slots


@dataclass(frozen=True)
class Head:
    """The file's head: the checkpoint slots' size and where the meta record is."""
    slot_size: int
    meta_offset: int
    meta_length: int

    @property
    def data_start(self) -> int:
        """Offset of the first chunk record."""
        return self.meta_offset + self.meta_length

    def slot_offset(self, seq: int) -> int:
        """Offset of the slot checkpoint ``seq`` goes to."""
        return HEAD_SIZE + (seq % 2) * self.slot_size


def encode_head(head: Head) -> bytes:
    """The head's bytes (fields, CRC32, zeros to ``HEAD_SIZE``)."""
    fields = _HEAD.pack(MAGIC, VERSION, head.slot_size, head.meta_offset, head.meta_length, 0)
    fields = fields[:-4] + struct.pack("<I", _crc(fields[:-4]))
    return fields + bytes(HEAD_SIZE - len(fields))


def read_head(path: Path, fd: int) -> Head:
    """Read and check the head (StoreError when it is not a store's or is damaged)."""
    raw = os.pread(fd, HEAD_SIZE, 0)
    if len(raw) < _HEAD.size or raw[:16] != MAGIC:
        raise StoreError(f"store = {str(path)!r} is not a wiperrs wipe store (no wiperrs "
                         "journal head)")
    _magic, version, slot, moff, mlen, crc = _HEAD.unpack_from(raw)
    if _crc(raw[:_HEAD.size - 4]) != crc or len(raw) != HEAD_SIZE or any(raw[_HEAD.size:]):
        raise damaged(path, "its head fails its CRC32 check")
    if version != VERSION:
        raise StoreError(f"store = {str(path)!r} has format version {version}, this wiperrs "
                         f"reads version {VERSION}")
    if moff != HEAD_SIZE + 2 * slot:
        raise damaged(path, "its head places the meta record inconsistently")
    return Head(slot, moff, mlen)


def encode_slot(head: Head, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray[Any, Any]],
                *, pad: bool = True) -> bytes:
    """A checkpoint record, zero-padded to the slot size (``pad``) or not."""
    rec = encode_record(CHECKPOINT, meta, arrays)
    if len(rec) > head.slot_size:
        raise StoreError(f"checkpoint of {len(rec)} bytes exceeds its slot ({head.slot_size})")
    return rec + bytes(head.slot_size - len(rec)) if pad else rec


def read_slot(path: Path, fd: int, head: Head, which: int) -> tuple[dict[str, Any], Directory,
                                                                    bytes] | None:
    """The checkpoint in slot ``which`` (0 or 1), or None when it is not valid."""
    off = HEAD_SIZE + which * head.slot_size
    raw = os.pread(fd, head.slot_size, off)
    header = parse_header(raw, off)
    if header is None or header.kind != CHECKPOINT or HEADER_SIZE + header.length > len(raw):
        return None
    rec = raw[:HEADER_SIZE + header.length]
    try:
        directory = read_directory(path, fd, header, rec)
        directory.read_all(fd, rec)
    except StoreError:
        return None
    if any(raw[len(rec):]):
        return None
    return directory.meta, directory, rec


def encode_close(seq: int) -> bytes:
    """The close record naming checkpoint ``seq``, the last of a clean close."""
    return encode_record(CLOSE, {"seq": int(seq)}, {})


def read_close(path: Path, fd: int, offset: int) -> int | None:
    """The checkpoint sequence number the close record at ``offset`` names (None: no valid
    close record there)."""
    header = parse_header(os.pread(fd, HEADER_SIZE, offset), offset)
    if header is None or header.kind != CLOSE:
        return None
    try:
        directory, _ = read_record(path, fd, offset, os.fstat(fd).st_size)
        return int(directory.meta["seq"])
    except (StoreError, KeyError, TypeError, ValueError):
        return None


def check_space(path: Path, exc: OSError, needed: int, what: str) -> StoreError:
    """The StoreError for a failed write: naming the path and, on a full disk, the space."""
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        try:
            free = os.statvfs(path.parent).f_bavail * os.statvfs(path.parent).f_frsize
        except OSError:
            free = -1
        return StoreError(
            f"store = {str(path)!r}: the disk is full ({what}): it needs about "
            f"{needed / 1e6:.3g} MB more, {max(free, 0) / 1e6:.3g} MB are free. Every "
            "finished chunk is saved: free space or move the store, then resume=True"
        )
    return StoreError(f"store = {str(path)!r}: writing failed ({what}): {exc}")
