"""Residual-triggered updates against fixed update intervals (notebook 06)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from reducedbasis.adaptive import simulate_adaptive
from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import err_max, norm_over_time
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import simulate_reduced

from .crane_cost import EvaluationMeter
from .runs import unreduced_run
from .settings import AdaptiveSettings, CraneSettings, SpringMassSettings
from .setups import Evaluations, StudySetup

__all__ = ["adaptive_study", "compare_schedules"]


def compare_schedules(system: SecondOrderSystem, quantity, grid: TimeGrid, method: str, m: int,
                   tolerance: float, t_min: float, t_check: float, tolerances, periods,
                   dt: float | None = None, form: str = "standard", options: Mapping | None = None,
                   meter: EvaluationMeter | None = None):
    """Adaptive schedules over ``tolerances`` against fixed schedules over ``periods``.

    Parameters
    ----------
    system : SecondOrderSystem
    quantity : callable
        ``(n, n_t)`` deflections -> ``(n_t,)`` plotted quantity.
    grid : TimeGrid
    method, m, dt, form :
        Basis method, size, snapshot spacing (s) and Galerkin form.
    tolerance, t_min, t_check : float
        The documented adaptive settings (one run, whose traces are returned).
    tolerances : sequence of float
        Tolerances of the adaptive scan (``t_min``, ``t_check`` as above).
    periods : sequence of float
        Update intervals ``T`` (s) of the fixed schedules.
    options : mapping, optional
        Tolerances of every reduced run (``rtol``, ``atol_relative``,
        ``snapshot_rtol``, ``snapshot_atol_relative``); the library's by default.
    meter : EvaluationMeter, optional
        The meter of ``system`` (a study setup's): ``total_flops`` then
        includes the model's evaluations of K(t), p(t) and their derivatives.

    Returns
    -------
    table : pandas.DataFrame
        One row per run: ``schedule`` (``fixed``/``adaptive``/``chosen``),
        ``T``, ``tolerance``, ``updates``, ``err_max``, ``total_flops``.
    traces : pandas.DataFrame
        For the chosen run: ``t``, ``error`` (``||u_red - u_full|| / max ||u_full||``)
        at every sample, ``indicator`` where it was checked (empty elsewhere),
        ``updated`` (1 at the updates).
    """
    options = dict(options or {})
    full = unreduced_run(system, grid, options)
    if method == "pod":  # the global basis of the unreduced run's snapshots (as in the summary's runs)
        options["basis_options"] = {**dict(options.get("basis_options") or {}), "snapshot_matrix": full.u}
    reference = quantity(full.u)
    rows = []
    evaluations = Evaluations(meter)
    for period in periods:
        evaluations.start("solve")
        run = simulate_reduced(system, method, m, grid, T=period, dt=dt, form=form, **options)
        rows.append({"schedule": "fixed", "T": float(period), "tolerance": np.nan,
                     "updates": len(run.windows) - 1, "err_max": err_max(quantity(run.u), reference),
                     "total_flops": run.total_flops + evaluations.run_flops()})
    chosen = None
    for value in sorted(set(map(float, tolerances)) | {float(tolerance)}):
        evaluations.start("solve")
        result = simulate_adaptive(system, method, m, grid, tolerance=value, t_min=t_min,
                                   t_check=t_check, dt=dt, form=form, **options)
        is_chosen = value == float(tolerance)
        if is_chosen:
            chosen = result
        rows.append({"schedule": "chosen" if is_chosen else "adaptive", "T": float(t_min),
                     "tolerance": value, "updates": result.updates,
                     "err_max": err_max(quantity(result.run.u), reference),
                     "total_flops": result.run.total_flops + evaluations.run_flops()})
    evaluations.start(None)
    error = norm_over_time(chosen.run.u - full.u) / np.max(norm_over_time(full.u))
    indicator = np.full(grid.times.size, np.nan)
    indicator[grid.sample_indices(chosen.indicator_times)] = chosen.indicator
    update = np.isin(np.arange(grid.times.size), grid.sample_indices(chosen.update_times))
    traces = pd.DataFrame({"t": np.round(grid.times, 10), "error": error, "indicator": indicator,
                           "updated": update.astype(np.int64)})
    return pd.DataFrame(rows), traces


def adaptive_study(setup: StudySetup, grid: TimeGrid, adaptive: AdaptiveSettings,
                   study: SpringMassSettings | CraneSettings):
    """Notebook 06 for one study: :func:`compare_schedules` with the configured settings.

    The adaptive runs use ``adaptive.method`` with ``adaptive.m[setup.study]``
    and the study's snapshot spacing ``dt``; the fixed schedules run every
    ``adaptive.periods`` and the study's own ``T``. Every run uses the
    study's tolerances (``setup.options``: for the crane those of its data
    file), as the summary's rows do.

    Returns
    -------
    table, traces : pandas.DataFrame
        As :func:`compare_schedules`.
    """
    periods = sorted(set(adaptive.periods) | {study.T})
    return compare_schedules(
        setup.system, setup.quantity, grid, adaptive.method, adaptive.m[setup.study],
        tolerance=adaptive.tolerance, t_min=adaptive.t_min, t_check=adaptive.t_check,
        tolerances=adaptive.tolerances, periods=periods, dt=study.dt, options=setup.options, meter=setup.meter)
