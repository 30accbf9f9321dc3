"""Studies: one unreduced run and a set of reduced runs on the same grid.

The run machinery every study shares: :class:`RunSpec` (the key columns of
one reduced run), :func:`run_reduced` (a specification becomes a run),
:func:`error_row` (a run becomes an error-and-cost row), :func:`timed`
(median wall times); :func:`run_study` makes the unreduced run and a set of
reduced runs on one grid, :func:`tidy_frame` turns them into the long data
tables (``method, m, start, source, t, <quantities>``) and :func:`error_summary` into one
row per run.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from reducedbasis.controlled import ControlledRun, simulate_controlled
from reducedbasis.flops import FlopCounter
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import Trajectory
from reducedbasis.metrics import err_max, err_rms, traj_err_rel
from reducedbasis.run_options import RunOptions
from reducedbasis.selector import BasisRankError
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import ReducedRun, simulate_full, simulate_reduced

from .settings import READINGS

__all__ = [
    "RunSpec",
    "unreduced_run",
    "StudyResult",
    "run_reduced",
    "run_controlled",
    "needs_unreduced",
    "run_study",
    "error_row",
    "timed",
    "wall_spread",
    "tidy_frame",
    "error_summary",
    "METHOD_ORDER",
    "TIME_DECIMALS",
    "NO_READING",
    "OUTPUT_COLUMN",
    "BREAKDOWNS",
    "breakdown_status",
    "update_times",
]

#: Order of method groups in the data files (``docs/outputs.md``), others after.
METHOD_ORDER = ("full", "path_derivatives", "snapshots", "ritz", "modal", "guyan", "pod")
#: Times are written rounded to this many decimals.
TIME_DECIMALS = 10
#: ``start`` and ``source`` of the unreduced run in the data files.
NO_READING = "none"
#: The data-file column of a model from files: its measured output (``models.<name>.output``).
OUTPUT_COLUMN = "output"
#: What a reduced run raises when it breaks down: a rank-deficient basis, a blow-up, a failed integration.
BREAKDOWNS = (BasisRankError, FloatingPointError, RuntimeError)

Quantity = Callable[[np.ndarray], np.ndarray]  # (n, n_t) deflections -> (n_t,) values


@dataclass(frozen=True)
class RunSpec:
    """Settings of one reduced run (the key columns of the summary table).

    Attributes
    ----------
    method : str
        Basis method name.
    m : int
        Basis size.
    T : float
        Update interval (s).
    dt : float or None
        Snapshot spacing (s); used by ``snapshots`` only, recorded for all
        (the study's setting).
    form : str
        ``"standard"`` or ``"mass_normalized"``.
    backtrack : float
        Backtrack time ``b`` (s).
    source : str
        The state each basis is built from: ``"restart"`` (the carried reduced
        state) or ``"reference"`` (the unreduced solution).
    start : str
        The state each window starts from: ``"reduced"`` or ``"unreduced"``
        (``docs/methods.md``, "Readings").
    """

    method: str
    m: int
    T: float
    dt: float | None = None
    form: str = "standard"
    backtrack: float = 0.0
    source: str = "restart"
    start: str = "reduced"


@dataclass(frozen=True)
class StudyResult:
    """The runs of a study.

    Attributes
    ----------
    study : str
        Study name (``"spring_mass"``, ``"crane"``).
    system : SecondOrderSystem
        The unreduced system.
    grid : TimeGrid
    full : Trajectory
        The unreduced ("actual") run.
    full_flops : float
        Its operation count.
    runs : tuple of (RunSpec, ReducedRun)
        In the order they were requested.
    """

    study: str
    system: SecondOrderSystem
    grid: TimeGrid
    full: Trajectory
    full_flops: float
    runs: tuple[tuple[RunSpec, ReducedRun], ...] = field(default_factory=tuple)

    def run(self, method: str, m: int, **settings) -> ReducedRun:
        """The run of ``method`` and ``m`` (and any other given settings)."""
        for spec, result in self.runs:
            if spec.method == method and spec.m == m and all(
                getattr(spec, key) == value for key, value in settings.items()
            ):
                return result
        raise KeyError(f"no run with method={method!r}, m={m}, {settings}")


def update_times(result: StudyResult) -> list[float]:
    """The basis update times of the study's runs (s): every window start but the first.

    All runs of the study share ``T``, so the first run's windows are taken.
    """
    return [float(window.t0) for window in result.runs[0][1].windows[1:]] if result.runs else []


def unreduced_run(system: SecondOrderSystem, grid: TimeGrid, options: Mapping,
                  counter: FlopCounter | None = None) -> Trajectory:
    """:func:`~reducedbasis.windows.simulate_full` integrated as the reduced runs' ``options`` say.

    ``options["integration"]`` (:class:`~reducedbasis.run_options.RunOptions`'
    default where absent): the unreduced run of a study is integrated as its
    windows and segments are.
    """
    integration = options.get("integration", RunOptions.integration)
    return simulate_full(system, grid, counter=counter, integration=integration)


def run_reduced(system: SecondOrderSystem, grid: TimeGrid, spec: RunSpec, full: Trajectory,
                **options) -> ReducedRun:
    """The reduced run of ``spec``: the one place a run specification becomes a run.

    ``full`` (the unreduced run on ``grid``) is the snapshot matrix of
    ``pod`` (an a-posteriori basis) and the reference of
    ``source="reference"`` runs. ``options`` go to
    :func:`~reducedbasis.windows.simulate_reduced` (tolerances, integrators).
    """
    return simulate_reduced(
        system, spec.method, spec.m, grid, T=spec.T, dt=spec.dt, form=spec.form,
        backtrack=spec.backtrack, **_unreduced_inputs(spec, full), **options,
    )


def run_controlled(system: SecondOrderSystem, grid: TimeGrid, spec: RunSpec, target: float, t_min: float,
                   rule: str, **options) -> ControlledRun:
    """The error-controlled twin of :func:`run_reduced` (``spec.T`` unused).

    ``target`` is the requested bound of the energy norm of the error
    (:func:`~reducedbasis.controlled.energy_target`), ``t_min`` (s) and
    ``rule`` are the controller's (:func:`~reducedbasis.controlled.simulate_controlled`);
    the basis keeps ``spec.m`` vectors. ``options``: tolerances, as for :func:`run_reduced`.
    """
    if needs_unreduced(spec):
        raise ValueError(f"spec: a controlled run starts and builds from the carried state, got {spec!r}")
    if spec.backtrack:
        raise ValueError(f"spec.backtrack = {spec.backtrack!r}: the error bound is for runs without backtracking")
    return simulate_controlled(system, spec.method, spec.m, grid, target=target, t_min=t_min, rule=rule,
                               dt=spec.dt, form=spec.form, **options)


def needs_unreduced(spec: RunSpec) -> bool:
    """Whether a run needs the unreduced run: an a-posteriori case, not a method a user can run ahead."""
    return spec.method == "pod" or spec.source == "reference" or spec.start == "unreduced"


def _unreduced_inputs(spec: RunSpec, full: Trajectory) -> dict:
    """What a run takes from the unreduced run: ``pod``'s snapshots, the reference of a reading."""
    needs_reference = spec.source == "reference" or spec.start == "unreduced"
    return {"source": spec.source, "start": spec.start, "reference": full if needs_reference else None,
            "basis_options": {"snapshot_matrix": full.u} if spec.method == "pod" else None}


def run_study(study: str, system: SecondOrderSystem, grid: TimeGrid,
              specs: Sequence[RunSpec], failures: list | None = None, **options) -> StudyResult:
    """Run the unreduced system and every reduced run of ``specs`` (:func:`run_reduced`).

    ``options`` go to :func:`~reducedbasis.windows.simulate_reduced`. A run
    that breaks down (:data:`BREAKDOWNS`) raises, unless a list ``failures``
    is given: then ``(spec, reason)`` is appended to it and the run left out.
    """
    counter = FlopCounter()
    full = unreduced_run(system, grid, options, counter)
    runs = []
    for spec in specs:
        try:
            runs.append((spec, run_reduced(system, grid, spec, full, **options)))
        except BREAKDOWNS as error:
            if failures is None:
                raise
            failures.append((spec, str(error)))
    return StudyResult(study, system, grid, full, counter["full"], tuple(runs))


def breakdown_status(error: Exception) -> str:
    """The ``status`` of a run that raised ``error`` (one of :data:`BREAKDOWNS`): rank_deficient or failed."""
    return "rank_deficient" if isinstance(error, BasisRankError) else "failed"


def error_row(study: str, spec: RunSpec, run: ReducedRun | None, full: Trajectory, full_flops: float,
              quantity: Quantity, full_quantity: np.ndarray | None = None, *,
              method: str | None = None, T: float | None = None) -> dict:
    """The key, error and cost columns of one reduced run (the summary table's).

    Parameters
    ----------
    study : str
    spec : RunSpec
        The run's settings (the key columns).
    run : ReducedRun or None
        ``None`` for a run that broke down: its error and cost columns are empty (NaN).
    full : Trajectory
        The unreduced run on the same grid, and ``full_flops`` its cost.
    quantity : callable
        ``(n, n_t)`` deflections -> ``(n_t,)`` plotted quantity;
        ``full_quantity`` its values for ``full`` when already computed.
    method, T : optional
        Key values that differ from ``spec``'s (error-controlled schedules).

    Returns
    -------
    dict
        ``study, method, form, m, T, dt, b, source, start, err_max, err_rms,
        traj_err_rel, basis_flops, solve_flops, full_flops``.
    """
    keys = {
        "study": study,
        "method": spec.method if method is None else method,
        "form": spec.form,
        "m": spec.m,
        "T": spec.T if T is None else T,
        "dt": spec.dt if spec.dt is not None else np.nan,
        "b": spec.backtrack,
        "source": spec.source,
        "start": spec.start,
    }
    if run is None:  # a run that broke down: its keys, no errors or costs
        return {**keys, "err_max": np.nan, "err_rms": np.nan, "traj_err_rel": np.nan, "basis_flops": np.nan,
                "solve_flops": np.nan, "full_flops": full_flops}
    if full_quantity is None:
        full_quantity = quantity(full.u)
    reduced_quantity = quantity(run.u)
    return {
        **keys,
        "err_max": err_max(reduced_quantity, full_quantity),
        "err_rms": err_rms(reduced_quantity, full_quantity),
        "traj_err_rel": traj_err_rel(run.u, full.u),
        "basis_flops": run.basis_flops,
        "solve_flops": run.solve_flops,
        "full_flops": full_flops,
    }


def timed(call: Callable[[], object], repeats: int, *, min_repeats: int | None = None,
          spread: float | None = None) -> tuple[object, float, list[float]]:
    """Call ``call`` up to ``repeats`` times: the last result, the median wall time (s), all times.

    The one timing helper of the studies (medians, as noisy machines need).
    With ``min_repeats`` and ``spread`` it stops after ``min_repeats`` calls
    as soon as :func:`wall_spread` of the times so far is at most ``spread``
    (the fewest repeats that pin the median down); otherwise it makes all
    ``repeats``.

    Raises
    ------
    ValueError
        For a ``repeats`` or ``min_repeats`` that is not a positive integer, a
        ``min_repeats`` above ``repeats`` or a ``spread`` that is not positive.
    """
    if isinstance(repeats, bool) or int(repeats) != repeats or repeats < 1:
        raise ValueError(f"repeats must be a positive integer, got {repeats}")
    least = int(repeats) if min_repeats is None else min_repeats
    if isinstance(least, bool) or int(least) != least or not 1 <= least <= repeats:
        raise ValueError(f"min_repeats must be an integer in [1, repeats = {repeats}], got {min_repeats}")
    if spread is not None and not (np.isfinite(spread) and spread > 0):
        raise ValueError(f"spread must be a positive number, got {spread}")
    walls, result = [], None
    for _ in range(int(repeats)):
        start = time.perf_counter()
        result = call()
        walls.append(time.perf_counter() - start)
        if len(walls) >= least and spread is not None and wall_spread(walls) <= spread:
            break
    return result, float(np.median(walls)), walls


def wall_spread(walls: Sequence[float]) -> float:
    """``(max - min) / median`` of wall times: the range the median lies in, relative (0 for one time).

    Examples
    --------
    >>> round(wall_spread([1.0, 1.1, 0.9]), 12)
    0.2
    """
    walls = np.asarray(walls, dtype=float)
    median = float(np.median(walls))
    return float((walls.max() - walls.min()) / median) if median > 0 else 0.0


def _method_rank(method: str) -> int:
    return METHOD_ORDER.index(method) if method in METHOD_ORDER else len(METHOD_ORDER)


def _reading_rank(spec: RunSpec) -> int:
    reading = (spec.start, spec.source)
    return READINGS.index(reading) if reading in READINGS else len(READINGS)


def tidy_frame(result: StudyResult, quantities: Mapping[str, Quantity]) -> pd.DataFrame:
    """Long table ``method, m, start, source, t, <quantities>`` of the full and every reduced run of ``result``.

    Rows are grouped by run: ``full`` first (``m = n``, ``start`` and
    ``source`` ``"none"``), then the methods in :data:`METHOD_ORDER` order,
    ``m`` ascending, the readings in :data:`~reducedbasis_studies.settings.READINGS`
    order, ``t`` ascending. The caller chooses the runs (the data files hold one
    form and one backtrack time); each (method, m, start, source) at most once.

    Raises
    ------
    ValueError
        If two runs share method, m, start and source.
    """
    times = np.round(result.grid.times, TIME_DECIMALS)
    blocks = [("full", result.system.n, NO_READING, NO_READING, result.full.u)]
    seen = set()
    order = sorted(result.runs, key=lambda item: (_method_rank(item[0].method), item[0].m, _reading_rank(item[0])))
    for spec, run in order:
        key = (spec.method, spec.m, spec.start, spec.source)
        if key in seen:
            raise ValueError(f"runs hold method {spec.method!r}, m = {spec.m}, start {spec.start!r}, "
                             f"source {spec.source!r} twice")
        seen.add(key)
        blocks.append((*key, run.u))
    frames = []
    for method, m, start, source, u in blocks:
        columns = {"method": method, "m": np.full(times.size, m, dtype=np.int64), "start": start,
                   "source": source, "t": times}
        for name, quantity in quantities.items():
            columns[name] = np.asarray(quantity(u), dtype=float)
        frames.append(pd.DataFrame(columns))
    return pd.concat(frames, ignore_index=True)


def error_summary(result: StudyResult, quantity: Quantity) -> pd.DataFrame:
    """One row per reduced run: key settings, errors against ``full``, operation counts.

    Columns: ``study, method, form, m, T, dt, b, source, start, err_max, err_rms,
    traj_err_rel, basis_flops, solve_flops, full_flops`` (``docs/outputs.md``), then
    ``growing_windows`` (windows whose projected system had a growing mode).
    """
    full_quantity = quantity(result.full.u)
    return pd.DataFrame([{**error_row(result.study, spec, run, result.full, result.full_flops, quantity,
                                      full_quantity), "growing_windows": run.growing_windows}
                         for spec, run in result.runs])
