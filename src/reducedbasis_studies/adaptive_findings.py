"""What notebook 06 (residual-triggered updates) states, computed from its tables.

Per study the notebook has the comparison table of
:func:`reducedbasis_studies.adaptive.compare_schedules` (one row per run:
``schedule`` ``fixed``/``adaptive``/``chosen``, ``T``, ``tolerance``,
``updates``, ``err_max``, ``total_flops``) and the traces of the chosen run
(``t``, ``error``, ``indicator``, ``updated``). The functions here select from
them (:func:`fixed_run`, :func:`chosen_run`, :func:`schedule_groups`,
:func:`checked_samples`), apply the verdict rules (:func:`beats`,
:func:`dominated_tolerances`, :func:`indicator_error_correlation`) and turn
them into :class:`~reducedbasis_studies.findings.Finding` records
(:func:`adaptive_findings`).

The goal tested: the documented adaptive settings beat the paper's fixed
update interval ``T`` of the study, with lower err_max *and* fewer operations.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .findings import Finding
from .settings import AdaptiveSettings, CraneSettings, SpringMassSettings

__all__ = [
    "LOG_FLOOR",
    "adaptive_findings",
    "study_findings",
    "fixed_run",
    "chosen_run",
    "beats",
    "dominated_tolerances",
    "checked_samples",
    "indicator_error_correlation",
    "schedule_groups",
]

#: Added to the indicator and the error before taking logarithms (a zero error becomes log(1e-300)).
LOG_FLOOR = 1e-300


def fixed_run(table: pd.DataFrame, T: float) -> pd.Series:
    """The fixed-schedule row of update interval ``T`` (s; compared with ``numpy.isclose``).

    Raises
    ------
    KeyError
        If the table has no fixed run of that ``T``.
    """
    rows = table[(table.schedule == "fixed") & np.isclose(table["T"], T)]
    if not len(rows):
        raise KeyError(f"no fixed schedule with T = {T:g} s")
    return rows.iloc[0]


def chosen_run(table: pd.DataFrame) -> pd.Series:
    """The row of the adaptive run with the documented settings (``schedule == "chosen"``)."""
    rows = table[table.schedule == "chosen"]
    if not len(rows):
        raise KeyError("no run with schedule 'chosen'")
    return rows.iloc[0]


def beats(run: pd.Series, other: pd.Series) -> bool:
    """Whether ``run`` has a lower err_max and fewer total operations than ``other`` (both strictly).

    Examples
    --------
    >>> a = pd.Series({"err_max": 0.1, "total_flops": 10.0})
    >>> b = pd.Series({"err_max": 0.2, "total_flops": 10.0})
    >>> beats(a, b), beats(b, a)
    (False, False)
    """
    return bool(run.err_max < other.err_max and run.total_flops < other.total_flops)


def dominated_tolerances(table: pd.DataFrame) -> list[float]:
    """Tolerances of the adaptive runs (scan and chosen) that a fixed schedule dominates.

    A run is dominated when some fixed schedule has an err_max no higher and
    no more total operations (ties count as dominated).

    Returns
    -------
    list of float
        The tolerances (dimensionless), in the table's order.

    Examples
    --------
    >>> table = pd.DataFrame({"schedule": ["fixed", "adaptive", "chosen"], "tolerance": [np.nan, 0.3, 0.7],
    ...                       "err_max": [0.5, 0.6, 0.4], "total_flops": [100.0, 120.0, 90.0]})
    >>> dominated_tolerances(table)
    [0.3]
    """
    fixed = table[table.schedule == "fixed"]
    scan = table[table.schedule != "fixed"]
    return [float(row.tolerance) for row in scan.itertuples()
            if ((fixed.err_max <= row.err_max) & (fixed.total_flops <= row.total_flops)).any()]


def checked_samples(traces: pd.DataFrame) -> pd.DataFrame:
    """The rows of the traces where the indicator was evaluated (no missing value)."""
    return traces.dropna()


def indicator_error_correlation(traces: pd.DataFrame) -> float:
    """Correlation coefficient of ``log(indicator)`` and ``log(error)`` at the checked samples.

    Both get :data:`LOG_FLOOR` added before the logarithm, so a sample of zero
    error (e.g. ``t = 0`` when the basis holds the initial state) enters as
    ``log(1e-300)``. Dimensionless, in [-1, 1]; NaN with fewer than two samples.
    """
    checked = checked_samples(traces)
    if len(checked) < 2:
        return float("nan")
    return float(np.corrcoef(np.log(checked.indicator + LOG_FLOOR), np.log(checked.error + LOG_FLOOR))[0, 1])


def schedule_groups(table: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """The rows the comparison figure plots: fixed runs, the adaptive scan by tolerance, the chosen run.

    Returns
    -------
    fixed, scan, chosen : pandas.DataFrame
        ``scan`` holds every adaptive run (the chosen one included), tolerance ascending.
    """
    fixed = table[table.schedule == "fixed"]
    scan = table[table.schedule != "fixed"].sort_values("tolerance")
    return fixed, scan, scan[scan.schedule == "chosen"]


def _listed(tolerances: Sequence[float]) -> str:
    return ", ".join(f"{value:g}" for value in tolerances) or "none"


def study_findings(study: str, table: pd.DataFrame, traces: pd.DataFrame, T: float) -> list[Finding]:
    """What one study's comparison shows: the goal, the indicator, the dominated runs.

    Parameters
    ----------
    study : str
        Study name, the topic of the findings.
    table : pandas.DataFrame
        Comparison table (:func:`~reducedbasis_studies.adaptive.compare_schedules`):
        err_max in the study's quantity's unit (m), ``total_flops`` in operations.
    traces : pandas.DataFrame
        Traces of the chosen run (error and indicator dimensionless).
    T : float
        The study's own (the paper's) update interval (s), among the fixed schedules.

    Returns
    -------
    list of Finding
        Whether the chosen run beats fixed ``T`` (``holds``: :func:`beats`);
        the correlation of log indicator and log error; if the chosen run made
        no update, that it is a single window; the adaptive runs a fixed
        schedule dominates (:func:`dominated_tolerances`) and the best fixed err_max.
    """
    fixed, chosen = fixed_run(table, T), chosen_run(table)
    wins = beats(chosen, fixed)
    text = (f"The chosen settings beat fixed T = {T:g} s (lower err_max and fewer flops): adaptive "
            f"err_max {chosen.err_max:.3g} with {int(chosen.updates)} updates and "
            f"{chosen.total_flops:.3g} flops, against err_max {fixed.err_max:.3g}, "
            f"{int(fixed.updates)} updates, {fixed.total_flops:.3g} flops.")
    findings = [Finding(study, text, wins, {
        "err_max_adaptive": float(chosen.err_max), "updates_adaptive": int(chosen.updates),
        "flops_adaptive": float(chosen.total_flops), "err_max_fixed": float(fixed.err_max),
        "updates_fixed": int(fixed.updates), "flops_fixed": float(fixed.total_flops), "T": float(T)})]
    checked = checked_samples(traces)
    correlation = indicator_error_correlation(traces)
    zeros = int(((checked.error == 0) | (checked.indicator == 0)).sum())
    note = (f" ({zeros} of them with a zero error or indicator, which enters as log({LOG_FLOOR:g}))"
            if zeros else "")
    findings.append(Finding(study, (
        f"Correlation of log indicator and log error at the {len(checked)} checked samples: "
        f"{correlation:.2f}{note}."), None,
        {"correlation": correlation, "samples": len(checked), "zeros": zeros}))
    if chosen.updates == 0:
        findings.append(Finding(study, (
            "The chosen run made 0 updates (the indicator never exceeded the tolerance after the first "
            f"basis): it is a single window, and it beats fixed T only if one basis for the whole run "
            f"beats updating every {T:g} s."), None, {"updates_adaptive": 0}))
    dominated = dominated_tolerances(table)
    best_fixed = float(table[table.schedule == "fixed"].err_max.min())
    findings.append(Finding(study, (
        f"Adaptive runs dominated by a fixed schedule (no lower err_max and no fewer flops): tolerances "
        f"{_listed(dominated)}; best fixed err_max {best_fixed:.3g}."), None,
        {"dominated": dominated, "best_fixed_err_max": best_fixed}))
    return findings


def adaptive_findings(results: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]], adaptive: AdaptiveSettings,
                      settings: Mapping[str, SpringMassSettings | CraneSettings]) -> list[Finding]:
    """What notebook 06 states: the settings, then :func:`study_findings` per study.

    Parameters
    ----------
    results : mapping
        Study name -> ``(table, traces)`` of :func:`~reducedbasis_studies.adaptive.adaptive_study`.
    adaptive : AdaptiveSettings
        The adaptive settings (``tolerance``, ``t_min`` and ``t_check`` in s, ``method``, ``m``).
    settings : mapping
        Study name -> the study's settings (its ``T``, s, is the fixed schedule compared with).

    Returns
    -------
    list of Finding
        First the settings (topic ``"settings"``), then per study in the order of ``results``.
    """
    sizes = ", ".join(f"{adaptive.m[study]} ({study})" for study in results)
    text = (f"tolerance = {adaptive.tolerance:g}, t_min = {adaptive.t_min:g} s, "
            f"t_check = {adaptive.t_check:g} s, method {adaptive.method}, m = {sizes}.")
    values = {"tolerance": adaptive.tolerance, "t_min": adaptive.t_min, "t_check": adaptive.t_check,
              "method": adaptive.method, "m": {study: adaptive.m[study] for study in results}}
    findings = [Finding("settings", text, None, values)]
    for study, (table, traces) in results.items():
        findings += study_findings(study, table, traces, settings[study].T)
    return findings
