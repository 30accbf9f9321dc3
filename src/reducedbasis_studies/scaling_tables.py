"""The tables ``notebooks/05_scaling`` derives from the scaling study's details.

:func:`accuracy_table` (reference accuracy and round-off floor per size),
:func:`bdf_step_growth`, :func:`breakdown_seconds` and :func:`time_shares`
(where the snapshot method's time goes), :func:`time_profiles` (cProfile of
one ``full`` and one ``reduced_snapshots`` run at the largest size) and
:func:`frequency_table` (lowest and highest frequency of each crane). What
the notebook states from them is :mod:`reducedbasis_studies.scaling_findings`.

Units: wall times in s, steps in s, tip errors relative to the peak
reference tip (dimensionless), frequencies in rad/s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.linalg
import scipy.sparse.linalg as sla

from reducedbasis.eigen import arpack_start

from .scaling import profile_run
from .scaling_solvers import CraneCase, full_run, snapshot_run
from .settings import ScalingSettings

__all__ = ["TimeProfiles", "accuracy_table", "bdf_step_growth", "breakdown_seconds", "time_shares", "time_profiles",
           "frequency_table"]

#: Keys of a ``snapshot_breakdown`` that are counts, not seconds.
_BREAKDOWN_COUNTS = ("steps", "unreduced_steps")


# --------------------------------------------------------------------- data
def accuracy_table(details: Sequence[Mapping], full_tol: float) -> pd.DataFrame:
    """Reference accuracy, round-off floor and chosen discretisations per size.

    Parameters
    ----------
    details : sequence of dict
        The per-size details of :func:`~reducedbasis_studies.scaling.scaling_study`.
    full_tol : float
        Tip-error target of ``full`` (relative).

    Returns
    -------
    pandas.DataFrame
        One row per size: ``N, n`` (n = 4N), ``reference_step`` (s),
        ``extended_precision`` (bool), ``halving_difference`` and
        ``estimated_error`` (relative tip errors of the reference),
        ``floor`` and ``floor_arithmetic_only`` (round-off floor and its
        arithmetic-only part, NaN if not measured), ``peak_tip_m`` (m),
        ``peak_time_s`` (s), ``full_step`` (s: the step of ``full`` meeting
        ``full_tol``, NaN if none did), ``m_snapshots``, ``m_global`` (the
        largest m tried).
    """
    def full_step(trials: Mapping[float, float]) -> float:
        meeting = [step for step, error in trials.items() if error <= full_tol]
        return min(meeting) if meeting else np.nan

    return pd.DataFrame([{
        "N": d["N"], "n": 4 * d["N"], "reference_step": d["reference"]["step"],
        "extended_precision": d["reference"]["extended_precision"],
        "halving_difference": d["reference"]["halving_difference"],
        "estimated_error": d["reference"]["estimated_error"],
        "floor": d.get("floor", {}).get("total", np.nan),
        "floor_arithmetic_only": d.get("floor", {}).get("arithmetic", np.nan),
        "peak_tip_m": d["reference"]["peak_tip"], "peak_time_s": d["reference"]["peak_time"],
        "full_step": full_step(d["full_trials"]),
        "m_snapshots": max(d["snapshot_trials"]), "m_global": max(d["global_trials"]),
    } for d in details])


def bdf_step_growth(table: pd.DataFrame) -> float:
    """Exponent p of BDF's step count ~ N^p between the two largest fully measured sizes.

    Returns
    -------
    float
        ``log(steps_2 / steps_1) / log(N_2 / N_1)`` over the two largest
        ``full_solve_ivp`` rows that are not extrapolated (their spans are
        equal: the whole run); NaN if fewer than two.
    """
    measured = table[(table.solver == "full_solve_ivp") & ~table.extrapolated.astype(bool)]
    if len(measured) < 2:
        return float("nan")
    last = measured.sort_values("N").tail(2)
    return float(np.log(last.steps.iloc[1] / last.steps.iloc[0]) / np.log(last.N.iloc[1] / last.N.iloc[0]))


def breakdown_seconds(breakdown: Mapping[str, float]) -> pd.Series:
    """The wall time of ``reduced_snapshots`` by part (s), without the step counts.

    Parameters
    ----------
    breakdown : mapping
        ``details[i]["snapshot_breakdown"]``: seconds per part (``segments``,
        ``projection``, ``reduced_steps``, ``other``) and the step counts
        ``steps``, ``unreduced_steps`` (dropped).

    Examples
    --------
    >>> breakdown_seconds({"segments": 0.5, "other": 0.25, "steps": 800}).to_dict()
    {'segments': 0.5, 'other': 0.25}
    """
    return pd.Series(dict(breakdown)).drop(list(_BREAKDOWN_COUNTS), errors="ignore").astype(float)


def time_shares(breakdown: Mapping[str, float]) -> pd.Series:
    """Each part's share of the ``reduced_snapshots`` wall time, in whole per cent.

    Parameters
    ----------
    breakdown : mapping
        As for :func:`breakdown_seconds`.

    Examples
    --------
    >>> time_shares({"segments": 0.5, "reduced_steps": 0.3, "other": 0.2, "steps": 800}).to_dict()
    {'segments': 50, 'reduced_steps': 30, 'other': 20}
    """
    parts = breakdown_seconds(breakdown)
    return (parts / parts.sum() * 100).round(0).astype(int)


@dataclass(frozen=True)
class TimeProfiles:
    """cProfile of one ``full`` and one ``reduced_snapshots`` run at the largest size.

    Attributes
    ----------
    N, m : int
        Sections of the crane and basis size of the snapshot run.
    step : float
        Step of ``full`` (s) (also the snapshot segments' step bound).
    full, snapshots : pandas.DataFrame
        :func:`~reducedbasis_studies.scaling.profile_run` frames, by own time
        (``function, calls, own_s, cumulative_s``).
    """

    N: int
    m: int
    step: float
    full: pd.DataFrame
    snapshots: pd.DataFrame


def time_profiles(table: pd.DataFrame, settings: ScalingSettings, top: int = 1000) -> TimeProfiles:
    """Profile ``full`` and ``reduced_snapshots`` at the largest N of ``table``, as timed there.

    Parameters
    ----------
    table : pandas.DataFrame
        The scaling table (the step of ``full``, s, and the m of ``reduced_snapshots``).
    settings : ScalingSettings
    top : int
        Functions kept per profile (by own time).

    Returns
    -------
    TimeProfiles
    """
    n_max = int(table.N.max())
    at = table[table.N == n_max].set_index("solver")
    step = float(at.loc["full", "step_s"])
    m = int(at.loc["reduced_snapshots", "m"])
    case = CraneCase(n_max, settings)
    full = profile_run(lambda: full_run(case, step), top)
    snapshots = profile_run(lambda: snapshot_run(case, m, step), top)
    return TimeProfiles(n_max, m, step, full, snapshots)


def _dense(matrix) -> np.ndarray:
    return matrix.toarray() if hasattr(matrix, "toarray") else np.asarray(matrix)


def _frequencies(case: CraneCase) -> tuple[float, float]:
    stiffness, mass = case.affine.stiffness(0.0), case.affine.mass
    if case.n <= 200:
        values = scipy.linalg.eigh(_dense(stiffness), _dense(mass), eigvals_only=True)
        return float(np.sqrt(values[0])), float(np.sqrt(values[-1]))
    stiffness, mass = stiffness.tocsc(), mass.tocsc()
    start = arpack_start(case.n)
    low = sla.eigsh(stiffness, k=1, M=mass, sigma=0.0, which="LM", return_eigenvectors=False, v0=start)[0]
    high = sla.eigsh(stiffness, k=1, M=mass, which="LA", tol=1e-6, return_eigenvectors=False, v0=start)[0]
    return float(np.sqrt(low)), float(np.sqrt(high))


def frequency_table(sizes: Sequence[int]) -> pd.DataFrame:
    """Lowest and highest natural frequency of each crane of the family, at t = 0.

    The eigenvalues of ``K(q(0)) x = omega^2 M x`` (dense for n <= 200, else
    Lanczos: shift-invert at 0 for the lowest, the largest directly, to a
    relative 1e-6).

    Returns
    -------
    pandas.DataFrame
        ``N, n, omega_1, omega_max`` (rad/s) and ``stiffness_ratio``
        ``(omega_max / omega_1)^2``.
    """
    rows = []
    for n_sections in sorted(int(size) for size in sizes):
        case = CraneCase(n_sections)
        low, high = _frequencies(case)
        rows.append({"N": n_sections, "n": case.n, "omega_1": low, "omega_max": high,
                     "stiffness_ratio": (high / low) ** 2})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------- findings
