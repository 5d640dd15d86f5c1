"""Static contact of the blade on the screen (beam on a unilateral Winkler foundation)."""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import _core, reference, validity
from .._common import checks, present
from .._common.types import FloatArray
from ..errors import ConvergenceError, InputError
from . import measures
from .blade import LOAD_RANGE, Blade
from .screen import Screen

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes


@dataclass(frozen=True, eq=False)
class Contact:
    """The contact force distribution of one blade on one screen.

    Attributes
    ----------
    s
        Node positions from the heel (m).
    force
        Contact force on each lip node (N); sums to ``load``.
    pressure
        Line pressure of the lip (N/m).
    initial_gap
        Gap between the unloaded blade, resting on the screen, and the screen (m).
    deflection
        Deflection of the backbone (m, positive away from the screen).
    in_contact
        Whether each node carries load.
    iterations
        Active-set iterations the solve took.
    warnings
        Where the result is outside the model's validity envelope, one line per bound crossed
        (:func:`wiperrs.validity.contact_warnings`); empty when it is inside.
        :func:`solve_contact` issues them as a :class:`wiperrs.ValidityWarning`.
    """

    s: FloatArray
    force: FloatArray
    pressure: FloatArray
    initial_gap: FloatArray
    deflection: FloatArray
    in_contact: NDArray[np.bool_]
    iterations: int
    blade: Blade
    screen: Screen
    load: float
    attachment: float
    warnings: tuple[str, ...] = field(default=())

    @property
    def compression(self) -> FloatArray:
        """Lip compression at each node (m, >= 0 where in contact): ``-deflection -
        initial_gap``."""
        out: FloatArray = -self.deflection - self.initial_gap
        return out

    @property
    def attachment_position(self) -> float:
        """Attachment point (m from the heel)."""
        return self.attachment * self.blade.length

    # Heel, centre and tip as an engineer reads them: see wiperrs.contact.measures.

    @property
    def heel_pressure(self) -> float:
        """Lip pressure at the heel, ``s = 0`` (N/m)."""
        return measures.point_pressures(self.s, self.pressure)[0]

    @property
    def centre_pressure(self) -> float:
        """Lip pressure at the middle of the blade, ``s = L/2`` (N/m; linear between nodes)."""
        return measures.point_pressures(self.s, self.pressure)[1]

    @property
    def tip_pressure(self) -> float:
        """Lip pressure at the tip, ``s = L`` (N/m)."""
        return measures.point_pressures(self.s, self.pressure)[2]

    def force_between(self, start: float, end: float) -> float:
        """Force carried by the lip between ``start`` and ``end`` (m from the heel), the
        integral of the pressure (N); the whole blade gives ``load``."""
        lo, hi = checks.finite("start", start), checks.finite("end", end)
        if not 0.0 <= lo < hi <= self.blade.length:
            raise InputError(f"(start, end) = ({lo}, {hi}) is invalid: allowed 0 <= start < end "
                             f"<= length = {self.blade.length}")
        return measures.force_between(self.s, self.pressure, lo, hi)

    @property
    def heel_force(self) -> float:
        """Force carried by the heel's end of the blade, its first :data:`END_FRACTION` of the
        length (N)."""
        return measures.region_forces(self.s, self.pressure)[0]

    @property
    def centre_force(self) -> float:
        """Force carried by the middle :data:`END_FRACTION` of the blade, centred on
        ``s = L/2`` (N)."""
        return measures.region_forces(self.s, self.pressure)[1]

    @property
    def tip_force(self) -> float:
        """Force carried by the tip's end of the blade, its last :data:`END_FRACTION` of the
        length (N)."""
        return measures.region_forces(self.s, self.pressure)[2]

    @property
    def contact_fraction(self) -> float:
        """Fraction of the nodes in contact."""
        return float(np.mean(self.in_contact))

    def plot(self, ax: Axes | None = None, *, label: str | None = None, **kwargs: Any) -> Axes:
        """Plot the line pressure along the blade (N/m against m), the arm connector shaded
        (and named in the legend)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
        ax.plot(self.s, self.pressure, label=label, **kwargs)
        half = 0.5 * self.blade.connector_length
        if half > 0:
            ax.axvspan(self.attachment_position - half, self.attachment_position + half,
                       color="0.9", zorder=0, lw=0, label="arm connector")
        ax.set_xlabel("position from heel s (m)")
        ax.set_ylabel("lip pressure (N/m)")
        ax.set_xlim(0.0, self.blade.length)
        ax.set_ylim(bottom=0.0)
        ax.legend(fontsize="small", loc="lower center")
        return ax

    def __repr__(self) -> str:
        b = self.blade
        n_in = int(np.count_nonzero(self.in_contact))
        header = (f"<wiperrs.Contact: {b.n_nodes} nodes on {present.num(b.length)} m, "
                  f"load {present.num(self.load)} N at s = "
                  f"{present.num(self.attachment_position)} m (attachment "
                  f"{present.num(self.attachment)})>")
        share = f"{100 * measures.END_FRACTION:g} %"
        peak = int(np.argmax(self.force))
        return present.block(header, [
            # Region sums and nodal values are different quantities: one row each, named.
            ("regions' force (N)", f"heel {present.num(self.heel_force)}, middle "
                                   f"{present.num(self.centre_force)}, tip "
                                   f"{present.num(self.tip_force)} (each on {share} of the "
                                   "length)"),
            ("nodal force (N)", f"largest {present.num(self.force[peak])} at node {peak}, "
                                f"total {present.num(self.force.sum())}"),
            ("pressure (N/m)", f"heel {present.num(self.heel_pressure)}, centre "
                               f"{present.num(self.centre_pressure)}, tip "
                               f"{present.num(self.tip_pressure)}; "
                               f"{present.span(self.pressure)} along the blade"),
            ("deflection (m)", present.span(self.deflection)),
            ("in contact", f"{n_in} of {b.n_nodes} nodes ({100 * self.contact_fraction:.0f} %)"),
            ("screen", present.screen_text(self.screen)),
            ("iterations", str(self.iterations)),
        ])

    def to_xarray(self) -> xr.Dataset:
        """The distributions as an :class:`xarray.Dataset` over ``node``.

        Coordinates ``node`` (index from the heel) and ``s`` (m); variables ``force`` (N),
        ``pressure`` (N/m), ``initial_gap`` and ``deflection`` (m), ``in_contact``, the
        blade's ``precurvature`` (1/m) and the screen (``screen_curvature`` in 1/m or
        ``screen_height`` in m), each with ``attrs["units"]``. The dataset's attributes hold
        ``load`` (N), ``attachment``, ``iterations``, the blade (``blade.ei``, ...) and
        ``wiperrs_version``.

        Examples
        --------
        >>> import wiperrs
        >>> c = wiperrs.solve_contact(wiperrs.Blade.reference(), wiperrs.Screen.arc(0.5), 15.0)
        >>> ds = c.to_xarray()
        >>> dict(ds.sizes), ds["force"].attrs["units"]
        ({'node': 308}, 'N')
        >>> round(float(ds["force"].sum()), 6)
        15.0
        """
        kind, screen = self.screen.resolve(self.blade.n_nodes)
        screen_var = (("node",), screen, "1/m", "screen curvature along the blade line") \
            if kind == "curvature" else (("node",), screen, "m", "screen height under the node")
        data = {
            **_distribution_vars(self, ("node",)),
            "precurvature": (("node",), self.blade.precurvature_array(), "1/m",
                             "unloaded blade curvature"),
            f"screen_{'curvature' if kind == 'curvature' else 'height'}": screen_var,
        }
        attrs = {"title": "wiperrs contact", "load": float(self.load),
                 "attachment": float(self.attachment), "iterations": int(self.iterations),
                 **present.flat_attrs("blade", _blade_fields(self.blade))}
        return present.new_dataset(data, _node_coords(self.s), attrs)


def _blade_args(blade: Blade) -> dict[str, Any]:
    return {
        "length": blade.length,
        **core_ei(blade),
        "connector_length": blade.connector_length,
        "connector_stiffness_factor": blade.connector_stiffness_factor,
        "foundation_stiffness": blade.foundation_stiffness,
        "precurvature": blade.precurvature_array(),
    }


def _node_coords(s: FloatArray) -> dict[str, tuple[Any, ...]]:
    return {"node": (("node",), np.arange(s.shape[0]), "1", "node index, 0 = heel"),
            "s": (("node",), s, "m", "position along the blade from the heel")}


def _blade_fields(blade: Blade) -> dict[str, Any]:
    """The blade's scalar fields (its pre-curvature goes in a variable)."""
    # A profiled EI goes in as its per-element array (a 1-D attribute), "ei" its mean.
    return {k: v for k, v in _blade_args(blade).items() if k != "precurvature"} | {
        "n_nodes": blade.n_nodes, "heel_radius": blade.heel_radius}


def _distribution_vars(c: Contact | ContactSet,
                       dims: tuple[str, ...]) -> dict[str, tuple[Any, ...]]:
    return {
        "force": (dims, c.force, "N", "contact force on the lip node"),
        "pressure": (dims, c.pressure, "N/m", "line pressure of the lip"),
        "initial_gap": (dims, c.initial_gap, "m", "gap of the unloaded blade to the screen"),
        "deflection": (dims, c.deflection, "m", "backbone deflection, positive away from the "
                       "screen"),
        "in_contact": (dims, c.in_contact, "1", "whether the node carries load"),
    }


#: Assembled solvers kept per blade (by attachment point); a sweep over attachments keeps at
#: most this many per blade, dropping the least recently used.
_SOLVERS_PER_BLADE = 16
#: Guards every blade's solver cache: a lookup, an insertion and an eviction are each one
#: step under it, so threads sharing a blade never see a half-updated cache (without it, two
#: threads evicting together popped the same key: KeyError, and the cache outgrew its bound).
#: A solver is built outside it, so threads building solvers do not wait for each other.
_SOLVERS_LOCK = threading.Lock()


def _solver(blade: Blade, attachment: float) -> _core.ContactSolver:
    """The blade's assembled solver for this attachment point, built once and kept on the
    (immutable) blade, so repeated solves skip assembly and the full-contact factorisation."""
    with _SOLVERS_LOCK:
        cache: OrderedDict[float, _core.ContactSolver] = blade.__dict__.setdefault(
            "_solvers", OrderedDict())
        solver = cache.get(attachment)
        if solver is not None:
            cache.move_to_end(attachment)
            return solver
    built = _core.ContactSolver(
        length=blade.length, n_nodes=blade.n_nodes, **core_ei(blade),
        connector_length=blade.connector_length,
        connector_stiffness_factor=blade.connector_stiffness_factor,
        foundation_stiffness=blade.foundation_stiffness, attachment=attachment)
    with _SOLVERS_LOCK:
        # Another thread may have built the same one meanwhile: keep the first.
        solver = cache.setdefault(attachment, built)
        cache.move_to_end(attachment)
        while len(cache) > _SOLVERS_PER_BLADE:
            cache.popitem(last=False)
    return solver


def core_ei(blade: Blade) -> dict[str, Any]:
    """The blade's EI as the core's solvers take it: a scalar ``ei``, or per element as
    ``ei_profile`` (with its mean as the unused scalar)."""
    if not blade.ei_profiled:
        return {"ei": float(blade.ei)}
    ei = blade.ei_array()
    return {"ei": float(np.mean(ei)), "ei_profile": np.ascontiguousarray(ei)}


def check_load(load: Any) -> float:
    """An arm load (N) in the physically meaningful :data:`~wiperrs.contact.blade.LOAD_RANGE`
    (cars use 5–30 N)."""
    return checks.in_range("load", load, *LOAD_RANGE, "N")


#: The beam-on-foundation length over the node spacing, ``(4 EI/k_f)^(1/4) / ds``, that the
#: contact solve accepts. Below 1 a load does not spread to the next node: the nodes do not
#: resolve the beam (the active set then cycles without converging). Above 2000 the assembled
#: system's conditioning, about this ratio to the fourth power, passes 1e13 and the force
#: balance loses digits (measured: 3.5e-13 at 550, 9e-9 at 1800, 1e-2 at 3700, and no
#: answer at all near 9000); the reference blade has 56 (2000 is about 11,000 nodes).
RESOLUTION_RANGE = (1.0, 2000.0)


def check_resolution(blade: Blade) -> None:
    """Refuse a blade whose node spacing cannot resolve (or whose arithmetic cannot hold) the
    contact solve: :data:`RESOLUTION_RANGE` bounds ``(4 EI/k_f)^(1/4) / ds``."""
    ratio = blade.characteristic_length() / blade.ds
    lo, hi = RESOLUTION_RANGE
    if lo <= ratio <= hi:
        return
    # The node count that brings the ratio back into the range, if any within the limits.
    target = lo if ratio < lo else hi
    nodes = int(np.ceil(blade.length * target / blade.characteristic_length())) + 1
    fix = (f"use n_nodes >= {nodes}" if ratio < lo else f"use n_nodes <= {max(nodes - 1, 3)}"
           ", or a stiffer lip (foundation_stiffness) or softer backbone (ei)")
    raise InputError(
        f"blade: the beam-on-foundation length (4 ei/foundation_stiffness)^(1/4) = "
        f"{blade.characteristic_length():.4g} m is {ratio:.6g} node spacings (ds = "
        f"{blade.ds:.4g} m): allowed {lo:g} to {hi:g} for a contact solve ("
        + ("a load would not spread to the next node" if ratio < lo
           else "the solve would lose its force balance to round-off") + f"); {fix}")


def _batch_warnings(blade: Blade, deflection: NDArray[np.float64], gap: NDArray[np.float64],
                    in_contact: NDArray[np.bool_]) -> tuple[str, ...]:
    """:func:`contact_warnings` of every row (screen) of a batch, each prefixed
    ``screens[i]:``, and one :class:`ValidityWarning` summarising them."""
    # The bounds, vectorised, pick the rows to describe (usually none).
    rows = np.flatnonzero(
        ((-deflection - gap).max(axis=1) > reference.LIP_HEIGHT)
        | (np.abs(deflection).max(axis=1) > validity.MAX_DEFLECTION_FRACTION * blade.length)
        | (in_contact.sum(axis=1) < min(validity.MIN_LOADED_NODES, blade.n_nodes)))
    notes = tuple(f"screens[{k}]: {note}" for k in rows.tolist()
                  for note in contact_warnings(blade, deflection[k], gap[k], in_contact[k]))
    if notes:
        validity.warn((f"{rows.size} of {deflection.shape[0]} contact results are outside "
                       f"the validity envelope (ContactSet.warnings lists them); the first: "
                       f"{notes[0]}",), "solve_contact_many", stacklevel=4)
    return notes


def _check(blade: Blade, load: float, attachment: float) -> tuple[float, float]:
    if not isinstance(blade, Blade):
        raise InputError(f"blade must be a wiperrs.Blade, got {type(blade).__name__}")
    check_resolution(blade)
    return check_load(load), checks.in_open_interval("attachment", attachment, 0.0, 1.0)


#: Relative error of the force and moment balance above which a solve is an error, not an
#: answer (the core balances to about 1e-13; this catches a solve that lost its accuracy).
BALANCE_TOLERANCE = 1e-6


def _check_balance(force: NDArray[np.float64], s: FloatArray, load: float, lever: float,
                   where: str = "") -> None:
    """Raise :class:`ConvergenceError` where the forces do not balance the load in force and
    moment about the heel (rows of a 2-D ``force`` are separate solves)."""
    length = float(s[-1])
    if force.ndim == 1:  # one solve: two reductions and scalar arithmetic (the common call)
        f_one = abs(float(force.sum()) - load) / load
        m_one = abs(float(force @ s) - load * lever) / (load * length)
        if max(f_one, m_one) <= BALANCE_TOLERANCE:
            return
    rows = np.atleast_2d(force)
    f_err = np.abs(rows.sum(axis=1) - load) / load
    m_err = np.abs(rows @ s - load * lever) / (load * length)
    worst = np.maximum(f_err, m_err)
    bad = np.flatnonzero(~(worst <= BALANCE_TOLERANCE))
    if bad.size:
        k = int(bad[0])
        label = f"{where}[{k}]: " if where else ""
        raise ConvergenceError(
            f"{label}the contact solve lost its balance: forces sum to {rows[k].sum():.10g} N "
            f"against the load {load:g} N and their moment misses the load's by a relative "
            f"{m_err[k]:.3g} (allowed {BALANCE_TOLERANCE:g}); the blade's numbers are too far "
            "apart for float64")


def contact_warnings(blade: Blade, deflection: FloatArray, gap: FloatArray,
                     in_contact: NDArray[np.bool_]) -> tuple[str, ...]:
    """:func:`wiperrs.validity.contact_warnings` of one contact result."""
    return validity.contact_warnings(-deflection - gap, deflection, in_contact, blade.length)


def solve_contact(blade: Blade, screen: Screen, load: float, attachment: float = 0.5) -> Contact:
    """Contact force on each lip node of ``blade`` pressed on ``screen``.

    Parameters
    ----------
    blade
        The blade (backbone, connector, lip foundation, pre-curvature).
    screen
        The screen along the blade line.
    load
        Arm load (N, > 0), pushing the blade onto the screen at the attachment point.
    attachment
        Attachment point as a fraction of the length from the heel, in (0, 1); the connector
        is centred on it and the pivot passes no moment.

    Returns
    -------
    Contact
        The distribution; ``force.sum() == load`` and ``(force * s).sum() == load * s_a`` to
        round-off.

    Examples
    --------
    >>> import wiperrs
    >>> blade = wiperrs.Blade.reference()
    >>> contact = wiperrs.solve_contact(blade, wiperrs.Screen.arc(0.5), load=15.0)
    >>> round(float(contact.force.sum()), 9)
    15.0
    >>> moment = (contact.force * contact.s).sum() - 15.0 * contact.attachment_position
    >>> bool(abs(moment) < 1e-9)
    True
    >>> contact.force.shape, contact.pressure.shape
    ((308,), (308,))
    """
    load, attachment = _check(blade, load, attachment)
    if not isinstance(screen, Screen):
        raise InputError(f"screen must be a wiperrs.Screen, got {type(screen).__name__}")
    kind, values = screen.resolve(blade.n_nodes)
    force, pressure, deflection, gap, in_contact, iterations = _solver(blade, attachment).solve(
        precurvature=blade.precurvature_array(), screen_kind=kind, screen=values, load=load)
    _check_balance(force, blade.s, load, attachment * blade.length)
    notes = validity.warn(contact_warnings(blade, deflection, gap, in_contact), "solve_contact")
    return Contact(
        s=blade.s, force=force, pressure=pressure, initial_gap=gap, deflection=deflection,
        in_contact=in_contact, iterations=iterations, blade=blade, screen=screen, load=load,
        attachment=attachment, warnings=notes,
    )


@dataclass(frozen=True, eq=False)
class ContactSet:
    """Contact distributions of one blade on many screens (rows = screens)."""

    s: FloatArray
    force: FloatArray
    pressure: FloatArray
    initial_gap: FloatArray
    deflection: FloatArray
    in_contact: NDArray[np.bool_]
    iterations: NDArray[np.uint64]
    blade: Blade
    load: float
    attachment: float
    #: Validity-envelope messages, each starting ``screens[i]:`` (see
    #: :func:`contact_warnings`); :func:`solve_contact_many` emits one
    #: :class:`wiperrs.ValidityWarning` summarising them.
    warnings: tuple[str, ...] = field(default=())

    def __len__(self) -> int:
        return int(self.force.shape[0])

    def __repr__(self) -> str:
        b = self.blade
        n_in = np.count_nonzero(self.in_contact, axis=1)
        header = (f"<wiperrs.ContactSet: {len(self)} screens × {b.n_nodes} nodes on "
                  f"{present.num(b.length)} m, load {present.num(self.load)} N at attachment "
                  f"{present.num(self.attachment)}>")
        return present.block(header, [
            # Nodal forces, named as such (Contact.heel_force is a region's sum).
            ("heel node's force (N)", present.span(self.force[:, 0])),
            ("tip node's force (N)", present.span(self.force[:, -1])),
            ("largest nodal force (N)", present.span(self.force.max(axis=1))),
            ("pressure (N/m)", present.span(self.pressure)),
            ("nodes in contact", f"{present.span(n_in)} of {b.n_nodes}"),
            ("iterations", present.span(self.iterations)),
        ])

    def to_xarray(self) -> xr.Dataset:
        """The distributions as an :class:`xarray.Dataset` over ``(screen, node)``.

        As :meth:`Contact.to_xarray`, with a leading ``screen`` dimension (the order of the
        screens given) and ``iterations`` per screen.

        Examples
        --------
        >>> import wiperrs
        >>> screens = [wiperrs.Screen.arc(k) for k in (0.2, 0.5)]
        >>> many = wiperrs.solve_contact_many(wiperrs.Blade.reference(), screens, 15.0)
        >>> dict(many.to_xarray().sizes)
        {'screen': 2, 'node': 308}
        """
        dims = ("screen", "node")
        data = {**_distribution_vars(self, dims),
                "iterations": (("screen",), self.iterations, "1", "active-set iterations"),
                "precurvature": (("node",), self.blade.precurvature_array(), "1/m",
                                 "unloaded blade curvature")}
        coords = {**_node_coords(self.s),
                  "screen": (("screen",), np.arange(len(self)), "1", "screen index")}
        attrs = {"title": "wiperrs contact set", "load": float(self.load),
                 "attachment": float(self.attachment),
                 **present.flat_attrs("blade", _blade_fields(self.blade))}
        return present.new_dataset(data, coords, attrs)



def solve_contact_many(
    blade: Blade,
    screens: Sequence[Screen],
    load: float,
    attachment: float = 0.5,
    *,
    n_threads: int | None = None,
) -> ContactSet:
    """Contact of one blade on many screens at once, in parallel in the Rust core.

    All screens must be of one kind (all curvatures or all heights). Results are identical to
    calling :func:`solve_contact` on each screen, whatever ``n_threads`` is (``None``: all
    cores; else 1 to 4 per core).

    Parameters
    ----------
    blade
        The blade.
    screens
        The screens (at least one), all curvatures or all heights.
    load
        Arm load (N, > 0).
    attachment
        Attachment point as a fraction of the length from the heel, in (0, 1).
    n_threads
        Threads of the core's pool (``None``: all cores); the results do not depend on it.

    Returns
    -------
    ContactSet
        One row per screen, in the order given.

    Examples
    --------
    >>> import numpy as np
    >>> import wiperrs
    >>> blade = wiperrs.Blade.reference()
    >>> screens = [wiperrs.Screen.arc(k) for k in (0.2, 0.5, 0.8)]
    >>> many = wiperrs.solve_contact_many(blade, screens, 15.0)
    >>> len(many), many.force.shape
    (3, (3, 308))
    >>> np.round(many.force.sum(axis=1), 9).tolist()
    [15.0, 15.0, 15.0]
    >>> one = wiperrs.solve_contact(blade, screens[1], 15.0)
    >>> bool(np.array_equal(many.force[1], one.force))
    True
    """
    load, attachment = _check(blade, load, attachment)
    if isinstance(screens, (str, bytes, Screen)) or not isinstance(screens, Sequence):
        raise InputError(f"screens must be a sequence of wiperrs.Screen, got "
                         f"{type(screens).__name__}")
    if len(screens) == 0:
        raise InputError("screens must hold at least one Screen")
    # Before any screen is resolved: per node its row of the stack, the core's results and
    # the validity check's temporaries (about 80 bytes), per screen its Python objects.
    checks.allocation(f"solve_contact_many over {len(screens)} screens of {blade.n_nodes} nodes",
                      len(screens), 80 * blade.n_nodes + 256, "solve fewer screens per call")
    resolved = []
    for i, screen in enumerate(screens):
        if not isinstance(screen, Screen):
            raise InputError(f"screens[{i}] must be a wiperrs.Screen, got {type(screen).__name__}")
        resolved.append(screen.resolve(blade.n_nodes))
    kinds = {k for k, _ in resolved}
    if len(kinds) != 1:
        raise InputError("screens must all be of one kind (curvature or heights), got both")
    threads = checks.n_threads(n_threads)
    # Row by row into one array, not np.stack: for tens of thousands of screens the stack is
    # one uninterruptible copy of a few hundred MB (0.3-0.8 s measured), past which a Ctrl-C
    # waits; a Python loop of row copies costs about as much and sees the signal between rows.
    stack = np.empty((len(resolved), blade.n_nodes))
    for i, (_, values) in enumerate(resolved):
        stack[i] = values
    force, pressure, deflection, gap, in_contact, iterations = _core.solve_contact_many(
        **_blade_args(blade), screen_kind=kinds.pop(), screens=stack, load=load,
        attachment=attachment, n_threads=threads,
    )
    _check_balance(force, blade.s, load, attachment * blade.length, where="screens")
    notes = _batch_warnings(blade, deflection, gap, in_contact)
    return ContactSet(
        s=blade.s, force=force, pressure=pressure, initial_gap=gap, deflection=deflection,
        in_contact=in_contact, iterations=iterations, blade=blade, load=load,
        attachment=attachment, warnings=notes,
    )
