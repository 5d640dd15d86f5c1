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


def _travel_message(travel: float, node: int) -> str:
    return (f"lip travel {1e3 * travel:.3g} mm at node {node} exceeds the "
            f"{1e3 * reference.LIP_FLIP_TRAVEL:g} mm at which a lip flips over: "
            "beyond the linear lip model")


def _reversal_message(frac: float, node: int) -> str:
    return (f"slip reverses {100 * frac:.3g} % of the time at node {node} "
            f"(limit {100 * reference.SLIP_REVERSAL_LIMIT:g} %): stick-slip beyond "
            "the linear lip model")


def dynamics_warnings(x: FloatArray, slip: FloatArray | None,
                      nodes: FloatArray | np.ndarray) -> tuple[str, ...]:
    """Messages for a lip history beyond the linear lip: travel over the flip travel, slip
    reversed for longer than the limit. ``slip`` is the conveyor speed minus the lip velocity
    at each sample and node (``None``: not known, not checked)."""
    env = LipEnvelope(x.shape[1] if x.ndim == 2 else 0)
    env.update(x, slip)
    return env.messages(nodes)


#: Rows per block when a history is scanned: bounds the temporaries (2.5 MB for the 308
#: nodes of the reference, cache-sized) whatever the history's length.
_BLOCK_ROWS = 1024


class LipEnvelope:
    """The linear lip's bounds over a history seen in pieces (a wipe run's chunks, or one
    long history in blocks, so no temporary the size of the history is made): per column,
    the largest lip travel ``|x|`` and the first sample where it occurs, and how many samples
    had the slip reversed (``slip <= 0``).

    :meth:`messages` equals :func:`dynamics_warnings` of the whole history, node included
    (the first sample in row order where the largest travel occurs, as ``argmax`` finds it).
    :meth:`state` and :meth:`from_state` keep it exactly in a wipe store's checkpoint.
    """

    def __init__(self, columns: int) -> None:
        self.travel = np.full(columns, -1.0)
        self.first = np.zeros(columns, dtype=np.int64)
        self.reversed = np.zeros(columns, dtype=np.int64)
        self.rows = 0  # samples of travel seen
        self.slip_rows = 0  # samples of slip seen

    def update(self, x: FloatArray, slip: FloatArray | None = None) -> None:
        """Add samples ``(rows, columns)`` of lip travel and (optionally) slip, reversed
        where ``slip <= 0`` (a conveyor running forwards)."""
        for a in range(0, x.shape[0], _BLOCK_ROWS):
            self._travel(np.abs(x[a:a + _BLOCK_ROWS]), self.rows + a)
        self.rows += x.shape[0]
        if slip is not None:
            for a in range(0, slip.shape[0], _BLOCK_ROWS):
                self.reversed += np.count_nonzero(slip[a:a + _BLOCK_ROWS] <= 0.0, axis=0)
            self.slip_rows += slip.shape[0]

    def update_run(self, x: FloatArray, v: FloatArray, omega: FloatArray, radius: FloatArray,
                   body_x: FloatArray | None = None) -> None:
        """Add a run's samples: the travel is ``x`` (less ``body_x`` with a body) and the slip
        ``omega r - v``, formed block by block. The slip is reversed when it runs against
        the conveyor: ``slip <= 0`` while ``omega >= 0``, ``slip >= 0`` while ``omega < 0``
        (a wipe's return stroke is not stick-slip)."""
        for a in range(0, x.shape[0], _BLOCK_ROWS):
            b = a + _BLOCK_ROWS
            travel = x[a:b] if body_x is None else x[a:b] - body_x[a:b]
            self.update(travel)
            slip = omega[a:b, None] * radius[None, :]
            slip -= v[a:b]
            backward = omega[a:b] < 0.0
            against = slip <= 0.0
            if backward.any():
                np.greater_equal(slip, 0.0, out=against, where=backward[:, None])
            self.reversed += np.count_nonzero(against, axis=0)
            self.slip_rows += slip.shape[0]

    def _travel(self, block: FloatArray, row0: int) -> None:
        if block.size == 0:
            return
        peak = block.max(axis=0)  # a fast reduction; the rows only where a column grows
        better = np.flatnonzero(peak > self.travel)
        if better.size:
            self.travel[better] = peak[better]
            self.first[better] = row0 + np.argmax(block[:, better], axis=0)

    def messages(self, nodes: FloatArray | np.ndarray) -> tuple[str, ...]:
        """The messages (see :func:`dynamics_warnings`); ``nodes`` are the columns' node
        indices."""
        out = []
        if self.rows and self.travel.size:
            top = float(self.travel.max())
            cols = np.flatnonzero(self.travel == top)
            col = int(cols[np.argmin(self.first[cols])]) if cols.size else 0
            if top > reference.LIP_FLIP_TRAVEL:
                out.append(_travel_message(top, int(nodes[col])))
        if self.slip_rows and self.reversed.size:
            frac = self.reversed / self.slip_rows
            col = int(np.argmax(frac))
            if frac[col] > reference.SLIP_REVERSAL_LIMIT:
                out.append(_reversal_message(float(frac[col]), int(nodes[col])))
        return tuple(out)

    def state(self) -> dict[str, np.ndarray]:
        """The exact state, as named arrays (a checkpoint's ``validity.*``)."""
        return {"validity.travel": self.travel.copy(), "validity.first": self.first.copy(),
                "validity.reversed": self.reversed.copy(),
                "validity.rows": np.array([self.rows, self.slip_rows], dtype=np.int64)}

    @classmethod
    def from_state(cls, state: dict[str, np.ndarray], columns: int) -> LipEnvelope:
        """The envelope :meth:`state` saved (a fresh one where it holds none)."""
        env = cls(columns)
        if "validity.rows" in state:
            env.travel = np.array(state["validity.travel"], dtype=np.float64)
            env.first = np.array(state["validity.first"], dtype=np.int64)
            env.reversed = np.array(state["validity.reversed"], dtype=np.int64)
            env.rows, env.slip_rows = (int(n) for n in state["validity.rows"])
        return env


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
