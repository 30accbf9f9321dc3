"""Benchmark: effectivity of the energy-norm error bound (reducedbasis.error_estimate) on both studies.

For every basis method and m of the paper's two studies (default settings,
T = 0.4 s, the studies' snapshot spacing; reduced start, restarted bases,
standard form), the bound of ``||e(t)||_E`` over the true energy error
against a tight unreduced run (DOP853, rtol 1e-12). Effectivity is counted
where the true error is resolved (above 1e-6 of its largest value: below,
the integrators' tolerances, not the basis, make the error). Columns:
the fraction of resolved samples with effectivity in [1, 10] (1 less
1e-9), its
minimum, median and value at the end of the run, and the bound's
Gronwall factor at the end (1 for constant K).

Usage: python benchmarks/error_bound_effectivity.py [output.csv]
       (default: results/benchmarks/error_bound_effectivity.csv)
"""

from __future__ import annotations

import os
import sys
import warnings

import numpy as np
import pandas as pd

from reducedbasis.error_estimate import energy_error, error_bound
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive
from reducedbasis.io import write_csv
from reducedbasis.selector import BasisRankError
from reducedbasis.windows import GrowingModeWarning, simulate_reduced
from reducedbasis_studies.settings import CraneSettings, SpringMassSettings
from reducedbasis_studies.setups import study_setup

GRID = TimeGrid(0.005, 400)
T = 0.4
STUDIES = {"spring_mass": (SpringMassSettings(), 0.005, (2, 3, 4, 5)),
           "crane": (CraneSettings(), 0.01, (4, 5, 6, 7))}
METHODS = ("path_derivatives", "snapshots", "ritz", "modal", "guyan")
RESOLVED = 1e-6


def effectivity_rows() -> list[dict]:
    """One row per study, method and m."""
    rows = []
    for study, (settings, dt, sizes) in STUDIES.items():
        setup = study_setup(settings)
        system = setup.system
        reference = integrate_adaptive(system, GRID.times, rtol=1e-12, atol=1e-14)
        for method in METHODS:
            for m in sizes:
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", GrowingModeWarning)
                        run = simulate_reduced(system, method, m, GRID, T=T, dt=dt, **setup.options)
                except BasisRankError:
                    continue
                bound = error_bound(system, run)
                true = energy_error(system, GRID.times, reference.u, reference.v, run.u, run.v)
                resolved = true > RESOLVED * np.max(true)
                ratio = bound.energy[resolved] / true[resolved]
                rows.append({"study": study, "method": method, "m": m, "resolved_samples": int(resolved.sum()),
                             # (1 - 1e-9: an exact bound equals the error to round-off)
                             "within_1_10": float(np.mean((ratio >= 1.0 - 1e-9) & (ratio <= 10.0))),
                             "min": float(ratio.min()), "median": float(np.median(ratio)),
                             "at_end": float(bound.energy[-1] / true[-1]), "growth_at_end": float(bound.growth[-1]),
                             "true_error_at_end": float(true[-1])})
    return rows


def main(output: str) -> pd.DataFrame:
    """Write the table to ``output`` (CSV) and return it."""
    table = pd.DataFrame(effectivity_rows())
    os.makedirs(os.path.dirname(output) or ".", exist_ok=True)
    write_csv(table, output)
    return table


if __name__ == "__main__":
    path = sys.argv[1] if len(sys.argv) > 1 else "results/benchmarks/error_bound_effectivity.csv"
    print(main(path).to_string(index=False))
