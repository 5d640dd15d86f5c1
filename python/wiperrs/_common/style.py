"""One visual style for every figure of the study: sizes, colours per case, the connector band,
and saving with the layout engine that keeps labels inside the picture."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Colours of the three cases of a factor (low / nominal / high, heel- / central / tip-biased),
#: and of the extra lines (single node, uniform load, uniform friction, optimised): the
#: Okabe–Ito palette, told apart with every common colour-vision deficiency (no red/green).
CASE_COLOURS = ("#0072B2", "#009E73", "#D55E00")
EXTRA_COLOURS = {"single": "#CC79A7", "uniform load": "#E69F00", "uniform friction": "#56B4E9",
                 "optimised": "#000000", "reference": "#009E73"}
#: The whole Okabe–Ito palette (black last), the colour cycle of every study figure.
OKABE_ITO = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442",
             "#000000")
#: Two-colour map of a verdict grid: blue where a finding holds, orange where it does not.
VERDICT_COLOURS = ("#E69F00", "#0072B2")
#: Line styles that keep coinciding curves visible (each drawn over the previous one).
STYLES = ("-", "--", ":")
#: Width of a one-panel figure and of a two-panel one (inches), and the resolution.
WIDTH, WIDE, DPI = 7.0, 10.0, 130


def figure(rows: int = 1, cols: int = 1, *, height: float = 3.6, width: float | None = None,
           **kwargs: Any) -> tuple[Figure, Any]:
    """A figure with constrained layout (labels and legends stay inside when saved)."""
    import matplotlib.pyplot as plt
    import numpy as np

    w = width if width is not None else (WIDTH if cols == 1 else WIDE)
    fig, axes = plt.subplots(rows, cols, figsize=(w, height), layout="constrained", **kwargs)
    for ax in np.atleast_1d(axes).ravel():  # lines without a colour of their own: Okabe–Ito
        ax.set_prop_cycle(color=list(OKABE_ITO))
    return fig, axes


def save(fig: Figure, path: Path, files: list[Path]) -> None:
    """Write the figure as PNG, close it and record the path."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    files.append(path)


def connector_band(ax: Axes, centre: float, length: float, *, colour: str = "0.88",
                   label: str | None = "arm connector") -> None:
    """Shade the connector's extent ``centre ± length/2`` (m) on an axis along the blade."""
    if length > 0:
        ax.axvspan(centre - length / 2, centre + length / 2, color=colour, zorder=0, lw=0,
                   label=label)


def verdict_map() -> Any:
    """The colour map of :data:`VERDICT_COLOURS` (0: does not hold, 1: holds)."""
    from matplotlib.colors import ListedColormap

    return ListedColormap(list(VERDICT_COLOURS))


def coincide(curves: list[Any], rtol: float = 0.01) -> bool:
    """Whether the curves agree within ``rtol`` of the largest value (then a figure says so)."""
    import numpy as np

    arrays = [np.asarray(c, dtype=float) for c in curves]
    scale = max(float(np.max(np.abs(a))) for a in arrays) or 1.0
    return all(float(np.max(np.abs(a - arrays[0]))) <= rtol * scale for a in arrays[1:])


def _drawn_tick_labels(axis: Any) -> list[Any]:
    """The tick labels an axis draws: those of the ticks inside its view (the locator also
    makes one beyond each end, which is never drawn)."""
    lo, hi = sorted(axis.get_view_interval())
    slack = 1e-9 * (hi - lo)
    return [label for tick, loc in zip(axis.get_major_ticks(), axis.get_majorticklocs(),
                                       strict=False)
            if lo - slack <= loc <= hi + slack for label in (tick.label1, tick.label2)]


def texts_outside(fig: Figure) -> list[str]:
    """The drawn texts of a figure (titles, axis and tick labels, annotations, legends) that
    reach outside its canvas: cut off in the saved picture."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    box = fig.bbox
    texts: list[Any] = [*fig.texts, *fig.legends]  # fig.texts holds the suptitle too
    for ax in fig.axes:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label, *ax.texts,
                  *_drawn_tick_labels(ax.xaxis), *_drawn_tick_labels(ax.yaxis)]
        if ax.get_legend() is not None:
            texts.append(ax.get_legend())
    out = []
    for t in texts:
        label = t.get_text() if hasattr(t, "get_text") else "legend"
        if not t.get_visible() or not str(label).strip():
            continue
        ext = t.get_window_extent(renderer)
        if (ext.x0 < box.x0 - 1 or ext.y0 < box.y0 - 1 or ext.x1 > box.x1 + 1
                or ext.y1 > box.y1 + 1):
            out.append(str(label))
    return out


def legend_outside(ax: Axes, **kwargs: Any) -> None:
    """A legend to the right of the axes, clear of the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
              fontsize="small", **kwargs)
