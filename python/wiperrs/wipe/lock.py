"""One writer per store: the exclusive lock a writer holds on its store's file, and the
check that the path still names that file.

A writer holds ``flock(LOCK_EX)`` on its file (the OS drops it when the process dies). Every
way of writing a store takes it first, overwriting included: ``overwrite=True`` locks the
file it replaces until the new one is renamed over it, so a run still writing there is
never replaced under its feet. A lock is taken on an open file, and a file can be renamed
over or removed between the open and the lock, so the path is checked to name the locked
file afterwards (else the lock is taken again on what is there now). Something that does not
take the lock (a ``cp``, an ``rm``, an older wiperrs) can still replace the file: a writer
checks before each chunk that its path names its file, and stops with a
:class:`~wiperrs.errors.StoreError` naming the other writer, never returning another run's
samples as its own.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

from ..errors import StoreError

#: (device, inode) of an open file.
Identity = tuple[int, int]


def identity(fd: int) -> Identity:
    """The (device, inode) of an open file."""
    st = os.fstat(fd)
    return st.st_dev, st.st_ino


def _at(path: Path) -> Identity | None:
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    return st.st_dev, st.st_ino


def holder(ident: Identity | None) -> str:
    """Who holds the write lock on the file ``ident`` (Linux ``/proc/locks``): "process N",
    "another writer in this process (pid N)", or "another writer" where it cannot be told."""
    if ident is None:
        return "another writer"
    dev, ino = ident
    key = f"{os.major(dev):02x}:{os.minor(dev):02x}:{ino}"
    try:
        with open("/proc/locks", encoding="ascii", errors="replace") as fh:
            for line in fh:
                parts = line.split()
                if len(parts) >= 6 and parts[1] == "FLOCK" and parts[5] == key:
                    pid = int(parts[4])
                    if pid == os.getpid():
                        return (f"another writer in this process (pid {pid}: another "
                                "thread, or a call still writing it)")
                    return f"process {pid}" if pid > 0 else "another writer"
    except (OSError, ValueError):
        pass
    return "another writer"


def _busy(path: Path, ident: Identity | None) -> StoreError:
    return StoreError(f"store = {str(path)!r} is being written by {holder(ident)}: one writer "
                      "at a time (wait for it to finish, or give another store)")


def lock_existing(path: Path, flags: int) -> int | None:
    """Open the file at ``path`` with ``flags`` and take its write lock: the descriptor, or
    None when there is no file. StoreError naming the writer that holds it."""
    while True:
        try:
            fd = os.open(path, flags)
        except FileNotFoundError:
            return None
        except OSError as exc:
            raise StoreError(f"store = {str(path)!r} cannot be opened: {exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            ident = identity(fd)
            os.close(fd)
            raise _busy(path, ident) from None
        if _at(path) == identity(fd):
            return fd
        os.close(fd)  # replaced between the open and the lock: lock what is there now


def lock_new(fd: int, path: Path) -> None:
    """Take the write lock of a file just created (nobody else can hold it yet)."""
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise _busy(path, identity(fd)) from None


def check_still_ours(path: Path, ours: Identity) -> None:
    """StoreError when ``path`` no longer names the file this writer holds (replaced or
    removed by something that did not take the lock)."""
    now = _at(path)
    if now == ours:
        return
    if now is None:
        raise StoreError(f"store = {str(path)!r} was removed while this run was writing it: "
                         "its samples are lost (run it again)")
    raise StoreError(f"store = {str(path)!r} was replaced by {holder(now)} while this run was "
                     "writing it (without taking the store's lock): the file there now holds "
                     "another run, not this one's samples (run this one again, to another "
                     "store)")
