"""The error bound's effectivity over time on a study's runs (reducedbasis.error_estimate).

For the runs the bound covers (reduced start, restarted bases, no
backtracking), the bound of ``||e(t)||_E`` against the true energy error of
the run against the study's unreduced run, sample by sample. Effectivity
(bound / true) is reported where the true error is resolved: above
``RESOLVED`` times its largest value (below, the integrators' tolerances,
not the basis, make the error).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from reducedbasis.error_estimate import energy_error, error_bound
from reducedbasis.integrators import Trajectory
from reducedbasis.systems import SecondOrderSystem

from .runs import RunSpec

__all__ = ["RESOLVED", "bounded_runs", "effectivity_frame", "effectivity_summary", "plot_effectivity"]

#: True errors below this fraction of their largest value are not counted.
RESOLVED = 1e-6


def bounded_runs(pairs: Iterable[tuple[RunSpec, object]]) -> list[tuple[RunSpec, object]]:
    """The ``(spec, run)`` pairs the bound covers: standard form, reduced start, restarted bases, b = 0."""
    return [(spec, run) for spec, run in pairs
            if spec.start == "reduced" and spec.source == "restart" and spec.backtrack == 0
            and spec.form == "standard"]


def effectivity_frame(system: SecondOrderSystem, full: Trajectory,
                      pairs: Iterable[tuple[RunSpec, object]]) -> pd.DataFrame:
    """Tidy rows ``method, m, t, bound, true, effectivity`` (NaN where the error is not resolved)."""
    parts = []
    for spec, run in pairs:
        bound = error_bound(system, run).energy
        true = energy_error(system, full.t, full.u, full.v, run.u, run.v)
        resolved = true > RESOLVED * np.max(true)
        effectivity = np.where(resolved, bound / np.where(resolved, true, 1.0), np.nan)
        parts.append(pd.DataFrame({"method": spec.method, "m": spec.m, "t": full.t, "bound": bound, "true": true,
                                   "effectivity": effectivity}))
    return pd.concat(parts, ignore_index=True)


def effectivity_summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Per method and m: resolved samples, the share with effectivity in [1, 10], its min, median, last."""
    rows = []
    for (method, m), group in frame.groupby(["method", "m"], sort=False):
        values = group.effectivity.dropna()
        rows.append({"method": method, "m": m, "resolved": len(values),
                     # (1 - 1e-9: an exact bound equals the error to round-off)
                     "within_1_10": float(np.mean((values >= 1 - 1e-9) & (values <= 10))),
                     "min": float(values.min()), "median": float(values.median()),
                     "at_end": float(group.effectivity.iloc[-1])})
    return pd.DataFrame(rows)


def plot_effectivity(frame: pd.DataFrame, ax) -> None:
    """Effectivity against time, one line per method and m, with the band [1, 10]."""
    for (method, m), group in frame.groupby(["method", "m"], sort=False):
        ax.semilogy(group.t, group.effectivity, lw=0.9, label=f"{method}, m = {m}")
    ax.axhspan(1.0, 10.0, color="0.9", zorder=0, label="1 to 10")
    ax.set(xlabel="time (s)", ylabel="bound / true energy error")
    ax.legend(fontsize=7, ncol=2)
