r"""Writing results: tidy CSV files and figures, atomically.

Everything the pipeline leaves under ``results/`` goes through this module so
that the output contract (``docs/outputs.md``) holds in one place:

* CSV: comma-separated, header row, no index column, ``\n`` line endings;
  floats in the shortest representation that round-trips (Python's
  ``repr``), ``-0.0`` written as ``0.0``, missing values as empty fields;
  integer columns as integers.
* Atomic (:func:`~reducedbasis.atomic_files.atomic_open`): the content is
  written to a temporary file in the destination directory and moved into
  place with :func:`os.replace`.  A reader (or Snakemake) never sees a
  half-written file; if writing fails, the previous file, if any, is left
  untouched and no temporary file remains.

The science code never writes files; notebooks call these helpers.
"""

from __future__ import annotations

import io as _io
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .atomic_files import PathLike, atomic_open

__all__ = [
    "figure_png",
    "format_float",
    "write_csv",
    "write_text",
    "save_figure",
]


def format_float(value: float) -> str:
    """Shortest round-trip text of a float; ``-0.0`` gives ``"0.0"``, NaN ``""``.

    Examples
    --------
    >>> format_float(0.1), format_float(-0.0), format_float(1e-300)
    ('0.1', '0.0', '1e-300')
    """
    number = float(value)
    if math.isnan(number):
        return ""
    # -0.0 + 0.0 == +0.0 under round-to-nearest; other values are unchanged.
    return repr(number + 0.0)


def _formatted(frame: pd.DataFrame) -> pd.DataFrame:
    """Copy of ``frame`` with every float column pre-formatted as text."""
    out = {}
    for name in frame.columns:
        column = frame[name]
        if pd.api.types.is_float_dtype(column.dtype):
            values = column.to_numpy(dtype=np.float64, na_value=np.nan)
            # NaN becomes None so that pandas writes its empty na_rep.
            out[name] = pd.Series(
                [None if math.isnan(v) else format_float(v) for v in values],
                index=frame.index,
                dtype=object,
            )
        elif column.dtype == object:
            # Mixed columns (e.g. after a concat): format the floats they hold.
            out[name] = column.map(
                lambda v: None
                if isinstance(v, float) and math.isnan(v)
                else format_float(v)
                if isinstance(v, float)
                else v
            )
        else:
            out[name] = column
    return pd.DataFrame(out, index=frame.index, columns=frame.columns)


def write_csv(frame: pd.DataFrame, path: PathLike) -> Path:
    r"""Write ``frame`` as a contract CSV file, atomically.

    Parameters
    ----------
    frame : pandas.DataFrame
        Tidy table; its index is not written.  Float columns are written in
        shortest round-trip form (``-0.0`` as ``0.0``, NaN as an empty field),
        integer columns as integers, everything else as pandas writes it.
    path : path-like
        Destination; parent directories are created.

    Returns
    -------
    pathlib.Path
        The destination.

    Raises
    ------
    ValueError
        If ``frame`` is not a DataFrame or its column names are not unique.

    Examples
    --------
    >>> import pandas as pd, tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     target = pathlib.Path(folder) / "x.csv"
    ...     _ = write_csv(pd.DataFrame({"m": [3], "v": [-0.0]}), target)
    ...     target.read_text()
    'm,v\n3,0.0\n'
    """
    if not isinstance(frame, pd.DataFrame):
        raise ValueError(f"frame must be a pandas DataFrame, got {type(frame).__name__}")
    if not frame.columns.is_unique:
        raise ValueError(f"frame columns must be unique, got {list(frame.columns)}")
    buffer = _io.StringIO()
    _formatted(frame).to_csv(buffer, index=False, lineterminator="\n")
    target = Path(path)
    with atomic_open(target, "w", newline="") as handle:
        handle.write(buffer.getvalue())
    return target


def write_text(text: str, path: PathLike) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    if not isinstance(text, str):
        raise ValueError(f"text must be a str, got {type(text).__name__}")
    target = Path(path)
    with atomic_open(target, "w", newline="") as handle:
        handle.write(text)
    return target


def figure_png(fig: Any, dpi: int = 150) -> bytes:
    """The PNG bytes of a matplotlib figure at ``dpi``, without metadata that changes from run to run.

    What :func:`save_figure` writes; :mod:`reducedbasis_studies.shown_figures` shows a figure without a file so.
    """
    buffer = _io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, metadata={"Software": None})
    return buffer.getvalue()


def save_figure(
    fig: Any, path: PathLike, *, dpi: int = 150, pdf: bool = True
) -> list[Path]:
    """Save a matplotlib figure as PNG (and a PDF copy beside it), atomically.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : path-like
        PNG destination; must end in ``.png``.  The PDF copy goes to the same
        path with suffix ``.pdf``.
    dpi : int
        PNG resolution; with the default figure sizes of
        :mod:`reducedbasis.plotting` 150 dpi gives about 1000 px across.
    pdf : bool
        Write the PDF copy too.

    Returns
    -------
    list of pathlib.Path
        The files written, PNG first.

    Notes
    -----
    Metadata that would change from run to run (creation dates) is left
    out, so re-running gives the same bytes for the same figure.
    """
    target = Path(path)
    if target.suffix.lower() != ".png":
        raise ValueError(f"path must end in .png, got {str(path)!r}")
    if isinstance(dpi, bool) or not isinstance(dpi, int) or dpi <= 0:
        raise ValueError(f"dpi must be a positive integer, got {dpi!r}")
    written = []
    with atomic_open(target, "wb") as handle:
        handle.write(figure_png(fig, dpi))
    written.append(target)
    if pdf:
        pdf_target = target.with_suffix(".pdf")
        # The PDF keeps the layout the PNG's draw computed (a constrained layout would be worked
        # out again: half of the PDF's time, for the same positions to a fraction of a point).
        engine = fig.get_layout_engine()
        fig.set_layout_engine("none")
        try:
            with atomic_open(pdf_target, "wb") as handle:
                fig.savefig(
                    handle,
                    format="pdf",
                    metadata={"CreationDate": None, "ModDate": None, "Producer": None},
                )
        finally:
            fig.set_layout_engine(engine)
        written.append(pdf_target)
    return written
