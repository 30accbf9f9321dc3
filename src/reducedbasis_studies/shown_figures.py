"""How a notebook shows a figure: as the PNG file it writes, then closed; one draw per file.

Under a notebook's inline backend every figure would be drawn three times
or more: for its PNG file, for its PDF copy, again for the page, and again
each time an interactive-mode figure turns stale while it is being built.
:func:`show_figure` draws the PNG and the PDF once each, shows the PNG's
bytes (so the page shows exactly the file), and closes the figure, so that
no backend draws it again.
The pipeline runs its notebooks with the non-interactive Agg backend
(``workflow/scripts/run_notebook.py``); a figure appears in a page only if it
is shown this way.
"""

from __future__ import annotations

import io
import os

import PIL.Image

from reducedbasis.io import figure_png, save_figure

__all__ = ["show_figure", "SHOWN_DPI"]

#: Resolution of a shown PNG (dots per inch): that of the PNG files; the page lays it out at the
#: figure's own ``dpi`` (100 in the paper style): the size of an inline figure, with 1.5 times its pixels a side.
SHOWN_DPI = 150


def show_figure(fig, path: str | os.PathLike | None = None) -> None:
    """Show ``fig`` in the notebook as its PNG, written to ``path`` if given, then close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure; closed on return, also when saving fails.
    path : path-like, optional
        PNG destination (:func:`reducedbasis.io.save_figure`, at :data:`SHOWN_DPI`, with its
        PDF copy); without it the figure is shown and no file is written.
    """
    import matplotlib.pyplot as plt
    from IPython.display import Image, display

    try:
        png = figure_png(fig, SHOWN_DPI) if path is None else save_figure(fig, path, dpi=SHOWN_DPI)[0].read_bytes()
        scale = fig.dpi / SHOWN_DPI
    finally:
        plt.close(fig)
    with PIL.Image.open(io.BytesIO(png)) as image:  # laid out at the figure's own dpi (CSS px)
        width = round(image.width * scale)
    display(Image(data=png, format="png", width=width))
