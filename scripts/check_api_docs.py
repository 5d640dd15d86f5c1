"""Check that the built API reference renders every public name.

Usage: ``python scripts/check_api_docs.py SITE_DIR`` after ``mkdocs build`` (``.ci/run``
runs it on its site). It reads the site's objects inventory (``SITE_DIR/objects.inv``, the
Sphinx format mkdocstrings writes: one line per rendered object) and requires an entry for

- every name in ``wiperrs.__all__`` (a module among them: also each public function and class
  it defines or lists in its ``__all__``);
- every function and class in the ``__all__`` of each public subpackage (``wiperrs.chatter``,
  ``wiperrs.wipe``, ...).

An object counts as rendered under its public path (``wiperrs.chatter.onset``) or where it is
defined (``wiperrs.chatter.onset.onset``): a function that shares its submodule's name can only
be rendered from its module. ``mkdocs --strict`` does not warn about a missing entry; this
does. Exit status 1 lists what is missing.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import sys
import types
import zlib
from collections.abc import Iterator
from pathlib import Path

#: Public names that are not documentation objects, and why.
EXEMPT = {"wiperrs.__version__": "a version string, shown on the site's front page"}


def inventory(path: Path) -> set[str]:
    """The object names in a Sphinx v2 inventory (four header lines, then zlib)."""
    raw = path.read_bytes()
    parts = raw.split(b"\n", 4)
    if len(parts) < 5 or not parts[0].startswith(b"# Sphinx inventory version 2"):
        raise SystemExit(f"check_api_docs: {path} is not a Sphinx v2 inventory")
    body = zlib.decompress(parts[4]).decode("utf-8")
    return {line.split(" ", 1)[0] for line in body.splitlines() if line.strip()}


def _defined_at(obj: object) -> str | None:
    """Where a function, class or module is defined (``module.qualname``)."""
    if isinstance(obj, types.ModuleType):
        return obj.__name__
    module, qualname = getattr(obj, "__module__", None), getattr(obj, "__qualname__", None)
    return f"{module}.{qualname}" if module and qualname else None


def _documentable(obj: object) -> bool:
    return inspect.isfunction(obj) or inspect.isclass(obj)


def _module_members(module: types.ModuleType) -> Iterator[tuple[str, object]]:
    """A module's public functions and classes: its ``__all__``, else what it defines."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n, o in vars(module).items() if not n.startswith("_")
                 and _documentable(o) and getattr(o, "__module__", None) == module.__name__]
    for name in names:
        obj = getattr(module, name)
        if _documentable(obj):
            yield f"{module.__name__}.{name}", obj


def required() -> Iterator[tuple[str, object]]:
    """(public path, object) for every name the reference must render."""
    import wiperrs

    for name in wiperrs.__all__:
        obj = getattr(wiperrs, name)
        yield f"wiperrs.{name}", obj
        if isinstance(obj, types.ModuleType):
            yield from _module_members(obj)
    for info in pkgutil.walk_packages(wiperrs.__path__, "wiperrs."):
        if info.ispkg and not any(part.startswith("_") for part in info.name.split(".")):
            package = importlib.import_module(info.name)
            for name in getattr(package, "__all__", ()):
                obj = getattr(package, name)
                if _documentable(obj):
                    yield f"{info.name}.{name}", obj


def missing(names: set[str]) -> list[str]:
    """The public paths with no rendered entry."""
    out = []
    for path, obj in required():
        if path in EXEMPT or path in names or _defined_at(obj) in names:
            continue
        out.append(path)
    return sorted(set(out))


def main() -> int:
    """Check the site named on the command line; 0 when every public name is rendered."""
    if len(sys.argv) != 2:
        raise SystemExit("usage: python scripts/check_api_docs.py SITE_DIR")
    names = inventory(Path(sys.argv[1]) / "objects.inv")
    gaps = missing(names)
    if gaps:
        print("check_api_docs: no rendered entry for:\n  " + "\n  ".join(gaps))
        return 1
    print(f"check_api_docs: every public name has an entry ({len(names)} in the inventory)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
