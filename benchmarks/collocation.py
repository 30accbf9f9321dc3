"""Benchmark: Gauss--Legendre collocation against DOP853 on the cranes' runs.

Side by side in one process, medians of ``REPEATS`` interleaved runs on the
paper grid (0.005 s, 0-2 s):

* ``dop853``: the library's :func:`~reducedbasis.integrators.integrate` as
  :func:`~reducedbasis.windows.simulate_full` calls it (rtol ``FULL_RTOL``,
  the absolute tolerance sized by a first pass);
* ``gauss4``: :func:`~reducedbasis.collocation.collocate` with its defaults
  (4 stages, ``omega_max h <= 0.4``), all stage operators evaluated at once;

on the unreduced paper crane (n = 8), the three-section crane of the
held-out set (n = 12) and the paper crane projected onto a POD basis of 6
vectors of its own run (a reduced model, standard form). ``u_difference`` is
the largest ``|u - u_ref|`` over ``max |u_ref|`` against DOP853 at rtol 1e-13
with a fixed absolute tolerance of 1e-16 m: the accuracy of each run.
``speedup`` is the DOP853 median over the collocation median of the same
system.

Usage: python benchmarks/collocation.py [output.csv] [repeats] [samples]   (repeats: 7 by default;
samples: the grid's 0.005-s steps, 400 (the paper's 2 s) by default)
"""

from __future__ import annotations

import sys
import time

import numpy as np
import pandas as pd

from reducedbasis.collocation import collocate
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate, integrate_adaptive
from reducedbasis.io import write_csv
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.pod import pod_modes
from reducedbasis.projection import project
from reducedbasis.tolerances import FULL_ATOL_RELATIVE, FULL_RTOL
from reducedbasis_studies.machine import with_machine

REPEATS = 7
GRID = TimeGrid(step=0.005, samples=400)


def systems(grid: TimeGrid = GRID):
    """(name, system) of the benchmark: two unreduced cranes and one reduced model (POD of its run on ``grid``)."""
    paper = Crane().system()
    yield "crane_n8", paper
    yield "crane3_n12", Crane(CraneParameters.scaled(3)).system()
    full = integrate_adaptive(paper, grid.times, rtol=1e-12, atol=1e-15)
    yield "crane_pod6_reduced", project(paper, pod_modes(full.u)[0][:, :6]).system


def _integrators(grid: TimeGrid):
    return {
        "dop853": lambda system: integrate(system.fresh(), grid.times, FULL_RTOL, FULL_ATOL_RELATIVE),
        "gauss4": lambda system: collocate(system.fresh(), grid.times),
    }


def measure(repeats: int = REPEATS, grid: TimeGrid = GRID) -> pd.DataFrame:
    """One row per (system, integrator) on ``grid``: median wall time, repeats, accuracy, flops."""
    rows = []
    for name, system in systems(grid):
        reference = integrate_adaptive(system, grid.times, rtol=1e-13, atol=1e-16)
        scale = float(np.max(np.abs(reference.u)))
        walls = {key: [] for key in _integrators(grid)}
        results = {}
        for _ in range(repeats):  # interleaved, so that a slow spell of the machine hits both
            for key, run in _integrators(grid).items():
                start = time.perf_counter()
                results[key] = run(system)
                walls[key].append(time.perf_counter() - start)
        medians = {key: float(np.median(values)) for key, values in walls.items()}
        for key, result in results.items():
            rows.append({
                "system": name, "n": system.n, "integrator": key, "wall_s": medians[key],
                "wall_repeats": repeats, "wall_spread": float(np.ptp(walls[key]) / medians[key]),
                "speedup": medians["dop853"] / medians[key],
                "u_difference": float(np.max(np.abs(result.u - reference.u)) / scale),
                "flops": float(result.flops), "method": result.method,
            })
    return pd.DataFrame(rows)


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "collocation.csv"
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else REPEATS
    samples = int(sys.argv[3]) if len(sys.argv) > 3 else GRID.samples
    table = with_machine(measure(repeats, TimeGrid(GRID.step, samples)))
    write_csv(table, out)
    print(table.drop(columns=[c for c in table.columns if c.startswith("machine_")]).to_string(index=False))
