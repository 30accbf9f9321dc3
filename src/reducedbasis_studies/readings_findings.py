"""The paper's statements tested reading by reading, computed from the tables.

:func:`readings_findings` is what the readings notebook (07) states from
``readings.csv`` and the verdicts. :func:`per_reading_findings` is what the
two study notebooks state from their error tables, which hold the paper's
two methods under all four readings: per reading, whether err_max falls as
m grows and whether the suggested method (snapshots) is better than path
derivatives at most sizes ("only marginally better in most cases"), the
figures' reading first, then how far the reading a user can run is from the
figures' one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import pandas as pd

from .findings import Finding, falls_monotonically, fmt
from .readings import PAPER_METHODS, PRACTICAL_READING, READINGS, reading_label, reading_rows

__all__ = ["readings_findings", "per_reading_findings", "convergence_finding", "compare_methods"]

_LABEL = {"path_derivatives": "path derivatives", "snapshots": "snapshots"}
_VERDICTS = {(True, True): "better", (False, False): "worse"}
_MIXED = "mixed"

#: ``(method, sizes, reading) -> text`` added to a convergence statement (e.g. the runs' peaks).
Extra = Callable[[str, Sequence[int], tuple[str, str]], str]


def _sizes(rows: pd.DataFrame) -> list[int]:
    return [int(value) for value in rows.m]


def _listed(sizes: Sequence[int]) -> str:
    return ", ".join(str(size) for size in sizes) or "none"


def _at(sizes: Sequence[int]) -> str:
    return f"m = {_listed(sizes)}" if sizes else "none"


def compare_methods(errors: pd.DataFrame, first: str, second: str,
                    sizes: Sequence[int] | None = None) -> pd.DataFrame:
    """``second`` against ``first`` at each basis size, by err_max and err_rms.

    Parameters
    ----------
    errors : pandas.DataFrame
        Error table (columns ``method, m, err_max, err_rms``; one row per
        method and m, e.g. the rows of one reading of the spring-mass error table).
    first, second : str
        The methods compared: the verdict is ``second``'s.
    sizes : sequence of int, optional
        Basis sizes, in this order (default: those of ``second``'s rows, ascending).

    Returns
    -------
    pandas.DataFrame
        One row per m: ``m``, ``err_max_first``, ``err_max_second``,
        ``err_rms_first``, ``err_rms_second`` (m, as the error table),
        ``ratio`` (``err_max_second / err_max_first``, dimensionless) and
        ``verdict``: ``"better"`` (lower by both measures), ``"worse"``
        (higher or equal by both) or ``"mixed"`` (lower by one only).

    Examples
    --------
    >>> errors = pd.DataFrame({"method": ["a", "b"], "m": [2, 2], "err_max": [0.4, 0.2],
    ...                        "err_rms": [0.1, 0.3]})
    >>> compare_methods(errors, "a", "b").verdict.tolist()
    ['mixed']
    """
    if sizes is None:
        sizes = sorted(_sizes(errors[errors.method == second]))
    rows = []
    for size in sizes:
        a = errors[(errors.method == first) & (errors.m == size)].iloc[0]
        b = errors[(errors.method == second) & (errors.m == size)].iloc[0]
        verdict = _VERDICTS.get((bool(b.err_max < a.err_max), bool(b.err_rms < a.err_rms)), _MIXED)
        rows.append({"m": int(size), "err_max_first": float(a.err_max), "err_max_second": float(b.err_max),
                     "err_rms_first": float(a.err_rms), "err_rms_second": float(b.err_rms),
                     "ratio": float(b.err_max / a.err_max), "verdict": verdict})
    columns = ["m", "err_max_first", "err_max_second", "err_rms_first", "err_rms_second", "ratio", "verdict"]
    return pd.DataFrame(rows, columns=columns)


def _trend(sizes: list[int], err: list[float]) -> tuple[str, bool | None]:
    """The convergence claim on an err_max sequence, and whether it holds (None: a single m)."""
    if len(sizes) >= 2:
        return (f"err_max falls monotonically with m (m = {_listed(sizes)}: {fmt(err, '.3g')}",
                falls_monotonically(err))
    return f"err_max at the single m = {_listed(sizes)}: {fmt(err, '.3g')} (no trend to judge", None


def convergence_finding(topic: str, method: str, reading: tuple[str, str], rows: pd.DataFrame,
                        extra: Extra | None = None) -> Finding:
    """Whether ``method``'s err_max in ``rows`` (one reading's errors) falls strictly with m.

    ``holds`` is ``None`` for a single m; ``extra`` adds text (e.g. the runs' peaks).
    """
    rows = rows[rows.method == method].sort_values("m")
    sizes, err = _sizes(rows), [float(value) for value in rows.err_max]
    claim, monotone = _trend(sizes, err)
    text = f"**{method}**: {claim}" + (f"; {extra(method, sizes, reading)}" if extra else "") + ")."
    return Finding(topic, text, monotone, {"method": method, "start": reading[0], "source": reading[1],
                                           "m": sizes, "err_max": err, "monotone": monotone})


def _comparison_findings(topic: str, rows: pd.DataFrame, sizes: Sequence[int], detail: bool,
                         reading: tuple[str, str]) -> list[Finding]:
    first, second = PAPER_METHODS
    table = compare_methods(rows, first, second, sizes)
    findings = []
    for row in table.itertuples() if detail else ():
        verdict = "mixed (better by one measure only)" if row.verdict == _MIXED else row.verdict
        text = (f"m = {row.m}: snapshots err_max {row.err_max_second:.4f} vs path derivatives "
                f"{row.err_max_first:.4f}, err_rms {row.err_rms_second:.4f} vs {row.err_rms_first:.4f} "
                f"-> **{verdict}**")
        findings.append(Finding(topic, text, None, {
            "m": row.m, "err_max_snapshots": row.err_max_second,
            "err_max_path_derivatives": row.err_max_first,
            "err_rms_snapshots": row.err_rms_second, "err_rms_path_derivatives": row.err_rms_first,
            "verdict": row.verdict}))
    groups = {verdict: [int(m) for m in table.m[table.verdict == verdict]]
              for verdict in ("better", "worse", _MIXED)}
    majority = len(groups["better"]) > len(table) / 2
    text = (f"Snapshots are better than path derivatives (lower err_max and err_rms) at most basis sizes "
            f"(\"only marginally better in most cases\"): better at {len(groups['better'])} of {len(table)} "
            f"({_at(groups['better'])}), worse at {_at(groups['worse'])}, mixed at {_at(groups[_MIXED])}; "
            f"err_max of snapshots over that of path derivatives {fmt(table.ratio, '.2f')}.")
    findings.append(Finding(topic, text, majority, {
        "start": reading[0], "source": reading[1], "better": groups["better"], "worse": groups["worse"],
        "mixed": groups[_MIXED], "ratio": [float(value) for value in table.ratio]}))
    return findings


def _reading_topic(reading: tuple[str, str], figures: tuple[str, str]) -> str:
    notes = [note for note, applies in (("the figures' reading", reading == figures),
                                        ("the one a user can run", reading == PRACTICAL_READING)) if applies]
    return f"reading {reading_label(reading)}" + (f" -- {' and '.join(notes)}" if notes else "")


def _distance_finding(errors: pd.DataFrame, figures: tuple[str, str], methods: Sequence[str]) -> list[Finding]:
    """err_max of the practical reading over that of the figures' reading, per paper method and m."""
    if figures == PRACTICAL_READING:
        return []
    topic = f"the reading a user can run {reading_label(PRACTICAL_READING)} against the figures'"
    findings = []
    practical_rows, drawn_rows = reading_rows(errors, PRACTICAL_READING), reading_rows(errors, figures)
    for method in methods:
        practical = practical_rows[practical_rows.method == method].set_index("m").err_max
        drawn = drawn_rows[drawn_rows.method == method].set_index("m").err_max
        sizes = sorted(size for size in practical.index if size in drawn.index)
        if not sizes:
            continue
        ratios = [float(practical[size] / drawn[size]) for size in sizes]
        text = (f"**{method}**: err_max {fmt(practical[sizes], '.3g')} against {fmt(drawn[sizes], '.3g')} "
                f"at m = {_listed(sizes)}: {min(ratios):.2g} to {max(ratios):.2g} times the figures' error.")
        findings.append(Finding(topic, text, None, {"method": method, "m": sizes, "ratio": ratios}))
    return findings


def per_reading_findings(errors: pd.DataFrame, methods: Sequence[str], sizes: Sequence[int],
                         figures: tuple[str, str], extra: Extra | None = None) -> list[Finding]:
    """The paper's statements per reading, from a study's error table.

    Parameters
    ----------
    errors : pandas.DataFrame
        Error table (``method, start, source, m, err_max, err_rms``) of one
        form and backtrack time.
    methods : sequence of str
        The paper's methods run (a subset of ``PAPER_METHODS``).
    sizes : sequence of int
        Basis sizes compared.
    figures : (start, source)
        The reading the study's figures are drawn under.
    extra : callable, optional
        Added to each convergence statement.

    Returns
    -------
    list of Finding
        Per reading that holds runs of ``methods`` (``figures`` first, then
        :data:`READINGS` order), under topic ``"reading (start, source)"``:
        each method's convergence in m (``holds``: err_max falls strictly),
        and, at the sizes both paper methods ran, whether snapshots are better at most
        sizes (:func:`compare_methods`; per-m verdicts for ``figures``
        only). Then the practical reading's err_max over the figures' one,
        per method (none when they are the same reading).
    """
    findings = []
    for reading in sorted(READINGS, key=lambda item: item != figures):
        rows = reading_rows(errors, reading)
        if not len(rows[rows.method.isin(methods)]):
            continue
        topic = _reading_topic(reading, figures)
        findings += [convergence_finding(topic, method, reading, rows, extra) for method in methods
                     if (rows.method == method).any()]
        both = [size for size in sizes
                if all(((rows.method == method) & (rows.m == size)).any() for method in PAPER_METHODS)]
        if len(methods) == len(PAPER_METHODS) and both:
            findings += _comparison_findings(topic, rows, both, reading == figures, reading)
    return findings + _distance_finding(errors, figures, methods)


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
    findings = [Finding("the paper's reading", f"The rule selects {reading_label(selected)}: the reading under which "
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
        text = f"{row.study}, {reading_label(reading)}: " + "; ".join(parts)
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
    practical = PRACTICAL_READING
    if selected != practical:
        for study, rows in table[table.b == 0].groupby("study", sort=False):
            keys = ["method", "m"]
            paper = rows[(rows.start == selected[0]) & (rows.source == selected[1])].set_index(keys).err_max
            used = rows[(rows.start == practical[0]) & (rows.source == practical[1])].set_index(keys).err_max
            common = paper.index.intersection(used.index)
            ratio = (used[common] / paper[common]).to_numpy()
            findings.append(Finding(
                "the reading a user can run", f"{study}: the practical reading {reading_label(practical)} has "
                f"{fmt([ratio.min()], '.2g')} to {fmt([ratio.max()], '.2g')} times the err_max of the paper's "
                f"reading over the methods and sizes run.", values={"study": study, "ratio_min": float(ratio.min()),
                                                                  "ratio_max": float(ratio.max())}))
    return findings
