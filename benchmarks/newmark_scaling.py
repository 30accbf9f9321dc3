"""Benchmark: Newmark time per step against system size (banded sparse chain).

Writes a table of median wall time per step for a spring-mass chain of
n = 1e3 ... 1e5 DOF (tridiagonal, sparse), with constant K (factorised once)
and with a time-varying K (refactorised every step), and the fitted log-log
slopes. A slope near 1 is the O(n) cost the sparse implementation promises.

Usage: python benchmarks/newmark_scaling.py [output.csv] [repeats] [largest_n]
  (defaults: 5 repeats, every size up to 100 000; a smaller largest_n keeps the sizes up to it)
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
import pandas as pd

from reducedbasis.fixed_step import newmark
from reducedbasis.io import write_csv
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.systems import SecondOrderSystem
from reducedbasis_studies.machine import with_machine

SIZES = (1_000, 3_000, 10_000, 30_000, 100_000)
STEPS = 100
REPEATS = 5


def _time_per_step(system: SecondOrderSystem, steps: int, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        newmark(system, 1e-3, steps)
        samples.append((time.perf_counter() - start) / steps)
    return float(np.median(samples))


def main(output: str, repeats: int = REPEATS, largest: int = SIZES[-1]) -> pd.DataFrame:
    """Write the table to ``output`` (CSV) and return it: medians of ``repeats`` timings per size up to ``largest``."""
    if isinstance(repeats, bool) or int(repeats) != repeats or repeats < 1:
        raise ValueError(f"repeats must be a positive integer, got {repeats!r}")
    sizes = [n for n in SIZES if n <= largest]
    if len(sizes) < 2:
        raise ValueError(f"largest_n must keep at least two sizes of {SIZES} for a slope, got {largest!r}")
    rows = []
    for n in sizes:
        rng = np.random.default_rng(n)
        constant = spring_mass_system(n, sparse=True, u0=rng.standard_normal(n))
        stiffness = constant.stiffness_at(0.0)
        varying = SecondOrderSystem(constant.mass, lambda t, k=stiffness: (1.0 + 0.1 * t) * k,
                                    u0=constant.u0)
        rows.append({
            "n": n,
            "steps": STEPS,
            "constant_K_s_per_step": _time_per_step(constant, STEPS, int(repeats)),
            "varying_K_s_per_step": _time_per_step(varying, STEPS // 4, int(repeats)),
        })
    table = with_machine(pd.DataFrame(rows))
    for column in ("constant_K_s_per_step", "varying_K_s_per_step"):
        slope = np.polyfit(np.log(table["n"]), np.log(table[column]), 1)[0]
        table[column.replace("_s_per_step", "_slope")] = slope
    os.makedirs(os.path.dirname(output) or ".", exist_ok=True)
    write_csv(table, output)
    return table


if __name__ == "__main__":
    path = sys.argv[1] if len(sys.argv) > 1 else "results/benchmarks/newmark_scaling.csv"
    count = int(sys.argv[2]) if len(sys.argv) > 2 else REPEATS
    largest = int(sys.argv[3]) if len(sys.argv) > 3 else SIZES[-1]
    print(main(path, count, largest).to_string())
