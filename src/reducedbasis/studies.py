"""Studies: one unreduced run and a set of reduced runs on the same grid.

A study is what a notebook of the pipeline calls: :func:`run_study` makes the
runs, :func:`tidy_frame` turns them into the long tables of ``outputs.md``
(``method, m, t, <quantities>``), :func:`error_summary` into one row of
errors and costs per run. :func:`spring_mass_study` is the paper's Study 1.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .flops import FlopCounter
from .integrators import Trajectory
from .metrics import err_max, err_rms, norm_over_time, traj_err_rel
from .models.spring_mass import spring_mass_system
from .systems import SecondOrderSystem
from .windows import ReducedRun, TimeGrid, simulate_full, simulate_reduced

__all__ = [
    "RunSpec",
    "StudyResult",
    "run_study",
    "tidy_frame",
    "error_summary",
    "spring_mass_study",
    "METHOD_ORDER",
    "TIME_DECIMALS",
]

#: Order of method groups in the data files (``outputs.md``), others after.
METHOD_ORDER = ("full", "path_derivatives", "snapshots", "ritz", "modal", "guyan", "pod")
#: Times are written rounded to this many decimals.
TIME_DECIMALS = 10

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
        ``"restart"`` or ``"reference"``.
    """

    method: str
    m: int
    T: float
    dt: float | None = None
    form: str = "standard"
    backtrack: float = 0.0
    source: str = "restart"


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


def run_study(study: str, system: SecondOrderSystem, grid: TimeGrid,
              specs: Sequence[RunSpec], **options) -> StudyResult:
    """Run the unreduced system and every reduced run of ``specs``.

    The unreduced run is the reference for ``source="reference"`` snapshots
    and the snapshot matrix of ``pod`` (an a-posteriori basis).
    ``options`` go to :func:`~reducedbasis.windows.simulate_reduced`.
    """
    counter = FlopCounter()
    full = simulate_full(system, grid, counter=counter)
    runs = []
    for spec in specs:
        basis_options = {"snapshot_matrix": full.u} if spec.method == "pod" else None
        run = simulate_reduced(
            system, spec.method, spec.m, grid, T=spec.T, dt=spec.dt, form=spec.form,
            backtrack=spec.backtrack, source=spec.source,
            reference=full if spec.source == "reference" else None,
            basis_options=basis_options, **options,
        )
        runs.append((spec, run))
    return StudyResult(study, system, grid, full, counter["full"], tuple(runs))


def _method_rank(method: str) -> int:
    return METHOD_ORDER.index(method) if method in METHOD_ORDER else len(METHOD_ORDER)


def tidy_frame(result: StudyResult, quantities: Mapping[str, Quantity]) -> pd.DataFrame:
    """Long table ``method, m, t, <quantities>`` of the full and reduced runs.

    Rows are grouped by (method, m): ``full`` first (with ``m = n``), then
    the methods in :data:`METHOD_ORDER` order, ``m`` ascending, ``t``
    ascending. Only standard-form, restart, ``b = 0`` runs are listed (the
    runs the data files hold); each (method, m) at most once.
    """
    times = np.round(result.grid.times, TIME_DECIMALS)
    blocks = [("full", result.system.n, result.full.u)]
    seen = set()
    plotted = [(spec, run) for spec, run in result.runs
               if spec.form == "standard" and spec.source == "restart" and spec.backtrack == 0]
    for spec, run in sorted(plotted, key=lambda item: (_method_rank(item[0].method), item[0].m)):
        if (spec.method, spec.m) in seen:
            raise ValueError(f"runs hold method {spec.method!r}, m = {spec.m} twice")
        seen.add((spec.method, spec.m))
        blocks.append((spec.method, spec.m, run.u))
    frames = []
    for method, m, u in blocks:
        columns = {"method": method, "m": np.full(times.size, m, dtype=np.int64), "t": times}
        for name, quantity in quantities.items():
            columns[name] = np.asarray(quantity(u), dtype=float)
        frames.append(pd.DataFrame(columns))
    return pd.concat(frames, ignore_index=True)


def error_summary(result: StudyResult, quantity: Quantity) -> pd.DataFrame:
    """One row per reduced run: key settings, errors against ``full``, operation counts.

    Columns: ``study, method, form, m, T, dt, b, source, err_max, err_rms,
    traj_err_rel, basis_flops, solve_flops, full_flops`` (``outputs.md``).
    """
    full_quantity = quantity(result.full.u)
    rows = []
    for spec, run in result.runs:
        reduced_quantity = quantity(run.u)
        rows.append({
            "study": result.study,
            "method": spec.method,
            "form": spec.form,
            "m": spec.m,
            "T": spec.T,
            "dt": spec.dt if spec.dt is not None else np.nan,
            "b": spec.backtrack,
            "source": spec.source,
            "err_max": err_max(reduced_quantity, full_quantity),
            "err_rms": err_rms(reduced_quantity, full_quantity),
            "traj_err_rel": traj_err_rel(run.u, result.full.u),
            "basis_flops": run.basis_flops,
            "solve_flops": run.solve_flops,
            "full_flops": result.full_flops,
        })
    return pd.DataFrame(rows)


def spring_mass_study(
    methods: Sequence[str] = ("path_derivatives", "snapshots"),
    sizes: Sequence[int] = (2, 3, 4, 5, 6),
    T: float = 0.4,
    dt: float = 0.005,
    form: str = "standard",
    backtrack: float = 0.0,
    n: int = 7,
    mass: float = 1.0,
    spring: float = 50.0,
    grid: TimeGrid = TimeGrid(0.005, 400),
    sources: Sequence[str] = ("restart",),
) -> StudyResult:
    """The paper's Study 1 (Figs. 4-8): the chain in free vibration from ``e1, e3``.

    Parameters
    ----------
    methods : sequence of str
        Basis methods, each run for every ``m`` of ``sizes``.
    sizes : sequence of int
        Basis sizes ``m``.
    T, dt, form, backtrack :
        Update interval (s), snapshot spacing (s), Galerkin form, backtrack (s).
    n, mass, spring :
        Chain size, masses (kg), spring stiffness (N/m).
    grid : TimeGrid
        Output grid (the paper's: 0.005 s, 0 to 2 s).
    sources : sequence of str
        Snapshot sources to run (``"restart"``, ``"reference"``); other
        methods always run with ``"restart"``.

    Examples
    --------
    >>> result = spring_mass_study(methods=["snapshots"], sizes=[3])
    >>> frame = tidy_frame(result, {"norm_u": norm_over_time})
    >>> list(frame.columns), len(frame)
    (['method', 'm', 't', 'norm_u'], 802)
    """
    system = spring_mass_system(n, mass, spring)
    specs = [RunSpec(method, int(m), T=T, dt=dt, form=form, backtrack=backtrack, source=source)
             for method in methods
             for source in (sources if method == "snapshots" else ("restart",))
             for m in sizes]
    return run_study("spring_mass", system, grid, specs)
