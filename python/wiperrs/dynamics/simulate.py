"""Lip dynamics: the chain of mass–spring–dampers on conveyors, and the blade in motion (a
body carrying the lip), integrated by the Rust core.

The paper's chain (``body=None``), for node ``i`` (displacement ``x_i`` in the wiping
direction)::

    m x_i'' + c x_i' + k x_i + k_c (2x_i - x_{i-1} - x_{i+1}) + c_c (2x_i' - x_{i-1}' - x_{i+1}')
        = mu(V_i - x_i') N_i,     V_i = omega(t) r_i,

with free ends (the end nodes have one neighbour) and per-node values from the per-length
:class:`~wiperrs.Lip`. With a :class:`~wiperrs.Body` the lip tip ``x`` is tied to the body
``y`` (see :mod:`wiperrs.dynamics.body`): node ``i`` stands for its cell of the blade
(``ds`` inside, ``ds/2`` at the ends, the weights of the contact forces), and the body is kept
in its modes up to :attr:`~wiperrs.Body.mode_cutoff`. See :func:`simulate`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _core, validity
from .._common import present
from .._common.checks import (
    allocation,
    array1,
    finite,
    flag,
    integer_at_least,
    is_scalar,
    node_indices,
    positive,
    real_array,
    sample_count,
    steps_per_sample,
)
from .._common.types import FloatArray
from ..errors import InputError
from .body import Body, check_body, check_support
from .friction import FrictionLaw, check_law
from .lip import Lip, node_length_checked

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes

#: ``omega``: a constant (rad/s, a step at t = 0), a table ``(times, values)`` or a callable.
Omega: TypeAlias = float | tuple[ArrayLike, ArrayLike] | Callable[[Any], Any]
#: ``normal_force``: per node (N), or a table ``(times, forces[times, nodes])``.
NormalForce: TypeAlias = ArrayLike | tuple[ArrayLike, ArrayLike]

Method = Literal["rk4", "dopri5"]
_METHODS = ("rk4", "dopri5")
_MIN_RTOL = 100 * float(np.finfo(np.float64).eps)
#: Largest absolute tolerance (m): the lip flips over at 1 mm of travel
#: (:data:`wiperrs.reference.LIP_FLIP_TRAVEL`), so a looser one controls no error at all.
MAX_ATOL = 1e-3
#: Most time steps of one run (``t_end / dt``): at the core's ~15 ns per node-step a billion
#: steps of the 308-node lip take over an hour (and of one node 15 s); a longer run is a wipe
#: run: :func:`wiperrs.simulate_wipe` streams it to a store in chunks and can be resumed.
MAX_STEPS = 1_000_000_000
#: The default step budget of dopri5 (tried steps): ten million, minutes of work at 308
#: nodes; a run that needs more is stiffer than the lip model is meant to be.
DOPRI5_MAX_STEPS = 10_000_000
_SHRINK = ("record fewer nodes (record=[...]), lower sample_rate or t_end, or use "
           "wiperrs.simulate_wipe with a store (it streams the samples to disk)")


@dataclass(frozen=True, eq=False)
class EnergyBalance:
    """The energy balance of a run at each sample time (J).

    ``stored - stored[0] = friction_work - dissipated`` up to the integration error (see
    :attr:`residual`).

    Attributes
    ----------
    friction_work
        Work done by friction on the lip since t = 0, ``∫ sum_i mu N_i x_i' dt``.
    dissipated
        Energy taken by the dampers since t = 0, ``∫ sum (c x'^2 + c_c (Δx')^2) dt`` (with a
        body also the tie ``c_l (x' - y')^2``, the body's own and the arm's damping).
    stored
        Kinetic plus elastic energy ``sum m x'^2/2 + k x^2/2 + k_c/2 sum (Δx)^2`` (with a
        body both layers' kinetic energy, the tie ``k_l (x - y)^2 / 2``, the bending and
        the arm's spring).
    """

    friction_work: FloatArray
    dissipated: FloatArray
    stored: FloatArray

    @property
    def residual(self) -> FloatArray:
        """``(stored - stored[0]) - (friction_work - dissipated)``: zero for an exact solution."""
        out: FloatArray = (self.stored - self.stored[0]) - (self.friction_work - self.dissipated)
        return out

    def __repr__(self) -> str:
        n = self.stored.shape[0]
        if n == 0:
            return "<wiperrs.EnergyBalance: no samples>"
        return present.block(f"<wiperrs.EnergyBalance: {n} samples, J>", [
            ("friction work", f"{present.num(self.friction_work[-1])} at the end"),
            ("dissipated", f"{present.num(self.dissipated[-1])} at the end"),
            ("stored", f"{present.span(self.stored)}, {present.num(self.stored[-1])} at the "
                       "end"),
            ("|residual|", f"max {present.num(np.max(np.abs(self.residual)))}"),
        ])


@dataclass(frozen=True, eq=False)
class Simulation:
    """One simulated run of the lip chain.

    Attributes
    ----------
    t
        Sample times (s), from 0 to the last sample time not after ``t_end``.
    x
        Displacements (m), shape ``(len(t), len(nodes))``.
    v
        Velocities (m/s), same shape.
    nodes
        The recorded node indices (columns of ``x`` and ``v``), 0 = heel.
    energy
        The energy balance, when asked for (``energy=True``), else ``None``.
    steps, rejected_steps
        Accepted and rejected integration steps (rejections: dopri5 only).
    isa
        The instruction set the core's kernels ran on (results do not depend on it).
    normal_force, radius, omega, lip, friction, t_end, dt, sample_rate, method, node_length,
    rtol, atol
        The inputs (``normal_force`` and ``radius`` as validated arrays; a force table as
        ``(times, forces)``).
    warnings
        Where the run leaves the linear lip model (:func:`wiperrs.validity.dynamics_warnings`;
        with a body the lip's travel is the tip's relative to the body): empty when it stays
        inside.
    body
        The body that carried the lip (``None``: the paper's chain).
    support
        Where the arm held the body, ``(s_start, s_end)`` (m from the heel; ``None`` without
        a body).
    body_x, body_v
        The body's displacement (m) and velocity (m/s) at the recorded nodes, the shape of
        ``x`` (``None`` without a body).
    body_modes
        The body modes the run kept (those up to ``body.mode_cutoff``; 0 without a body).
    """

    t: FloatArray
    x: FloatArray
    v: FloatArray
    nodes: NDArray[np.intp]
    energy: EnergyBalance | None
    steps: int
    rejected_steps: int
    isa: str
    normal_force: FloatArray | tuple[FloatArray, FloatArray]
    radius: FloatArray
    omega: Omega
    lip: Lip
    friction: FrictionLaw
    t_end: float
    dt: float
    sample_rate: float
    method: str
    node_length: float
    rtol: float
    atol: float
    warnings: tuple[str, ...] = ()
    body: Body | None = None
    support: tuple[float, float] | None = None
    body_x: FloatArray | None = None
    body_v: FloatArray | None = None
    body_modes: int = 0

    @property
    def n_nodes(self) -> int:
        """Number of nodes of the chain (recorded or not)."""
        return int(self.radius.shape[0])

    def column(self, node: int) -> int:
        """Column of ``x``/``v`` holding ``node`` (negative counts from the tip)."""
        n = self.n_nodes
        if not -n <= node < n:
            raise InputError(f"node = {node} is out of range: allowed -{n} to {n - 1}")
        node %= n
        hits = np.flatnonzero(self.nodes == node)
        if hits.size == 0:
            raise InputError(f"node {node} was not recorded (recorded: {self.nodes.tolist()})")
        return int(hits[0])

    def displacement(self, node: int) -> FloatArray:
        """Displacement history of one node (m)."""
        out: FloatArray = self.x[:, self.column(node)]
        return out

    def velocity(self, node: int) -> FloatArray:
        """Velocity history of one node (m/s)."""
        out: FloatArray = self.v[:, self.column(node)]
        return out

    def body_displacement(self, node: int) -> FloatArray:
        """The body's displacement history at one node (m); a run with a body only."""
        if self.body_x is None:
            raise InputError("this run has no body (the paper's chain): body_x is None")
        out: FloatArray = self.body_x[:, self.column(node)]
        return out

    @property
    def lip_travel(self) -> FloatArray:
        """The lip's travel on what carries it (m, the shape of ``x``): ``x - body_x`` with a
        body, ``x`` on the paper's fixed body. The flip-over limit applies to it."""
        if self.body_x is None:
            return self.x
        out: FloatArray = self.x - self.body_x
        return out

    def plot(
        self,
        nodes: Sequence[int] | None = None,
        ax: Axes | None = None,
        *,
        quantity: Literal["x", "v"] = "x",
        **kwargs: Any,
    ) -> Axes:
        """Plot displacement (mm) or velocity (mm/s) against time for some nodes.

        By default the heel, the centre and the tip (each when recorded; else the recorded
        nodes nearest them).
        """
        import matplotlib.pyplot as plt

        if quantity not in ("x", "v"):
            raise InputError(f"quantity = {quantity!r} is invalid: allowed 'x' or 'v'")
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
        n = self.n_nodes
        if nodes is None:
            if self.nodes.size == 0:
                raise InputError("no node was recorded")
            picks: list[int] = []
            for target in (0, (n - 1) // 2, n - 1):
                near = int(self.nodes[np.argmin(np.abs(self.nodes - target))])
                if near not in picks:
                    picks.append(near)
            nodes = picks
        names = {0: "heel", (n - 1) // 2: "centre", n - 1: "tip"}
        data = self.x if quantity == "x" else self.v
        for node in nodes:
            col = self.column(node)
            i = int(self.nodes[col])
            label = f"node {i}" + (f" ({names[i]})" if i in names else "")
            ax.plot(self.t, 1e3 * data[:, col], label=label, **kwargs)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("lip displacement (mm)" if quantity == "x" else "lip velocity (mm/s)")
        ax.legend()
        return ax

    def __repr__(self) -> str:
        n_t = self.t.shape[0]
        header = (f"<wiperrs.Simulation: {self.method}, {n_t} samples × {self.nodes.shape[0]} "
                  f"nodes, t = {present.span(self.t)} s at {present.num(self.sample_rate)} Hz>")
        steps = f"{self.steps} accepted"
        if self.method == "dopri5":
            steps += f", {self.rejected_steps} rejected (rtol {present.num(self.rtol)}, atol " \
                     f"{present.num(self.atol)})"
        else:
            steps += f" (dt {present.num(self.dt)} s)"
        energy = "not integrated" if self.energy is None else (
            "residual max " + present.num(np.max(np.abs(self.energy.residual))) + " J"
            if self.energy.stored.size else "no samples")
        return present.block(header, [
            ("x (m)", present.span(self.x)),
            ("v (m/s)", present.span(self.v)),
            ("nodes", present.node_list(self.nodes, self.n_nodes)),
            ("normal force (N)", present.span(self._force_rows()) + " per node"),
            ("omega (rad/s)", _omega_text(self.omega)),
            ("lip", present.lip_text(self.lip)),
            ("body", "none (the paper's chain)" if self.body is None else
             f"{present.body_text(self.body)}, held over s = {present.num(self.support[0])} to "  # type: ignore[index]
             f"{present.num(self.support[1])} m, {self.body_modes} modes kept"),  # type: ignore[index]
            ("friction", repr(self.friction)),
            ("steps", steps),
            ("energy", energy),
            ("isa", self.isa),
        ])

    def _force_rows(self) -> FloatArray:
        nf = self.normal_force
        return nf[1] if isinstance(nf, tuple) else nf

    def to_xarray(self) -> xr.Dataset:
        """The run as an :class:`xarray.Dataset` over ``(time, node)``.

        Coordinates ``time`` (s), ``node`` (the recorded node indices, 0 = heel), ``s`` (m
        from the heel, ``node * node_length``) and ``radius`` (m from the spindle);
        variables ``x`` (m), ``v`` (m/s), the ``normal_force`` per node (N; over
        ``force_time`` when it was a table) and, when integrated, the energy balance
        ``friction_work``, ``dissipated`` and ``stored`` (J over ``time``), each with
        ``attrs["units"]``. The dataset's attributes hold the method, time grid and
        tolerances, the step counts, ``omega`` (rad/s; ``"table"`` or ``"callable"``
        otherwise), the lip (``lip.mass``, ...), the friction law (``friction.law``,
        ``friction.g1``, ...) and ``wiperrs_version``.

        Examples
        --------
        >>> import wiperrs
        >>> design = wiperrs.Design.paper_chain().replace("t_end", 0.05)
        >>> sim = wiperrs.run(design, record=[0, -1]).simulation
        >>> ds = sim.to_xarray()
        >>> ds["x"].dims, ds["x"].attrs["units"], ds["s"].attrs["units"]
        (('time', 'node'), 'm', 'm')
        >>> ds.sizes["time"] == sim.t.size, ds["node"].values.tolist()
        (True, [0, 307])
        >>> bool(abs(float(ds["s"][-1]) - design.blade.length) < 1e-12)    # the tip
        True
        """
        rec = self.nodes
        nf = self.normal_force
        data: dict[str, tuple[Any, ...]] = {
            "x": (("time", "node"), self.x, "m", "lip displacement in the wiping direction"),
            "v": (("time", "node"), self.v, "m/s", "lip velocity in the wiping direction"),
        }
        coords: dict[str, tuple[Any, ...]] = {
            "time": (("time",), self.t, "s", "sample time"),
            "node": (("node",), rec, "1", "node index, 0 = heel"),
            "s": (("node",), rec * self.node_length, "m", "position along the blade from the "
                  "heel"),
            "radius": (("node",), self.radius[rec], "m", "distance from the wiper spindle"),
        }
        if isinstance(nf, tuple):
            coords["force_time"] = (("force_time",), nf[0], "s", "time of a force table row")
            data["normal_force"] = (("force_time", "node"), nf[1][:, rec], "N",
                                    "normal force on the node")
        else:
            data["normal_force"] = (("node",), nf[rec], "N", "normal force on the node")
        if self.body_x is not None and self.body_v is not None:
            data["body_x"] = (("time", "node"), self.body_x, "m",
                              "body displacement in the wiping direction")
            data["body_v"] = (("time", "node"), self.body_v, "m/s",
                              "body velocity in the wiping direction")
        if self.energy is not None:
            for name, text in (("friction_work", "work done by friction since t = 0"),
                               ("dissipated", "energy taken by the dampers since t = 0"),
                               ("stored", "kinetic plus elastic energy")):
                data[name] = (("time",), getattr(self.energy, name), "J", text)
        attrs = {
            "title": "wiperrs lip simulation", "method": self.method, "t_end": self.t_end,
            "dt": self.dt, "sample_rate": self.sample_rate, "rtol": self.rtol,
            "atol": self.atol, "node_length": self.node_length, "n_nodes": self.n_nodes,
            "steps": self.steps, "rejected_steps": self.rejected_steps, "isa": self.isa,
            "omega": _omega_attr(self.omega), **present.flat_attrs("lip", self.lip),
            **present.friction_attrs(self.friction),
        }
        if self.body is not None and self.support is not None:
            attrs.update(present.flat_attrs("body", self.body))
            attrs.update({"support_start": self.support[0], "support_end": self.support[1],
                          "body_modes": self.body_modes})
        return present.new_dataset(data, coords, attrs)


def _omega_text(omega: Omega) -> str:
    if callable(omega):
        return "a callable of t"
    if isinstance(omega, tuple):
        values = np.asarray(omega[1], dtype=np.float64)
        return f"table of {values.size} points, {present.span(values)}"
    return f"{present.num(omega)} (a step at t = 0)"


def _omega_attr(omega: Omega) -> float | str:
    if callable(omega):
        return "callable"
    if isinstance(omega, tuple):
        return "table"
    return float(omega)


def _lip(lip: Any) -> Lip:
    if not isinstance(lip, Lip):
        raise InputError(f"lip must be a wiperrs.Lip, got {type(lip).__name__}")
    return lip


#: Largest distance of a node from the spindle (m): wiper arms are under 2 m.
MAX_RADIUS = 100.0
#: Largest normal force on one node (N): the whole arm load (at most 1e4 N, see
#: :data:`wiperrs.contact.blade.LOAD_RANGE`) on a single node.
MAX_NODE_FORCE = 1e4


#: Largest |wiper angular speed| (rad/s): the fastest wipers (75 cycles/min over 110 degrees)
#: peak near 7.5 rad/s; 50 rad/s is 8 turns a second. A value beyond is no wipe (135 is
#: degrees per second typed as rad/s).
MAX_OMEGA = 50.0


def check_omega(name: str, value: Any) -> float:
    """A wiping angular speed (rad/s) within ``+-MAX_OMEGA``."""
    x = finite(name, value)
    if abs(x) > MAX_OMEGA:
        hint = (f" ({x:g} degrees per second would be {math.radians(x):.4g} rad/s)"
                if abs(math.radians(x)) <= MAX_OMEGA else "")
        raise InputError(f"{name} = {x:g} is invalid: allowed -{MAX_OMEGA:g} to {MAX_OMEGA:g} "
                         f"rad/s{hint}")
    return x


#: Largest conveyor speed ``|omega| r`` of :func:`simulate` (m/s): the chain is also driven far
#: beyond a wiper to check it (the closed-form tests slide at 1e4 m/s to keep the slip of one
#: sign); beyond 1e5 m/s nothing slides, and 1e308 rad/s overflows the state.
MAX_CONVEYOR_SPEED = 1e5


#: Largest initial displacement (m): a thousand times the lip's flip travel (1 mm); beyond it
#: the state is no lip (1e308 overflowed in the first step).
MAX_TRAVEL = 1.0


def _omega_range(name: str, values: FloatArray, times: FloatArray | None,
                 reach: float) -> None:
    """Every speed (rad/s) drives the conveyor at the farthest node (``reach`` m from the
    spindle) within :data:`MAX_CONVEYOR_SPEED`; the first beyond is named."""
    limit = MAX_CONVEYOR_SPEED / reach if reach > 0.0 else math.inf
    far = np.flatnonzero(np.abs(values) > limit)
    if far.size:
        i = int(far[0])
        when = "" if times is None else f" at t = {times[i]:g} s"
        raise InputError(f"{name} = {values[i]:g}{when} is invalid: allowed -{limit:.4g} to "
                         f"{limit:.4g} rad/s (a conveyor speed of at most "
                         f"{MAX_CONVEYOR_SPEED:g} m/s at radius {reach:g} m)")


def _radius(radius: ArrayLike) -> FloatArray:
    r = array1("radius", radius, max_abs=MAX_RADIUS)
    if r.size == 0:
        raise InputError("radius must hold at least one node")
    bad = np.flatnonzero(r < 0)
    if bad.size:
        raise InputError(
            f"radius[{bad[0]}] = {r[bad[0]]} is invalid: allowed >= 0 (distance from the spindle)"
        )
    return r


def _node_length(node_length: float | None, r: FloatArray) -> float:
    n = r.size
    if node_length is not None:
        return node_length_checked(node_length)
    if n == 1:
        raise InputError("node_length is required for a single node (the lip length it stands for)")
    ds = float(r[-1] - r[0]) / (n - 1)
    if not ds > 0:
        raise InputError(
            f"radius must increase from heel to tip to give the node spacing, got "
            f"radius[0] = {r[0]}, radius[-1] = {r[-1]}; or pass node_length"
        )
    gaps = np.diff(r)
    worst = float(np.max(np.abs(gaps - ds)))
    if worst > 1e-6 * ds:
        raise InputError(
            f"radius is not equally spaced (spacing {gaps.min():.6g} to {gaps.max():.6g} m); "
            "the chain needs equal node lengths: pass node_length explicitly"
        )
    return node_length_checked(ds)


def _forces(
    normal_force: NormalForce, n: int
) -> tuple[FloatArray | tuple[FloatArray, FloatArray], NDArray[np.float64], FloatArray | None]:
    """(as stored, 2-D rows for the core, times or None)."""
    if isinstance(normal_force, tuple):
        if len(normal_force) != 2:
            raise InputError(
                "normal_force as a tuple must be (times, forces[times, nodes]), "
                f"got {len(normal_force)} items"
            )
        times = array1("normal_force times", normal_force[0])
        if times.size == 0:
            raise InputError("normal_force times must hold at least one time")
        if np.any(np.diff(times) <= 0):
            i = int(np.flatnonzero(np.diff(times) <= 0)[0]) + 1
            raise InputError(
                f"normal_force times[{i}] = {times[i]} is not after times[{i - 1}] = "
                f"{times[i - 1]}: times must be strictly increasing")
        table = real_array("normal_force forces", normal_force[1])
        if table.ndim == 2 and table.shape[0] == times.size and table.shape[1] != n:
            raise InputError(mismatch(table.shape[1], n, "normal_force forces has {} columns"))
        if table.shape != (times.size, n):
            raise InputError(
                f"normal_force forces has shape {table.shape}, expected "
                f"({times.size}, {n}) (times, nodes)"
            )
        _check_forces(table)
        table.setflags(write=False)
        return (times, table), np.ascontiguousarray(table), times
    f = array1("normal_force", normal_force)
    if f.size != n:
        raise InputError(mismatch(f.size, n))
    _check_forces(f)
    return f, np.ascontiguousarray(f.reshape(1, n)), None


def mismatch(forces: int, nodes: int, what: str = "normal_force has {} values") -> str:
    """The message for forces and radii of different lengths: either may be the wrong one,
    so both are named."""
    return (f"{what.format(forces)} and radius {nodes}: both give one value per node, so "
            "their lengths must match")


def _check_forces(f: NDArray[np.float64]) -> None:
    bad = np.argwhere(~np.isfinite(f) | (f < 0) | (f > MAX_NODE_FORCE))
    if bad.size:
        idx = tuple(int(i) for i in bad[0])
        where = ", ".join(str(i) for i in idx)
        raise InputError(
            f"normal_force[{where}] = {f[idx]} is invalid: allowed 0 to {MAX_NODE_FORCE:g} N "
            "(zero where the lip has lifted)"
        )


def check_run_size(t_end: float, dt: float, sample_rate: float, recorded: int,
                   energy: bool = False, body: bool = False) -> int:
    """Refuse, before anything is allocated, a run whose output would not fit in memory
    (samples × recorded nodes × 16 bytes for x and v, 32 with the body's too, plus the times
    and the energy; against :func:`wiperrs._common.memory.memory_limit`) or whose
    step count is beyond :data:`MAX_STEPS`; returns the number of steps of ``dt``."""
    samples = sample_count("t_end", t_end, sample_rate)
    # t, x, v (and the body's x, v with a body) and the energy; the validity check after
    # the run works block by block, so the output is all that must fit.
    per_sample = 8 * ((4 if body else 2) * recorded + 1 + (3 if energy else 0))
    allocation(f"the output of {samples + 1} samples x {recorded} recorded nodes", samples + 1,
               per_sample, _SHRINK)
    steps = samples * steps_per_sample(dt, sample_rate)
    if steps > MAX_STEPS:
        raise InputError(f"t_end = {t_end} is invalid with dt = {dt}: {steps:.4g} time steps, "
                         f"allowed at most {MAX_STEPS:.0e} (about an hour for the reference "
                         "lip); raise dt (up to the stability limit, see stable_dt) or lower "
                         "t_end, or use wiperrs.simulate_wipe with a store for long runs")
    return steps


def _sample_callable(omega: Callable[[Any], Any], times: FloatArray) -> FloatArray:
    """omega at `times`: one vectorised call if the callable takes arrays, else one call per
    time."""
    values: NDArray[np.float64] | None = None
    try:
        out = real_array("omega(t)", omega(times))
        if out.shape == times.shape:
            values = out
        elif out.ndim == 0:
            values = np.full(times.shape, float(out))
    except Exception:  # not vectorised (or failing on arrays): called per time below
        values = None
    if values is None:
        values = np.empty(times.shape)
        for j, t in enumerate(times):
            try:
                values[j] = finite(f"omega({t})", omega(float(t)))
            except InputError as err:
                raise InputError(f"omega(t) did not return a real number: {err}") from None
            except Exception as err:
                # The user's callable failed: an input error of simulate, its cause chained.
                raise InputError(f"omega({t}) raised {type(err).__name__}: {err}") from err
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InputError(
            f"omega(t) = {values[bad[0]]} at t = {times[bad[0]]} is invalid: allowed finite values"
        )
    return np.ascontiguousarray(values)


def _omega(
    omega: Omega, n_steps: int, dt: float, reach: float
) -> tuple[str, FloatArray, FloatArray | None, float | None]:
    """(kind, values, times, spacing) for the core, every speed checked against the
    conveyor's limit at ``reach`` (m, the farthest node)."""
    kind, values, times, spacing = _omega_values(omega, n_steps, dt)
    grid = times if spacing is None else np.asarray(spacing * np.arange(values.size),
                                                    dtype=np.float64)
    _omega_range("omega" if kind == "constant" else "omega(t)" if spacing else "omega values",
                 values, None if kind == "constant" else grid, reach)
    return kind, values, times, spacing


def _omega_values(
    omega: Omega, n_steps: int, dt: float
) -> tuple[str, FloatArray, FloatArray | None, float | None]:
    if callable(omega):
        spacing = 0.5 * dt
        allocation(f"omega(t) sampled at {2 * n_steps + 1} times (every dt/2)",
                   2 * n_steps + 1, 16, "raise dt or give omega as a (times, values) table")
        grid = np.arange(2 * n_steps + 1, dtype=np.float64) * spacing
        return "uniform", _sample_callable(omega, grid), None, spacing
    if isinstance(omega, tuple):
        if len(omega) != 2:
            raise InputError(f"omega as a tuple must be (times, values), got {len(omega)} items")
        times = array1("omega times", omega[0])
        values = array1("omega values", omega[1], times.size)
        if times.size == 0:
            raise InputError("omega times must hold at least one time")
        if np.any(np.diff(times) <= 0):
            i = int(np.flatnonzero(np.diff(times) <= 0)[0]) + 1
            raise InputError(
                f"omega times[{i}] = {times[i]} is not after times[{i - 1}] = {times[i - 1]}: "
                "times must be strictly increasing"
            )
        return "table", values, times, None
    if not is_scalar(omega):
        raise InputError(
            "omega must be a number (rad/s), a (times, values) tuple or a callable of t"
        )
    return "constant", np.array([finite("omega", omega)]), None, None


def simulate(
    normal_force: NormalForce,
    radius: ArrayLike,
    omega: Omega,
    t_end: float,
    *,
    lip: Lip,
    friction: FrictionLaw,
    dt: float,
    sample_rate: float,
    method: Method = "rk4",
    record: Sequence[int] | NDArray[np.integer[Any]] | None = None,
    x0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    node_length: float | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    energy: bool = False,
    max_steps: int | None = None,
    body: Body | None = None,
    support: tuple[float, float] | None = None,
    body_x0: ArrayLike | None = None,
    body_v0: ArrayLike | None = None,
) -> Simulation:
    """Simulate the lip chain (or, with a ``body``, the blade in motion) from ``t = 0`` to
    ``t_end``.

    Parameters
    ----------
    normal_force
        Normal force on each node (N, >= 0; zero where the lip has lifted), or a time table
        ``(times, forces)`` with ``forces`` of shape ``(len(times), n)``, interpolated
        linearly in time and held constant outside ``times``. A tuple is always a table.
    radius
        Distance of each node from the wiper spindle (m, >= 0); its length is the node count.
        The conveyor under node ``i`` moves at ``omega(t) * radius[i]``.
    omega
        Wiping angular speed (rad/s; every value, sampled or tabled, drives the conveyor at
        the farthest node at most :data:`MAX_CONVEYOR_SPEED`): a constant (a step at
        ``t = 0``, the lip starting at rest), a table ``(times, values)`` interpolated
        linearly (held outside), or a callable of ``t``. A callable is sampled once, on the
        grid ``t = j dt/2`` (the RK4 stage times ``t_k`` and ``t_k + dt/2``) — called once
        with the array of all grid times if it accepts arrays, else once per time — and
        interpolated linearly between grid points for dopri5's stage times.
    t_end
        End time (s); the run stops at the last sample time not after it.
    lip
        Per-length lip properties.
    friction
        Friction law (:class:`Stribeck`, :class:`Coulomb` or :class:`ExponentialStribeck`),
        applied to the slip ``V_i - x_i'``.
    dt
        RK4 time step (s). It must be within the estimated stability limit (else
        :class:`~wiperrs.StabilityError` names the largest stable ``dt``, see
        :func:`stable_dt`). For dopri5 it only sets the grid of a callable ``omega``.
        ``1/dt`` must be a whole multiple of ``sample_rate``.
    sample_rate
        Output samples per second.
    method
        ``"rk4"``: fixed-step classic Runge–Kutta (fast). ``"dopri5"``: adaptive
        Dormand–Prince 5(4) with MATLAB ode45's error control, initial step, step-size
        limits and FSAL; the sample times come from ode45's 4th-order interpolant, the
        end time is hit exactly (as ode45 with a vector ``tspan``). Its largest step is
        ``0.1 * t_end``.
    record
        Node indices to keep (negative counts from the tip); default all.
    max_steps
        The most steps the run may take: RK4 runs longer than this are refused before they
        start; dopri5 stops with a :class:`~wiperrs.SimulationError` once it has tried this
        many (a stiff lip at tight tolerances). Default: :data:`MAX_STEPS` for RK4,
        :data:`DOPRI5_MAX_STEPS` for dopri5; allowed 1 to :data:`MAX_STEPS`.
    x0, v0
        Initial displacement (m, within ``+-MAX_TRAVEL``) and velocity (m/s, within
        ``+-MAX_CONVEYOR_SPEED``) per node; default rest.
    node_length
        Length of blade each node stands for (m). Required for a single node (the paper's
        single-MSD model); otherwise defaults to the node spacing
        ``(radius[-1] - radius[0]) / (n - 1)`` (equal spacing is checked).
    rtol, atol
        dopri5 tolerances: relative in ``[100 eps, 1)``, absolute in ``(0, MAX_ATOL]`` (m).
        RK4 does not use them, but they are checked the same way with either method.
    energy
        Also integrate the energy balance (friction work, dissipation, stored energy).
    body
        The body that carries the lip (:class:`~wiperrs.Body`): the lip is then the lip tip,
        tied to the body by its ``stiffness`` and ``damping``; ``None`` (default): the paper's
        chain on a fixed body (results bit-identical to a run without these arguments).
    support
        With a body, required: where the arm holds it, the connector's extent
        ``(s_start, s_end)`` in m along the blade from the heel node (for a design,
        :meth:`wiperrs.Design.support`).
    body_x0, body_v0
        With a body, its initial displacement (m) and velocity (m/s) per node (default rest;
        bounded as ``x0`` and ``v0``),
        projected on the kept modes (:attr:`~wiperrs.Body.mode_cutoff`).

    Returns
    -------
    Simulation

    Raises
    ------
    InputError
        An input outside its allowed range (the message names it and the range).
    StabilityError
        ``dt`` beyond RK4's estimated stability limit.
    SimulationError
        The state became non-finite (names the end time of the step and the lowest-index
        node that is not finite), or dopri5's step size fell to its minimum.

    Examples
    --------
    The reference design's contact forces drive the chain after a step to 1 rad/s:

    >>> import numpy as np
    >>> import wiperrs
    >>> d = wiperrs.Design.paper_chain()
    >>> contact = wiperrs.solve_contact(d.blade, d.screen, d.load, d.attachment)
    >>> sim = wiperrs.simulate(contact.force, d.blade.radius, 1.0, 0.05, lip=d.lip,
    ...                        friction=d.friction, dt=d.dt, sample_rate=d.sample_rate,
    ...                        energy=True)
    >>> float(sim.t[-1]), sim.x.shape[1]
    (0.05, 308)
    >>> bool(np.abs(sim.energy.residual).max() < 1e-6)    # energy balance (J)
    True
    """
    lip = _lip(lip)
    law = check_law(friction)
    r = _radius(radius)
    n = r.size
    ds = _node_length(node_length, r)
    t_end = positive("t_end", t_end)
    dt = positive("dt", dt)
    sample_rate = positive("sample_rate", sample_rate)
    if method not in _METHODS:
        raise InputError(f"method = {method!r} is invalid: allowed 'rk4' or 'dopri5'")
    rtol, atol = _tolerances(rtol, atol)
    energy = flag("energy", energy)
    step_budget = _max_steps(max_steps, method)
    stored_force, rows, force_times = _forces(normal_force, n)
    rec = node_indices("record", record, n)
    body = check_body(body)
    support, bx0, bv0 = _body_inputs(body, support, body_x0, body_v0, n, ds)
    n_steps = check_run_size(t_end, dt, sample_rate, n if rec is None else len(rec), energy,
                             body is not None)
    omega_kind, omega_values, omega_times, omega_spacing = _omega(omega, n_steps, dt,
                                                                  float(r.max()))
    x0a = np.zeros(n) if x0 is None else array1("x0", x0, n, MAX_TRAVEL)
    v0a = np.zeros(n) if v0 is None else array1("v0", v0, n, MAX_CONVEYOR_SPEED)
    out = _core.simulate(
        lip=lip._spec(),
        friction=law._spec(),
        node_length=ds,
        radius=r,
        forces=rows,
        force_times=force_times,
        omega_kind=omega_kind,
        omega_values=omega_values,
        omega_times=omega_times,
        omega_spacing=omega_spacing,
        x0=np.ascontiguousarray(x0a),
        v0=np.ascontiguousarray(v0a),
        method=method,
        t_end=t_end,
        dt=dt,
        sample_rate=sample_rate,
        record=rec,
        record_x=True,
        record_v=True,
        rtol=rtol,
        atol=atol,
        energy=energy,
        max_steps=step_budget,
        body=None if body is None else body._spec(),
        support=support,
        body_x0=bx0,
        body_v0=bv0,
    )
    t, x, v, en = out.t, out.x, out.v, out.energy
    assert x is not None and v is not None  # both were asked for
    steps, rejected, isa = out.steps, out.rejected, out.isa
    balance = None if en is None else EnergyBalance(*en)
    nodes = np.arange(n, dtype=np.intp) if rec is None else np.array(rec, dtype=np.intp)
    speed = _omega_at(t, omega_kind, omega_values, omega_times, omega_spacing)
    # Block by block: no temporary the size of the output (it was checked to fit alone).
    envelope = validity.LipEnvelope(nodes.size)
    envelope.update_run(x, v, speed, r[nodes], out.body_x)
    found = envelope.messages(nodes)
    validity.warn(found, "simulate")
    return Simulation(
        t=t, x=x, v=v, nodes=nodes, energy=balance, steps=steps, rejected_steps=rejected,
        isa=isa, normal_force=stored_force, radius=r, omega=omega, lip=lip, friction=law,
        t_end=t_end, dt=dt, sample_rate=sample_rate, method=method, node_length=ds,
        rtol=rtol, atol=atol, warnings=found, body=body, support=support,
        body_x=out.body_x, body_v=out.body_v, body_modes=out.body_modes,
    )


def _body_inputs(
    body: Body | None, support: object, body_x0: ArrayLike | None, body_v0: ArrayLike | None,
    n: int, ds: float,
) -> tuple[tuple[float, float] | None, FloatArray | None, FloatArray | None]:
    """The support and the body's initial state, checked (all ``None`` without a body)."""
    if body is None:
        for name, value in (("support", support), ("body_x0", body_x0), ("body_v0", body_v0)):
            if value is not None:
                raise InputError(f"{name} is only for a run with a body (body = None)")
        return None, None, None
    if support is None:
        raise InputError("support = None is invalid with a body: give where the arm holds it, "
                         "(s_start, s_end) in m along the blade from the heel (for a design: "
                         "design.support())")
    extent = check_support(support, max(ds * (n - 1), ds))
    states = [None if a is None else np.ascontiguousarray(array1(name, a, n, bound))
              for name, a, bound in (("body_x0", body_x0, MAX_TRAVEL),
                                     ("body_v0", body_v0, MAX_CONVEYOR_SPEED))]
    return extent, states[0], states[1]


def _tolerances(rtol: Any, atol: Any) -> tuple[float, float]:
    """dopri5's tolerances, checked whichever the method (RK4 ignores them, but a value out of
    range is refused all the same, so that switching the method never meets a new error)."""
    r = finite("rtol", rtol)
    if not _MIN_RTOL <= r < 1.0:
        raise InputError(f"rtol = {r} is invalid: allowed in [2.2e-14 (100 eps), 1)")
    a = positive("atol", atol)
    if a > MAX_ATOL:
        raise InputError(f"atol = {a:g} is invalid: allowed > 0 to {MAX_ATOL:g} m")
    return r, a


def _max_steps(max_steps: int | None, method: str) -> int:
    if max_steps is None:
        return MAX_STEPS if method == "rk4" else DOPRI5_MAX_STEPS
    # Bounded before any conversion: the core counts steps in 64-bit integers.
    return integer_at_least("max_steps", max_steps, 1, MAX_STEPS)


def _omega_at(t: FloatArray, kind: str, values: FloatArray, times: FloatArray | None,
              spacing: float | None) -> FloatArray:
    """The wiper's angular velocity at the sample times, as the core interpolates it."""
    if kind == "constant":
        return np.full(t.shape, values[0])
    if kind == "table":
        assert times is not None
        return np.interp(t, times, values)
    assert spacing is not None
    return np.interp(t, spacing * np.arange(values.size), values)


def stable_dt(
    normal_force: NormalForce,
    radius: ArrayLike,
    *,
    lip: Lip,
    friction: FrictionLaw,
    node_length: float | None = None,
    body: Body | None = None,
    support: tuple[float, float] | None = None,
) -> float:
    """The largest RK4 time step :func:`simulate` accepts for these inputs (s).

    The estimate bounds every eigenvalue of the chain linearised about any state: oscillatory
    modes up to the top chain frequency ``sqrt((k + k_c (2 + 2 cos(pi/n))) / m)`` and real
    modes up to ``(c + max|mu'| N_max + 4 c_c) / m`` (damping and friction slope), against
    RK4's stability region (2.78 on the negative real axis, 2.8 for lightly damped
    oscillation, 2.6 anywhere in the left half-plane). With a ``body`` (and its ``support``)
    the same bounds come from Gershgorin's circles of the lip nodes and the kept body modes,
    each node taken at its own largest force (as :func:`simulate` guards it).
    """
    lip = _lip(lip)
    law = check_law(friction)
    r = _radius(radius)
    ds = _node_length(node_length, r)
    _, rows, _ = _forces(normal_force, r.size)
    body = check_body(body)
    extent, _, _ = _body_inputs(body, support, None, None, r.size, ds)
    dt_max, _, _, _ = _core.stability_limit(
        lip=lip._spec(),
        friction=law._spec(),
        node_length=ds,
        n_nodes=r.size,
        max_force=np.ascontiguousarray(rows.max(axis=0)),
        body=None if body is None else body._spec(),
        support=extent,
    )
    if not (math.isfinite(dt_max) and dt_max > 0.0):
        raise InputError(f"no stable RK4 step exists for these inputs (the estimate is "
                         f"{dt_max:g} s): the chain's frequencies or rates are beyond float "
                         "range; check the lip, friction and normal_force magnitudes")
    return dt_max
