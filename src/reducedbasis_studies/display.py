"""How a notebook shows what it found and what it measured: a findings table first, long tables last.

:func:`findings_table` is the table a rendered notebook opens with (one row
per statement: topic, statement, verdict); :func:`table_preview` shows a long
table at the end, its numbers to three significant digits, units in the
column names, at most ``rows`` rows, with a link to the whole CSV.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from .findings import Finding

__all__ = ["findings_table", "markdown_table", "table_preview", "FINDINGS_HEADER", "PREVIEW_ROWS"]

#: Rows of a long table a rendered notebook shows (the CSV holds them all).
PREVIEW_ROWS = 20
#: The columns of :func:`findings_table` (the front page reads its rows by them).
FINDINGS_HEADER = ("topic", "statement", "verdict")
_VERDICTS = {True: "holds", False: "**does not hold**", None: ""}


def findings_table(findings: Iterable[Finding]) -> str:
    r"""The findings as one Markdown table: topic (once per group), statement, verdict.

    Examples
    --------
    >>> print(findings_table([Finding("a", "x = 1."), Finding("a", "y | 2.", holds=False)]))
    | topic | statement | verdict |
    | --- | --- | --- |
    | a | x = 1. |  |
    |  | y \| 2. | **does not hold** |
    <BLANKLINE>
    """
    lines = ["| " + " | ".join(FINDINGS_HEADER) + " |", "| --- | --- | --- |"]
    topic = None
    for finding in findings:
        shown = "" if finding.topic == topic else _cell(finding.topic)
        topic = finding.topic
        lines.append(f"| {shown} | {_cell(finding.text)} | {_VERDICTS[finding.holds]} |")
    if len(lines) == 2:
        lines.append("| — | no statement | |")
    return "\n".join(lines) + "\n"


def _cell(text: str) -> str:
    """``text`` on one line, its pipes escaped (a Markdown table cell)."""
    return " ".join(str(text).split()).replace("|", "\\|")


def markdown_table(frame: pd.DataFrame, digits: int = 4, missing: str | None = None) -> str:
    """``frame`` as a Markdown table, floats to ``digits`` significant digits (NaN as ``missing``, if given)."""
    def cell(value) -> str:
        if missing is not None and value is not None and not isinstance(value, str) and pd.isna(value):
            return missing  # NaN, and pandas' NA of a nullable column
        if isinstance(value, float):
            return f"{value:.{digits}g}"
        return _cell(value)

    header = "| " + " | ".join(_cell(name) for name in frame.columns) + " |"
    rule = "| " + " | ".join("---" for _ in frame.columns) + " |"
    body = ["| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([header, rule, *body])


def table_preview(frame: pd.DataFrame, path: str | os.PathLike | None, units: Mapping[str, str] | None = None,
                  rows: int = PREVIEW_ROWS, page_dir: str | os.PathLike | None = None) -> str:
    """The first ``rows`` rows of ``frame`` as Markdown, numbers to three significant digits, and a link to ``path``.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table (written to ``path`` by the notebook).
    path : path-like or None
        Where the whole table is (None: a table written nowhere, no link).
    units : mapping of str to str, optional
        Unit of a column, shown in its name (``err_max (m)``).
    rows : int
        Rows shown, >= 1.
    page_dir : path-like, optional
        The directory of the rendered page the link is relative to; by
        default the pipeline's, ``results/notebooks`` beside the table's folder.

    Raises
    ------
    ValueError
        For ``rows`` below 1.
    """
    if not (isinstance(rows, (int, np.integer)) and rows >= 1):
        raise ValueError(f"rows must be a whole number >= 1, got {rows!r}")
    units = dict(units or {})
    shown = frame.head(rows).rename(columns={name: f"{name} ({unit})" for name, unit in units.items()})
    body = markdown_table(shown, digits=3, missing="")
    extent = f"all {len(frame)} rows" if len(frame) <= rows else f"the first {rows} of {len(frame)} rows"
    if path is None:
        return f"{body}\n\n{extent}\n"
    path = Path(path)
    page_dir = path.parent.parent / "notebooks" if page_dir is None else Path(page_dir)
    target = os.path.relpath(path, page_dir).replace(os.sep, "/")
    return f"{body}\n\n{extent}; the whole table: [{path.name}]({target})\n"
