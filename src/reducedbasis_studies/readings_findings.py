"""What the readings notebook states, computed from readings.csv and the verdicts."""

from __future__ import annotations

import pandas as pd

from .findings import Finding, fmt
from .readings import PAPER_METHODS, READINGS

__all__ = ["readings_findings"]

_LABEL = {"path_derivatives": "path derivatives", "snapshots": "snapshots"}


def _name(start: str, source: str) -> str:
    return f"(start = {start}, source = {source})"


def readings_findings(table: pd.DataFrame, verdicts: pd.DataFrame, selected: tuple[str, str]) -> list[Finding]:
    """The selected reading, each reading's verdicts, and how far the practical reading is from it.

    Parameters
    ----------
    table : pandas.DataFrame
        ``readings.csv`` (:func:`~reducedbasis_studies.readings.readings_table`, marked).
    verdicts : pandas.DataFrame
        :func:`~reducedbasis_studies.readings.reading_verdicts` of ``table``.
    selected : (str, str)
        The reading :func:`~reducedbasis_studies.readings.select_paper_reading` chose.
    """
    findings = [Finding("the paper's reading", f"The rule selects {_name(*selected)}: the reading under which "
                        "the paper's figures and statements come out best (criteria in "
                        "`reducedbasis_studies.readings.select_paper_reading`).",
                        values={"start": selected[0], "source": selected[1]})]
    for row in verdicts.itertuples(index=False):
        reading = (row.start, row.source)
        plain = table[(table.study == row.study) & (table.start == row.start) & (table.source == row.source)
                      & (table.b == 0)]
        parts = []
        for method in PAPER_METHODS:
            rows = plain[plain.method == method].sort_values("m")
            falls = bool(getattr(row, f"falls_{method}"))
            parts.append(f"{_LABEL[method]} err_max {fmt(rows.err_max)} m "
                         f"({'falls' if falls else 'does not fall'} with m)")
        text = f"{row.study}, {_name(*reading)}: " + "; ".join(parts)
        text += f"; snapshots better at {row.suggested_better} of {row.sizes} sizes"
        if isinstance(row.within_axes, bool) or row.within_axes in (True, False):
            text += ("; every curve inside the printed axes of Figs. 4-8" if row.within_axes
                     else "; some curve leaves the printed axes of Figs. 4-8")
        text += (f"; largest jump at an update {row.jump_relative:.2g} of the peak"
                 + (f", backtracking smaller at {row.backtracking_reduces} of {row.backtracked_sizes} sizes"
                    if row.backtracked_sizes else "") + ".")
        holds = bool(row.falls_path_derivatives) and bool(row.falls_snapshots)
        findings.append(Finding("each reading (b = 0)", text, holds=holds if reading == selected else None,
                                values={"study": row.study, "start": row.start, "source": row.source}))
    practical = READINGS[0]
    if selected != practical:
        for study, rows in table[table.b == 0].groupby("study", sort=False):
            keys = ["method", "m"]
            paper = rows[(rows.start == selected[0]) & (rows.source == selected[1])].set_index(keys).err_max
            used = rows[(rows.start == practical[0]) & (rows.source == practical[1])].set_index(keys).err_max
            common = paper.index.intersection(used.index)
            ratio = (used[common] / paper[common]).to_numpy()
            findings.append(Finding(
                "the reading a user can run", f"{study}: the practical reading {_name(*practical)} has "
                f"{fmt([ratio.min()], '.2g')} to {fmt([ratio.max()], '.2g')} times the err_max of the paper's "
                f"reading over the methods and sizes run.", values={"study": study, "ratio_min": float(ratio.min()),
                                                                  "ratio_max": float(ratio.max())}))
    return findings
