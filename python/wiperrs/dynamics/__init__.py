"""Lip dynamics: the lip chain's per-length properties, the body that carries the lip (the
blade in motion), the friction laws that drive them, and their time integration on the
conveyors."""

from .body import Body
from .friction import Coulomb, ExponentialStribeck, FrictionLaw, Stribeck
from .lip import Lip
from .simulate import EnergyBalance, Simulation, simulate, stable_dt

__all__ = [
    "Body",
    "Coulomb",
    "EnergyBalance",
    "ExponentialStribeck",
    "FrictionLaw",
    "Lip",
    "Simulation",
    "Stribeck",
    "simulate",
    "stable_dt",
]
