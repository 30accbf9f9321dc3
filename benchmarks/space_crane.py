"""Benchmark: the space crane's reduced inverse dynamics at n >= 10^4, and the unreduced run's growth with n.

The report case was written down before any setting was chosen: 3 booms of
4 bays (55 m), every strut in 34 bar elements, n = 10 503, first period
42.4 s, a 127-s manoeuvre (three periods) with the default joint amplitudes.
The setting of the reduced run was chosen on the tuning set only -- the
default crane (n = 54, 48 s) and the same 4-bay crane with 4 elements per
strut (n = 1 053, 127 s) -- as the cheapest tried that kept both errors
below 1e-3 (a tenth of the target) on both: ``benchmarks/space_crane_tuning.py``
(modal bases of 2 to 4 configurations per window, m = 15 to 30, T = 8 to 48 s,
reduced step 0.1 s; 0.2 s had given 1.7e-3 on the default crane at m = 30,
T = 16 s) chose three
configurations per window (``points = 3``), m = 15, T = 48 s. docs/models.md
lists the tuning runs.

Everything runs on one core (BLAS limited to one thread). Timed, in one
process, one after another: the unreduced run
(generalized-alpha, rho_inf = 0.8, h = 0.02 s, LAB forces from the upper
partition), once (it takes minutes); the unreduced run at the largest step
that met the same rule on the tuning set (``ADEQUATE_STEP`` = 0.05 s: tip and
LAB forces within 1e-3 of an h = 0.01 s run on both tuning cranes; 0.1 s gave
1.2e-3 on the default crane), once: the cheapest unreduced run a user would
make; then each reduced run ``repeats`` times (five by default: a run of one or two seconds varies by a
factor of two from run to run on a shared machine, where the minutes of an unreduced run average it
out), the median kept: the chosen one, the same with m = 30, and the other
bases of the package at the chosen m and T (the modal basis of the window's
start alone, restarted snapshots 0.2 s apart, path derivatives, Ritz
vectors, and POD of the unreduced run, whose wall time leaves that run
out). A reduced run's wall time covers everything from the unreduced
system to the LAB forces (bases, projections, the reduced steps, and each
window's reduced accelerations for the upper partition). ``real_time_factor``
is the manoeuvre's duration over the wall time, ``speedup`` the unreduced
run's wall time (h = 0.02 s) over the reduced one's, ``speedup_adequate`` that
of the unreduced run at ``ADEQUATE_STEP``; ``meets`` holds when both the tip and
the LAB-force errors (largest difference over the unreduced peak) are at most
1 %.

The scaling part steps the unreduced crane for ``SCALING_STEPS`` steps at
each subdivision of ``SCALING_SEGMENTS`` (n = 1 053 ... 100 593), each size
in a fresh process so that its peak memory is its own; the slope of wall
time per step against n is fitted from n = 3 573 on.

Usage: python benchmarks/space_crane.py [output_prefix] [repeats]
       (defaults: results/benchmarks/space_crane, 5); writes
       <prefix>_runs.csv, <prefix>_scaling.csv and <prefix>_targets.csv.
"""

from __future__ import annotations

import os

# One core: BLAS on one thread here and in the processes of the scaling part (SuperLU is serial).
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_variable] = "1"

import multiprocessing  # noqa: E402
import sys  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from reducedbasis.io import write_csv  # noqa: E402
from reducedbasis.models.space_crane import SpaceCrane, SpaceCraneParameters  # noqa: E402
from reducedbasis_studies.machine import with_machine  # noqa: E402
from reducedbasis_studies.runs import timed  # noqa: E402
from reducedbasis_studies.scaling import fit_slope  # noqa: E402
from reducedbasis_studies.space_crane import errors, reduced_run, step_time, unreduced_run  # noqa: E402

REPORT = SpaceCraneParameters(bays=4, segments=34, duration=127.0)
STEP, EVERY = 0.02, 10
ADEQUATE_STEP, ADEQUATE_EVERY = 0.05, 4
CHOSEN = {"method": "modal", "m": 15, "T": 48.0, "points": 3, "reduced_step": 0.1}  # space_crane_tuning.py's
COMPARED = (
    CHOSEN,
    {**CHOSEN, "m": 30},
    {**CHOSEN, "points": 1},
    {**CHOSEN, "method": "snapshots", "points": 1, "dt": 0.2},
    {**CHOSEN, "method": "path_derivatives", "points": 1},
    {**CHOSEN, "method": "ritz", "points": 1},
    # POD of the unreduced run (h = 0.02 s) itself: the a-posteriori best case of m vectors, not a causal
    # method; its wall time leaves out the unreduced run it needs.
    {**CHOSEN, "method": "pod", "points": 1},
)
SCALING_SEGMENTS = (4, 12, 34, 100, 320)
SCALING_STEPS = 20
FRESH_PROCESSES = True
SLOPE_FROM_N = 3000
TARGET_ERROR, TARGET_SPEEDUP, TARGET_SLOPE = 0.01, 50.0, 1.1


def scaling() -> pd.DataFrame:
    """:func:`~reducedbasis_studies.space_crane.step_time` at every size of :data:`SCALING_SEGMENTS`.

    Each in a fresh process (:data:`FRESH_PROCESSES`), so that its peak memory is its own.
    """
    context = multiprocessing.get_context("spawn")
    rows = []
    for segments in SCALING_SEGMENTS:
        parameters = SpaceCraneParameters(bays=REPORT.bays, segments=segments, duration=REPORT.duration)
        arguments = (parameters, STEP, SCALING_STEPS)
        if FRESH_PROCESSES:
            with context.Pool(1) as pool:
                row = pool.apply(step_time, arguments)
        else:
            row = step_time(*arguments)
        row["run_wall_s"] = row["wall_per_step_s"] * REPORT.duration / STEP
        rows.append(row)
        print(f"scaling: n = {row['n']}: {1e3 * row['wall_per_step_s']:.1f} ms/step, "
              f"peak {row['peak_rss_gb']:.2f} GB", flush=True)
    return pd.DataFrame(rows)


def runs(repeats: int) -> tuple[pd.DataFrame, float, int]:
    """The unreduced run and every reduced run of :data:`COMPARED` on the report case."""
    crane = SpaceCrane(REPORT)
    unreduced = unreduced_run(crane, STEP, EVERY)
    print(f"unreduced: n = {crane.n}, {unreduced.wall:.1f} s", flush=True)
    adequate = unreduced_run(crane, ADEQUATE_STEP, ADEQUATE_EVERY)
    error = errors(adequate, unreduced)
    print(f"unreduced at h = {ADEQUATE_STEP}: {adequate.wall:.1f} s, tip {error['tip_error']:.2e}, "
          f"LAB {error['lab_force_error']:.2e}", flush=True)
    rows = [{"method": "unreduced", "m": crane.n, "points": np.nan, "T": np.nan, "reduced_step": STEP,
             "wall_s": unreduced.wall, "repeats": 1, "tip_error": 0.0, "lab_force_error": 0.0},
            {"method": "unreduced", "m": crane.n, "points": np.nan, "T": np.nan, "reduced_step": ADEQUATE_STEP,
             "wall_s": adequate.wall, "repeats": 1, **error}]
    for spec in COMPARED:
        options = {key: spec[key] for key in ("points", "reduced_step", "dt") if key in spec}
        if spec["method"] == "pod":
            options["snapshot_matrix"] = unreduced.u
        result, wall, _ = timed(lambda spec=spec, options=options: reduced_run(
            crane, spec["method"], spec["m"], spec["T"], STEP, EVERY, **options), repeats)
        error = errors(result, unreduced)
        rows.append({"method": spec["method"], "m": spec["m"], "points": spec["points"], "T": spec["T"],
                     "reduced_step": spec["reduced_step"], "wall_s": wall, "repeats": repeats, **error})
        print(f"{spec}: {wall:.2f} s, tip {error['tip_error']:.2e}, LAB {error['lab_force_error']:.2e}", flush=True)
    table = pd.DataFrame(rows).assign(n=crane.n, manoeuvre_s=REPORT.duration)
    table["real_time_factor"] = REPORT.duration / table.wall_s
    table["speedup"] = unreduced.wall / table.wall_s
    table["speedup_adequate"] = adequate.wall / table.wall_s
    table["meets"] = (table.tip_error <= TARGET_ERROR) & (table.lab_force_error <= TARGET_ERROR)
    return table, unreduced.wall, crane.n


def targets(table: pd.DataFrame, sizes: pd.DataFrame) -> pd.DataFrame:
    """The issue's targets: real time and speed-up of the chosen run, the unreduced slope up to n >= 10^5."""
    chosen = table[(table.method == CHOSEN["method"]) & (table.m == CHOSEN["m"])
                   & (table.points == CHOSEN["points"])].iloc[0]
    fitted = sizes[sizes.n >= SLOPE_FROM_N]
    slope = fit_slope(fitted.n.to_numpy(float), fitted.wall_per_step_s.to_numpy(float))
    rows = [
        ("chosen reduced run: tip and LAB-force errors <= 1 %", max(chosen.tip_error, chosen.lab_force_error),
         TARGET_ERROR, bool(chosen.meets)),
        ("chosen reduced run: real-time factor (manoeuvre / wall) >= 1", chosen.real_time_factor, 1.0,
         chosen.real_time_factor >= 1.0),
        ("chosen reduced run: speed-up over unreduced (h = 0.02 s) >= 50", chosen.speedup, TARGET_SPEEDUP,
         chosen.speedup >= TARGET_SPEEDUP),
        (f"chosen reduced run: speed-up over unreduced at its own step (h = {ADEQUATE_STEP} s) >= 50",
         chosen.speedup_adequate, TARGET_SPEEDUP, chosen.speedup_adequate >= TARGET_SPEEDUP),
        (f"unreduced: slope of wall time vs n, n = {int(fitted.n.min())}..{int(fitted.n.max())}", slope,
         TARGET_SLOPE, slope <= TARGET_SLOPE),
        (f"unreduced: peak memory at n = {int(sizes.n.max())} (GB)", float(sizes.peak_rss_gb.iloc[-1]), np.nan,
         True),
    ]
    return pd.DataFrame(rows, columns=["target", "measured", "threshold", "met"])


def main(prefix: str, repeats: int = 5) -> pd.DataFrame:
    """Write the three tables beside ``prefix`` and return the targets."""
    if isinstance(repeats, bool) or int(repeats) != repeats or repeats < 1:
        raise ValueError(f"repeats must be a positive integer, got {repeats!r}")
    warnings.simplefilter("ignore")  # growing-mode warnings of the other bases are counted in their errors
    os.makedirs(os.path.dirname(prefix) or ".", exist_ok=True)
    sizes = with_machine(scaling())
    write_csv(sizes, f"{prefix}_scaling.csv")
    table, _, _ = runs(int(repeats))
    table = with_machine(table)
    write_csv(table, f"{prefix}_runs.csv")
    result = with_machine(targets(table, sizes))
    write_csv(result, f"{prefix}_targets.csv")
    return result


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "results/benchmarks/space_crane"
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    print(main(out, count).to_string(index=False))
