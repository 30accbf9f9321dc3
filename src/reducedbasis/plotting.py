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
    "COST_MARKERS",
    "SCALING_STYLES",
    "mark_updates",
    "plot_error_vs_cost",
    "plot_sweep",
    "method_label",
    "method_style",
    "new_figure",
    "paper_style",
    "plot_methods",
    "plot_scaling",
    "plot_taylor_coefficients",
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
    with mpl.rc_context(rc):
        yield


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
            _apply_axes_style(ax)
    return fig, axes


def _apply_axes_style(ax: Any) -> None:
    ax.tick_params(direction="in", top=True, right=True)
    for spine in ax.spines.values():
        spine.set_linewidth(PAPER_RC["axes.linewidth"])


def _require_columns(frame: pd.DataFrame, columns: Iterable[str], name: str) -> None:
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"{name} lacks columns {missing}; has {list(frame.columns)}")


def plot_taylor_coefficients(table: pd.DataFrame, ax: Any = None) -> Any:
    """Fig. 2: percent of each Taylor coefficient, one curve per ``k``.

    Parameters
    ----------
    table : pandas.DataFrame
        Columns ``k``, ``derivative``, ``percent`` (and ``m``), as returned
        by :func:`reducedbasis.taylor.taylor_coefficient_table`.
    ax : matplotlib Axes, optional
        Where to draw; a new paper-style figure if omitted.

    Returns
    -------
    matplotlib Axes
    """
    _require_columns(table, ["k", "derivative", "percent"], "table")
    if ax is None:
        _, ax = new_figure()
    markers = ["o", "s", "^", "v", "D", "x", "+", "*"]
    with paper_style():
        for index, (k, group) in enumerate(table.groupby("k", sort=False)):
            group = group.sort_values("derivative")
            ax.plot(
                group["derivative"],
                group["percent"],
                color="black",
                linewidth=0.9,
                marker=markers[index % len(markers)],
                markerfacecolor="none",
                label=f"k = {k:g}",
            )
        ax.set_xlabel("derivative #")
        ax.set_ylabel("% of coefficients (w.r.t. Taylor series)")
        ax.set_xlim(table["derivative"].min() - 0.2, table["derivative"].max() + 0.2)
        ax.set_ylim(0.0, 105.0)
        ax.xaxis.set_major_locator(mpl.ticker.MultipleLocator(1))
        if "m" in table.columns and table["m"].nunique() == 1:
            ax.set_title(f"m = {int(table['m'].iloc[0])}")
        ax.legend(loc="upper right")
    return ax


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
    _require_columns(frame, ["method", x, y], "frame")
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


#: Marker of each basis method on the error-versus-cost plane.
COST_MARKERS: dict[str, str] = {
    "path_derivatives": "P", "snapshots": "o", "ritz": "s", "modal": "^", "guyan": "D", "pod": "v",
}


def plot_error_vs_cost(summary: pd.DataFrame, ax: Any, study: str) -> Any:
    """err_max against total flops (log-log) for one study of the summary table.

    One marker shape per method, filled for the standard form and open for the
    mass-normalised one, with ``m`` written beside each point.
    """
    _require_columns(summary, ["study", "method", "form", "m", "err_max", "basis_flops", "solve_flops"],
                     "summary")
    rows = summary[summary["study"] == study]
    if rows.empty:
        raise ValueError(f"study {study!r} has no rows in summary")
    with paper_style():
        for (method, form), group in rows.groupby(["method", "form"], sort=False):
            total = group["basis_flops"] + group["solve_flops"]
            color = method_style(method).get("color", "black")
            filled = form == "standard"
            ax.loglog(total, group["err_max"], linestyle="none",
                      marker=COST_MARKERS.get(method, "x"), markersize=6,
                      markerfacecolor=color if filled else "none", markeredgecolor=color,
                      label=f"{method_label(method)} ({'standard' if filled else 'mass-normalised'})")
            for x, y, m in zip(total, group["err_max"], group["m"]):
                ax.annotate(str(int(m)), (x, y), textcoords="offset points", xytext=(4, 2), fontsize=7,
                            color=color)
        ax.set(xlabel="total operations (basis + reduced solve), flops", ylabel="err_max", title=study)
        ax.xaxis.set_minor_formatter(mpl.ticker.NullFormatter())
        ax.yaxis.set_minor_formatter(mpl.ticker.NullFormatter())
    return ax


def plot_sweep(sweep: pd.DataFrame, ax: Any) -> Any:
    """Heat map of err_max over (T, dt) with total flops written in each cell.

    Failed points are left blank and labelled with their status
    (``rank_deficient``, ``failed``); unstable ones are coloured and marked.
    """
    _require_columns(sweep, ["T", "dt", "status", "err_max", "total_flops"], "sweep")
    periods = sorted(sweep["T"].unique())
    spacings = sorted(sweep["dt"].unique())
    values = np.full((len(spacings), len(periods)), np.nan)
    for row in sweep.itertuples(index=False):
        values[spacings.index(row.dt), periods.index(row.T)] = row.err_max
    with paper_style():
        finite = values[np.isfinite(values) & (values > 0)]
        norm = mpl.colors.LogNorm(vmin=finite.min(), vmax=finite.max()) if finite.size else None
        image = ax.imshow(np.ma.masked_invalid(values), origin="lower", cmap="viridis", norm=norm,
                          aspect="auto")
        ax.figure.colorbar(image, ax=ax, label="err_max")
        for row in sweep.itertuples(index=False):
            x, y = periods.index(row.T), spacings.index(row.dt)
            bright = norm is not None and np.isfinite(row.err_max) and norm(row.err_max) > 0.6
            if row.status in ("ok", "unstable"):
                text = f"{row.err_max:.2g}\n{row.total_flops:.2g} fl"
                if row.status == "unstable":
                    text += "\nunstable"
            else:
                text = row.status.replace("_", "\n")
            ax.text(x, y, text, ha="center", va="center", fontsize=7,
                    color="black" if bright or row.status not in ("ok", "unstable") else "white")
        ax.set_xticks(range(len(periods)), [f"{value:g}" for value in periods])
        ax.set_yticks(range(len(spacings)), [f"{value:g}" for value in spacings])
        ax.set(xlabel="update interval T (s)", ylabel="snapshot spacing Δt (s)")
    return ax


#: Line style of each solver of the scaling study (``reducedbasis.scaling``).
SCALING_STYLES: dict[str, dict[str, Any]] = {
    "full": {"label": "full (generalized-α, O(n))", "color": "black", "marker": "o"},
    "full_solve_ivp": {"label": "solve_ivp BDF", "color": "tab:red", "marker": "v"},
    "full_solve_ivp_radau": {"label": "solve_ivp Radau", "color": "tab:orange", "marker": "^"},
    "reduced_snapshots": {"label": "reduced: windowed snapshots", "color": "tab:blue", "marker": "s"},
    "reduced_global": {"label": "reduced: global POD, online", "color": "tab:green", "marker": "D"},
    "reduced_global_offline": {"label": "reduced: global POD, offline", "color": "tab:green",
                               "marker": "d", "linestyle": ":"},
}


def plot_scaling(table: pd.DataFrame, ax: Any = None, slopes: Mapping[str, float] | None = None,
                 solvers: Sequence[str] | None = None) -> Any:
    """Wall time per simulated second against n, log-log, one line per solver.

    Parameters
    ----------
    table : pandas.DataFrame
        ``results/tables/scaling.csv``: columns ``solver, n, wall_per_sim_s``
        and, optionally, ``extrapolated`` (drawn with open markers and a
        dashed line).
    ax : matplotlib Axes, optional
    slopes : mapping, optional
        Fitted slope per solver, shown in the legend.
    solvers : sequence of str, optional
        Solvers to draw (default: those of :data:`SCALING_STYLES` present).

    Returns
    -------
    matplotlib Axes
    """
    _require_columns(table, ["solver", "n", "wall_per_sim_s"], "table")
    if ax is None:
        _, ax = new_figure()
    if solvers is None:
        solvers = [name for name in SCALING_STYLES if name in set(table["solver"])]
    with paper_style():
        for solver in solvers:
            rows = table[table["solver"] == solver].sort_values("n")
            if rows.empty:
                raise ValueError(f"solvers names {solver!r}, which table does not hold")
            style = dict(SCALING_STYLES.get(solver, {"label": solver, "marker": "x"}))
            label = style.pop("label")
            if slopes is not None and solver in slopes and np.isfinite(slopes[solver]):
                label += f" (slope {slopes[solver]:.2f})"
            extrapolated = (rows["extrapolated"].astype(bool).to_numpy() if "extrapolated" in rows
                            else np.zeros(len(rows), dtype=bool))
            measured = rows[~extrapolated]
            line = ax.plot(measured["n"], measured["wall_per_sim_s"], label=label,
                           markerfacecolor="none" if style.get("linestyle") == ":" else None, **style)
            if extrapolated.any():
                color = line[0].get_color()
                tail = rows.iloc[max(0, int(np.argmax(extrapolated)) - 1):]
                ax.plot(tail["n"], tail["wall_per_sim_s"], color=color, linestyle="--", marker=None)
                ax.plot(rows[extrapolated]["n"], rows[extrapolated]["wall_per_sim_s"], color=color,
                        linestyle="none", marker=style.get("marker"), markerfacecolor="none",
                        label=f"{SCALING_STYLES.get(solver, {}).get('label', solver)}, extrapolated")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set(xlabel="degrees of freedom n", ylabel="wall time per simulated second (s/s)")
        ax.grid(True, which="major", color="0.85", linewidth=0.6)
        ax.legend(loc="best", fontsize=8)
    return ax
