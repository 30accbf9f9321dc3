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
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import ReducedRun

from .runs import RunSpec, run_reduced

__all__ = ["ESTIMATES", "EXACT", "RESOLVED", "bounded_runs", "companion_runner", "effectivity_frame",
           "effectivity_statistics", "effectivity_summary", "plot_effectivity"]

#: True errors below this fraction of their largest value are not counted.
RESOLVED = 1e-6
#: Effectivities down to 1 less this count as 1: a bound exact up to the integrators' tolerances (a
#: companion of n vectors) falls short of the error by about 1e-8 of it.
EXACT = 1e-6
#: The two estimates, in the order of the frame's rows.
ESTIMATES = ("residual", "hierarchical")


def bounded_runs(pairs: Iterable[tuple[RunSpec, object]]) -> list[tuple[RunSpec, object]]:
    """The ``(spec, run)`` pairs the bound covers: standard form, reduced start, restarted bases, b = 0."""
    return [(spec, run) for spec, run in pairs
            if spec.start == "reduced" and spec.source == "restart" and spec.backtrack == 0
            and spec.form == "standard"]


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

    ``companion`` gives each specification's companion run (:func:`companion_runner`).
    """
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
    return pd.DataFrame(rows)


def plot_effectivity(frame: pd.DataFrame, ax) -> None:
    """Effectivity against time, one line per method and m, with the band [1, 10]."""
    for (method, m), group in frame.groupby(["method", "m"], sort=False):
        ax.semilogy(group.t, group.effectivity, lw=0.9, label=f"{method}, m = {m}")
    ax.axhspan(1.0, 10.0, color="0.9", zorder=0, label="1 to 10")
    ax.set(xlabel="time (s)", ylabel="bound / true energy error")
    ax.legend(fontsize=7, ncol=2)
