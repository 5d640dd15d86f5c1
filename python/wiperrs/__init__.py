"""wiperrs: windscreen-wiper blade contact and lip dynamics, with a Rust core.

The public API is listed in ``__all__``; every quantity is in SI units.
"""

from . import analysis, cases, chatter, errors, io, reference, validity
from ._core import __version__
from .contact.blade import Blade, design_precurvature
from .contact.screen import Screen
from .contact.solve import Contact, ContactSet, solve_contact, solve_contact_many
from .contact.surface import Surface
from .design import Design, RunResult, run
from .dynamics.body import Body
from .dynamics.friction import Coulomb, ExponentialStribeck, FrictionLaw, Stribeck
from .dynamics.lip import Lip
from .dynamics.simulate import EnergyBalance, Simulation, simulate, stable_dt
from .errors import (
    ConvergenceError,
    InputError,
    SimulationError,
    StabilityError,
    StoreError,
    ValidityWarning,
    WiperrsError,
)
from .optimise import BladeOptimum, optimise_blade
from .sweep import sweep
from .wipe.arc import ArcContact, contact_through_arc
from .wipe.pattern import WipePattern
from .wipe.run import StrokeStats, WipeProgress, WipeRun, WipeSpectrum, simulate_wipe

__all__ = [
    "ArcContact",
    "Blade",
    "BladeOptimum",
    "Body",
    "Contact",
    "ContactSet",
    "ConvergenceError",
    "Coulomb",
    "Design",
    "EnergyBalance",
    "ExponentialStribeck",
    "FrictionLaw",
    "InputError",
    "Lip",
    "RunResult",
    "Screen",
    "Simulation",
    "SimulationError",
    "StabilityError",
    "StoreError",
    "Stribeck",
    "StrokeStats",
    "Surface",
    "ValidityWarning",
    "WipePattern",
    "WipeProgress",
    "WipeRun",
    "WipeSpectrum",
    "WiperrsError",
    "__version__",
    "analysis",
    "cases",
    "chatter",
    "contact_through_arc",
    "design_precurvature",
    "errors",
    "io",
    "optimise_blade",
    "reference",
    "run",
    "simulate",
    "simulate_wipe",
    "solve_contact",
    "solve_contact_many",
    "stable_dt",
    "sweep",
    "validity",
]
