"""User files: a path argument checked for its type, and a read bounded in size.

A path that is not one (``None``, a number) is an :class:`InputError` naming the argument,
not the ``TypeError`` of :class:`pathlib.Path`. A file is read at most ``limit`` bytes (and one
more, to tell that it is longer): ``/dev/zero`` or a mistaken multi-gigabyte file is refused
with its limit, never read whole into memory (a ``MemoryError``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = ["path_argument", "read_limited"]

#: Bytes read per call while reading a file of unknown size (a device, a pipe).
_BLOCK = 1 << 20


def path_argument(name: str, value: Any) -> Path:
    """``value`` as a :class:`~pathlib.Path`: a ``str`` or an ``os.PathLike`` only."""
    if isinstance(value, (str, os.PathLike)):
        return Path(value)
    raise InputError(f"{name} must be a file path (str or os.PathLike), got "
                     f"{type(value).__name__}")


def read_limited(path: Path, limit: int, what: str) -> bytes:
    """The bytes of ``path``, refused with an :class:`InputError` when it holds more than
    ``limit`` (``what`` names the kind of file and why the limit). A regular file is judged by
    its size before anything is read; anything else (a device, a pipe) by what it yields, in
    blocks, stopping one byte past the limit. An unreadable file is an ``OSError``."""
    with open(path, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        if os.path.isfile(path) and size > limit:
            _too_large(path, f"is {size} bytes", limit, what)
        parts: list[bytes] = []
        got = 0
        while got <= limit:
            block = fh.read(min(_BLOCK, limit + 1 - got))
            if not block:
                break
            parts.append(block)
            got += len(block)
    if got > limit:
        _too_large(path, f"yields more than {limit / 2**20:g} MiB", limit, what)
    return b"".join(parts)


def _too_large(path: Path, size: str, limit: int, what: str) -> None:
    raise InputError(f"{path} {size}: allowed at most {limit / 2**20:g} MiB ({limit} bytes) "
                     f"for {what}")
