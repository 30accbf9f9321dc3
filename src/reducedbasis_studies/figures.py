"""The figures of the studies: Fig. 2, error against cost, the sweep, the scaling, the readings.

Built on the paper-like style of :mod:`reducedbasis.plotting`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from reducedbasis.plotting import (
    apply_axes_style,
    mark_updates,
    method_label,
    method_style,
    new_figure,
    paper_style,
    plot_methods,
    require_columns,
)

from .readings import reading_label, reading_rows
from .settings import PAPER_METHODS, READINGS
from .summary import bounded, total_flops

__all__ = ["COST_MARKERS", "SCALING_STYLES", "plot_error_control", "plot_error_vs_cost", "plot_studies_error_vs_cost",
           "plot_readings",
           "plot_scaling", "plot_sweep", "plot_taylor_coefficients"]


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
    require_columns(table, ["k", "derivative", "percent"], "table")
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



#: Marker of each basis method on the error-versus-cost plane.
COST_MARKERS: dict[str, str] = {
    "path_derivatives": "P", "snapshots": "o", "ritz": "s", "modal": "^", "guyan": "D", "pod": "v",
    "modal_configurations": "<",
}


def plot_error_vs_cost(summary: pd.DataFrame, ax: Any, study: str) -> Any:
    """err_max against total flops (log-log) for one study of the summary table.

    One marker shape per method, filled for the standard form and open for the
    mass-normalised one, with ``m`` written beside each point; error-controlled
    rows one series per target (``x`` the loosest, ``+`` the others). Rows of the
    a-posteriori reading ``start = unreduced`` are left out (they measure each
    window's own error, not a run a user can make), and so are the runs that
    did not stay bounded (``status`` other than ``ok``: an ``unstable`` run's
    error can be 1e270, which no axis shows beside the others; the table lists
    them).
    """
    require_columns(summary, ["study", "method", "form", "m", "err_max", "basis_flops", "solve_flops"],
                     "summary")
    rows = bounded(summary)
    rows = rows[rows["study"] == study]
    if "start" in rows:
        rows = rows[rows["start"] == "reduced"]
    if rows.empty:
        raise ValueError(f"study {study!r} has no rows in summary")
    with paper_style():
        targets = rows["target_rel"] if "target_rel" in rows else pd.Series(np.nan, index=rows.index)
        for (method, form, target), group in rows.groupby(["method", "form", targets], sort=False, dropna=False):
            total = total_flops(group)
            color = method_style(method).get("color", "black")
            filled = form == "standard"
            marker, aimed = COST_MARKERS.get(method, "x"), ""
            if not pd.isna(target):  # a controlled twin: one marker for the loosest target, one for the others
                marker, aimed = ("x" if target == targets.max() else "+"), f", target {target:g} × peak"
            ax.loglog(total, group["err_max"], linestyle="none", marker=marker, markersize=6,
                      markerfacecolor=color if filled else "none", markeredgecolor=color,
                      label=f"{method_label(method)} ({'standard' if filled else 'mass-normalised'}{aimed})")
            for x, y, m in zip(total, group["err_max"], group["m"]):
                ax.annotate(str(int(m)), (x, y), textcoords="offset points", xytext=(4, 2), fontsize=7,
                            color=color)
        ax.set(xlabel="total operations (basis + reduced solve), flops", ylabel="err_max", title=study)
        ax.xaxis.set_minor_formatter(mpl.ticker.NullFormatter())
        ax.yaxis.set_minor_formatter(mpl.ticker.NullFormatter())
    return ax


def plot_studies_error_vs_cost(summary: pd.DataFrame, studies: Sequence[str]) -> Any:
    """One :func:`plot_error_vs_cost` panel per study, side by side, under one legend of every study's series."""
    fig, axes = new_figure(width=max(9.0, 6.5 * len(studies)), height=6.2, ncols=len(studies))
    axes = np.atleast_1d(axes)
    for ax, study in zip(axes, studies):
        plot_error_vs_cost(summary, ax, study)
    legend = {}  # each label once, whichever panel has it
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
    fig.legend(legend.values(), legend.keys(), loc="outside lower center", ncols=min(3, len(legend)), fontsize=8,
               frameon=False)
    return fig


def plot_sweep(sweep: pd.DataFrame, ax: Any) -> Any:
    """Heat map of err_max over (T, dt) with total flops written in each cell.

    Failed points are left blank and labelled with their status
    (``rank_deficient``, ``failed``); unstable ones are coloured and marked.
    """
    require_columns(sweep, ["T", "dt", "status", "err_max", "total_flops"], "sweep")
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
    require_columns(table, ["solver", "n", "wall_per_sim_s"], "table")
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


def plot_readings(table: pd.DataFrame, study: str, axes: Sequence[Any]) -> Sequence[Any]:
    """err_max against m, one line per reading, one panel per method (b = 0).

    ``table`` is ``readings.csv``; the paper's reading (``paper_reading``) is
    drawn solid and labelled so.
    """
    require_columns(table, ["study", "method", "m", "start", "source", "b", "err_max", "paper_reading"], "table")
    rows = table[(table.study == study) & (table.b == 0)]
    with paper_style():
        for ax, method in zip(axes, PAPER_METHODS):
            for (start, source), group in rows[rows.method == method].groupby(["start", "source"], sort=False):
                group = group.sort_values("m")
                paper = bool(group.paper_reading.any())
                ax.semilogy(group.m, group.err_max, "o-" if paper else "s--", linewidth=1.6 if paper else 0.9,
                            label=f"{start}, {source}" + (" (the paper's)" if paper else ""))
            ax.set(xlabel="basis size m", ylabel="err_max", title=f"{study}: {method_label(method)}",
                   xticks=sorted(set(rows.m)))
            ax.legend(fontsize=7)
    return axes


def plot_reading_panels(frame: pd.DataFrame, column: str, sizes: Sequence[int], methods: Sequence[str],
                        ylabel: str, figures: tuple[str, str] | None = None,
                        update_times: Sequence[float] = ()) -> Any:
    """One panel per basis size (rows) and reading (columns): ``column`` of ``full`` and of ``methods``.

    Parameters
    ----------
    frame : pandas.DataFrame
        A study data file (``method, m, start, source, t, <column>``).
    column : str
        The plotted quantity, labelled ``ylabel``.
    sizes : sequence of int
        Basis sizes, one row of panels each.
    methods : sequence of str
        Reduced methods drawn in every panel.
    figures : (start, source), optional
        The reading of the paper's figures: its column title says so.
    update_times : sequence of float
        Basis-update times (s), dotted.

    Returns
    -------
    numpy.ndarray of matplotlib Axes
        Shape ``(len(sizes), len(READINGS))``.
    """
    require_columns(frame, ["method", "m", "start", "source", "t", column], "frame")
    full = frame[frame.method == "full"]
    with paper_style():
        _, axes = plt.subplots(len(sizes), len(READINGS), sharex=True, sharey="row", squeeze=False,
                                        figsize=(3.2 * len(READINGS), 2.2 * len(sizes)), layout="constrained")
        for i, size in enumerate(sizes):
            for j, reading in enumerate(READINGS):
                ax = axes[i, j]
                apply_axes_style(ax)
                rows = reading_rows(frame[(frame.m == size) & frame.method.isin(methods)], reading)
                plot_methods(pd.concat([full, rows]), y=column, methods=["full", *dict.fromkeys(rows.method)],
                             ax=ax, markevery=8)
                mark_updates(ax, update_times)
                if (i, j) != (0, 0):  # one legend: the first panel's
                    ax.get_legend().remove()
                title = reading_label(reading) + (" -- the figures'" if reading == figures else "")
                ax.set_title(f"m = {size}: {title}", fontsize=8)
        for ax in axes[-1]:
            ax.set_xlabel("time (s)")
        for ax in axes[:, 0]:
            ax.set_ylabel(ylabel)
    return axes


def plot_error_control(cases: pd.DataFrame, targets: Sequence[float]) -> Any:
    """Achieved against requested err_max (both over the output's peak), one panel per system.

    ``cases`` has the columns of ``results/tables/error_control.csv``
    (:data:`reducedbasis_studies.error_control.COLUMNS`). Each line is a
    (method, m, basis) case; open markers and dashes the size kept, filled the
    basis allowed to grow; on or below the dashed diagonal the target is met.

    Returns
    -------
    matplotlib Figure
    """
    require_columns(cases, ["system", "method", "m", "m_max", "target_rel", "target", "err_max"], "cases")
    names = list(dict.fromkeys(cases.system))
    columns = (len(names) + 1) // 2
    fig, axes = plt.subplots(2, columns, figsize=(3.2 * columns, 6.4), squeeze=False, layout="constrained")
    for ax, name in zip(axes.flat, names):
        part = cases[cases.system == name]
        for (method, m, m_max), group in part.groupby(["method", "m", "m_max"]):
            grown = m_max > m
            peak = group.target / group.target_rel
            ax.loglog(group.target_rel, group.err_max / peak, "o-" if grown else "o--", ms=3,
                      mfc=None if grown else "none", label=f"{method} m={m}" + (f"→{m_max}" if grown else ""))
        ax.loglog(targets, targets, "k--", lw=0.8, label="achieved = requested")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("requested err_max / peak", fontsize=8)
        ax.set_ylabel("achieved err_max / peak", fontsize=8)
        ax.legend(fontsize=5)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    return fig
