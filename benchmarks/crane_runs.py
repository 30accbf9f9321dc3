"""Benchmark: the two-section crane's runs, affine evaluation against bar-by-bar assembly.

Side by side in one process, medians of ``REPEATS`` interleaved runs, with the
study's DOP853 tolerances (``reducedbasis_studies.crane.crane_run_options``,
``integration="dop853"``; ``benchmarks/collocation.py`` compares with the
collocation the study now runs) on the
paper grid (0.005 s, 0-2 s):

* ``full``: the unreduced run through the affine terms (``Crane.system``)
  and through the bar-by-bar assembly of ``K(q(t))`` and ``p(t)`` (the form
  every crane run used before), with the largest tip difference between them;
* ``floor``: DOP853 on a right-hand side that costs nothing, over about as
  many evaluations as the affine unreduced run's main pass
  (``rhs_evaluations``; its tolerance-sizing first pass at rtol 1e-6 makes
  1982 more on the paper crane) -- the part of its time no evaluation can
  remove;
* every reduced run of the data file's methods and sizes (reduced start,
  restart snapshots, standard form), affine, with its time over the
  unreduced affine run.

``tip_difference_m`` is the largest difference of the tip displacement from
the unreduced affine run: round-off for the bar-by-bar run, the tip error
``err_max`` for a reduced run.

Usage: python benchmarks/crane_runs.py [output.csv] [repeats] [samples]   (repeats: 7 by default;
samples: the grid's 0.005-s steps, 400 (the paper's 2 s) by default)
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from reducedbasis.grid import TimeGrid
from reducedbasis.io import write_csv
from reducedbasis.models.crane import Crane
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.tolerances import FULL_RTOL
from reducedbasis.windows import simulate_full, simulate_reduced
from reducedbasis_studies.crane import PAPER_GRID, crane_run_options
from reducedbasis_studies.machine import with_machine

REPEATS = 7
METHODS = ("path_derivatives", "snapshots")
SIZES = (4, 5, 6, 7)
T, DT = 0.4, 0.01


def bar_by_bar_system(crane: Crane) -> SecondOrderSystem:
    """The crane system evaluated by assembling every bar at every time (the independent form)."""
    return SecondOrderSystem(crane.mass, crane.stiffness, crane.load, u0=np.zeros(crane.n),
                             v0=np.zeros(crane.n), load_derivative=crane.load_derivative,
                             stiffness_derivative=crane.stiffness_derivative)


def _median_time(run, repeats: int = REPEATS) -> tuple[float, object]:
    samples, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        samples.append(time.perf_counter() - start)
    return float(np.median(samples)), result


def main(output: str, repeats: int = REPEATS, samples: int = PAPER_GRID.samples) -> pd.DataFrame:
    """Write the table to ``output`` (CSV) and return it; medians of ``repeats`` runs (reduced: at most 3).

    The runs cover ``samples`` steps of the paper grid's 0.005 s (all of its 2 s by default).
    """
    for name, value in (("repeats", repeats), ("samples", samples)):
        if isinstance(value, bool) or int(value) != value or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    repeats = int(repeats)
    crane = Crane()
    affine, assembled = crane.system(), bar_by_bar_system(crane)
    grid = TimeGrid(PAPER_GRID.step, int(samples))
    simulate_full(affine, grid), simulate_full(assembled, grid)  # warm-up
    samples = {"affine": [], "assembled": []}
    for _ in range(repeats):  # interleaved: both see the same machine
        for name, system in (("affine", affine), ("assembled", assembled)):
            start = time.perf_counter()
            result = simulate_full(system, grid)
            samples[name].append(time.perf_counter() - start)
            if name == "affine":
                full = result
            else:
                reference = result
    full_s = float(np.median(samples["affine"]))
    tip = crane.tip_displacement(full.u)
    rows = [{
        "run": "full", "method": "full", "m": 0, "evaluation": "affine", "wall_s": full_s,
        "ratio_to_full": 1.0, "rhs_evaluations": full.nfev, "tip_difference_m": 0.0,
    }, {
        "run": "full", "method": "full", "m": 0, "evaluation": "bar_by_bar",
        "wall_s": float(np.median(samples["assembled"])),
        "ratio_to_full": float(np.median(samples["assembled"])) / full_s,
        "rhs_evaluations": reference.nfev,
        "tip_difference_m": float(np.max(np.abs(crane.tip_displacement(reference.u) - tip))),
    }]

    zero = np.zeros(2 * crane.n)
    steps = max(1, full.nfev // 12)  # DOP853: 12 evaluations per step

    def floor():
        span = float(grid.times[-1])
        return solve_ivp(lambda t, y: zero, (0.0, span), zero + 1.0, method="DOP853", rtol=FULL_RTOL,
                         atol=1.0, t_eval=grid.times, first_step=span / steps, max_step=span / steps)

    floor_s, floor_result = _median_time(floor, repeats)
    rows.append({"run": "floor", "method": "none", "m": 0, "evaluation": "zero_cost_rhs",
                 "wall_s": floor_s, "ratio_to_full": floor_s / full_s,
                 "rhs_evaluations": int(floor_result.nfev), "tip_difference_m": np.nan})

    options = crane_run_options(integration="dop853")  # this benchmark measures DOP853 (collocation.py: both)
    for method in METHODS:
        for m in SIZES:
            wall, run = _median_time(lambda: simulate_reduced(affine, method, m, grid, T=T, dt=DT,
                                                              **options), repeats=min(3, repeats))
            rows.append({"run": "reduced", "method": method, "m": m, "evaluation": "affine",
                         "wall_s": wall, "ratio_to_full": wall / full_s, "rhs_evaluations": np.nan,
                         "tip_difference_m": float(np.max(np.abs(crane.tip_displacement(run.u) - tip)))})
    table = with_machine(pd.DataFrame(rows))
    os.makedirs(os.path.dirname(output) or ".", exist_ok=True)
    write_csv(table, output)
    return table


if __name__ == "__main__":
    path = sys.argv[1] if len(sys.argv) > 1 else "results/benchmarks/crane_runs.csv"
    count = int(sys.argv[2]) if len(sys.argv) > 2 else REPEATS
    samples = int(sys.argv[3]) if len(sys.argv) > 3 else PAPER_GRID.samples
    print(main(path, count, samples).to_string(index=False))
