"""What notebook 02 (Study 1, the spring-mass chain) states, computed from its tables.

The notebook writes two tables: the tidy data frame ``method, m, start,
source, t, norm_u`` (:func:`reducedbasis_studies.runs.tidy_frame`) and the
error table, one row per reduced run (:func:`reducedbasis_studies.runs.error_summary`).
Both hold path derivatives and snapshots under the four window-start
readings of :data:`~reducedbasis_studies.settings.READINGS` and the other
methods under ``(reduced, restart)``. The functions here turn them into
:class:`~reducedbasis_studies.findings.Finding` records: the unreduced peak;
per reading, the paper's two statements -- err_max falls as m grows, and
the suggested method (snapshots) is better than path derivatives at most
sizes ("only marginally better in most cases") -- the figures' reading
first; how far the reading a user can run, ``(reduced, restart)``, is from
the figures' one; the other methods; the most accurate method at each m;
and the runs whose ``‖u‖`` exceeds the unreduced peak.

The figure helpers (:func:`figure_rows`, :func:`update_times`; the methods
drawn: :func:`reducedbasis_studies.readings.figure_methods`) are the data selections of the notebook's plots.
"""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from .findings import Finding, fmt
from .readings import PRACTICAL_READING, reading_frame, reading_label, reading_rows
from .readings_findings import convergence_finding, per_reading_findings
from .runs import update_times
from .settings import PAPER_METHODS, SpringMassSettings

__all__ = [
    "PEAK_EXCESS",
    "spring_mass_findings",
    "best_method_per_m",
    "peak_norms",
    "figure_rows",
    "update_times",
]

#: A reduced ``max ‖u‖`` counts as exceeding the unreduced one only above ``(1 + PEAK_EXCESS)`` times it
#: (runs whose peak is the initial state ``u0`` itself agree with it to round-off).
PEAK_EXCESS = 1e-9


def best_method_per_m(errors: pd.DataFrame) -> pd.DataFrame:
    """The method of lowest err_max at each basis size, among the runs of :data:`PRACTICAL_READING`.

    Only that reading holds every method; the others hold the paper's two.

    Parameters
    ----------
    errors : pandas.DataFrame
        Error table (columns ``method, start, source, m, err_max``).

    Returns
    -------
    pandas.DataFrame
        ``m, method, err_max`` (err_max in m), m ascending; a tie goes to the
        method listed first in ``errors``.

    Examples
    --------
    >>> errors = pd.DataFrame({"method": ["a", "b", "a", "b"], "start": "reduced", "source": "restart",
    ...                        "m": [2, 2, 3, 3], "err_max": [0.5, 0.4, 0.1, 0.2]})
    >>> best_method_per_m(errors).method.tolist()
    ['b', 'a']
    """
    practical = reading_rows(errors, PRACTICAL_READING)
    best = practical.loc[practical.groupby("m").err_max.idxmin()]
    return best[["m", "method", "err_max"]].reset_index(drop=True)


def peak_norms(frame: pd.DataFrame, method: str, sizes: Sequence[int],
               reading: tuple[str, str] = PRACTICAL_READING) -> list[float]:
    """``max_t ‖u(t)‖`` of ``method``'s run under ``reading`` at each basis size of ``sizes`` (m).

    Parameters
    ----------
    frame : pandas.DataFrame
        Tidy data frame (columns ``method, m, start, source, t, norm_u``, norm_u in m).
    method : str
    sizes : sequence of int
    reading : (start, source)
    """
    rows = reading_rows(frame[frame.method == method], reading)
    return [float(rows[rows.m == size].norm_u.max()) for size in sizes]


def _peak_finding(frame: pd.DataFrame, errors: pd.DataFrame, peak_full: float) -> Finding:
    exceeding, parts = [], []
    for row in errors.itertuples():
        reading = (row.start, row.source)
        (peak,) = peak_norms(frame, row.method, [row.m], reading)
        if peak > peak_full * (1 + PEAK_EXCESS):
            exceeding.append((row.method, int(row.m), row.start, row.source, peak))
            parts.append(f"{row.method} m = {row.m} {reading_label(reading)} ({peak:.3f})")
    text = f"Reduced runs whose max ‖u‖ exceeds the actual {peak_full:.3f}: {'; '.join(parts) or 'none'}."
    return Finding("peaks", text, None, {"exceeding": exceeding, "peak_full": peak_full})


def spring_mass_findings(frame: pd.DataFrame, errors: pd.DataFrame, settings: SpringMassSettings,
                         figures: tuple[str, str] = PRACTICAL_READING) -> list[Finding]:
    """What the spring-mass runs show, computed from the notebook's two tables.

    Parameters
    ----------
    frame : pandas.DataFrame
        Tidy data frame ``method, m, start, source, t, norm_u`` (norm_u in m)
        (:func:`~reducedbasis_studies.runs.tidy_frame`).
    errors : pandas.DataFrame
        Error table (:func:`~reducedbasis_studies.runs.error_summary`):
        ``method, start, source, m, err_max, err_rms, ...`` (errors in m).
    settings : SpringMassSettings
        The study's settings: ``methods`` (in this order) and ``m``.
    figures : (start, source)
        The reading Figs. 4-8 are drawn under.

    Returns
    -------
    list of Finding
        In this order: the unreduced peak ``max ‖u‖`` (topic ``"actual"``);
        per reading that holds runs (the figures' first, then
        :data:`~reducedbasis_studies.settings.READINGS` order), per paper method
        err_max and ``max ‖u‖`` over m with whether err_max falls strictly
        with m (``holds``: the paper's convergence in m; ``None`` for a
        single m), and, if both paper methods ran, whether snapshots are
        better at most sizes (:func:`compare_methods`; per-m verdicts for
        the figures' reading); the practical reading's err_max over the
        figures' one; the other methods' convergence (practical reading);
        the most accurate method (lowest err_max) at each m; the reduced
        runs whose peak exceeds the unreduced one.
    """
    peak_full = float(frame[frame.method == "full"].norm_u.max())
    findings = [Finding("actual", f"Actual: max ‖u‖ = {peak_full:.3f}.", None, {"peak_norm_u": peak_full})]
    paper = [method for method in PAPER_METHODS if method in settings.methods]

    def peaks(method: str, sizes: Sequence[int], reading: tuple[str, str]) -> str:
        return f"max ‖u‖ {fmt(peak_norms(frame, method, sizes, reading), '.3f')}"

    findings += per_reading_findings(errors, paper, settings.m, figures, peaks)
    practical = reading_rows(errors, PRACTICAL_READING)
    others = [method for method in settings.methods if method not in PAPER_METHODS]
    findings += [convergence_finding(f"other methods, reading {reading_label(PRACTICAL_READING)}", method,
                                     PRACTICAL_READING, practical, peaks) for method in others]
    for row in best_method_per_m(errors).itertuples():
        text = f"m = {row.m}: {row.method} ({row.err_max:.3f})."
        findings.append(Finding(f"most accurate method by err_max, reading {reading_label(PRACTICAL_READING)}",
                                text, None, {"m": int(row.m), "method": row.method, "err_max": float(row.err_max)}))
    findings.append(_peak_finding(frame, errors, peak_full))
    return findings


def figure_rows(frame: pd.DataFrame, m: int, reading: tuple[str, str] = PRACTICAL_READING) -> pd.DataFrame:
    """The rows of the figure of basis size ``m``: the unreduced run and every run of that m under ``reading``."""
    return reading_frame(frame, reading, m)


