"""The result of a stability analysis of steady sliding: :class:`Stability`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .._common.types import FloatArray

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


@dataclass(frozen=True, eq=False)
class Stability:
    """The linear stability of the lip chain sliding steadily (``x' = 0``) on its conveyors.

    Linearised about steady sliding, ``M y'' + (C + diag(mu'(V_i) N_i)) y' + K y = 0``: each
    eigenvalue ``lambda = sigma ± i 2 pi f`` is a mode that grows (``sigma > 0``: chatter sets
    in) or decays at the rate ``sigma``. A negative friction slope ``mu'`` (the falling branch
    of the Stribeck curve) is a negative damper.

    Attributes
    ----------
    growth_rate
        ``sigma`` of each mode (1/s), sorted descending; > 0 is unstable.
    frequency
        Its frequency ``|Im lambda| / 2 pi`` (Hz; 0 for a real eigenvalue). Each complex
        pair is one mode.
    damping_ratio
        ``-sigma / |lambda|`` (negative when unstable).
    mode_shapes
        Complex displacement shape of each mode along the blade, modes × nodes (largest
        component 1); ``None`` when not asked for. With a body, the lip's part.
    body_mode_shapes
        With a body (the two-layer blade), the body's part of each mode, scaled with the
        lip's; ``None`` for the paper's chain.
    steady_state
        The steady sliding deflection ``x*`` of each node (m): ``K x* = mu(V_i) N_i``.
    friction_slope
        ``mu'(V_i)`` at each node's conveyor speed (s/m).
    node_damping
        Each node's own damping with friction ``c + mu'(V_i) N_i`` (N s/m).
    negative_damping_nodes
        Nodes where that damping is negative: locally, friction feeds energy in.
    regularised_nodes
        Nodes whose slip speed is below the friction law's
        :attr:`~wiperrs.Stribeck.regularised_below`: there ``mu'`` is set by the
        regularisation of the law's sign at ``v = 0``, not by its physics, and so is any
        growth rate they drive (see :attr:`warnings`).
    omega
        Wiper angular velocity of the analysis (rad/s).
    certified
        Whether the reported eigenvalues are proven: complete, each within its
        ``error_bound`` (1/s), and none unreported to the right of them.
    solver
        ``"aberth"`` (the chain's O(n²) certified iteration), ``"shift-invert"`` (the two-layer
        blade's rightmost modes, certified by an argument-principle count) or ``"dense"``
        (every eigenvalue of the two-layer blade, or either's fallback).
    error_bound
        A true eigenvalue lies within this distance of each reported one (1/s; NaN from the
        dense solver).
    warnings
        What limits the analysis (regularised nodes, an uncertified result).
    """

    growth_rate: FloatArray
    frequency: FloatArray
    damping_ratio: FloatArray
    mode_shapes: NDArray[np.complex128] | None
    steady_state: FloatArray
    friction_slope: FloatArray
    node_damping: FloatArray
    negative_damping_nodes: NDArray[np.bool_]
    regularised_nodes: NDArray[np.bool_]
    omega: float
    certified: bool
    solver: str
    error_bound: FloatArray = field(repr=False)
    warnings: tuple[str, ...] = ()
    complete: bool = field(default=False, repr=False)
    body_mode_shapes: NDArray[np.complex128] | None = field(default=None, repr=False)

    @property
    def max_growth_rate(self) -> float:
        """The largest growth rate (1/s): > 0 means steady sliding is unstable."""
        return float(self.growth_rate[0])

    @property
    def unstable(self) -> bool:
        """Whether any mode grows (:attr:`max_growth_rate` > 0)."""
        return self.max_growth_rate > 0.0

    @property
    def n_unstable(self) -> int:
        """Number of growing modes (pairs counted once) among those reported; a lower bound
        when every reported mode grows and not all were asked for."""
        return int(np.count_nonzero(self.growth_rate > 0.0))

    @property
    def dominant_frequency(self) -> float:
        """Frequency of the fastest-growing mode (Hz)."""
        return float(self.frequency[0])

    def __repr__(self) -> str:
        state = "unstable" if self.unstable else "stable"
        return (f"Stability({state}: {self.n_unstable} growing of {self.growth_rate.size} "
                f"modes reported, max growth {self.max_growth_rate:.4g} 1/s at "
                f"{self.dominant_frequency:.4g} Hz, omega {self.omega:.4g} rad/s, "
                f"{int(self.negative_damping_nodes.sum())} of {self.steady_state.size} nodes "
                f"negatively damped, solver {self.solver}"
                f"{'' if self.certified else ' (not certified)'})")

    def plot(self, *, modes: int = 20) -> Figure:
        """The rightmost ``modes`` eigenvalues in the complex plane (growth rate against
        frequency) and the most unstable mode's shape along the blade."""
        from .._common.style import figure

        fig, (a1, a2) = figure(1, 2)
        k = min(modes, self.growth_rate.size)
        a1.scatter(self.frequency[:k], self.growth_rate[:k], s=18,
                   c=np.where(self.growth_rate[:k] > 0, "#D55E00", "#0072B2"))
        a1.axhline(0.0, color="0.4", lw=0.8)
        a1.set_xlabel("frequency (Hz)")
        a1.set_ylabel("growth rate sigma (1/s)")
        a1.set_title(f"the {k} rightmost modes (red: growing)")
        self._plot_shape(a2)
        return fig

    def _plot_shape(self, ax: Axes) -> None:
        n = self.steady_state.size
        node = np.arange(n)
        if self.mode_shapes is None:
            ax.text(0.5, 0.5, "mode shapes not computed", ha="center", transform=ax.transAxes)
            return
        shape = self.mode_shapes[0]
        ax.plot(node, np.abs(shape), color="k", label="|shape|")
        ax.plot(node, shape.real, color="#1f77b4", lw=0.8, label="real part")
        ax.plot(node, shape.imag, color="#ff7f0e", lw=0.8, label="imaginary part")
        bad = np.flatnonzero(self.negative_damping_nodes)
        if bad.size:
            ax.axvspan(bad[0], bad[-1], color="0.85", lw=0,
                       label="negatively damped nodes")
        ax.set_xlabel("node (0 = heel)")
        ax.set_ylabel("mode shape (largest = 1)")
        ax.set_title(f"fastest-growing mode: {self.dominant_frequency:.4g} Hz, "
                     f"sigma {self.max_growth_rate:.3g} 1/s", fontsize="medium")
        ax.legend(fontsize="small", loc="best")


def from_core(out: Any, *, omega: float, complete: bool) -> Stability:
    """A :class:`Stability` from the core's ``StabilityOutput``, with its warnings."""
    regularised = np.asarray(out.regularised, dtype=bool)
    notes = []
    if regularised.any():
        idx = np.flatnonzero(regularised)
        notes.append(f"{idx.size} node(s) (from node {idx[0]}) slide below "
                     f"{out.regularised_below:.3g} m/s, where the friction law is regularised: "
                     "their slope, and the growth rates it drives, depend on the "
                     "regularisation, not on measured friction")
    if not out.certified:
        notes.append(f"the eigenvalues are not certified (solver {out.solver}): the reported "
                     "ones may miss a mode")
    return Stability(
        growth_rate=np.asarray(out.growth_rate), frequency=np.asarray(out.frequency),
        damping_ratio=np.asarray(out.damping_ratio), mode_shapes=out.shapes,
        steady_state=np.asarray(out.steady_state), friction_slope=np.asarray(out.friction_slope),
        node_damping=np.asarray(out.node_damping),
        negative_damping_nodes=np.asarray(out.negative_damping, dtype=bool),
        regularised_nodes=regularised, omega=float(omega), certified=bool(out.certified),
        solver=str(out.solver), error_bound=np.asarray(out.error_bound), warnings=tuple(notes),
        complete=complete, body_mode_shapes=out.body_shapes)
