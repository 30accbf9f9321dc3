"""Figures in the style of the paper (Das, Utku & Wada 1990).

The paper's figures are black-and-white line plots: the unreduced ("actual")
solution as a solid line, path derivatives as ``+`` markers and the suggested
method (snapshots) as ``o`` markers.  :data:`METHOD_STYLES` holds that
convention once, keyed by the method names of the data files, so every
figure labels methods the same way.  Saving is :func:`reducedbasis.io.save_figure`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

__all__ = [
    "METHOD_STYLES",
    "PAPER_RC",
    "apply_axes_style",
    "mark_updates",
    "require_columns",
    "method_label",
    "method_style",
    "new_figure",
    "paper_style",
    "plot_methods",
]

#: rcParams of the paper-like style.
PAPER_RC: dict[str, Any] = {
    "figure.figsize": (6.4, 4.4),
    "figure.dpi": 100,
    "font.family": "serif",
    "font.size": 11,
    "axes.linewidth": 0.8,
    "axes.grid": False,
    "axes.spines.top": True,
    "axes.spines.right": True,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "legend.frameon": False,
    "lines.linewidth": 1.2,
    "lines.markersize": 5,
    "savefig.bbox": "tight",
    "pdf.fonttype": 42,
    "svg.hashsalt": "reducedbasis",
}

#: Plot style and legend label of each method name of the data files.
METHOD_STYLES: dict[str, dict[str, Any]] = {
    "full": {"label": "actual", "color": "black", "linestyle": "-", "marker": None},
    "path_derivatives": {
        "label": "path derivatives",
        "color": "tab:blue",
        "linestyle": "none",
        "marker": "+",
        "markersize": 7,
    },
    "snapshots": {
        "label": "suggested method",
        "color": "tab:red",
        "linestyle": "none",
        "marker": "o",
        "markerfacecolor": "none",
    },
    "ritz": {"label": "Ritz vectors", "color": "tab:green", "linestyle": "none", "marker": "x"},
    "modal": {"label": "modal", "color": "tab:purple", "linestyle": "none", "marker": "s",
              "markerfacecolor": "none"},
    "guyan": {"label": "Guyan", "color": "tab:brown", "linestyle": "none", "marker": "^",
              "markerfacecolor": "none"},
    "pod": {"label": "POD", "color": "tab:orange", "linestyle": "none", "marker": "d",
            "markerfacecolor": "none"},
    # the space crane's modal basis of several configurations per window (summary.csv)
    "modal_configurations": {"label": "modal, several configurations", "color": "tab:pink", "linestyle": "none",
                             "marker": "s"},
}


def method_style(method: str) -> dict[str, Any]:
    """Matplotlib keyword arguments (label included) for ``method``.

    Unknown names get a dashed line labelled with the name itself.
    """
    style = METHOD_STYLES.get(method)
    if style is None:
        return {"label": method.replace("_", " "), "linestyle": "--", "marker": None}
    return dict(style)


def method_label(method: str) -> str:
    """Legend label of ``method`` as the paper names it (e.g. "actual")."""
    return str(method_style(method)["label"])


@contextlib.contextmanager
def paper_style(overrides: Mapping[str, Any] | None = None) -> Iterator[None]:
    """Context in which new figures use :data:`PAPER_RC` (plus ``overrides``)."""
    rc = dict(PAPER_RC)
    if overrides:
        rc.update(overrides)
    interactive = mpl.is_interactive()
    try:
        with mpl.rc_context(rc):
            try:
                yield
            finally:
                interactive = mpl.is_interactive()
    finally:
        # A backend loaded inside (in Jupyter, a notebook's first figure loads the inline one, which
        # turns interactive mode on) must stay interactive: restored, no later figure would be shown.
        mpl.interactive(interactive)


def new_figure(
    width: float | None = None, height: float | None = None, ncols: int = 1
) -> tuple[Any, Any]:
    """A figure in the paper style with ``ncols`` axes side by side.

    Returns ``(fig, ax)``, or ``(fig, array of axes)`` when ``ncols > 1``.
    """
    size = PAPER_RC["figure.figsize"]
    with paper_style():
        fig, axes = plt.subplots(
            1, ncols, figsize=(width or size[0] * ncols, height or size[1]), layout="constrained"
        )
        for ax in np.atleast_1d(axes):
            apply_axes_style(ax)
    return fig, axes


def apply_axes_style(ax: Any) -> None:
    """Give ``ax`` the paper's axes style in place: inward ticks on all four sides, paper spine width.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to style.
    """
    ax.tick_params(direction="in", top=True, right=True)
    for spine in ax.spines.values():
        spine.set_linewidth(PAPER_RC["axes.linewidth"])


def require_columns(frame: pd.DataFrame, columns: Iterable[str], name: str) -> None:
    """Check that ``frame`` has every one of ``columns``.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table to check.
    columns : iterable of str
        The required column names.
    name : str
        What to call ``frame`` in the error message.

    Raises
    ------
    ValueError
        If a column is missing.
    """
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"{name} lacks columns {missing}; has {list(frame.columns)}")


def plot_methods(
    frame: pd.DataFrame,
    *,
    x: str = "t",
    y: str = "norm_u",
    methods: Sequence[str] | None = None,
    ax: Any = None,
    markevery: int = 8,
) -> Any:
    """Draw one curve per method of a tidy frame, in the paper's style.

    Parameters
    ----------
    frame : pandas.DataFrame
        Rows of one comparison (e.g. one ``m`` plus the ``full`` rows) with a
        ``method`` column and the columns ``x`` and ``y``.
    x, y : str
        Columns to plot.
    methods : sequence of str, optional
        Methods to draw, in this order; default: ``full`` first, then the
        others in order of appearance.
    ax : matplotlib Axes, optional
        Where to draw; a new paper-style figure if omitted.
    markevery : int
        Draw a marker at every ``markevery``-th sample of the marker styles
        (401 markers on a 0.005 s grid would hide the line).

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> ax = plot_methods(frame[(frame.m == 3) | (frame.method == "full")])  # doctest: +SKIP
    >>> ax.set(xlabel="time (seconds)", ylabel="norm of displacement n-tuple")  # doctest: +SKIP
    """
    require_columns(frame, ["method", x, y], "frame")
    if isinstance(markevery, bool) or not isinstance(markevery, int) or markevery < 1:
        raise ValueError(f"markevery must be a positive integer, got {markevery!r}")
    if ax is None:
        _, ax = new_figure()
    if methods is None:
        present = list(dict.fromkeys(frame["method"]))
        methods = (["full"] if "full" in present else []) + [
            m for m in present if m != "full"
        ]
    with paper_style():
        for method in methods:
            rows = frame[frame["method"] == method].sort_values(x)
            if rows.empty:
                raise ValueError(f"methods names {method!r}, which frame does not hold")
            style = method_style(method)
            if style.get("marker"):
                style["markevery"] = markevery
            ax.plot(rows[x].to_numpy(), rows[y].to_numpy(), **style)
        ax.legend(loc="best")
    return ax


def mark_updates(ax: Any, times: Iterable[float]) -> Any:
    """Mark basis-update times with light dotted vertical lines.

    Parameters
    ----------
    ax : matplotlib Axes
    times : iterable of float
        Update times (s); the first window's start is usually left out.

    Returns
    -------
    matplotlib Axes
    """
    for time in times:
        ax.axvline(float(time), color="0.6", linestyle=":", linewidth=0.8, zorder=0)
    return ax

