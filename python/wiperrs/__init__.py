"""wiperrs: windscreen-wiper blade contact and lip dynamics, with a Rust core.

The public API is listed in ``__all__``; every quantity is in SI units.
"""

from __future__ import annotations

from . import analysis, errors, io
from ._core import __version__
from .errors import (
    ConvergenceError,
    InputError,
    SimulationError,
    StabilityError,
    WiperrsError,
)

__all__ = [
    "ConvergenceError",
    "InputError",
    "SimulationError",
    "StabilityError",
    "WiperrsError",
    "__version__",
    "analysis",
    "errors",
    "io",
]
