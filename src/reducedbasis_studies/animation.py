"""A truss in motion, unreduced and reduced side by side: a GIF by matplotlib's animation module.

:func:`write_motion` draws one panel per run, its bars as line collections
whose segments each frame replaces, and writes the frames as a GIF (Pillow,
which matplotlib already needs); :func:`gif_html` is the ``<img>`` that embeds it in
a notebook's page (nbconvert renders no ``image/gif`` output, but HTML).
"""

from __future__ import annotations

import base64
import html
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.collections import LineCollection
from mpl_toolkits.mplot3d.art3d import Line3DCollection

__all__ = ["frame_samples", "write_motion", "gif_html"]


def frame_samples(samples: int, frames: int) -> list[int]:
    """At most ``frames`` grid samples, evenly spread from the first to the last of ``samples`` (>= 1)."""
    if not (isinstance(frames, int) and frames >= 2):
        raise ValueError(f"frames must be a whole number >= 2, got {frames!r}")
    if not (isinstance(samples, int) and samples >= 1):
        raise ValueError(f"samples must be a whole number >= 1, got {samples!r}")
    step = max(1, -(-(samples - 1) // (frames - 1)))  # ceiling: no more than `frames` frames
    picked = list(range(0, samples, step))
    return picked if picked[-1] == samples - 1 else [*picked, samples - 1]


def write_motion(path: str | os.PathLike, titles: Sequence[str], frames: int,
                 segments: Callable[[int, int], Sequence[np.ndarray]], styles: Sequence[dict],
                 limits: Sequence[tuple[float, float]] | None = None, *, fps: int = 8,
                 size: tuple[float, float] = (8.0, 3.4), dpi: int = 80,
                 title: Callable[[int], str] | None = None) -> Path:
    """Write a GIF of ``frames`` frames, one panel per entry of ``titles``; atomic (a temporary file renamed).

    Parameters
    ----------
    path : path-like
        The GIF (must end in ``.gif``).
    titles : sequence of str
        Each panel's title (the run it shows).
    frames : int
        Number of frames, >= 1.
    segments : callable
        ``segments(panel, frame)``: one array of line segments (k, 2, d) per
        layer (e.g. the rigid truss, the deflected one), ``d`` = 2 or 3 (3: 3-D panels).
    styles : sequence of dict
        Each layer's line style (``colors``, ``linewidths``, ``linestyles``).
    limits : sequence of (float, float), optional
        The axes' limits, one pair per coordinate (m), the same in every
        frame; by default the extent of every frame's segments, 5 % wider.
    fps : int
        Frames per second of the GIF.
    size, dpi :
        Figure size (in) and resolution.
    title : callable, optional
        ``title(frame)``: the figure's title at each frame (e.g. the time).
    """
    target = Path(path)
    if target.suffix.lower() != ".gif":
        raise ValueError(f"path must end in .gif, got {str(path)!r}")
    if not (isinstance(frames, int) and frames >= 1):
        raise ValueError(f"frames must be a whole number >= 1, got {frames!r}")
    drawn = [[[np.asarray(lines, dtype=float) for lines in segments(panel, frame)] for frame in range(frames)]
             for panel in range(len(titles))]  # every panel's segments at every frame, made once
    dimension = drawn[0][0][0].shape[-1]
    if limits is None:
        points = np.concatenate([lines.reshape(-1, dimension) for panel in drawn for frame in panel
                                 for lines in frame])
        low, high = points.min(axis=0), points.max(axis=0)
        centre, half = (low + high) / 2, 0.525 * (high - low).max()
        limits = [(c - half, c + half) for c in centre]
    three_d = dimension == 3
    figure = plt.figure(figsize=size, dpi=dpi)  # (a constrained layout, worked out at every frame: slow)
    layers = []
    for panel, name in enumerate(titles):
        ax = figure.add_subplot(1, len(titles), panel + 1, projection="3d" if three_d else None)
        kind = Line3DCollection if three_d else LineCollection
        layers.append([kind(lines, **style) for lines, style in zip(drawn[panel][0], styles)])
        for collection in layers[-1]:
            ax.add_collection3d(collection) if three_d else ax.add_collection(collection)
        for set_limits, pair in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim) if three_d else
                                    (ax.set_xlim, ax.set_ylim), limits):
            set_limits(*pair)
        ax.set_box_aspect((1, 1, 1), zoom=1.4) if three_d else ax.set_aspect("equal")
        ax.set_title(name, fontsize=9)
        ax.set_axis_off()  # (tick labels, drawn again at every frame, were most of a frame's time)
    heading = figure.suptitle(title(0) if title else "", fontsize=10)

    def update(frame: int):
        for panel, collections in enumerate(layers):
            for collection, lines in zip(collections, drawn[panel][frame]):
                collection.set_segments(lines)
        if title is not None:
            heading.set_text(title(frame))
        return [collection for collections in layers for collection in collections]

    animation = FuncAnimation(figure, update, frames=frames, blit=False)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(suffix=".gif", dir=target.parent)
    os.close(handle)
    try:
        animation.save(temporary, writer=PillowWriter(fps=fps), dpi=dpi)
        os.chmod(temporary, 0o644)  # (mkstemp's 0600 would hide the file from a web server)
        os.replace(temporary, target)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
        plt.close(figure)
    return target


def gif_html(path: str | os.PathLike, alt: str) -> str:
    """An ``<img>`` holding the GIF at ``path`` (base64): the page shows it with no file beside it."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img src="data:image/gif;base64,{data}" alt="{html.escape(alt)}" style="max-width:100%">'
