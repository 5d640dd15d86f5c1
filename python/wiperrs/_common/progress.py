"""Progress bars: on a terminal only.

A bar redrawn into a redirected log is noise (the optimiser once wrote 172 updates in 0.18 s
to one), so a bar asked for is shown only when stderr is a terminal (tqdm's ``disable=None``)
and is refreshed at most a few times a second.
"""

from __future__ import annotations

import sys
from typing import Any


def bar(enabled: bool, **options: Any) -> Any:
    """A tqdm bar on stderr, shown when ``enabled`` and stderr is a terminal; else a silent
    one (its ``update`` and ``close`` do nothing)."""
    from tqdm.auto import tqdm

    options.setdefault("mininterval", 0.2)
    return tqdm(disable=None if enabled else True, file=sys.stderr, **options)
