"""Where the models stop describing a real blade, and the warnings results carry beyond it.

The lip chain is linear in the lip's travel: a real lip flips over at a tip travel of the order
of a millimetre (:data:`wiperrs.reference.LIP_FLIP_TRAVEL`), and a node that slides backwards
for a noticeable part of the time (slip reversed, :data:`wiperrs.reference.SLIP_REVERSAL_LIMIT`)
is in stick–slip that a linear lip spring does not describe. The static contact is a Winkler
lip that cannot be compressed beyond its height (:data:`wiperrs.reference.LIP_HEIGHT`), and a
blade held on a handful of nodes is no longer wiping. Results beyond these limits are still
returned (they are what the equations give), but each carries a message in its ``warnings``
attribute and a :class:`~wiperrs.errors.ValidityWarning` is issued, so that they are never
reported as predictions by accident.
"""

from __future__ import annotations

import contextlib
import warnings as _warnings
from collections.abc import Iterator
from typing import Any

import numpy as np

from . import reference
from ._common.types import FloatArray
from .errors import ValidityWarning

#: Fewest nodes that must carry the load (or every node of a shorter blade): fewer is a point
#: contact the node spacing does not resolve (an attachment at 0.001 puts the load on two
#: nodes and reports a deflection of hundreds of metres).
MIN_LOADED_NODES = 5
#: Largest backbone deflection as a fraction of the blade length: at half the length the
#: slopes are of order 1 rad, far outside the small-slope beam theory of the contact solve
#: (the reference deflects about a tenth of its length, most of it its pre-curvature
#: flattened).
MAX_DEFLECTION_FRACTION = 0.5


def lip_travel(x: FloatArray) -> tuple[float, int]:
    """The largest lip travel ``max |x|`` (m) of a history ``(samples, nodes)`` and the column
    where it occurs."""
    flat = int(np.argmax(np.abs(x)))
    return float(np.abs(x).flat[flat]), flat % x.shape[1]


def slip_reversal(slip: FloatArray) -> tuple[float, int]:
    """The largest fraction of the samples with reversed slip (``slip <= 0``) over the nodes
    of a slip history ``(samples, nodes)``, and the column where it occurs."""
    frac = np.mean(slip <= 0.0, axis=0)
    col = int(np.argmax(frac))
    return float(frac[col]), col


def dynamics_warnings(x: FloatArray, slip: FloatArray | None,
                      nodes: FloatArray | np.ndarray) -> tuple[str, ...]:
    """Messages for a lip history beyond the linear lip: travel over the flip travel, slip
    reversed for longer than the limit. ``slip`` is the conveyor speed minus the lip velocity
    at each sample and node (``None``: not known, not checked)."""
    out = []
    if x.size:
        travel, col = lip_travel(x)
        if travel > reference.LIP_FLIP_TRAVEL:
            out.append(f"lip travel {1e3 * travel:.3g} mm at node {int(nodes[col])} exceeds the "
                       f"{1e3 * reference.LIP_FLIP_TRAVEL:g} mm at which a lip flips over: "
                       "beyond the linear lip model")
    if slip is not None and slip.size:
        frac, col = slip_reversal(slip)
        if frac > reference.SLIP_REVERSAL_LIMIT:
            out.append(f"slip reverses {100 * frac:.3g} % of the time at node {int(nodes[col])} "
                       f"(limit {100 * reference.SLIP_REVERSAL_LIMIT:g} %): stick-slip beyond "
                       "the linear lip model")
    return tuple(out)


def contact_warnings(compression: FloatArray, deflection: FloatArray, in_contact: np.ndarray,
                     length: float) -> tuple[str, ...]:
    """Messages for a contact beyond its models: lip compression over the lip height
    (:data:`wiperrs.reference.LIP_HEIGHT`), backbone deflection over
    :data:`MAX_DEFLECTION_FRACTION` of the blade ``length`` (m), or the load held on fewer than
    :data:`MIN_LOADED_NODES` nodes."""
    out = []
    worst = float(compression.max()) if compression.size else 0.0
    if worst > reference.LIP_HEIGHT:
        out.append(f"lip compression {1e3 * worst:.3g} mm exceeds the "
                   f"{1e3 * reference.LIP_HEIGHT:g} mm lip height: the lip is crushed, beyond "
                   "the Winkler lip model")
    sag = max(float(deflection.max()), -float(deflection.min())) if deflection.size else 0.0
    if sag > MAX_DEFLECTION_FRACTION * length:
        out.append(f"backbone deflection {sag:.4g} m is beyond {MAX_DEFLECTION_FRACTION:g} of "
                   f"the blade length ({MAX_DEFLECTION_FRACTION * length:.4g} m): outside the "
                   "small-slope beam theory of the solve")
    held = int(np.count_nonzero(in_contact))
    need = min(MIN_LOADED_NODES, in_contact.size)
    if held < need:
        out.append(f"only {held} node(s) carry the load (fewer than {need}): a point contact "
                   "the node spacing does not resolve")
    return tuple(out)


def warn(messages: tuple[str, ...], what: str, *, stacklevel: int = 3) -> tuple[str, ...]:
    """Issue one :class:`ValidityWarning` listing ``messages`` (nothing if there are none), and
    return them (what goes in the result's ``warnings``). ``stacklevel`` 3 points at the
    caller of the public function that calls this."""
    if messages:
        _warnings.warn(f"{what}: " + "; ".join(messages), ValidityWarning,
                       stacklevel=stacklevel)
    return messages


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """Within it, :class:`ValidityWarning` is not issued (the results still carry their
    ``warnings``): for studies that collect and report them together. Warning filters are
    process-wide, so this also covers runs on worker threads started inside it."""
    with _warnings.catch_warnings():
        _warnings.simplefilter("ignore", ValidityWarning)
        yield


# --------------------------------------------------------------- the reference's ranges


def _lip_damping_ratio(lip: Any) -> float:
    """The lip's damping ratio at its own frequency, ``c / (2 sqrt(k m))``."""
    return float(lip.damping / (2.0 * np.sqrt(lip.stiffness * lip.mass)))


def _body_damping_ratio(body: Any, length: float) -> float:
    """The body's mass-proportional damping ratio at its first free-free bending mode
    (:data:`wiperrs.reference.BODY_DAMPING`)."""
    omega1 = (4.7300408 / length) ** 2 * np.sqrt(body.bending_stiffness / body.mass)
    return float(body.damping / (2.0 * body.mass * omega1))


def _support_damping_ratio(body: Any, length: float) -> float:
    """The arm-blade translation's damping ratio (:data:`wiperrs.reference.ARM_DAMPING`)."""
    moving = body.mass * length + body.arm_mass
    stiff = body.support_stiffness
    return float(body.support_damping / (2.0 * np.sqrt(stiff * moving))) if stiff > 0 else 0.0


def _design_values(design: Any) -> dict[str, Any]:
    """The design's value of each :data:`wiperrs.reference.TABLE` name with a range (the lip
    tip's mass only with a body, where the lip is the tip)."""
    blade, lip, body = design.blade, design.lip, design.body
    out: dict[str, Any] = {
        "blade.ei": blade.ei, "blade.connector_length": blade.connector_length,
        "blade.connector_stiffness_factor": blade.connector_stiffness_factor,
        "blade.foundation_stiffness": blade.foundation_stiffness,
        "blade.heel_radius": blade.heel_radius, "lip.stiffness": lip.stiffness,
        "lip.damping_ratio": _lip_damping_ratio(lip),
        "lip.coupling_stiffness": lip.coupling_stiffness, "omega": abs(design.omega),
    }
    if body is not None:
        out.update({
            "lip.tip_mass": lip.mass, "body.mass": body.mass,
            "body.bending_stiffness": body.bending_stiffness,
            "body.damping_ratio": _body_damping_ratio(body, blade.length),
            "body.support_stiffness": body.support_stiffness, "body.arm_mass": body.arm_mass,
            "body.support_damping_ratio": _support_damping_ratio(body, blade.length),
            "body.mode_cutoff": body.mode_cutoff,
        })
    return out


def design_warnings(design: Any) -> tuple[str, ...]:
    """Messages for a design's values outside the ranges :data:`wiperrs.reference.TABLE`
    states (the ranges the study checked its findings over): each names the value and the
    range. Physical limits are checked where the values are set (an ``InputError``); these
    values are physical, but the study says nothing about them. The reference design and the
    paper's chain give none."""
    values = _design_values(design)
    out = []
    for entry in reference.TABLE:
        if entry.range is None or entry.name not in values:
            continue
        lo, hi = entry.range
        given = np.atleast_1d(np.asarray(values[entry.name], dtype=np.float64))
        outside = given[(given < lo * (1 - 1e-12)) | (given > hi * (1 + 1e-12))]
        if outside.size:
            shown = "|omega|" if entry.name == "omega" else entry.name
            out.append(f"{shown} = {float(outside[0]):.4g} {entry.unit} is outside the "
                       f"reference range {lo:.4g} to {hi:.4g} {entry.unit} ({entry.source}): "
                       "the study's findings were not checked there")
    return tuple(out)
