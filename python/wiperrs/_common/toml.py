"""TOML for design files: a guarded reader (:func:`loads`, :func:`read`) and a small writer
(:func:`dumps`: tables of scalars, strings and arrays of numbers).

The standard library reads TOML (:mod:`tomllib`) but does not write it. Design files need
only one level of tables holding booleans, integers, finite or non-finite floats, strings and
flat arrays of those, plus comments (``wiperrs init`` writes a commented example), which no
writer library keeps; so this writes them itself, and the tests read every output back with
:mod:`tomllib`.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .files import path_argument, read_limited

__all__ = ["MAX_BYTES", "dumps", "loads", "read", "value"]

#: The byte-order mark some editors (Notepad) put at the start of a UTF-8 file. TOML forbids
#: it, but the CSV readers accept it, so the TOML reader strips it too.
_BOM = "\ufeff"
#: Largest design file read (bytes): a design of the most nodes
#: (:data:`wiperrs._common.checks.MAX_NODES`) with its pre-curvature and screen heights per
#: node, about 25 characters a value, is under 50 MB.
MAX_BYTES = 64 * 2**20


def loads(text: str, source: str = "") -> dict[str, Any]:
    """Parse TOML text; a UTF-8 byte-order mark is dropped. Invalid TOML (with its line and
    column) and arrays nested so deep that the standard parser runs out of stack (design
    files hold flat arrays only) are an :class:`InputError` starting with ``source``."""
    prefix = f"{source}: " if source else ""
    try:
        return tomllib.loads(text.removeprefix(_BOM))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{prefix}invalid TOML: {exc}") from None
    except RecursionError:
        raise InputError(f"{prefix}invalid design TOML: arrays or tables nested too deep "
                         "(design values are numbers, strings or flat arrays)") from None


def read(path: str | Path) -> dict[str, Any]:
    """Read a TOML file (UTF-8, with or without a byte-order mark) of at most
    :data:`MAX_BYTES`; an unreadable, oversized file or invalid TOML is an
    :class:`InputError` starting with the path."""
    p = path_argument("path", path)
    try:
        text = read_limited(p, MAX_BYTES, "a design file (a design of the most nodes, with "
                            "per-node arrays, is under 50 MB)").decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise InputError(f"{p}: cannot be read ({reason})") from None
    return loads(text, str(p))

_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f",
            "\r": "\\r"}


def _string(text: str) -> str:
    out = []
    for ch in text:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _float(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    text = repr(float(x))
    return text if any(c in text for c in ".eE") else text + ".0"


def value(obj: Any, *, width: int = 100, indent: str = "") -> str:
    """One TOML value: bool, int, float, str, or a flat sequence / 1-D array of them."""
    if isinstance(obj, (bool, np.bool_)):
        return "true" if obj else "false"
    if isinstance(obj, (int, np.integer)):
        return str(int(obj))
    if isinstance(obj, (float, np.floating)):
        return _float(float(obj))
    if isinstance(obj, str):
        return _string(obj)
    if isinstance(obj, np.ndarray):
        if obj.ndim != 1:
            raise TypeError(f"only 1-D arrays can be written to TOML, got shape {obj.shape}")
        obj = obj.tolist()
    if isinstance(obj, Sequence):
        items = [value(item) for item in obj]
        flat = "[" + ", ".join(items) + "]"
        if len(indent) + len(flat) <= width:
            return flat
        lines, line = [], ""
        for item in items:
            piece = item + ","
            if line and len(line) + 1 + len(piece) > width - 4:
                lines.append(line)
                line = piece
            else:
                line = f"{line} {piece}" if line else piece
        if line:
            lines.append(line)
        return "[\n" + "".join(f"    {ln}\n" for ln in lines) + "]"
    raise TypeError(f"cannot write a {type(obj).__name__} to TOML")


def _key(name: str) -> str:
    if name and all(c.isalnum() or c in "_-" for c in name) and name.isascii():
        return name
    return _string(name)


def dumps(
    doc: Mapping[str, Mapping[str, Any]],
    *,
    header: str = "",
    comments: Mapping[str, str] | None = None,
) -> str:
    """A TOML document of one level of tables.

    Parameters
    ----------
    doc : mapping of table name to mapping of key to value
        The tables, written in order.
    header : str
        Comment lines written first (each prefixed with ``# ``).
    comments : mapping, optional
        Comments by ``"table"`` (written above the table) or ``"table.key"`` (written above
        the key).
    """
    notes = comments or {}
    out: list[str] = [f"# {line}".rstrip() for line in header.splitlines()]
    for table, entries in doc.items():
        if out:
            out.append("")
        if table in notes:
            out.extend(f"# {line}".rstrip() for line in notes[table].splitlines())
        out.append(f"[{_key(table)}]")
        for key, item in entries.items():
            note = notes.get(f"{table}.{key}")
            if note:
                out.extend(f"# {line}".rstrip() for line in note.splitlines())
            out.append(f"{_key(key)} = {value(item, indent=key + ' = ')}")
    return "\n".join(out) + "\n"
