"""Figures of the crane study (paper Figs. 9-14), in the paper's style.

- :func:`plot_tip` -- Figs. 11-14: tip displacement against time, the
  unreduced ("actual") solution as a solid line and the reduced system as
  ``+`` markers, basis updates marked;
- :func:`plot_lab_forces` -- the LAB forces of the unreduced run and one
  reduced run;
- :func:`draw_truss` -- the crane (Fig. 9): nodes, bars, LABs, fixed nodes,
  joints and the end node, optionally deformed (deflections magnified);
- :func:`plot_deformed_frames` -- a strip of deformed configurations;
- :func:`plot_backtracking` -- the tip near an update with and without
  backtracking.

Every function draws into axes it is given (or a new paper-style figure)
and returns them; saving is :func:`reducedbasis.io.save_figure`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from reducedbasis.models.crane import Crane
from reducedbasis.plotting import mark_updates, method_style, new_figure, paper_style

from .animation import frame_samples, write_motion

__all__ = [
    "REDUCED_STYLE",
    "plot_tip",
    "plot_lab_forces",
    "draw_truss",
    "bar_segments",
    "write_crane_motion",
    "plot_deformed_frames",
    "plot_backtracking",
]

#: The paper's Figs. 11-14 draw the reduced system as ``+`` markers.
REDUCED_STYLE: dict[str, Any] = {"color": "black", "linestyle": "none", "marker": "+",
                                 "markersize": 6}
ACTUAL_STYLE: dict[str, Any] = {"color": "black", "linestyle": "-", "linewidth": 1.2,
                                "label": "actual"}


def _styles(methods: Sequence[str]) -> dict[str, dict[str, Any]]:
    """``+`` for a single reduced method (the paper's figures), method styles otherwise."""
    if len(methods) == 1:
        label = method_style(methods[0])["label"]
        return {methods[0]: {**REDUCED_STYLE, "label": f"reduced system ({label})"}}
    return {method: method_style(method) for method in methods}


def _rows(frame: pd.DataFrame, method: str, m: int | None) -> pd.DataFrame:
    rows = frame[frame["method"] == method]
    if m is not None:
        rows = rows[rows["m"] == m]
    if rows.empty:
        raise ValueError(f"frame holds no rows of method {method!r}" + ("" if m is None else f", m = {m}"))
    if {"start", "source"} <= set(rows.columns) and len(rows.groupby(["start", "source"])) > 1:
        raise ValueError(f"frame holds several readings of method {method!r}"
                         + ("" if m is None else f", m = {m}") + "; select one (readings.reading_frame)")
    return rows.sort_values("t")


def plot_tip(frame: pd.DataFrame, m: int, methods: Sequence[str] = ("snapshots",),
             update_times: Sequence[float] = (), ax: Any = None, markevery: int = 4) -> Any:
    """Figs. 11-14: tip displacement of ``full`` and of ``methods`` at basis size ``m``.

    Parameters
    ----------
    frame : pandas.DataFrame
        The crane data file (``method, m, start, source, t, tip, ...``; one reading).
    m : int
        Basis size of the reduced runs drawn.
    methods : sequence of str
        Reduced methods to draw (one: ``+`` markers as in the paper).
    update_times : sequence of float
        Basis-update times (s), drawn as dotted lines.
    ax : matplotlib Axes, optional
    markevery : int
        Marker at every ``markevery``-th sample.
    """
    if ax is None:
        _, ax = new_figure()
    with paper_style():
        full = _rows(frame, "full", None)
        ax.plot(full["t"], full["tip"], **ACTUAL_STYLE)
        for method, style in _styles(methods).items():
            rows = _rows(frame, method, m)
            ax.plot(rows["t"], rows["tip"], markevery=markevery, **style)
        mark_updates(ax, update_times)
        ax.set(xlabel="time (sec)", ylabel="tip displacement (m)", xlim=(full["t"].min(), full["t"].max()),
               title=f"m = {m}")
        ax.set_ylim(0.0, 1.3 * float(full["tip"].max()))  # room for the legend
        ax.legend(loc="upper left", ncols=2 if len(methods) > 1 else 1)
    return ax


def plot_lab_forces(frame: pd.DataFrame, sizes: Sequence[int], method: str = "snapshots",
                    axes: Any = None, update_times: Sequence[float] = (), markevery: int = 4) -> Any:
    """LAB forces ``tau_k`` (N) against time: the unreduced run and reduced runs of ``method``.

    One panel per LAB (columns ``tau_1, tau_2, ...`` of the data file); one
    marker per basis size of ``sizes`` (``+`` first, then ``x``, ...).
    """
    names = [column for column in frame.columns if column.startswith("tau_")]
    if not names:
        raise ValueError(f"frame lacks LAB-force columns tau_k; has {list(frame.columns)}")
    if axes is None:
        _, axes = new_figure(ncols=len(names), height=3.8) if len(names) > 1 else new_figure()
    axes = np.atleast_1d(axes)
    full = _rows(frame, "full", None)
    label = method_style(method)["label"]
    markers = ["+", "x", "1", "2", "3"]
    colors = ["black", "tab:red", "tab:blue", "tab:green", "tab:purple"]
    with paper_style():
        for ax, name in zip(axes, names):
            index = name.split("_")[1]
            ax.plot(full["t"], full[name], **ACTUAL_STYLE)
            for number, m in enumerate(sizes):
                rows = _rows(frame, method, m)
                ax.plot(rows["t"], rows[name], linestyle="-", linewidth=0.5, markevery=markevery,
                        marker=markers[number % len(markers)], markersize=5,
                        color=colors[number % len(colors)], label=f"reduced system ({label}), m = {m}")
            ax.axhline(0.0, color="0.8", linewidth=0.6, zorder=0)
            mark_updates(ax, update_times)
            ax.set(xlabel="time (sec)", ylabel=f"LAB {index} force $\\tau_{index}$ (N)",
                   xlim=(full["t"].min(), full["t"].max()))
        axes[0].legend(loc="best", fontsize=8)
    return axes


def _node_coordinates(crane: Crane, t: float, deflection=None, scale: float = 1.0) -> np.ndarray:
    """Complex coordinates of all 2N + 2 nodes (``B_k`` = 2k, ``T_k`` = 2k + 1)."""
    free = crane.rigid_positions(t)
    if deflection is not None:
        free = free + scale * np.asarray(deflection, dtype=float)
    nodes = np.empty(2 * crane.n_sections + 2, dtype=complex)
    nodes[0], nodes[1] = 0.0, 1j * crane.parameters.depth
    nodes[2:] = free[0::2] + 1j * free[1::2]
    return nodes


def draw_truss(crane: Crane, ax: Any = None, t: float = 0.0, deflection=None, scale: float = 1.0,
               labels: bool = True, rigid: bool = False) -> Any:
    """Draw the crane at time ``t`` (the straight configuration at t = 0).

    Section bars are thin black lines, LABs thick red ones, nodes dots;
    ``B_0`` and ``T_0`` sit on the hatched base; the end node ``T_N`` is
    ringed. With ``deflection`` (free DOF, m) the deformed truss
    ``x_r + scale * u`` is drawn, and with ``rigid`` the rigid configuration
    too (grey, dashed).

    Parameters
    ----------
    crane : Crane
    ax : matplotlib Axes, optional
    t : float
        Time of the rigid configuration ``x_r(q(t))`` (s).
    deflection : array_like, shape (n,), optional
    scale : float
        Magnification of the deflection.
    labels : bool
        Name the nodes, joints, LABs and the end node.
    rigid : bool
        Also draw the rigid configuration.
    """
    if ax is None:
        _, ax = new_figure(width=6.4, height=3.6)
    nodes = _node_coordinates(crane, t, deflection, scale)
    labs = set(int(b) for b in crane.lab_bars)
    with paper_style():
        if rigid and deflection is not None:
            straight = _node_coordinates(crane, t)
            for start, end in crane.bar_nodes:
                ax.plot(*_segment(straight, start, end), color="0.65", linestyle="--", linewidth=0.7, zorder=1)
        for bar, (start, end) in enumerate(crane.bar_nodes):
            is_lab = bar in labs
            ax.plot(*_segment(nodes, start, end), color="tab:red" if is_lab else "black",
                    linewidth=2.6 if is_lab else 1.0, solid_capstyle="round", zorder=2,
                    label=("LAB (length-adjustable bar)" if is_lab and bar == min(labs) else None))
        ax.plot(nodes.real[2:], nodes.imag[2:], "o", color="black", markersize=4, zorder=3,
                label="free node (x, y)")
        ax.plot(nodes.real[:2], nodes.imag[:2], "s", color="black", markerfacecolor="white",
                markersize=6, zorder=3, label="fixed node")
        end = nodes[-1]
        ax.plot(end.real, end.imag, "o", markersize=13, markerfacecolor="none", markeredgecolor="tab:blue",
                markeredgewidth=1.4, zorder=3, label="end node (tip)")
        depth = crane.parameters.depth
        # The inertial base: a wall at x = 0 with short hatch strokes behind it.
        ax.plot([0.0, 0.0], [-0.12 * depth, 1.12 * depth], color="0.3", linewidth=1.0, zorder=1)
        for y in np.linspace(-0.1 * depth, 1.1 * depth, 9):
            ax.plot([0.0, -0.06], [y, y - 0.06], color="0.4", linewidth=0.7, zorder=1)
        if labels:
            _label_truss(crane, ax, nodes)
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, fontsize=8)
            ax.margins(x=0.12, y=0.15)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    return ax


def bar_segments(crane: Crane, t: float, deflection=None, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The section bars' and the LABs' end points, (k, 2, 2) each (m): at ``t``, plus ``scale`` x ``deflection``."""
    nodes = _node_coordinates(crane, t, deflection, scale)
    ends = np.array([[[nodes[a].real, nodes[a].imag], [nodes[b].real, nodes[b].imag]] for a, b in crane.bar_nodes])
    labs = np.isin(np.arange(len(ends)), [int(bar) for bar in crane.lab_bars])
    return ends[~labs], ends[labs]


def _segment(nodes: np.ndarray, start: int, end: int) -> tuple[list[float], list[float]]:
    return [nodes[start].real, nodes[end].real], [nodes[start].imag, nodes[end].imag]


def _label_truss(crane: Crane, ax: Any, nodes: np.ndarray) -> None:
    offset = 0.045
    for k in range(crane.n_sections + 1):
        bottom, top = nodes[2 * k], nodes[2 * k + 1]
        ax.annotate(f"$B_{k}$", (bottom.real, bottom.imag), textcoords="offset points", xytext=(4, -13),
                    fontsize=9)
        ax.annotate(f"$T_{k}$", (top.real, top.imag), textcoords="offset points", xytext=(-4, 8), fontsize=9)
    for k in range(1, crane.n_sections + 1):
        joint = nodes[2 * (k - 1)]
        ax.annotate(f"joint {k} ($q_{k}$)", (joint.real, joint.imag), textcoords="offset points",
                    xytext=(10, 10), fontsize=7, color="0.3")
        lab = 0.5 * (nodes[2 * k - 1] + nodes[2 * k + 1])
        ax.annotate(f"LAB {k}", (lab.real, lab.imag + offset), ha="center", fontsize=8, color="tab:red")
    tip = nodes[-1]
    ax.annotate("end node", (tip.real, tip.imag), textcoords="offset points", xytext=(12, -14),
                fontsize=8, color="tab:blue")


def plot_deformed_frames(crane: Crane, times: Sequence[float], deflections: np.ndarray,
                         scale: float = 5.0, axes: Any = None) -> Any:
    """A strip of the deformed crane at ``times`` (deflections magnified ``scale`` times).

    Parameters
    ----------
    crane : Crane
    times : sequence of float
        Times of the frames (s).
    deflections : ndarray, shape (n, len(times))
        Deflections ``u`` at those times (m).
    scale : float
        Magnification.
    axes : sequence of matplotlib Axes, optional
        One per frame; a new one-row figure if omitted.
    """
    deflections = np.asarray(deflections, dtype=float)
    if deflections.shape != (crane.n, len(times)):
        raise ValueError(f"deflections must have shape ({crane.n}, {len(times)}), got {deflections.shape}")
    if axes is None:
        _, axes = new_figure(width=2.0 * len(times), height=2.6, ncols=len(times))
    axes = np.atleast_1d(axes)
    frames = [_node_coordinates(crane, t, deflections[:, j], scale) for j, t in enumerate(times)]
    rigid = [_node_coordinates(crane, t) for t in times]
    everything = np.concatenate(frames + rigid)
    pad = 0.1
    limits = ((everything.real.min() - pad, everything.real.max() + pad),
              (everything.imag.min() - pad, everything.imag.max() + pad))
    for ax, t, j in zip(axes, times, range(len(times))):
        draw_truss(crane, ax, t=t, deflection=deflections[:, j], scale=scale, labels=False, rigid=True)
        ax.set(xlim=limits[0], ylim=limits[1], title=f"t = {t:g} s")
        ax.set_xlabel("")
        ax.set_ylabel("")
        ax.tick_params(labelleft=False, labelbottom=False)
    return axes


def plot_backtracking(t: np.ndarray, tip_full: np.ndarray, tips: dict[str, np.ndarray],
                      update_times: Sequence[float], window: float = 0.06, axes: Any = None) -> Any:
    """The tip near each basis update: actual and reduced runs (e.g. with and without backtracking).

    One panel per update time, ``[t0 - window, t0 + window]``.

    Parameters
    ----------
    t : ndarray
        Grid (s).
    tip_full : ndarray
        Unreduced tip (m).
    tips : dict
        Label -> reduced tip on ``t`` (m).
    update_times : sequence of float
    window : float
        Half-width of each panel (s).
    """
    if axes is None:
        _, axes = new_figure(width=3.0 * len(update_times), height=3.4, ncols=len(update_times))
    axes = np.atleast_1d(axes)
    markers = ["+", "x", "1", "o", "s"]
    with paper_style():
        for ax, t0 in zip(axes, update_times):
            near = (t >= t0 - window - 1e-12) & (t <= t0 + window + 1e-12)
            ax.plot(t[near], tip_full[near], **ACTUAL_STYLE)
            for index, (label, tip) in enumerate(tips.items()):
                before, after = near & (t < t0 - 1e-12), near & (t >= t0 - 1e-12)
                line, = ax.plot(t[before], tip[before], marker=markers[index % len(markers)],
                                linestyle="-", linewidth=0.6, markersize=5, label=label)
                ax.plot(t[after], tip[after], marker=markers[index % len(markers)], linestyle="-",
                        linewidth=0.6, markersize=5, color=line.get_color())
            mark_updates(ax, [t0])
            ax.set(xlabel="time (sec)", title=f"update at t = {t0:g} s")
        axes[0].set_ylabel("tip displacement (m)")
        axes[0].legend(loc="best", fontsize=8)
    return axes


def write_crane_motion(crane: Crane, times: np.ndarray, runs: Mapping[str, np.ndarray], path, scale: float,
                       frames: int = 40) -> Path:
    """A GIF of the crane over ``times`` (s): one panel per run of ``runs`` (label -> deflections (n, n_t), m).

    Each panel shows the rigid configuration (grey, dashed), the bars and the
    LABs (red) deflected ``scale`` times, at ``frames`` evenly spread samples
    (:func:`~reducedbasis_studies.animation.write_motion`).
    """
    samples = frame_samples(len(times), frames)
    deflections = list(runs.values())

    def segments(panel: int, frame: int):
        j = samples[frame]
        bars, labs = bar_segments(crane, float(times[j]), deflections[panel][:, j], scale)
        return np.concatenate(bar_segments(crane, float(times[j]))), bars, labs

    styles = [{"colors": "0.7", "linewidths": 0.7, "linestyles": "--"}, {"colors": "black", "linewidths": 1.0},
              {"colors": "tab:red", "linewidths": 2.4}]
    return write_motion(path, list(runs), len(samples), segments, styles,
                        title=lambda frame: f"t = {times[samples[frame]]:.2f} s, deflection x {scale:g}")
