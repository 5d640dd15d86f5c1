"""wiperrs: windscreen-wiper blade contact and lip dynamics, with a Rust core.

The public API is listed in ``__all__``; every quantity is in SI units.
"""

from __future__ import annotations

from . import analysis, cases, errors, io
from ._core import __version__
from .blade import Blade, design_precurvature
from .contact import Contact, ContactSet, solve_contact, solve_contact_many
from .errors import (
    ConvergenceError,
    InputError,
    SimulationError,
    StabilityError,
    WiperrsError,
)
from .screen import Screen

__all__ = [
    "Blade",
    "Contact",
    "ContactSet",
    "ConvergenceError",
    "InputError",
    "Screen",
    "SimulationError",
    "StabilityError",
    "WiperrsError",
    "__version__",
    "analysis",
    "cases",
    "design_precurvature",
    "errors",
    "io",
    "solve_contact",
    "solve_contact_many",
]
