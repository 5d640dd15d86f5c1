"""The blade in motion: the body (rail, rubber back, spoiler) that carries the lip tip, bending
in the screen's plane and held by the arm at the connector (per-unit-length properties).

Lateral displacements along ``s`` in ``[0, L]``, in the wiping direction: body ``y``, lip tip
``x``::

    body: m_b y_tt + c_b y_t + (B y_ss)_ss + chi (k_a y + c_a y_t + m_a / l_c y_tt)
              = k_l (x - y) + c_l (x_t - y_t)                  free ends (y_ss = y_sss = 0)
    lip:  m_l x_tt + k_l (x - y) + c_l (x_t - y_t) - (k_c x_s)_s - (c_c x_ts)_s
              = mu(V - x_t) q                                  x_s = 0 at the ends

with ``chi`` = 1 over the connector, where the arm holds the body with total stiffness
``K_a = k_a l_c`` (``support_stiffness``), damping ``C_a`` (``support_damping``) and effective
mass ``m_a`` (``arm_mass``). The lip is a :class:`~wiperrs.Lip` whose ``mass`` is the tip's
and whose ``stiffness`` / ``damping`` tie it to the body (``k_l``, ``c_l``). The body fixed
(``body=None`` everywhere) is the paper's chain.
"""

from __future__ import annotations

import enum
import math
import weakref
from dataclasses import dataclass, is_dataclass, replace
from typing import TYPE_CHECKING, TypeVar

from .. import _core, reference
from .._common.checks import in_range, integer_at_least
from .._common.types import FloatArray
from ..errors import InputError
from .lip import Lip

if TYPE_CHECKING:
    from ..contact.blade import Blade

# Physically meaningful ranges (SI), each a factor of a thousand or more beyond the reference
# body on both sides.
#: Mass per length (kg/m): the reference body is 0.14.
MASS_RANGE = (1e-5, 1e3)
#: Bending stiffness in the screen's plane (N m^2): the reference rail is 19.
BENDING_STIFFNESS_RANGE = (0.0, 1e9)
#: Damping per length (N s/m^2): the reference is 3.5.
DAMPING_RANGE = (0.0, 1e9)
#: The arm's lateral stiffness at the blade (N/m): the reference is 1.4e4.
SUPPORT_STIFFNESS_RANGE = (0.0, 1e12)
#: The arm's lateral damping at the blade (N s/m): the reference is 4.7.
SUPPORT_DAMPING_RANGE = (0.0, 1e9)
#: The arm's effective mass at the blade (kg): the reference is 0.074.
ARM_MASS_RANGE = (0.0, 1e3)
#: The highest body mode the integrators keep (Hz; ``math.inf`` keeps every one).
MODE_CUTOFF_RANGE = (1.0, math.inf)

#: The core's value of each live body (equal bodies share one).
_SPECS: weakref.WeakKeyDictionary[Body, _core.BodySpec] = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class Body:
    """The body of the blade in motion, per unit length (SI), and the arm that holds it.

    Attributes
    ----------
    mass
        kg/m, > 0: rail, rubber back and spoiler (not the lip tip, not the adapter).
    bending_stiffness
        N m^2, >= 0: ``B``, the body's bending stiffness in the screen's plane (the rail on
        its edge).
    damping
        N s/m^2, >= 0: damping of the body to ground per length (``c_b``).
    support_stiffness
        N/m, >= 0: the arm's total lateral stiffness at the blade (``K_a``), spread over the
        connector (this also gives the support its yaw stiffness).
    support_damping
        N s/m, >= 0: the arm's total lateral damping at the blade (``C_a``).
    arm_mass
        kg, >= 0: the arm's effective mass at the blade (``m_a``), spread over the connector.
    mode_cutoff
        Hz, >= 1: the body modes the integrators keep (a numerical choice, not physics): the
        highest bending modes of a 2 mm mesh ring near 4 MHz, where no rail is an
        Euler–Bernoulli beam any more, and would force a 1e-7 s step; those above the cutoff
        respond quasi-statically to the lip and are left out. ``math.inf`` keeps every mode
        (the full nodal model). The linear stability analysis (:mod:`wiperrs.chatter`) uses
        the same kept modes, so it predicts what the integrators run.
    """

    mass: float
    bending_stiffness: float
    damping: float = 0.0
    support_stiffness: float = 0.0
    support_damping: float = 0.0
    arm_mass: float = 0.0
    mode_cutoff: float = reference.BODY_MODE_CUTOFF

    def __post_init__(self) -> None:
        for name, bounds, unit in (
                ("mass", MASS_RANGE, "kg/m"),
                ("bending_stiffness", BENDING_STIFFNESS_RANGE, "N m^2"),
                ("damping", DAMPING_RANGE, "N s/m^2"),
                ("support_stiffness", SUPPORT_STIFFNESS_RANGE, "N/m"),
                ("support_damping", SUPPORT_DAMPING_RANGE, "N s/m"),
                ("arm_mass", ARM_MASS_RANGE, "kg")):
            object.__setattr__(self, name, in_range(name, getattr(self, name), *bounds, unit))
        cutoff = self.mode_cutoff
        if not (isinstance(cutoff, (int, float)) and not isinstance(cutoff, bool)
                and cutoff >= MODE_CUTOFF_RANGE[0]):
            raise InputError(f"mode_cutoff = {cutoff!r} is invalid: allowed >= 1 Hz "
                             "(math.inf keeps every body mode)")
        object.__setattr__(self, "mode_cutoff", float(cutoff))

    @classmethod
    def reference(cls) -> Body:
        """The reference body: every value and its source is in :mod:`wiperrs.reference`.

        - ``mass = 0.141`` kg/m (derived: a 600 mm flat blade of 101 g, Valeo, less a 15 g
          adapter, an estimate, and the lip tip);
        - ``bending_stiffness = 18.9`` N m² (derived: the 10 x 1.1 mm rail on its edge,
          ``E t b³ / 12``; the rail's section is an estimate);
        - ``damping = 3.45`` N s/m² (a 2 % damping ratio at the first bending mode, an
          estimate, mass-proportional);
        - ``support_stiffness = 1.36e4`` N/m (derived: the arm as a cantilever
          ``3 EI / l³`` over the 0.445 m from the spindle, lateral EI 400 N m² an estimate);
        - ``arm_mass = 0.074`` kg (derived: 33/140 of a 0.25 kg arm, an estimate, plus the
          adapter);
        - ``support_damping = 4.75`` N s/m (a 5 % damping ratio of the arm-blade
          translation, an estimate);
        - ``mode_cutoff = 5000`` Hz (numerical: twice the squeal band's top).
        """
        return cls(
            mass=reference.BODY_MASS,
            bending_stiffness=reference.BODY_BENDING_STIFFNESS,
            damping=reference.BODY_DAMPING,
            support_stiffness=reference.ARM_STIFFNESS,
            support_damping=reference.ARM_DAMPING,
            arm_mass=reference.ARM_EFFECTIVE_MASS,
            mode_cutoff=reference.BODY_MODE_CUTOFF,
        )

    def _spec(self) -> _core.BodySpec:
        """The body as the core's one structured value, built once per (immutable) body."""
        spec = _SPECS.get(self)
        if spec is None:
            spec = _core.BodySpec(
                mass=self.mass, bending_stiffness=self.bending_stiffness, damping=self.damping,
                support_stiffness=self.support_stiffness,
                support_damping=self.support_damping, arm_mass=self.arm_mass,
                mode_cutoff=self.mode_cutoff)
            _SPECS[self] = spec
        return spec

    def mode_frequencies(self, blade: Blade, attachment: float, *, lip: Lip | None = None,
                         count: int | None = None) -> FloatArray:
        """The undamped body modes (Hz), lowest first, of this body held by the arm over the
        blade's connector centred on ``attachment`` (fraction of the length from the heel),
        with the lip tip (``lip``, default :meth:`Lip.reference`) riding on it as a rigid
        added mass: what an engineer should expect from the arm and the rail (translation and
        yaw on the arm, then the rail's bending modes). ``count``: the lowest ``count``
        (default every mode of the mesh; the highest are mesh modes, see ``mode_cutoff``).

        Examples
        --------
        >>> import wiperrs
        >>> f = wiperrs.Body.reference().mode_frequencies(wiperrs.Blade.reference(), 0.5,
        ...                                              count=4)
        >>> [round(float(v), 1) for v in f]
        [5.6, 40.4, 84.4, 258.8]
        """
        frequencies, _ = self.modes(blade, attachment, lip=lip, count=count)
        return frequencies

    def modes(self, blade: Blade, attachment: float, *, lip: Lip | None = None,
              count: int | None = None) -> tuple[FloatArray, FloatArray]:
        """As :meth:`mode_frequencies`, with the mode shapes: ``(frequencies (Hz), shapes)``,
        ``shapes[k]`` the body's displacement at each node in mode ``k``, mass-normalised
        (``sum_i m_i phi_k,i phi_l,i = delta_kl``, in 1/sqrt(kg))."""
        lip = Lip.reference() if lip is None else lip
        if not isinstance(lip, Lip):
            raise InputError(f"lip must be a wiperrs.Lip, got {type(lip).__name__}")
        n = blade.n_nodes
        k = None if count is None else integer_at_least("count", count, 1, n)
        frequencies, shapes = _core.body_modes(
            body=self._spec(), support=support_extent(blade, attachment), lip_mass=lip.mass,
            n_nodes=n, node_length=blade.ds, count=k)
        return frequencies, shapes


def support_extent(blade: Blade, attachment: float) -> tuple[float, float]:
    """Where the arm holds the body: the connector's extent ``(s_start, s_end)`` along the
    blade (m from the heel), centred on ``attachment`` (a fraction of the length) and cut to
    the blade. A blade without a connector (``connector_length = 0``) cannot hold a body."""
    a = in_range("attachment", attachment, 0.0, 1.0, "(fraction of the blade length)")
    half = 0.5 * blade.connector_length
    if half <= 0.0:
        raise InputError("connector_length = 0 is invalid with a body: the arm holds the body "
                         "over its connector; give the blade a connector (e.g. 0.06 m)")
    centre = a * blade.length
    start, end = max(0.0, centre - half), min(blade.length, centre + half)
    return float(start), float(end)


def check_body(body: object) -> Body | None:
    """``body`` as a :class:`Body`, or ``None`` (the paper's chain)."""
    if body is None or isinstance(body, Body):
        return body
    raise InputError(f"body must be a wiperrs.Body or None, got {type(body).__name__}")


def check_support(support: object, length: float) -> tuple[float, float]:
    """A connector extent ``(s_start, s_end)`` (m along the blade from the heel node), with
    ``0 <= s_start < s_end <= length``."""
    if not (isinstance(support, (tuple, list)) and len(support) == 2):
        raise InputError(f"support = {support!r} is invalid: allowed (s_start, s_end), the "
                         "connector's extent in m along the blade from the heel")
    start = in_range("support[0]", support[0], 0.0, length, "m")
    end = in_range("support[1]", support[1], 0.0, length, "m")
    if not end > start:
        raise InputError(f"support = ({start}, {end}) is invalid: allowed s_start < s_end "
                         "(the connector has a length)")
    return start, end


def rigid_frequencies(body: Body, blade: Blade, lip: Lip) -> tuple[float, float]:
    """The translation and yaw frequencies (Hz) of a rigid blade on the arm with a centred
    connector: ``sqrt(K_a / (m_b L + m_l L + m_a))`` and
    ``sqrt(K_a l_c^2 / 12 / ((m_b + m_l) L^3 / 12 + m_a l_c^2 / 12))`` (a check on the modes;
    the connector's springs spread evenly over its length)."""
    length, lc = blade.length, blade.connector_length
    mass = (body.mass + lip.mass) * length + body.arm_mass
    translation = math.sqrt(body.support_stiffness / mass) / (2 * math.pi)
    inertia = (body.mass + lip.mass) * length**3 / 12 + body.arm_mass * lc**2 / 12
    yaw = math.sqrt(body.support_stiffness * lc**2 / 12 / inertia) / (2 * math.pi)
    return translation, yaw


__all__ = ["Body", "check_body", "check_support", "rigid_frequencies", "support_extent"]


class DesignBody(enum.Enum):
    """The default of the design-based calls' ``body=``: the design's own body."""

    OWN = "the design's own body"


#: ``body=`` left out: the call uses ``design.body``.
OWN_BODY = DesignBody.OWN

_D = TypeVar("_D")


def with_body(design: _D, body: Body | DesignBody | None) -> _D:
    """``design`` with ``body`` in place of its own (``None``: the paper's chain on a fixed
    base, with the design's lip), or ``design`` itself for :data:`OWN_BODY`: the ``body=`` of
    :func:`wiperrs.run`, :func:`wiperrs.sweep`, the chatter calls and the optimiser."""
    if body is OWN_BODY:
        return design
    body = check_body(body)
    if not is_dataclass(design) or isinstance(design, type) or not hasattr(design, "body"):
        raise InputError(f"design must be a wiperrs.Design, got {type(design).__name__}")
    return replace(design, body=body)
