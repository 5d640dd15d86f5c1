"""The result of :func:`wiperrs.optimise_blade`: :class:`BladeOptimum`."""

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._common import style
from .._common.types import FloatArray
from ..contact.blade import Blade
from ..contact.solve import ContactSet
from ..design import Design


@dataclass(frozen=True)
class BladeOptimum:
    """An optimised blade and how it compares with the base design.

    Attributes
    ----------
    design
        The base design carrying the optimised blade (and load and attachment, where they
        varied); ``design.to_toml`` writes it and ``Design.from_toml`` reads it back equal.
    blade
        The optimised blade.
    objective
        The final objective (a CV, dimensionless, for a uniformity objective; 1/s for
        ``"min-growth"``): the worst case over the cases when ``worst_case``, else their mean.
    history
        The objective after each iteration (same measure), starting with the base design.
    before, after
        The contacts of the base and the optimised design on each case (a
        :class:`wiperrs.ContactSet`, rows in the order of ``cases``).
    cases
        Each case's label (the screen, or the wipe angle).
    objective_before, objective_after
        The objective on each case, before and after (same measure as ``objective``).
    converged
        Whether the optimiser met its tolerance; when False, ``design`` is the best feasible
        point it reached and ``message`` says why it stopped.
    message
        The optimiser's reason for stopping.
    interrupted
        Whether a Ctrl-C (KeyboardInterrupt) stopped the iterations: ``design`` is then the
        best feasible point found before it (see :func:`wiperrs.optimise_blade`).
    iterations, evaluations
        Optimiser iterations and contact evaluations (each solves every case once).
    variables
        The varied names.
    objective_name
        How the objective is named in reports.
    """

    design: Design
    blade: Blade
    objective: float
    history: FloatArray
    before: ContactSet
    after: ContactSet
    cases: tuple[str, ...]
    objective_before: FloatArray
    objective_after: FloatArray
    converged: bool
    message: str
    iterations: int
    evaluations: int
    variables: tuple[str, ...]
    objective_name: str
    omega: FloatArray = field(repr=False)
    interrupted: bool = False

    def __repr__(self) -> str:
        worst = int(np.argmax(self.objective_after))
        return (f"BladeOptimum({self.objective_name} over {len(self.cases)} case(s), vary "
                f"{', '.join(self.variables)}: {self.objective_before.max():.4g} -> "
                f"{self.objective:.4g} (worst case {self.cases[worst]}), "
                f"{'converged' if self.converged else 'NOT converged'} after "
                f"{self.iterations} iterations: {self.message})")

    @property
    def lift_off(self) -> NDArray[np.bool_]:
        """Per case: whether the optimised blade lifts off somewhere (full contact could only
        be required where the base blade had it)."""
        return np.asarray(~self.after.in_contact.all(axis=1))

    @property
    def improvement(self) -> FloatArray:
        """How much each case improved: ``objective_before - objective_after`` (>= 0 where
        the optimum is better)."""
        return np.asarray(self.objective_before - self.objective_after, dtype=np.float64)

    def table(self) -> Any:
        """Per case: the objective before and after, and the improvement (a DataFrame)."""
        import pandas as pd

        return pd.DataFrame({"case": list(self.cases), "before": self.objective_before,
                             "after": self.objective_after, "improvement": self.improvement,
                             "lift_off_after": self.lift_off})

    def plot(self, path: Any = None) -> Any:
        """Pressure and friction per unit length before/after on up to three cases (the
        first, middle and last), the design profiles, and the objective per iteration.
        Returns the figure (saved to ``path`` when given)."""
        fig, axes = style.figure(2, 2, height=6.4)
        s = self.blade.s
        picks = sorted({0, len(self.cases) // 2, len(self.cases) - 1})
        mu = [np.asarray(self.design.friction.mu(abs(w) * self.blade.radius))
              for w in self.omega]
        for k, colour in zip(picks, style.CASE_COLOURS, strict=False):
            for contact, line, when in ((self.before, ":", "before"),
                                        (self.after, "-", "after")):
                axes[0, 0].plot(s, contact.pressure[k], line, color=colour,
                                label=f"{self.cases[k]}, {when}")
                axes[0, 1].plot(s, mu[k] * contact.pressure[k], line, color=colour)
        axes[0, 0].set(xlabel="position from heel s (m)", ylabel="lip pressure (N/m)",
                       title="Pressure")
        axes[0, 1].set(xlabel="position from heel s (m)",
                       ylabel="friction per length mu p (N/m)", title="Friction")
        axes[0, 0].legend(fontsize=7)
        base = self.before.blade
        axes[1, 0].plot(s, base.precurvature_array(), ":", color="0.3", label="before")
        axes[1, 0].plot(s, self.blade.precurvature_array(), "-", color=style.OKABE_ITO[5],
                        label="after")
        axes[1, 0].set(xlabel="position from heel s (m)", ylabel="pre-curvature (1/m)",
                       title="Design profile")
        axes[1, 0].legend(fontsize=7)
        if "ei" in self.variables:
            twin = axes[1, 0].twinx()
            mid = 0.5 * (s[1:] + s[:-1])
            twin.plot(mid, base.ei_array(), ":", color=style.OKABE_ITO[3])
            twin.plot(mid, self.blade.ei_array(), "-", color=style.OKABE_ITO[3])
            twin.set_ylabel("backbone EI (N m²)", color=style.OKABE_ITO[3])
        axes[1, 1].semilogy(np.arange(self.history.size), np.maximum(self.history, 1e-16),
                            "o-", ms=3)
        axes[1, 1].set(xlabel="iteration", ylabel=f"objective: {self.objective_name}",
                       title="Objective (worst case or mean over the cases)")
        for ax in axes[0]:
            style.connector_band(ax, self.design.attachment * self.blade.length,
                                 self.blade.connector_length)
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig
