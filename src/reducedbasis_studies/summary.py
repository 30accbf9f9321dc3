"""Error versus cost over every basis method (``docs/outputs.md``, summary table).

:func:`measure_runs` makes the runs of one study -- every method, form and
basis size -- and records their errors against the unreduced run, their
operation counts and their median wall times. :func:`summary_markdown`
writes the readable table with the best method at each ``m``, and
:func:`sweep_point` runs one point of the update-interval sweep, recording a
failure (rank deficiency, blow-up) as a status instead of dropping it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from reducedbasis.controlled import energy_target
from reducedbasis.error_estimate import check_bound_assumptions
from reducedbasis.flops import FlopCounter
from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import err_max

from .display import markdown_table
from .runs import (
    BREAKDOWNS,
    RunSpec,
    breakdown_status,
    error_row,
    needs_unreduced,
    run_controlled,
    run_reduced,
    timed,
    unreduced_run,
    wall_spread,
)
from .settings.beyond import twin_t_min
from .setups import Evaluations, StudySetup

__all__ = [
    "CONTROLLED_SUFFIX",
    "CONTROLLED_METHODS",
    "Control",
    "KEY_COLUMNS",
    "SUMMARY_COLUMNS",
    "measure_runs",
    "ROW_KINDS",
    "best_methods",
    "summary_markdown",
    "sweep_point",
    "needs_unreduced",
    "carried",
    "completed",
    "bounded",
    "FAILED_STATUSES",
    "total_flops",
    "EVALUATION_COLUMNS",
    "SWEEP_COLUMNS",
]

KEY_COLUMNS = ["study", "method", "form", "m", "T", "dt", "b", "source", "start"]
SUMMARY_COLUMNS = KEY_COLUMNS + [
    "err_max", "err_rms", "traj_err_rel", "basis_flops", "solve_flops", "full_flops",
    "wall_s", "wall_s_full", "updates", "tolerance", "growing_windows", "a_posteriori",
    "unreduced_charged", "basis_eval_flops", "solve_eval_flops", "full_eval_flops", "wall_spread",
    "wall_repeats", "status", "detail", "target_rel", "target", "err_bound", "bound_flops",
]
#: ``status`` of a run that did not reach the end of the grid: no errors, costs or times (``detail`` says why).
FAILED_STATUSES = ("rank_deficient", "failed")
#: The model's own evaluations of K(t), p(t) and their derivatives (crane_cost's model; 0 for constant K, p).
EVALUATION_COLUMNS = ["basis_eval_flops", "solve_eval_flops", "full_eval_flops"]

#: The ``rows`` of :func:`measure_runs`: every row, the fixed-schedule runs, the controlled twins.
ROW_KINDS = ("all", "fixed", "controlled")
#: Suffix of the method names of error-controlled runs (:func:`measure_runs`).
CONTROLLED_SUFFIX = "_controlled"
#: The methods with controlled twins: restarted bases, rebuilt from the carried state (the others do not change
#: with the state: on a constant K an update rebuilds the same basis).
CONTROLLED_METHODS = ("snapshots", "path_derivatives")
SWEEP_COLUMNS = ["study", "method", "m", "T", "dt", "status", "err_max", "total_flops", "detail"]
#: A run whose plotted quantity exceeds this multiple of the unreduced peak is "unstable".
BLOW_UP_FACTOR = 10.0


@dataclass(frozen=True)
class Control:
    """The summary's error-controlled twins.

    Attributes
    ----------
    targets : tuple of float
        Requested err_max of the plotted quantity, relative to the peak of the unreduced one.
    t_min : float
        The controller's least interval between updates (s).
    rule : str
        Its trigger rule (:data:`reducedbasis.controlled.RULES`).
    """

    targets: tuple[float, ...]
    t_min: float
    rule: str = "extrapolate"

    def on_grid(self, step: float) -> Control:
        """The twins on a grid of ``step`` (s): ``t_min`` rounded up to whole steps (:func:`twin_t_min`)."""
        return replace(self, t_min=twin_t_min(self.t_min, step))


def measure_runs(setup: StudySetup, grid: TimeGrid, specs: Sequence[RunSpec],
                 repeats: int = 5, control: Control | None = None, *,
                 min_repeats: int | None = None, spread: float | None = None, rows: str = "all",
                 refused: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Errors, operation counts and median wall times of every run of ``specs``.

    The unreduced run is timed the same way and is the reference of the
    errors, the snapshot matrix of ``pod`` (whose basis is therefore an
    a-posteriori best case; the training run is not charged to it) and the
    reference of ``source="reference"`` runs.

    Parameters
    ----------
    setup : StudySetup
    grid : TimeGrid
    specs : sequence of RunSpec
    repeats : int
        Wall times are medians of at most this many runs ...
    control : Control, optional
        Each spec of a method of :data:`CONTROLLED_METHODS` a user can run
        (not an a-posteriori reading) is followed by its error-controlled
        twins (:func:`~reducedbasis_studies.runs.run_controlled`), one per
        target, as method ``<method>_controlled`` with ``T = t_min`` (rounded
        up to whole grid steps, :func:`twin_t_min`). The
        target on the quantity, ``target_rel`` times the unreduced peak,
        becomes one on the energy norm through ``setup.output_rows``
        (:func:`~reducedbasis.controlled.energy_target`).
    min_repeats, spread : optional
        ... and at least ``min_repeats``, stopping once the times' range is
        within ``spread`` of their median (:func:`~reducedbasis_studies.runs.timed`);
        by default every run is repeated ``repeats`` times.
    rows : {"all", "fixed", "controlled"}
        Every row, or the fixed-schedule runs or the twins only (two jobs;
        :func:`~reducedbasis_studies.summary_findings.read_summary` merges them).
    refused : mapping of str to str, optional
        Methods not to run, and why (a model that is not symmetric: its modal
        basis): their rows are ``failed`` with that ``detail``, no twins.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`SUMMARY_COLUMNS`, one row per spec (then its
        controlled twins), in order; ``updates`` counts basis updates after
        the first, ``tolerance`` is empty (it was the residual indicator's);
        ``a_posteriori``: the run needs the unreduced run (``pod``,
        ``source="reference"``, ``start="unreduced"``), and
        ``unreduced_charged`` says whether that run is in its cost columns (it
        is not); :data:`EVALUATION_COLUMNS`: the model's own evaluations
        (``setup.meter``) in the last timed repeat; ``wall_spread``,
        ``wall_repeats``: the range of the reduced run's times over their
        median, and how many were made; ``status`` as in :func:`sweep_point`
        (``ok``, ``unstable``, ``rank_deficient``, ``failed``: a run of a
        user's model may break down, e.g. a growing mode of the
        mass-normalised form; a twin is ``failed`` on a system outside the
        bound's assumptions), ``detail`` the reason. Rows of
        :data:`FAILED_STATUSES` have empty error, cost and time columns.
        Controlled twins also have ``target_rel``, ``target`` (the requested
        err_max), ``err_bound`` (the largest energy bound over the run times
        the largest output factor over the grid: a bound of the quantity's
        error at every sample) and ``bound_flops`` (the part of
        ``solve_flops`` the bound costs); a twin is also ``failed`` when the
        unreduced quantity is zero throughout (no relative target). ``row``: its place among all rows.

    Raises
    ------
    ValueError
        For a ``control`` with targets and a setup without ``output_rows``; for another ``rows``.
    """
    if rows not in ROW_KINDS:
        raise ValueError(f"rows must be one of {ROW_KINDS}, got {rows!r}")
    control = None if control is None else control.on_grid(grid.step)
    measured = _MeasuredRuns(setup, grid, repeats, {"min_repeats": min_repeats, "spread": spread})
    targets = () if control is None else tuple(control.targets)
    peak = float(np.max(np.abs(measured.full_quantity)))
    energy_per_output, outside_bound = _output_energy(setup, grid, peak) if targets else (None, None)

    def bound_columns(controlled) -> tuple:
        return controlled.run, {"err_bound": float(np.max(controlled.bound)) / energy_per_output,
                                "bound_flops": controlled.estimate_flops}

    def controlled_twin(spec: RunSpec, relative: float) -> dict:
        keys = {"method": spec.method + CONTROLLED_SUFFIX, "T": float(control.t_min)}
        requested = {"target_rel": float(relative), "target": relative * peak}
        if outside_bound is not None:
            return {**measured.failure(spec, keys, "failed", outside_bound), **requested}
        def run():
            return run_controlled(setup.system, grid, spec, relative * peak * energy_per_output, control.t_min,
                                  control.rule, **setup.options)

        return {**measured.attempt(spec, run, keys, bound_columns), **requested}

    refused = dict(refused or {})
    table, position = [], 0
    for spec in specs:
        if spec.method in refused:
            if rows != "controlled":
                table.append({"row": position, **measured.failure(spec, {}, "failed", refused[spec.method])})
            position += 1
            continue
        if rows != "controlled":
            table.append({"row": position, **measured.attempt(
                spec, lambda spec=spec: run_reduced(setup.system, grid, spec, measured.full, **setup.options), {})})
        position += 1
        for relative in targets if spec.method in CONTROLLED_METHODS and not needs_unreduced(spec) else ():
            if rows != "fixed":
                table.append({"row": position, **controlled_twin(spec, relative)})
            position += 1
    measured.evaluations.start(None)
    return pd.DataFrame(table, columns=SUMMARY_COLUMNS + ["row"])


def _output_energy(setup: StudySetup, grid: TimeGrid, peak: float) -> tuple[float | None, str | None]:
    """The energy-norm target per unit output target, and why the bound does not apply (None if it does).

    Raises
    ------
    ValueError
        For a setup without ``output_rows``.
    """
    if setup.output_rows is None:
        raise ValueError(f"setup.output_rows: required for controlled runs of study {setup.study!r}")
    try:
        check_bound_assumptions(setup.system)
        # K(t) at every output time (positive definite there too).
        energy_per_output = energy_target(setup.system, setup.output_rows, 1.0, times=grid.times)
    except ValueError as error:
        return None, f"no error bound for this system: {error}"
    if not peak > 0:
        return energy_per_output, "the unreduced quantity is zero throughout: no target relative to its peak"
    return energy_per_output, None


class _MeasuredRuns:
    """The unreduced run of a study, counted and timed, and the rows of runs timed against it.

    Parameters
    ----------
    setup : StudySetup
    grid : TimeGrid
    repeats : int
    timing : dict
        ``min_repeats`` and ``spread`` of :func:`~reducedbasis_studies.runs.timed`.
    """

    def __init__(self, setup: StudySetup, grid: TimeGrid, repeats: int, timing: dict) -> None:
        self.setup, self.repeats, self.timing = setup, repeats, timing
        counter = FlopCounter()
        self.evaluations = Evaluations(setup.meter)
        self.evaluations.start("full")
        unreduced_run(setup.system, grid, setup.options, counter)
        self.full_flops, self.full_eval = counter["full"], self.evaluations.flops("full")
        self.full, self.wall_full, _ = timed(lambda: unreduced_run(setup.system, grid, setup.options), repeats,
                                             **timing)
        self.full_quantity = setup.quantity(self.full.u)

    def _keys(self, spec: RunSpec, reduced, keys: dict) -> dict:
        setup = self.setup
        return error_row(setup.study, spec, reduced, self.full, self.full_flops, setup.quantity, self.full_quantity,
                         **keys)

    def row(self, spec: RunSpec, reduced, walls: list[float], keys: dict) -> dict:
        """The row of a completed run with its timed ``walls`` (s)."""
        evaluations = self.evaluations
        return {**self._keys(spec, reduced, keys),
                "wall_s": float(np.median(walls)), "wall_s_full": self.wall_full,
                "updates": len(reduced.windows) - 1, "growing_windows": reduced.growing_windows,
                "a_posteriori": needs_unreduced(spec), "unreduced_charged": False,
                "basis_eval_flops": evaluations.flops("basis"), "solve_eval_flops": evaluations.flops("solve"),
                "full_eval_flops": self.full_eval, "wall_spread": wall_spread(walls), "wall_repeats": len(walls)}

    def counted(self, run):
        """``run()``, its evaluations counted afresh (each timed repeat: the last one's are kept)."""
        self.evaluations.start("solve")
        return run()

    def failure(self, spec: RunSpec, keys: dict, status: str, detail: str) -> dict:
        """The row of a run that did not complete: the keys, ``status`` and ``detail`` only."""
        return {**self._keys(spec, None, keys), "wall_s_full": self.wall_full, "a_posteriori": needs_unreduced(spec),
                "unreduced_charged": False, "full_eval_flops": self.full_eval, "status": status, "detail": detail}

    def attempt(self, spec: RunSpec, run, keys: dict, columns=lambda result: (result, {})) -> dict:
        """The row of ``run`` timed, or of its failure; ``columns(result)``: its ReducedRun and any more columns."""
        try:
            result, _, walls = timed(lambda: self.counted(run), self.repeats, **self.timing)
        except BREAKDOWNS as error:
            return self.failure(spec, keys, breakdown_status(error), str(error))
        reduced, more = columns(result)
        return {**self.row(spec, reduced, walls, keys), **more,
                "status": bounded_status(self.setup.quantity(reduced.u), self.full_quantity), "detail": ""}


def total_flops(table: pd.DataFrame) -> pd.Series:
    """Basis plus solve operations of each row, with the model's evaluations where the table has them."""
    total = table.basis_flops + table.solve_flops
    if {"basis_eval_flops", "solve_eval_flops"} <= set(table.columns):
        total = total + table.basis_eval_flops.fillna(0.0) + table.solve_eval_flops.fillna(0.0)
    return total


def completed(summary: pd.DataFrame) -> pd.DataFrame:
    """The rows of runs that reached the end of the grid (``status`` not in :data:`FAILED_STATUSES`).

    A table without the column (written before it existed) holds completed runs only.
    """
    if "status" not in summary:
        return summary
    return summary[~summary.status.isin(FAILED_STATUSES)]


def bounded(summary: pd.DataFrame) -> pd.DataFrame:
    """The rows of runs that completed and stayed bounded (``status`` ``ok``; all rows of a table without it)."""
    if "status" not in summary:
        return summary
    return summary[summary.status == "ok"]


def carried(summary: pd.DataFrame) -> pd.DataFrame:
    """The completed rows whose windows start from the carried reduced state, bases built from it.

    ``start == "reduced"`` and ``source == "restart"``: the reading a user can
    run. Rows with ``start = unreduced`` measure each window's own error, rows
    with ``source = reference`` build each basis from the unreduced solution,
    and runs that failed (:func:`completed`) are not compared with them. A table
    without the columns (written before they existed) holds carried runs only.
    """
    summary = completed(summary)
    if "start" in summary:
        summary = summary[summary.start == "reduced"]
    if "source" in summary:
        summary = summary[summary.source == "restart"]
    return summary


def best_methods(summary: pd.DataFrame, within: float = 0.10) -> pd.DataFrame:
    """Per study and ``m``: the most accurate run, and the cheapest nearly as accurate.

    The *best* run has the smallest ``err_max``; the *cheapest* is the run of
    least total flops (basis + solve) whose ``err_max`` is at most
    ``(1 + within)`` times the best. Only rows that start each window from the
    carried state (:func:`carried`) compete.

    Returns
    -------
    pandas.DataFrame
        Columns ``study, m, best_method, best_form, best_err_max,
        cheapest_method, cheapest_form, cheapest_err_max, cheapest_flops``.
    """
    rows = []
    summary = carried(summary)
    table = summary.assign(total_flops=total_flops(summary))
    for (study, m), group in table.groupby(["study", "m"], sort=False):
        best = group.loc[group.err_max.idxmin()]
        near = group[group.err_max <= (1.0 + within) * best.err_max]
        cheapest = near.loc[near.total_flops.idxmin()]
        rows.append({
            "study": study, "m": int(m),
            "best_method": best.method, "best_form": best.form, "best_err_max": best.err_max,
            "cheapest_method": cheapest.method, "cheapest_form": cheapest.form,
            "cheapest_err_max": cheapest.err_max, "cheapest_flops": cheapest.total_flops,
        })
    return pd.DataFrame(rows)


LEGEND = """\
# Error versus cost of every reduced basis

One row per reduced run of the pipeline. Keys: `study`, `method` (basis),
`form` (`standard` Galerkin form, Eq. 5, or `mass_normalized`, Eq. 24), `m`
(basis size), `T` (update interval, s), `dt` (snapshot spacing, s; used by
`snapshots` only), `b` (backtrack, s), `source` (the state each basis is built
from: `restart`, the carried reduced state; `reference`, the unreduced
solution), `start` (the state each window starts from: `reduced`, carried over,
the only choice in real use; `unreduced`, the unreduced solution, which
measures each window's own error: the reading the paper's figures use,
docs/methods.md "Readings"). `err_max`, `err_rms`:
maximum and RMS over the output grid of the error of the plotted quantity
(`||u||` for the spring-mass chain, tip displacement in m for the crane)
against the unreduced run; `traj_err_rel`: largest error of the whole
deflection vector relative to its largest norm. Operation counts by the
project's flop model (`reducedbasis.flops`): `basis_flops` builds the bases
(snapshot segments included), `solve_flops` projects and integrates the
reduced system, `full_flops` is the unreduced run; `*_eval_flops` are the
model's own evaluations of K(t), p(t) and their derivatives in each (the
crane's, counted as in `crane_cost.csv`; 0 for the chain, whose K and p are
constant). Totals ("flops" below) are basis + solve + both evaluations. `wall_s`, `wall_s_full`:
median wall times over `summary.min_repeats` to `summary.repeats` repeats (3 to 5:
the fewest whose range is within `summary.spread`, 10 %, of the median;
`wall_spread`, `wall_repeats`), measured alone on the build machine; those of the
`_controlled` rows on one core beside other jobs (rule `summary_twins`, single runs).
`updates`: basis updates after the first; `growing_windows`: windows whose
projected system had a growing mode (mass-normalised form). `status`: `ok`,
`unstable` (the plotted quantity exceeds 10 times the unreduced peak),
`rank_deficient` or `failed` (the run broke down: no errors, costs or times;
`detail` says why). Methods suffixed `_controlled` rebuild the basis when
the a-posteriori error bound would exceed the requested `target`
(`target_rel` times the unreduced peak), by the rule `error_control.rule`
(extrapolate: the bound extrapolated to the end of the run), at least `T` =
`error_control.t_min` apart, instead of every `T`; the size stays m.
`err_bound` bounds the quantity's error at every sample (the largest energy
bound times the largest output factor) and `bound_flops` is the part of
`solve_flops` the bound costs.
`tolerance` is empty (it was the residual indicator's, whose rows these replace).
`a_posteriori`: the run needs the unreduced run (`pod`, built from it; rows
with `source = reference` or `start = unreduced`): a measurement device, not a
method one could run ahead of time; `unreduced_charged`: whether that run is in
the row's cost columns (it is not, anywhere). Only rows with `start = reduced`
compete for "best" and "cheapest" below.
"""


def summary_markdown(summary: pd.DataFrame) -> str:
    """The summary as Markdown: legend, the best methods per study and ``m``, the table."""
    lines = [LEGEND]
    for study, best in best_methods(summary).groupby("study", sort=False):
        lines.append(f"## {study}\n")
        lines.append("Best run by err_max at each m, and the cheapest run (total flops) "
                     "whose err_max is within 10 % of the best:\n")
        for row in best.itertuples(index=False):
            lines.append(
                f"- m = {row.m}: best **{row.best_method}** ({row.best_form}), err_max "
                f"{row.best_err_max:.4g}; cheapest within 10 %: **{row.cheapest_method}** "
                f"({row.cheapest_form}), err_max {row.cheapest_err_max:.4g}, "
                f"{row.cheapest_flops:.4g} flops"
            )
        lines.append("")
    lines.append("## All runs\n")
    lines.append(markdown_table(summary))
    return "\n".join(lines) + "\n"


def sweep_point(setup: StudySetup, grid: TimeGrid, method: str, m: int, T: float,
                dt: float) -> pd.DataFrame:
    """One point of the (T, dt) sweep: error and total flops, or why it failed.

    Total flops are those of :func:`total_flops`: the model's evaluations included.

    ``status`` is ``"ok"``, ``"unstable"`` (the plotted quantity exceeds
    ``BLOW_UP_FACTOR`` times the unreduced peak: err_max is still given),
    ``"rank_deficient"`` (a window found fewer than ``m`` independent
    candidates) or ``"failed"`` (the integration broke down); failed points
    have empty err_max and total_flops and the reason in ``detail``.
    """
    full = unreduced_run(setup.system, grid, setup.options)
    full_quantity = setup.quantity(full.u)
    row = {"study": setup.study, "method": method, "m": int(m), "T": float(T), "dt": float(dt),
           "status": "ok", "err_max": np.nan, "total_flops": np.nan, "detail": ""}
    evaluations = Evaluations(setup.meter)
    evaluations.start("solve")
    try:
        run = run_reduced(setup.system, grid, RunSpec(method, int(m), T=T, dt=dt), full, **setup.options)
    except BREAKDOWNS as error:
        row.update(status=breakdown_status(error), detail=str(error))
    else:
        reduced_quantity = setup.quantity(run.u)
        row.update(err_max=err_max(reduced_quantity, full_quantity),
                   total_flops=run.total_flops + evaluations.run_flops(),
                   status=bounded_status(reduced_quantity, full_quantity))
    return pd.DataFrame([row], columns=SWEEP_COLUMNS)


def bounded_status(reduced_quantity: np.ndarray, full_quantity: np.ndarray) -> str:
    """``"unstable"`` if the plotted quantity exceeds :data:`BLOW_UP_FACTOR` times the unreduced peak, else ``"ok"``."""
    return "unstable" if np.max(np.abs(reduced_quantity)) > BLOW_UP_FACTOR * np.max(np.abs(full_quantity)) else "ok"
