"""What notebook 02 (Study 1, the spring-mass chain) states, computed from its tables.

The notebook writes two tables: the tidy data frame ``method, m, t, norm_u``
(:func:`reducedbasis_studies.runs.tidy_frame`, restart runs only) and the
error table, one row per reduced run with both snapshot sources
(:func:`reducedbasis_studies.runs.error_summary`). The functions here turn
them into :class:`~reducedbasis_studies.findings.Finding` records: the
unreduced peak, err_max against m per method (the paper: the reduced curves
converge to the actual one as m grows), the most accurate method at each m,
the suggested method (snapshots) against path derivatives (the paper: "only
marginally better in most cases"), the snapshots read from the unreduced
trajectory, and the runs whose ``‖u‖`` exceeds the unreduced peak.

The figure helpers (:func:`figure_methods`, :func:`figure_rows`,
:func:`update_times`) are the data selections of the notebook's plots.
"""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from .findings import Finding, falls_monotonically, fmt
from .runs import StudyResult
from .settings import PAPER_METHODS, SpringMassSettings

__all__ = [
    "PEAK_EXCESS",
    "spring_mass_findings",
    "compare_methods",
    "best_method_per_m",
    "peak_norms",
    "figure_methods",
    "figure_rows",
    "update_times",
]

#: The two bases of the paper's Figs. 4-8: Noor's path derivatives and the suggested method.
#: A reduced ``max ‖u‖`` counts as exceeding the unreduced one only above ``(1 + PEAK_EXCESS)`` times it
#: (runs whose peak is the initial state ``u0`` itself agree with it to round-off).
PEAK_EXCESS = 1e-9

_VERDICTS = {(True, True): "better", (False, False): "worse"}
_MIXED = "mixed"


def _restart(errors: pd.DataFrame) -> pd.DataFrame:
    return errors[errors.source == "restart"]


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
        method and m, e.g. the restart rows of the spring-mass error table).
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


def best_method_per_m(errors: pd.DataFrame) -> pd.DataFrame:
    """The method of lowest err_max at each basis size (restart runs).

    Parameters
    ----------
    errors : pandas.DataFrame
        Error table (columns ``method, source, m, err_max``).

    Returns
    -------
    pandas.DataFrame
        ``m, method, err_max`` (err_max in m), m ascending; a tie goes to the
        method listed first in ``errors``.

    Examples
    --------
    >>> errors = pd.DataFrame({"method": ["a", "b", "a", "b"], "source": "restart",
    ...                        "m": [2, 2, 3, 3], "err_max": [0.5, 0.4, 0.1, 0.2]})
    >>> best_method_per_m(errors).method.tolist()
    ['b', 'a']
    """
    restart = _restart(errors)
    best = restart.loc[restart.groupby("m").err_max.idxmin()]
    return best[["m", "method", "err_max"]].reset_index(drop=True)


def peak_norms(frame: pd.DataFrame, method: str, sizes: Sequence[int]) -> list[float]:
    """``max_t ‖u(t)‖`` of ``method``'s run at each basis size of ``sizes`` (m).

    Parameters
    ----------
    frame : pandas.DataFrame
        Tidy data frame (columns ``method, m, t, norm_u``, norm_u in m).
    method : str
    sizes : sequence of int
    """
    return [float(frame[(frame.method == method) & (frame.m == size)].norm_u.max()) for size in sizes]


def _trend(sizes: list[int], err: list[float]) -> tuple[str, bool | None]:
    """The convergence claim on an err_max sequence, and whether it holds (None: a single m)."""
    if len(sizes) >= 2:
        return (f"err_max falls monotonically with m (m = {_listed(sizes)}: {fmt(err, '.3f')}",
                falls_monotonically(err))
    return f"err_max at the single m = {_listed(sizes)}: {fmt(err, '.3f')} (no trend to judge", None


def _convergence(method: str, sizes: list[int], err: list[float], peaks: list[float]) -> Finding:
    claim, monotone = _trend(sizes, err)
    text = f"**{method}**: {claim}; max ‖u‖ {fmt(peaks, '.3f')})."
    return Finding("convergence in m", text, monotone,
                   {"method": method, "m": sizes, "err_max": err, "peak_norm_u": peaks, "monotone": monotone})


def _comparison_findings(restart: pd.DataFrame, sizes: Sequence[int]) -> list[Finding]:
    first, second = PAPER_METHODS
    table = compare_methods(restart, first, second, sizes)
    topic = "suggested method (snapshots) against path derivatives, same m"
    findings = []
    for row in table.itertuples():
        verdict = "mixed (better by one measure only)" if row.verdict == _MIXED else row.verdict
        text = (f"m = {row.m}: snapshots err_max {row.err_max_second:.4f} vs {row.err_max_first:.4f}, "
                f"err_rms {row.err_rms_second:.4f} vs {row.err_rms_first:.4f} -> **{verdict}**")
        findings.append(Finding(topic, text, None, {
            "m": row.m, "err_max_snapshots": row.err_max_second,
            "err_max_path_derivatives": row.err_max_first,
            "err_rms_snapshots": row.err_rms_second, "err_rms_path_derivatives": row.err_rms_first,
            "verdict": row.verdict}))
    groups = {verdict: [int(m) for m in table.m[table.verdict == verdict]]
              for verdict in ("better", "worse", _MIXED)}
    majority = len(groups["better"]) > len(table) / 2
    text = (f"Snapshots are better than path derivatives (lower err_max and err_rms) at most basis sizes, "
            f"as the paper reads its figures (\"only marginally better in most cases\"): better at "
            f"{len(groups['better'])} of {len(table)} ({_at(groups['better'])}), worse at "
            f"{_at(groups['worse'])}, mixed at {_at(groups[_MIXED])}; err_max of snapshots over "
            f"that of path derivatives {fmt(table.ratio, '.2f')}.")
    findings.append(Finding(topic, text, majority, {
        "better": groups["better"], "worse": groups["worse"], "mixed": groups[_MIXED],
        "ratio": [float(value) for value in table.ratio]}))
    return findings


def _reference_findings(errors: pd.DataFrame) -> list[Finding]:
    reference = errors[(errors.method == "snapshots") & (errors.source == "reference")].sort_values("m")
    if not len(reference):
        return []
    topic = "snapshots from the unreduced trajectory (`reference`)"
    sizes, err = _sizes(reference), [float(value) for value in reference.err_max]
    claim, monotone = _trend(sizes, err)
    text = ("Snapshots read from the unreduced trajectory (`reference`) instead of restarted at the reduced "
            f"state: {claim}).")
    findings = [Finding(topic, text, monotone, {"m": sizes, "err_max": err, "monotone": monotone})]
    restart = errors[(errors.method == "snapshots") & (errors.source == "restart")]
    shared = [size for size in sizes if size in set(_sizes(restart))]
    if shared:
        restart_err = {int(row.m): float(row.err_max) for row in restart.itertuples()}
        reference_err = dict(zip(sizes, err))
        lower = [size for size in shared if reference_err[size] < restart_err[size]]
        other = [size for size in shared if size not in lower]
        findings.append(Finding(topic, (
            f"err_max of `reference` snapshots below that of `restart` snapshots at {_at(lower)}; "
            f"not below at {_at(other)}."), None, {"lower": lower, "not_lower": other}))
    return findings


def _peak_finding(frame: pd.DataFrame, restart: pd.DataFrame, methods: Sequence[str],
                  peak_full: float) -> Finding:
    exceeding, parts = [], []
    for method in methods:
        sizes = sorted(_sizes(restart[restart.method == method]))
        above = [(size, peak) for size, peak in zip(sizes, peak_norms(frame, method, sizes))
                 if peak > peak_full * (1 + PEAK_EXCESS)]
        exceeding += [(method, size, peak) for size, peak in above]
        if above:
            parts.append(f"{method} " + ", ".join(f"m = {size} ({peak:.3f})" for size, peak in above))
    text = f"Reduced runs whose max ‖u‖ exceeds the actual {peak_full:.3f}: {'; '.join(parts) or 'none'}."
    return Finding("peaks", text, None, {"exceeding": exceeding, "peak_full": peak_full})


def spring_mass_findings(frame: pd.DataFrame, errors: pd.DataFrame,
                         settings: SpringMassSettings) -> list[Finding]:
    """What the spring-mass runs show, computed from the notebook's two tables.

    Parameters
    ----------
    frame : pandas.DataFrame
        Tidy data frame ``method, m, t, norm_u`` (norm_u in m): ``full`` and
        the restart runs (:func:`~reducedbasis_studies.runs.tidy_frame`).
    errors : pandas.DataFrame
        Error table (:func:`~reducedbasis_studies.runs.error_summary`):
        ``method, source, m, err_max, err_rms, ...`` (errors in m).
    settings : SpringMassSettings
        The study's settings: ``methods`` (in this order) and ``m``.

    Returns
    -------
    list of Finding
        In this order: the unreduced peak ``max ‖u‖`` (topic ``"actual"``);
        per method, err_max and ``max ‖u‖`` over m with whether err_max falls
        strictly with m (``holds``: the paper's convergence in m; ``None``
        for a single m); the most accurate method (lowest err_max) at each
        m; if both path derivatives and snapshots ran, their verdict at each
        m (:func:`compare_methods`) and whether snapshots are better at most
        sizes (``holds``: the paper's "better in most cases"); the
        ``reference`` snapshots' err_max over m (``holds``: convergence) and
        where it is below the restart snapshots'; the reduced runs whose
        peak exceeds the unreduced one.
    """
    restart = _restart(errors)
    peak_full = float(frame[frame.method == "full"].norm_u.max())
    findings = [Finding("actual", f"Actual: max ‖u‖ = {peak_full:.3f}.", None, {"peak_norm_u": peak_full})]
    for method in settings.methods:
        rows = restart[restart.method == method].sort_values("m")
        sizes = _sizes(rows)
        findings.append(_convergence(method, sizes, [float(value) for value in rows.err_max],
                                     peak_norms(frame, method, sizes)))
    for row in best_method_per_m(errors).itertuples():
        text = f"m = {row.m}: {row.method} ({row.err_max:.3f})."
        findings.append(Finding("most accurate method by err_max", text, None,
                                {"m": int(row.m), "method": row.method, "err_max": float(row.err_max)}))
    if set(PAPER_METHODS) <= set(settings.methods):
        findings += _comparison_findings(restart, settings.m)
    findings += _reference_findings(errors)
    findings.append(_peak_finding(frame, restart, settings.methods, peak_full))
    return findings


def figure_methods(settings: SpringMassSettings) -> list[str]:
    """The reduced methods a figure shows: the paper's two if run, else every method run.

    Examples
    --------
    >>> figure_methods(SpringMassSettings()), figure_methods(SpringMassSettings(methods=("modal",)))
    (['path_derivatives', 'snapshots'], ['modal'])
    """
    return [name for name in PAPER_METHODS if name in settings.methods] or list(settings.methods)


def figure_rows(frame: pd.DataFrame, m: int) -> pd.DataFrame:
    """The rows of the figure of basis size ``m``: the unreduced run and every run of that m."""
    return frame[(frame.method == "full") | (frame.m == m)]


def update_times(result: StudyResult) -> list[float]:
    """The basis update times of the study's runs (s): every window start but the first.

    All runs of the study share ``T``, so the first run's windows are taken.
    """
    return [float(window.t0) for window in result.runs[0][1].windows[1:]] if result.runs else []
