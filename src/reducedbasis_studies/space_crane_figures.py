"""Figures of the space-crane study (notebook 10): the truss in motion, the tip, the LAB forces, error versus cost."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection

from reducedbasis.models.space_crane import SpaceCrane

from .animation import frame_samples, write_motion
from .figures import COST_MARKERS

__all__ = ["node_positions", "truss_instants", "plot_truss", "plot_tip", "plot_lab_forces", "plot_error_vs_cost",
           "run_label", "standard_runs", "write_space_crane_motion"]


def node_positions(crane: SpaceCrane, t: float, u: np.ndarray | None = None, magnification: float = 1.0) -> np.ndarray:
    """Every node's position (n_nodes, 3) (m): rigid at ``t``, plus ``magnification`` times the deflection ``u``."""
    geometry = crane.geometry
    positions = np.array(geometry.reference, dtype=float)                # fixed nodes stay where they are
    free = crane.rigid_positions(t)
    if u is not None:
        free = free + magnification * np.asarray(u, dtype=float)
    positions[geometry.free] = free.reshape(-1, 3)
    return positions


def _bars(ax, crane: SpaceCrane, positions: np.ndarray, **style) -> None:
    segments = positions[crane.geometry.bars]                               # (n_bars, 2, 3)
    ax.add_collection3d(Line3DCollection(segments, **style))


def truss_instants(tip: np.ndarray, u: np.ndarray, bay_length: float) -> tuple[list[int], float]:
    """Samples to draw, and the magnification of the deflection (one significant digit).

    The samples: the start, a quarter and half of the run, and the tip's
    largest deflection; the magnification makes the largest node
    displacement about half a bay (``bay_length``, m).
    """
    count = u.shape[1]
    samples = sorted({0, count // 4, count // 2, int(np.argmax(np.linalg.norm(tip, axis=0)))})
    peak = float(np.abs(u).max())
    return samples, (float(f"{0.5 * bay_length / peak:.0g}") if peak > 0 else 1.0)


def plot_truss(crane: SpaceCrane, times: Sequence[float], deflections: np.ndarray, magnification: float) -> Figure:
    """The truss at ``times`` (s): rigid (grey) and deflected by ``magnification`` x ``deflections`` (n, len(times))."""
    figure = plt.figure(figsize=(3.2 * len(times), 3.9), layout="constrained")
    every = np.vstack([node_positions(crane, t) for t in times])
    low, high = every.min(axis=0), every.max(axis=0)
    centre, half = (low + high) / 2, (high - low).max() / 2 * 1.05
    for index, t in enumerate(times):
        ax = figure.add_subplot(1, len(times), index + 1, projection="3d")
        _bars(ax, crane, node_positions(crane, t), colors="0.75", linewidths=0.6)
        _bars(ax, crane, node_positions(crane, t, deflections[:, index], magnification), colors="C0",
              linewidths=0.9)
        for axis, set_limits in zip(range(3), (ax.set_xlim, ax.set_ylim, ax.set_zlim)):
            set_limits(centre[axis] - half, centre[axis] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_title(f"t = {t:g} s", fontsize=9)
        ax.set_xlabel("x (m)", fontsize=7)
        ax.set_ylabel("y (m)", fontsize=7)
        ax.set_zlabel("z (m)", fontsize=7)
        ax.tick_params(labelsize=6)
    figure.suptitle(f"Space crane, n = {crane.n}: rigid (grey), deflected x {magnification:g} (blue)", fontsize=10)
    return figure


def standard_runs(table: pd.DataFrame) -> pd.DataFrame:
    """The unreduced run and the standard-form runs of a fixed schedule (tables without ``form``: every row)."""
    if "target_rel" in table:
        table = table[table.target_rel.isna()]  # not the error-controlled twins
    return table[table.form.isin(["none", "standard"])] if "form" in table else table


def run_label(method: str, points: int, m: int) -> str:
    """``modal (3 configurations), m = 15`` and the like."""
    name = method.replace("_", " ")
    if method == "modal":
        name += " (window start)" if points == 1 else f" ({points} configurations)"
    return f"{name}, m = {m}"


def plot_tip(crane: SpaceCrane, series: pd.DataFrame, runs: Sequence[tuple[str, int, int]]) -> Figure:
    """Left: the end effector's rigid path (3-D). Right: its deflection components, unreduced and ``runs``."""
    figure = plt.figure(figsize=(10, 3.6), layout="constrained")
    path = figure.add_subplot(1, 2, 1, projection="3d")
    full = series[series.method == "full"]
    tip_path = crane.tip_rows() @ crane.rigid_positions(full.t.to_numpy())
    path.plot(*tip_path, color="k")
    path.scatter(*tip_path[:, 0], color="C2", label="start")
    path.scatter(*tip_path[:, -1], color="C3", label="end")
    path.set_title("end-effector path (rigid)", fontsize=9)
    path.legend(fontsize=7)
    ax = figure.add_subplot(1, 2, 2)
    for axis, color in zip("xyz", ("C0", "C1", "C2")):
        ax.plot(full.t, full[f"tip_{axis}"], color=color, label=f"unreduced {axis}")
        for style, (method, points, m) in zip(("--", ":"), runs):
            rows = series[(series.method == method) & (series.points == points) & (series.m == m)]
            ax.plot(rows.t, rows[f"tip_{axis}"], style, color=color,
                    label=run_label(method, points, m) if axis == "x" else None)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tip deflection (m)")
    ax.legend(fontsize=7, ncols=2)
    return figure


def plot_lab_forces(series: pd.DataFrame, runs: Sequence[tuple[str, int, int]]) -> Figure:
    """Each LAB's force (kN) over the manoeuvre: unreduced (solid) and ``runs`` (dashed, dotted)."""
    labs = sorted(column for column in series.columns if column.startswith("tau_"))
    figure, axes = plt.subplots(1, len(labs), figsize=(3.6 * len(labs), 3.2), layout="constrained", squeeze=False)
    full = series[series.method == "full"]
    for ax, column in zip(axes[0], labs):
        ax.plot(full.t, full[column] / 1e3, color="k", label="unreduced")
        for style, (method, points, m) in zip(("--", ":"), runs):
            rows = series[(series.method == method) & (series.points == points) & (series.m == m)]
            ax.plot(rows.t, rows[column] / 1e3, style, label=run_label(method, points, m))
        ax.set_title(f"LAB {column.split('_')[1]}", fontsize=9)
        ax.set_xlabel("t (s)")
    axes[0, 0].set_ylabel("force (kN, tension +)")
    axes[0, 0].legend(fontsize=7)
    return figure


def plot_error_vs_cost(table: pd.DataFrame, target: float = 0.01) -> Figure:
    """The larger of the tip and LAB-force errors against the flops of each standard-form run, the target dashed."""
    figure, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    reduced = standard_runs(table)
    reduced = reduced[reduced.method != "full"]
    for (method, points), rows in reduced.groupby(["method", "points"], sort=False):
        rows = rows.sort_values("m")
        error = np.maximum(rows.tip_error, rows.lab_force_error)
        label = run_label(method, points, 0).rsplit(",", 1)[0]
        ax.loglog(rows.flops, error, marker=COST_MARKERS.get(method, "x"), linestyle="-" if points <= 1 else "--",
                  label=label)
        for x, y, m in zip(rows.flops, error, rows.m):
            ax.annotate(f"{m}", (x, y), fontsize=7, textcoords="offset points", xytext=(3, 3))
    ax.axhline(target, color="k", linestyle=":", label=f"target {target:g}")
    ax.set_xlabel("flops of the reduced run (bases, projections, steps)")
    ax.set_ylabel("max(tip error, LAB-force error) / peak")
    ax.legend(fontsize=7)
    return figure


def write_space_crane_motion(crane: SpaceCrane, times: np.ndarray, runs: Mapping[str, np.ndarray], path,
                             magnification: float, frames: int = 30) -> Path:
    """A GIF of the space crane over ``times`` (s): one 3-D panel per run (label -> deflections (n, n_t), m).

    Rigid (grey) and deflected ``magnification`` times (blue), at ``frames``
    evenly spread samples (:func:`~reducedbasis_studies.animation.write_motion`).
    """
    samples = frame_samples(len(times), frames)
    deflections = list(runs.values())
    bars = crane.geometry.bars

    def segments(panel: int, frame: int):
        j = samples[frame]
        t = float(times[j])
        return (node_positions(crane, t)[bars],
                node_positions(crane, t, deflections[panel][:, j], magnification)[bars])

    styles = [{"colors": "0.75", "linewidths": 0.6}, {"colors": "C0", "linewidths": 0.9}]
    return write_motion(path, list(runs), len(samples), segments, styles, size=(8.0, 4.0),
                        title=lambda frame: f"t = {times[samples[frame]]:.1f} s, deflection x {magnification:g}")
