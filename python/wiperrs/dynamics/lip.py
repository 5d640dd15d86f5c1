"""The lip of the blade as a chain of mass–spring–damper nodes (per-unit-length properties):
on a fixed body (the paper's chain) or tied to a moving :class:`~wiperrs.Body` (the blade in
motion)."""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np

from .. import _core, reference
from .._common.checks import MAX_NODES, in_range, integer_at_least
from .._common.types import FloatArray

# Physically meaningful ranges of the lip's per-length properties (SI), each a factor of a
# thousand or more beyond the reference lip on both sides. Outside them the per-node values
# overflow (a 1e308 N coupling over a 2 mm node is infinite) and no time step is stable.
#: Mass per length (kg/m): the reference lip tip is 2.6e-3, the paper's chain 0.15.
MASS_RANGE = (1e-6, 1e3)
#: Stiffness per length to the rest position (N/m^2): the reference is 1e4.
STIFFNESS_RANGE = (1e-3, 1e12)
#: Damping per length (N s/m^2): the reference is 1.55.
DAMPING_RANGE = (0.0, 1e9)
#: Coupling stiffness (N): the reference is 0.45.
COUPLING_STIFFNESS_RANGE = (0.0, 1e9)
#: Coupling damping (N s): the reference is 7e-5.
COUPLING_DAMPING_RANGE = (0.0, 1e6)
#: Length of blade one node stands for (m): a million nodes on 1 cm to one node on 10 m.
NODE_LENGTH_RANGE = (1e-9, 10.0)


def node_length_checked(value: float) -> float:
    """A node length (m) in :data:`NODE_LENGTH_RANGE`."""
    return in_range("node_length", value, *NODE_LENGTH_RANGE, "m")


#: The core's value of each live lip (equal lips share one).
_SPECS: weakref.WeakKeyDictionary[Lip, _core.LipSpec] = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class Lip:
    """Lip properties per unit length of blade (SI), so that results keep their meaning when
    the node count changes.

    A node of length ``ds`` has mass ``m = mass * ds``, stiffness to its rest position
    ``k = stiffness * ds`` and damping ``c = damping * ds``; neighbouring nodes are joined by
    a spring ``coupling_stiffness / ds`` and a damper ``coupling_damping / ds`` (the coupling
    coefficients multiply x'' along the blade in the continuum limit).

    Attributes
    ----------
    mass
        kg/m, > 0.
    stiffness
        N/m^2, > 0 (foundation stiffness of the lip in the wiping direction).
    damping
        N s/m^2, >= 0.
    coupling_stiffness
        N, >= 0.
    coupling_damping
        N s, >= 0.
    """

    mass: float
    stiffness: float
    damping: float = 0.0
    coupling_stiffness: float = 0.0
    coupling_damping: float = 0.0

    def __post_init__(self) -> None:
        for name, bounds, unit in (
                ("mass", MASS_RANGE, "kg/m"), ("stiffness", STIFFNESS_RANGE, "N/m^2"),
                ("damping", DAMPING_RANGE, "N s/m^2"),
                ("coupling_stiffness", COUPLING_STIFFNESS_RANGE, "N"),
                ("coupling_damping", COUPLING_DAMPING_RANGE, "N s")):
            object.__setattr__(self, name, in_range(name, getattr(self, name), *bounds, unit))

    @classmethod
    def reference(cls) -> Lip:
        """The reference lip of the blade in motion: the lip tip on its hinge, tied to the
        body (:class:`~wiperrs.Body`), with the friction on it. Every value and its source
        is in :mod:`wiperrs.reference`; in short:

        - ``mass = 2.6e-3`` kg/m (derived: the flap, 1.5 x 4 mm of rubber at 1300 kg/m³,
          rotating on its hinge carries a third of its 7.8e-3 kg/m at the tip);
        - ``stiffness = 1e4`` N/m² (derived: the lip neck as a hinge in series with the flap,
          G = 1.2 MPa, 0.6–1.8e4): the tie between tip and body; the tip then rings at
          312 Hz on the body (the 0.2–1 kHz of a rubber flap);
        - damping ratio 5 % at that frequency (estimate: half a rubber loss factor of 0.1),
          ``damping = 0.51`` N s/m²;
        - ``coupling_stiffness = 0.34`` N (derived: the twist of the lip flap,
          ``G t³ / (3 l)``), with stiffness-proportional ``coupling_damping``.

        For the paper's single-layer chain (no body) use :meth:`paper_chain`.
        """
        return cls(
            mass=reference.LIP_TIP_MASS,
            stiffness=reference.LIP_TIP_STIFFNESS,
            damping=reference.LIP_TIP_DAMPING,
            coupling_stiffness=reference.COUPLING_STIFFNESS,
            coupling_damping=reference.LIP_TIP_COUPLING_DAMPING,
        )

    @classmethod
    def paper_chain(cls) -> Lip:
        """The lip of the paper's single-layer chain: the blade body per metre riding on the
        lip's tangential spring (no :class:`~wiperrs.Body`). Every value and its source is in
        :mod:`wiperrs.reference`; in short:

        - ``mass = 0.15`` kg/m (derived: a 600 mm flat blade weighs 101 g; the node mass is
          the blade body on the lip spring, not the rubber flap alone, which would ring at
          0.2–1 kHz);
        - ``stiffness = 1e4`` N/m² (derived: the lip neck as a hinge in series with the flap,
          G = 1.2 MPa, 0.6–1.8e4); the node then rings at 41 Hz, inside the 30–50 Hz of the
          companion simulations and the < 100 Hz chatter band (an outcome, not a target);
        - damping ratio 5 % at the node frequency (estimate: half a rubber loss factor of
          0.1), ``damping = 2 * 0.05 * sqrt(stiffness * mass) = 3.87`` N s/m²;
        - ``coupling_stiffness = 0.34`` N (derived: the twist of the lip flap,
          ``G t³ / (3 l)``), with stiffness-proportional ``coupling_damping`` (same loss
          factor).

        Use it to reproduce the paper; the two-layer :meth:`reference` with a body is the
        physically consistent blade.
        """
        return cls(
            mass=reference.LIP_MASS,
            stiffness=reference.LIP_STIFFNESS,
            damping=reference.LIP_DAMPING,
            coupling_stiffness=reference.COUPLING_STIFFNESS,
            coupling_damping=reference.COUPLING_DAMPING,
        )

    def _spec(self) -> _core.LipSpec:
        """The lip as the core's one structured value, built once per (immutable) lip and kept
        beside it (a lip stays picklable for executors)."""
        spec = _SPECS.get(self)
        if spec is None:
            spec = _core.LipSpec(mass=self.mass, stiffness=self.stiffness, damping=self.damping,
                                 coupling_stiffness=self.coupling_stiffness,
                                 coupling_damping=self.coupling_damping)
            _SPECS[self] = spec
        return spec

    @property
    def node_frequency(self) -> float:
        """Undamped frequency of one node on its own spring (Hz); independent of ``ds``."""
        return math.sqrt(self.stiffness / self.mass) / (2.0 * math.pi)

    def node_values(self, node_length: float) -> tuple[float, float, float, float, float]:
        """Per-node ``(m, k, c, k_c, c_c)`` for nodes of length ``node_length`` (m)."""
        ds = node_length_checked(node_length)
        return (
            self.mass * ds,
            self.stiffness * ds,
            self.damping * ds,
            self.coupling_stiffness / ds,
            self.coupling_damping / ds,
        )

    def mode_frequencies(self, n_nodes: int, node_length: float) -> FloatArray:
        """Undamped free-chain mode frequencies (Hz), lowest first:
        ``omega_j^2 = (k + 2 k_c (1 - cos(j pi / n))) / m``, j = 0 ... n-1."""
        n = integer_at_least("n_nodes", n_nodes, 1, MAX_NODES)
        m, k, _, kc, _ = self.node_values(node_length)
        j = np.arange(n, dtype=np.float64)
        omega = np.sqrt((k + 2.0 * kc * (1.0 - np.cos(j * np.pi / n))) / m)
        out: FloatArray = omega / (2.0 * np.pi)
        return out
