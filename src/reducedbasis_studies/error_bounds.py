"""The error bounds' effectivity over time on a study's runs (reducedbasis.error_estimate).

For the runs the bounds cover (reduced start, restarted bases, no
backtracking), two estimates of ``||e(t)||_E`` against the true energy error
of the run against the study's unreduced run, sample by sample: the run's
own residual bound (``residual``) and the hierarchical bound through a
companion run of the same specification with
:func:`~reducedbasis.error_estimate.companion_size` vectors
(``hierarchical``). Effectivity (bound / true) is reported where the true
error is resolved: above ``RESOLVED`` times its largest value (below, the
integrators' tolerances, not the basis, make the error).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import replace

import numpy as np
import pandas as pd

from reducedbasis.error_estimate import companion_size, energy_error, error_bound, hierarchical_bound
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import Trajectory
from reducedbasis.plotting import new_figure
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import ReducedRun

from .runs import RunSpec, run_reduced

__all__ = ["COLUMNS", "ESTIMATES", "EXACT", "RESOLVED", "SUMMARY_COLUMNS", "bounded_runs", "companion_runner",
           "coverage_statement", "effectivity_figures", "effectivity_frame", "effectivity_statistics",
           "effectivity_summary", "plot_effectivity", "uncovered_settings"]

#: True errors below this fraction of their largest value are not counted.
RESOLVED = 1e-6
#: Effectivities down to 1 less this count as 1: a bound exact up to the integrators' tolerances (a
#: companion of n vectors) falls short of the error by about 1e-8 of it.
EXACT = 1e-6
#: The two estimates, in the order of the frame's rows.
ESTIMATES = ("residual", "hierarchical")
#: The columns of :func:`effectivity_frame` (also when no run is covered).
COLUMNS = ("estimate", "method", "m", "t", "bound", "true", "effectivity")
#: The columns of :func:`effectivity_summary`.
SUMMARY_COLUMNS = ("estimate", "method", "m", "resolved", "within_1_10", "min", "median", "at_end")


def uncovered_settings(spec: RunSpec) -> list[str]:
    """The settings of ``spec`` the bound does not cover (empty if it covers the run).

    The bound covers the standard form, the reduced start, restarted bases
    and no backtracking (``docs/methods.md``, "Error bound").
    """
    reasons = []
    if spec.form != "standard":
        reasons.append(f"form = {spec.form}")
    if spec.backtrack != 0:
        reasons.append(f"backtrack = {spec.backtrack:g} s")
    if (spec.start, spec.source) != ("reduced", "restart"):
        reasons.append(f"reading ({spec.start}, {spec.source})")
    return reasons


def bounded_runs(pairs: Iterable[tuple[RunSpec, object]]) -> list[tuple[RunSpec, object]]:
    """The ``(spec, run)`` pairs the bound covers: standard form, reduced start, restarted bases, b = 0."""
    return [(spec, run) for spec, run in pairs if not uncovered_settings(spec)]


def coverage_statement(pairs: Iterable[tuple[RunSpec, object]]) -> str:
    """One Markdown sentence: how many of the runs the bounds cover, or, if none, which settings leave them out."""
    specs = [spec for spec, _ in pairs]
    covered = sum(not uncovered_settings(spec) for spec in specs)
    if covered:
        return f"The bounds cover {covered} of the {len(specs)} runs."
    reasons = sorted({reason for spec in specs for reason in uncovered_settings(spec)})
    return (f"The bounds cover none of the {len(specs)} runs: they are derived for the standard form, the "
            f"reduced start, restarted bases and no backtracking, and these runs have {', '.join(reasons)}. "
            "No effectivity is shown.")


def companion_runner(system: SecondOrderSystem, grid: TimeGrid, full: Trajectory,
                     pairs: Iterable[tuple[RunSpec, ReducedRun]], **options) -> Callable[[RunSpec], ReducedRun]:
    """The companion of a specification: itself with ``companion_size(m, n)`` vectors.

    Taken from ``pairs`` where the study has made it, else run on ``system``
    and ``grid`` with ``options`` (the study's tolerances) and kept.
    """
    known = dict(pairs)

    def companion(spec: RunSpec) -> ReducedRun:
        wanted = replace(spec, m=companion_size(spec.m, system.n))
        if wanted not in known:
            known[wanted] = run_reduced(system, grid, wanted, full, **options)
        return known[wanted]

    return companion


def effectivity_frame(system: SecondOrderSystem, full: Trajectory, pairs: Iterable[tuple[RunSpec, object]],
                      companion: Callable[[RunSpec], ReducedRun]) -> pd.DataFrame:
    """Tidy rows ``estimate, method, m, t, bound, true, effectivity`` (NaN where the error is not resolved).

    No rows (the same columns) if ``pairs`` is empty. ``companion`` gives each specification's companion
    run (:func:`companion_runner`).
    """
    system = system.remembering()  # every run is bounded at the same times: K(t), p(t) once per time
    parts = []
    for spec, run in pairs:
        true = energy_error(system, full.t, full.u, full.v, run.u, run.v)
        resolved = true > RESOLVED * np.max(true)
        bounds = {"residual": error_bound(system, run).energy,
                  "hierarchical": hierarchical_bound(system, run, companion(spec)).energy}
        for estimate in ESTIMATES:
            bound = bounds[estimate]
            effectivity = np.where(resolved, bound / np.where(resolved, true, 1.0), np.nan)
            parts.append(pd.DataFrame({"estimate": estimate, "method": spec.method, "m": spec.m, "t": full.t,
                                       "bound": bound, "true": true, "effectivity": effectivity}))
    if not parts:
        return pd.DataFrame(columns=list(COLUMNS))
    return pd.concat(parts, ignore_index=True)


def effectivity_statistics(values) -> dict:
    """``within_1_10`` (the share of ``values`` in [1 - EXACT, 10]), ``min`` and ``median`` of effectivities."""
    values = np.asarray(values, dtype=float)
    return {"within_1_10": float(np.mean((values >= 1 - EXACT) & (values <= 10))), "min": float(values.min()),
            "median": float(np.median(values))}


def effectivity_summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Per estimate, method and m: resolved samples, the share with effectivity in [1, 10], its min, median, last."""
    rows = []
    for (estimate, method, m), group in frame.groupby(["estimate", "method", "m"], sort=False):
        values = group.effectivity.dropna()
        rows.append({"estimate": estimate, "method": method, "m": m, "resolved": len(values),
                     **effectivity_statistics(values), "at_end": float(group.effectivity.iloc[-1])})
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))


def plot_effectivity(frame: pd.DataFrame, ax) -> None:
    """Effectivity against time, one line per method and m, with the band [1, 10]."""
    for (method, m), group in frame.groupby(["method", "m"], sort=False):
        ax.semilogy(group.t, group.effectivity, lw=0.9, label=f"{method}, m = {m}")
    ax.axhspan(1.0, 10.0, color="0.9", zorder=0, label="1 to 10")
    ax.set(xlabel="time (s)", ylabel="bound / true energy error")
    ax.legend(fontsize=7, ncol=2)


def effectivity_figures(frame: pd.DataFrame, title: str, methods: Iterable[str] | None = None) -> list:
    """One figure per estimate of :func:`plot_effectivity` (of ``methods`` only if given); none for an empty frame.

    Each is titled ``"{title}: {estimate} bound / true error"``.
    """
    if methods is not None:
        frame = frame[frame.method.isin(list(methods))]
    figures = []
    for estimate in ESTIMATES if len(frame) else ():
        fig, ax = new_figure()
        plot_effectivity(frame[frame.estimate == estimate], ax)
        ax.set_title(f"{title}: {estimate} bound / true error")
        figures.append(fig)
    return figures
