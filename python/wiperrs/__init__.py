"""wiperrs: windscreen-wiper blade contact and lip dynamics, with a Rust core.

The public API is listed in ``__all__``; every quantity is in SI units.
"""

from __future__ import annotations

from . import analysis, cases, errors, io
from ._core import __version__
from .arc import ArcContact, contact_through_arc
from .blade import Blade, design_precurvature
from .contact import Contact, ContactSet, solve_contact, solve_contact_many
from .errors import (
    ConvergenceError,
    InputError,
    SimulationError,
    StabilityError,
    WiperrsError,
)
from .friction import Coulomb, ExponentialStribeck, FrictionLaw, Stribeck
from .lip import Lip
from .pattern import WipePattern
from .screen import Screen
from .simulate import EnergyBalance, Simulation, simulate, stable_dt
from .surface import Surface

__all__ = [
    "ArcContact",
    "Blade",
    "Contact",
    "ContactSet",
    "ConvergenceError",
    "Coulomb",
    "EnergyBalance",
    "ExponentialStribeck",
    "FrictionLaw",
    "InputError",
    "Lip",
    "Screen",
    "Simulation",
    "SimulationError",
    "StabilityError",
    "Stribeck",
    "Surface",
    "WipePattern",
    "WiperrsError",
    "__version__",
    "analysis",
    "cases",
    "contact_through_arc",
    "design_precurvature",
    "errors",
    "io",
    "simulate",
    "solve_contact",
    "solve_contact_many",
    "stable_dt",
]
