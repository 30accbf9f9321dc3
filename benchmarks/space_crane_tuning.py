"""Benchmark: the setting of the space crane's benchmark, chosen on the tuning cranes only.

The tuning set is the default crane (3 booms of 2 bays, n = 54, 48 s) and the
4-bay crane with 4 elements per strut (n = 1 053, 127 s); the report case of
``benchmarks/space_crane.py`` (n = 10 503) is not run here. Each candidate is
a windowed run with modal bases of ``points`` configurations per window
(``modal(..., points, span=T)``), m vectors, window length T, stepped by
generalized-alpha at ``REDUCED_STEP``; each is compared with the unreduced run
of its crane (h = 0.02 s), tip and LAB forces over their peaks. A candidate
whose last window asks for configurations past the manoeuvre's end, where the
crane rests in its last one, can find too few independent modes: it is
recorded as ``rank_deficient`` and does not meet the rule.

The rule, as when the first setting was chosen: of the candidates whose tip
and LAB-force errors are both at most ``TUNING_ERROR`` (a tenth of the 1 %
target) on both cranes, the one with the fewest flops on the larger crane
(the operation count: the same on every machine; the wall time is recorded
beside it). ``chosen`` marks it.

Usage: python benchmarks/space_crane_tuning.py [output]
       (default results/benchmarks/space_crane_tuning.csv)
"""

from __future__ import annotations

import itertools
import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_variable] = "1"

import sys  # noqa: E402

import pandas as pd  # noqa: E402

from reducedbasis.io import write_csv  # noqa: E402
from reducedbasis.models.space_crane import SpaceCrane, SpaceCraneParameters  # noqa: E402
from reducedbasis.selector import BasisRankError  # noqa: E402
from reducedbasis_studies.machine import with_machine  # noqa: E402
from reducedbasis_studies.space_crane import errors, reduced_run, unreduced_run  # noqa: E402

TUNING = {"default": SpaceCraneParameters(), "n1053": SpaceCraneParameters(bays=4, segments=4, duration=127.0)}
STEP, EVERY = 0.02, 10
REDUCED_STEP = 0.1
POINTS = (2, 3, 4)
SIZES = (15, 20, 30)
WINDOWS = (8.0, 16.0, 24.0, 32.0, 48.0)
TUNING_ERROR = 1e-3
COST_CRANE = "n1053"


def candidates() -> list[dict]:
    """Every tried setting: configurations per window, m, T (s)."""
    return [{"points": points, "m": m, "T": T} for points, m, T in itertools.product(POINTS, SIZES, WINDOWS)]


def tuning_runs() -> pd.DataFrame:
    """Each candidate on each tuning crane: errors, flops, wall time."""
    rows = []
    for name, parameters in TUNING.items():
        crane = SpaceCrane(parameters)
        reference = unreduced_run(crane, STEP, EVERY)
        for spec in candidates():
            if spec["T"] > parameters.duration:
                continue
            row = {"crane": name, "n": crane.n, **spec, "reduced_step": REDUCED_STEP}
            try:
                result = reduced_run(crane, "modal", spec["m"], spec["T"], STEP, EVERY, points=spec["points"],
                                     reduced_step=REDUCED_STEP)
            except BasisRankError as error:  # configurations past the manoeuvre's end repeat its last one
                rows.append({**row, "status": f"rank_deficient: {error}", "tip_error": float("nan"),
                             "lab_force_error": float("nan"), "flops": float("nan"), "wall_s": float("nan")})
                continue
            rows.append({**row, "status": "ok", **errors(result, reference),
                         "flops": result.run.basis_flops + result.run.solve_flops, "wall_s": result.wall})
            print(rows[-1], flush=True)
    return pd.DataFrame(rows)


def choose(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with ``meets`` (both errors within :data:`TUNING_ERROR`) and the ``chosen`` candidate marked."""
    table = table.assign(meets=(table.tip_error <= TUNING_ERROR) & (table.lab_force_error <= TUNING_ERROR))
    keys = ["points", "m", "T"]
    everywhere = table.groupby(keys).meets.agg(lambda met: bool(met.all()) and len(met) == len(TUNING))
    cost = table[table.crane == COST_CRANE].set_index(keys).flops
    passing = cost[everywhere.reindex(cost.index, fill_value=False)]
    if passing.empty:
        raise RuntimeError(f"no candidate keeps both errors within {TUNING_ERROR:g} on every tuning crane")
    chosen = passing.idxmin()
    return table.assign(chosen=[tuple(row) == chosen for row in table[keys].itertuples(index=False)])


def main(output: str = "results/benchmarks/space_crane_tuning.csv") -> None:
    table = choose(tuning_runs())
    write_csv(with_machine(table), output)
    best = table[table.chosen & (table.crane == COST_CRANE)].iloc[0]
    print(f"chosen: points = {best['points']}, m = {best['m']}, T = {best['T']} s "
          f"({best['flops']:.3g} flops on {COST_CRANE})")


if __name__ == "__main__":
    main(*sys.argv[1:2])
