"""Benchmark: effectivity of the energy-norm error bounds (reducedbasis.error_estimate).

Two estimates: the run's own residual bound (``error_bound``) and the
hierarchical bound through a companion run of ``companion_size(m, n)``
vectors of the same method (``hierarchical_bound``). The companion's size
(``COMPANION_EXTRA`` = 2) was chosen on the paper's two studies, the tuning
set; the held-out systems of the error-control evaluation
(``reducedbasis_studies.error_control.HELD_OUT``), at the same sizes, are
the evidence on systems it was not chosen on.

For every basis method and m (default settings, T = 0.4 s, the studies'
snapshot spacing; reduced start, restarted bases, standard form; the paper's
chain with every method, the other systems with snapshots and path
derivatives), the bound of ``||e(t)||_E`` over the true energy error against
a tight unreduced run (DOP853, rtol 1e-12). Effectivity is counted where the
true error is resolved (above 1e-6 of its largest value: below, the
integrators' tolerances, not the basis, make the error). Columns: the
fraction of resolved samples with effectivity in [1, 10] (1 less 1e-6: a
bound that is exact up to the integrators' tolerances, as with a companion
of n vectors, falls short of the error by about 1e-8 of it), its minimum,
median and value at the end of the run, and the bound's Gronwall factor at
the end (1 for constant K).

Usage: python benchmarks/error_bound_effectivity.py [output.csv]
       (default: results/benchmarks/error_bound_effectivity.csv)
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pandas as pd

from reducedbasis.error_estimate import companion_size, energy_error, error_bound, hierarchical_bound
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive
from reducedbasis.io import write_csv
from reducedbasis.selector import BasisRankError
from reducedbasis.windows import growing_modes_unwarned, simulate_reduced
from reducedbasis_studies import error_control
from reducedbasis_studies.error_bounds import RESOLVED, effectivity_statistics
from reducedbasis_studies.settings import CraneSettings, SpringMassSettings
from reducedbasis_studies.setups import study_setup

GRID = TimeGrid(0.005, 400)
T = 0.4
CHAIN_SIZES, CRANE_SIZES = (2, 3, 4, 5), (4, 5, 6, 7)
ALL_METHODS = ("path_derivatives", "snapshots", "ritz", "modal", "guyan")
RESTARTED = ("path_derivatives", "snapshots")


def _systems():
    """``(set, system name, system, snapshot spacing, sizes, methods, options)``."""
    for name, settings, dt, sizes, methods in (("spring_mass", SpringMassSettings(), 0.005, CHAIN_SIZES, ALL_METHODS),
                                               ("crane", CraneSettings(), 0.01, CRANE_SIZES, ALL_METHODS)):
        setup = study_setup(settings)
        yield "tuning", name, setup.system, dt, sizes, methods, setup.options
    for name, (_, case) in error_control.HELD_OUT.items():
        if case.benchmark_scale:  # the large cranes: generalized-alpha, the error-control evaluation's alone
            continue
        system, _, case = error_control.setup(name)
        sizes = CHAIN_SIZES if case.kind == "chain" else CRANE_SIZES
        yield "held_out", name, system, case.dt, sizes, RESTARTED, {}


def _quiet_run(system, method, m, dt, options):
    with growing_modes_unwarned():
        return simulate_reduced(system, method, m, GRID, T=T, dt=dt, **options)



def effectivity_rows() -> list[dict]:
    """One row per system, method, m and estimate (``residual`` or ``hierarchical``)."""
    rows = []
    for group, name, system, dt, sizes, methods, options in _systems():
        reference = integrate_adaptive(system, GRID.times, rtol=1e-12, atol=1e-14)
        for method in methods:
            for m in sizes:
                try:
                    run = _quiet_run(system, method, m, dt, options)
                except BasisRankError:
                    continue
                true = energy_error(system, GRID.times, reference.u, reference.v, run.u, run.v)
                resolved = true > RESOLVED * np.max(true)
                own = error_bound(system, run)
                estimates = [("residual", own.energy)]
                try:  # a companion with dependent candidates leaves the residual bound's row alone
                    companion = _quiet_run(system, method, companion_size(m, system.n), dt, options)
                    estimates.append(("hierarchical", hierarchical_bound(system, run, companion).energy))
                except BasisRankError:
                    pass
                for estimate, energy in estimates:
                    rows.append({"set": group, "study": name, "n": system.n, "method": method, "m": m,
                                 "estimate": estimate, "companion_m": companion_size(m, system.n),
                                 "resolved_samples": int(resolved.sum()),
                                 **effectivity_statistics(energy[resolved] / true[resolved]),
                                 "at_end": float(energy[-1] / true[-1]),
                                 "growth_at_end": float(own.growth[-1]), "true_error_at_end": float(true[-1])})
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
