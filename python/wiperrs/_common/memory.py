"""How much memory this process may still take: the bounds the size checks compare with.

The machine's RAM is only one bound. A process under ``ulimit -v`` (``RLIMIT_AS``) or
``RLIMIT_DATA``, or in a cgroup with a memory limit (a container, a batch job), fails far
below it: NumPy raises ``MemoryError``, a Rust allocation aborts. So the checks take the least
of the machine's memory, the cgroup's limit and what the rlimits leave beside what the
process has mapped already, as the core's ``alloc::limit`` does.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

try:
    import resource
except ImportError:  # pragma: no cover - not on POSIX
    resource = None  # type: ignore[assignment]

#: Where cgroup v2 and the v1 memory controller are mounted (Linux).
_CGROUP_V2 = Path("/sys/fs/cgroup")
_CGROUP_V1 = Path("/sys/fs/cgroup/memory")
_UNLIMITED = 2**63


def _kib_field(path: str, name: str) -> int | None:
    """A ``Name:  123 kB`` field of a /proc file, in bytes."""
    try:
        with open(path, encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith(name):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


@functools.cache
def physical_memory() -> int:
    """Bytes of physical memory of this machine; a very large number where it cannot be
    told."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return _UNLIMITED


def _cgroup_dirs() -> list[tuple[Path, str, str, str]]:
    """(folder, limit file, usage file, file-cache field of memory.stat) of each cgroup
    level of this process, innermost first."""
    try:
        lines = Path("/proc/self/cgroup").read_text().splitlines()
    except OSError:
        return []
    out = []
    for line in lines:
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _, controllers, path = parts
        if controllers == "":
            root, files = _CGROUP_V2, ("memory.max", "memory.current", "file")
        elif "memory" in controllers.split(","):
            root, files = _CGROUP_V1, ("memory.limit_in_bytes", "memory.usage_in_bytes",
                                       "total_cache")
        else:
            continue
        here = root / path.lstrip("/")
        for level in (here, *here.parents):
            out.append((level, *files))
            if level == root:
                break
    return out


def _read_int(path: Path) -> int | None:
    try:
        return int(path.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _stat_field(path: Path, name: str) -> int:
    try:
        for line in path.read_text().splitlines():
            key, _, value = line.partition(" ")
            if key == name:
                return int(value)
    except (OSError, ValueError):
        return 0
    return 0


def cgroup_memory() -> tuple[int, int]:
    """The tightest cgroup memory limit on this process and what it leaves free (bytes:
    the limit less the cgroup's usage other than file cache, which the kernel reclaims);
    both very large without a limit."""
    limit = free = _UNLIMITED
    for folder, limit_file, usage_file, cache in _cgroup_dirs():
        cap = _read_int(folder / limit_file)
        if cap is None or cap >= _UNLIMITED // 2:
            continue
        used = (_read_int(folder / usage_file) or 0) - _stat_field(folder / "memory.stat", cache)
        limit, free = min(limit, cap), min(free, cap - max(used, 0))
    return limit, max(free, 0)


def rlimit_headroom() -> int:
    """What ``RLIMIT_AS`` and ``RLIMIT_DATA`` leave beside the process's current address
    space and data (``VmSize``, ``VmData``); very large when neither is set."""
    if resource is None:  # pragma: no cover - not on POSIX
        return _UNLIMITED
    left = _UNLIMITED
    for which, field in ((resource.RLIMIT_AS, "VmSize:"), (resource.RLIMIT_DATA, "VmData:")):
        soft = resource.getrlimit(which)[0]
        if soft != resource.RLIM_INFINITY and soft >= 0:
            left = min(left, soft - (_kib_field("/proc/self/status", field) or 0))
    return max(left, 0)



@functools.cache
def _machine_limit() -> int:
    """The machine's memory and its cgroup's limit, read once (they do not change while it
    runs; a sweep checks each design against them)."""
    return min(physical_memory(), cgroup_memory()[0])


def memory_limit() -> int:
    """The most bytes one allocation (or one call's buffers together) may take: the least
    of the machine's memory, the cgroup's limit and the rlimits' headroom (read each time,
    and only where an rlimit is set: what the process has mapped changes)."""
    return min(_machine_limit(), rlimit_headroom())


def memory_available() -> int | None:
    """Bytes available for new allocations now: the least of Linux ``MemAvailable``, what
    the cgroup's limit leaves free and the rlimits' headroom (None where none is known)."""
    found = [v for v in (_kib_field("/proc/meminfo", "MemAvailable:"), cgroup_memory()[1],
                         rlimit_headroom()) if v is not None and v < _UNLIMITED]
    return min(found) if found else None
