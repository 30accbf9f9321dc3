"""Checks of the crane study: snapshot tolerance, integration, linearisation.

:func:`snapshot_tolerance_table` measures how the reduced tip moves when
only the snapshot segments' absolute tolerance changes,
:func:`integration_check` how much of the result is the reduced
integrator's, and :func:`exact_vs_linear` what the linearisation of the crane
costs against the geometrically exact model.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pandas as pd

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import err_max, err_rms, norm_over_time, traj_err_rel
from reducedbasis.models.crane import Crane
from reducedbasis.models.crane_exact import simulate_exact
from reducedbasis.selector import KEPT
from reducedbasis.windows import ReducedRun, simulate_full, simulate_reduced

from .crane import PAPER_GRID, CraneStudy, crane_parameters
from .runs import RunSpec, run_reduced, timed

__all__ = ["snapshot_tolerance_table", "integration_check", "exact_vs_linear"]


def _min_kept_ratio(run: ReducedRun) -> float:
    ratios = [ratio for window in run.windows
              for status, ratio in zip(window.selection.statuses, window.selection.residual_ratios)
              if status == KEPT]
    return float(min(ratios))


def snapshot_tolerance_table(
    study: CraneStudy,
    sizes: Sequence[int] = (6, 7),
    spacings: Sequence[float] = (0.005, 0.01),
    atol_relatives: Sequence[float] = (1e-8, 1e-11, 1e-14, 1e-17),
) -> pd.DataFrame:
    """How the reduced tip moves when only the snapshot segments' absolute tolerance changes.

    For every snapshot spacing and basis size, restart snapshots (standard
    form, the study's T and reduced tolerances) with DOP853 segments'
    ``atol = atol_relative * max |u|`` of the segment, for each
    ``atol_relative`` (rtol stays the study's). The runs integrate with
    DOP853 whatever the study's ``integration``: the table measures DOP853's
    absolute tolerance (collocation has none).

    Returns
    -------
    pandas.DataFrame
        Columns ``dt, m, atol_relative, atol_window0`` (the absolute
        tolerance of the first window's segment, m), ``err_max, err_rms``
        (tip against the unreduced run), ``shift_max`` (largest change of the
        tip against the run with the smallest ``atol_relative``, m),
        ``min_kept_ratio`` (smallest residual ratio of a kept snapshot over
        all windows) and ``window0_last_ratio`` (residual ratio of the
        first window's last kept snapshot).
    """
    crane, grid, full = study.crane, study.grid, study.full
    tip_full = crane.tip_displacement(full.u)
    T = study.T
    atol_relatives = sorted(float(a) for a in atol_relatives)
    rows = []
    previous_phase, study.system.meter.phase = study.system.meter.phase, None
    try:
        for spacing in spacings:
            for m in sizes:
                tips = {}
                for atol in atol_relatives:
                    options = dict(study.options, snapshot_atol_relative=atol, integration="dop853")
                    run = simulate_reduced(study.system, "snapshots", int(m), grid, T=T,
                                           dt=float(spacing), **options)
                    tips[atol] = crane.tip_displacement(run.u)
                    first = run.windows[0].selection
                    kept = [r for s, r in zip(first.statuses, first.residual_ratios) if s == KEPT]
                    segment_end = int(round(int(m) * float(spacing) / grid.step))
                    peak = np.max(np.abs(full.u[:, : segment_end + 1]))
                    rows.append({
                        "dt": float(spacing), "m": int(m), "atol_relative": atol,
                        "atol_window0": atol * peak,
                        "err_max": err_max(tips[atol], tip_full),
                        "err_rms": err_rms(tips[atol], tip_full),
                        "shift_max": np.nan,
                        "min_kept_ratio": _min_kept_ratio(run),
                        "window0_last_ratio": float(kept[-1]),
                    })
                tightest = tips[atol_relatives[0]]
                for row in rows[-len(atol_relatives):]:
                    row["shift_max"] = float(np.max(np.abs(tips[row["atol_relative"]] - tightest)))
    finally:
        study.system.meter.phase = previous_phase
    return pd.DataFrame(rows)


def integration_check(study: CraneStudy, rtols: Sequence[float] = (1e-11, 1e-13)) -> pd.DataFrame:
    """How much of the data runs' tip is the integrator's.

    Reruns every data run of the reading (reduced, restart) (``data_methods``
    x sizes) with DOP853 at each of ``rtols`` (``atol_relative`` scaled with
    rtol as in the study; the study's own run where it is DOP853 at that
    rtol) and compares every tip, the study's own run included, with the
    DOP853 run at the smallest rtol.

    Returns
    -------
    pandas.DataFrame
        Columns ``method, m, integration`` (``gauss`` or ``dop853``),
        ``rtol`` (DOP853's; empty for collocation), ``tip_change_max`` (m,
        against the tightest DOP853 run), ``err_max`` (tip against the
        unreduced run), ``wall_s``, ``study`` (whether the row is the study's
        own run).
    """
    crane, grid = study.crane, study.grid
    tip_full = crane.tip_displacement(study.full.u)
    base_rtol, own = study.options["rtol"], study.options["integration"]
    ratio = study.options["atol_relative"] / base_rtol
    all_rtols = sorted(set(float(r) for r in rtols) | ({float(base_rtol)} if own == "dop853" else set()))
    rows = []
    previous_phase, study.system.meter.phase = study.system.meter.phase, None
    try:
        for method in study.data_methods:
            for m in study.sizes:
                spec = RunSpec(method, m, T=study.T, dt=study.dt)
                record = next(r for r in study.runs if r.spec == spec)
                runs = {(own, base_rtol if own == "dop853" else np.nan): (record.run, record.wall_s)}
                for rtol in all_rtols:
                    if own == "dop853" and rtol == base_rtol:
                        continue
                    options = dict(study.options, rtol=rtol, atol_relative=ratio * rtol, integration="dop853")
                    run, wall, _ = timed(lambda: run_reduced(study.system, grid, spec, study.full, **options), 1)
                    runs["dop853", rtol] = (run, wall)
                tightest = crane.tip_displacement(runs["dop853", all_rtols[0]][0].u)
                for (integration, rtol), (run, wall) in runs.items():
                    tip = crane.tip_displacement(run.u)
                    rows.append({"method": method, "m": m, "integration": integration, "rtol": rtol,
                                 "tip_change_max": float(np.max(np.abs(tip - tightest))),
                                 "err_max": err_max(tip, tip_full), "wall_s": wall,
                                 "study": bool(run is record.run)})
    finally:
        study.system.meter.phase = previous_phase
    return pd.DataFrame(rows)


def exact_vs_linear(n_sections: int = 2, factors: Sequence[float] = (1.0, 0.5, 0.25),
                    grid: TimeGrid = PAPER_GRID) -> pd.DataFrame:
    """What the linearisation costs: the geometrically exact crane against the linear one.

    For each factor the angle amplitudes are scaled by it; both models are
    integrated from rest on ``grid`` (the linear one as the study's
    unreduced run).

    Returns
    -------
    pandas.DataFrame
        Columns ``factor, tip_peak`` (linear, m), ``tip_diff_max`` (largest
        ``|tip_exact - tip_lin|``, m), ``tip_diff_relative`` (over the linear
        tip peak), ``vector_diff_max`` (largest ``||u_exact - u_lin||``, m),
        ``vector_diff_relative`` (over the largest ``||u_lin||``),
        ``tau_diff_max`` (largest LAB-force difference, N),
        ``tau_diff_relative`` (over the largest ``|tau_lin|``) and
        ``halving_ratio`` (``vector_diff_max`` of the previous factor over
        this one's; about 4 for a first-order agreement when the factors
        halve).
    """
    base = crane_parameters(n_sections)
    rows = []
    for factor in factors:
        parameters = replace(base, amplitudes=tuple(float(factor) * a for a in base.amplitudes))
        crane = Crane(parameters)
        linear = simulate_full(crane.system(), grid)
        exact = simulate_exact(crane, grid.times)
        tip_lin = crane.tip_displacement(linear.u)
        tip_exact = crane.tip_displacement(exact.deflection)
        difference = norm_over_time(exact.deflection - linear.u)
        tau_lin = crane.lab_forces(grid.times, linear.u)
        rows.append({
            "factor": float(factor),
            "tip_peak": float(tip_lin.max()),
            "tip_diff_max": err_max(tip_exact, tip_lin),
            "tip_diff_relative": err_max(tip_exact, tip_lin) / float(tip_lin.max()),
            "vector_diff_max": float(difference.max()),
            "vector_diff_relative": traj_err_rel(exact.deflection, linear.u),
            "tau_diff_max": err_max(exact.lab_forces, tau_lin),
            "tau_diff_relative": err_max(exact.lab_forces, tau_lin) / float(np.abs(tau_lin).max()),
        })
    frame = pd.DataFrame(rows)
    frame["halving_ratio"] = frame.vector_diff_max.shift(1) / frame.vector_diff_max
    return frame
