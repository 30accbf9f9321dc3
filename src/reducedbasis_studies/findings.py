"""What a notebook states, as records computed from the study's tables.

Each study's findings module (``spring_mass_findings``, ``crane_findings``,
``summary_findings``, ``scaling_findings``, ``adaptive_findings``) turns the
tables a notebook has just written into a list of :class:`Finding` records:
the statement with its numbers filled in, the numbers themselves and, for a
claim (a statement of the paper, a target, a reference value), whether it
holds. The notebook only renders them (:func:`to_markdown`); the verdict
rules live here and are tested.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Finding", "to_markdown", "falls_monotonically", "fmt", "growing_mode_findings"]


@dataclass(frozen=True)
class Finding:
    """One statement of a notebook, computed from its tables.

    Attributes
    ----------
    topic : str
        Short heading the statement belongs to (e.g. ``"convergence in m"``).
    text : str
        The statement, Markdown, with its numbers filled in.
    holds : bool or None
        For a claim (the paper's, a target, a reference value): whether the
        measurement supports it. ``None`` for a plain measurement.
    values : mapping
        The numbers behind the text (for tests and for readers of the record).
    """

    topic: str
    text: str
    holds: bool | None = None
    values: Mapping[str, object] = field(default_factory=dict)


def to_markdown(findings: Iterable[Finding]) -> str:
    """Findings as Markdown: one bullet each, grouped under their topic in order.

    Examples
    --------
    >>> print(to_markdown([Finding("a", "x = 1."), Finding("a", "y = 2.", holds=False)]))
    **a**
    <BLANKLINE>
    - x = 1.
    - y = 2. (**does not hold**)
    <BLANKLINE>
    """
    lines: list[str] = []
    topic = None
    for finding in findings:
        if finding.topic != topic:
            if lines:
                lines.append("")
            lines += [f"**{finding.topic}**", ""]
            topic = finding.topic
        verdict = {True: " (holds)", False: " (**does not hold**)", None: ""}[finding.holds]
        lines.append(f"- {finding.text}{verdict}")
    return "\n".join(lines) + "\n"


def falls_monotonically(values: Sequence[float]) -> bool:
    """Whether every value is smaller than the one before (at least two values).

    Examples
    --------
    >>> falls_monotonically([0.5, 0.3, 0.1]), falls_monotonically([0.5, 0.6, 0.1])
    (True, False)
    """
    values = np.asarray(values, dtype=float)
    return bool(values.size >= 2 and np.all(np.diff(values) < 0))


def fmt(values: Iterable[float], spec: str = ".3g") -> str:
    """Numbers joined by commas in one format.

    Examples
    --------
    >>> fmt([0.12345, 2.0])
    '0.123, 2'
    """
    return ", ".join(f"{float(value):{spec}}" for value in values)


def growing_mode_findings(errors, topic: str = "growing modes") -> list[Finding]:
    """The runs whose projected system had a growing mode, from an errors table's ``growing_windows``.

    What :class:`~reducedbasis.windows.GrowingModeWarning` says run by run,
    stated once: how many runs had a window whose projected system can grow
    (a complex or negative eigenvalue), and which (method, form, m, reading,
    backtrack: windows). ``values``: ``runs``, ``growing`` (the count) and
    ``windows`` (the growing windows of each such run, by its label).
    Empty for a table without the column.
    """
    if "growing_windows" not in errors:
        return []
    growing = errors[errors.growing_windows > 0]
    labels = {f"{row.method}, {row.form}, m = {row.m}, ({row.start}, {row.source})"
              + (f", b = {row.b:g} s" if "b" in errors and row.b > 0 else ""): int(row.growing_windows)
              for row in growing.itertuples()}
    if not labels:
        text = f"No run's projected system had a growing mode ({len(errors)} runs)."
    else:
        listed = "; ".join(f"{label}: {windows} window{'s' if windows > 1 else ''}"
                           for label, windows in labels.items())
        text = (f"{len(labels)} of {len(errors)} runs had windows whose projected system has a growing mode "
                f"(a complex or negative eigenvalue): {listed}.")
    return [Finding(topic, text, values={"runs": len(errors), "growing": len(labels), "windows": labels})]
