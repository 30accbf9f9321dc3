"""Study 2: the planar adaptive crane (paper Figs. 9-14), unreduced and reduced.

What the crane notebook calls. :func:`crane_study` makes every run of the
study on one time grid -- the unreduced ("actual") run, the runs of the data
file (``results/data/crane.csv``: path derivatives and snapshots for
m = 4..7 under the four window-start readings, T = 0.4 s, dt = 0.01 s,
standard form), both Galerkin forms for the cost comparison, and the
restart/reference snapshot runs with and without backtracking for the jumps
at basis updates -- and
returns a :class:`CraneStudy` whose methods turn them into the tables of the
pipeline:

- :meth:`CraneStudy.frame` -- ``method, m, start, source, t, tip, tau_1, ..., tau_N``
  (``docs/outputs.md``);
- :meth:`CraneStudy.errors` -- one row per run: errors against the
  unreduced run, operation counts of the package's flop model, operation
  counts of the crane's own evaluations (below), wall time;
- :meth:`CraneStudy.jumps` -- one row per basis update of every run;
- :meth:`CraneStudy.forms` and :meth:`CraneStudy.costs` -- the comparison
  of the forms, and of path derivatives against snapshots.

:func:`snapshot_tolerance_table` measures how the tip moves when only the
snapshot segments' absolute tolerance changes, :func:`integration_check` how
much of the result is the reduced integrator's, and :func:`exact_vs_linear`
what the linearisation of the crane costs (geometrically exact model).

The crane's own evaluation costs are counted by :mod:`reducedbasis_studies.crane_cost`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from reducedbasis import tolerances
from reducedbasis.flops import FlopCounter
from reducedbasis.integrators import Trajectory
from reducedbasis.metrics import err_max
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.projection import project
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import ReducedRun, TimeGrid, simulate_full

from .crane_cost import EvaluationMeter, MeteredSystem, ModelEvaluations
from .runs import RunSpec, StudyResult, error_summary, run_reduced, tidy_frame, timed
from .settings import CraneSettings, method_readings

__all__ = [
    "PAPER_GRID",
    "CRANE_RTOL",
    "CRANE_ATOL_RELATIVE",
    "crane_parameters",
    "crane_run_options",
    "crane_quantities",
    "ModelEvaluations",
    "EvaluationMeter",
    "CraneRun",
    "CraneStudy",
    "crane_study",
]

#: The paper's output grid: 0.005 s, 0 to 2 s.
PAPER_GRID = TimeGrid(0.005, 400)
#: Error control of the reduced integration (DOP853). Measured on the paper
#: case against rtol 3e-14: the tip moves by at most 5e-8 m at rtol 1e-12
#: (snapshots, m = 6, whose last basis directions amplify any change of the
#: state) and by 3e-7 m at rtol 1e-11, so 1e-12 is the loosest decade that
#: keeps the integrator's share of the tip error below 1e-7 m.
CRANE_RTOL = 1e-12
#: Absolute tolerance of the reduced integration, relative to the response (the
#: library's ``REDUCED_ATOL_RELATIVE`` is 1e-10, for its ``REDUCED_RTOL`` 1e-11).
CRANE_ATOL_RELATIVE = 1e-11


def crane_parameters(n_sections: int = 2) -> CraneParameters:
    """The crane of ``docs/models.md`` with ``n_sections`` sections.

    ``n_sections = 2`` is the paper's crane; larger ``N`` the "large crane"
    family of :meth:`~reducedbasis.models.crane.CraneParameters.scaled`
    (which is the paper case for ``N = 2``).
    """
    if isinstance(n_sections, bool) or int(n_sections) != n_sections or n_sections < 2:
        raise ValueError(f"n_sections must be an integer >= 2, got {n_sections!r}")
    return CraneParameters.scaled(int(n_sections))


def crane_run_options(rtol: float = CRANE_RTOL, integration: str = "gauss") -> dict[str, float | str]:
    """Integration options of :func:`~reducedbasis.windows.simulate_reduced` for crane runs.

    ``integration`` (``RunOptions.integration``): collocation (``"gauss"``,
    the study's default: the crane's K(q(t)) and p(t) are known in advance,
    and a DOP853 run costs its Python calls, not its arithmetic) or DOP853.

    The reduced integration at ``rtol`` (absolute tolerance relative to the
    response, in the ratio of :data:`CRANE_ATOL_RELATIVE` to
    :data:`CRANE_RTOL`) and the snapshot segments at the library's
    ``SNAPSHOT_RTOL``, ``SNAPSHOT_ATOL_RELATIVE`` (:mod:`reducedbasis.tolerances`
    says why the absolute one is 1e-14; the first specification's 1e-8 moves
    the m = 6 tip by 1.6e-3 m): every crane run
    of the pipeline (data file, summary, sweeps) uses these, so that their
    numbers agree.
    """
    if not (np.isfinite(rtol) and rtol > 0):
        raise ValueError(f"rtol must be a positive number, got {rtol!r}")
    return {"rtol": float(rtol), "atol_relative": float(rtol) * CRANE_ATOL_RELATIVE / CRANE_RTOL,
            "snapshot_rtol": tolerances.SNAPSHOT_RTOL, "snapshot_atol_relative": tolerances.SNAPSHOT_ATOL_RELATIVE,
            "integration": integration}


def crane_quantities(crane: Crane, times) -> dict[str, Callable[[np.ndarray], np.ndarray]]:
    """The plotted quantities of the crane data file, for deflections on ``times``.

    Returns ``{"tip": ..., "tau_1": ..., ..., "tau_N": ...}``: functions of a
    deflection history ``u`` (n x n_t, on ``times``) giving the tip
    displacement ``||u_{T_N}||`` (m) and the constitutive LAB forces
    ``tau_k = k_b g_{LAB k}^T u`` (N, tension positive) of the same
    (unreduced or reconstructed) deflection.
    """
    times = np.asarray(times, dtype=float)
    quantities: dict[str, Callable[[np.ndarray], np.ndarray]] = {"tip": crane.tip_displacement}
    for k in range(crane.n_sections):
        quantities[f"tau_{k + 1}"] = lambda u, k=k: crane.lab_forces(times, u)[k]
    return quantities


# --------------------------------------------------------------------- study
@dataclass(frozen=True)
class CraneRun:
    """One reduced run of the crane study and what it cost.

    Attributes
    ----------
    spec : RunSpec
    run : ReducedRun
    wall_s : float
        Wall time of the run (s), bases included (one measurement).
    evaluations : dict
        ``{"basis": ModelEvaluations, "solve": ModelEvaluations}``.
    """

    spec: RunSpec
    run: ReducedRun
    wall_s: float
    evaluations: dict[str, ModelEvaluations]


@dataclass(frozen=True)
class CraneStudy:
    """The runs of the crane study.

    Attributes
    ----------
    crane : Crane
    system : MeteredSystem
        The unreduced system (metered).
    grid : TimeGrid
    full : Trajectory
        The unreduced ("actual") run.
    full_flops : float
        Its operation count (linear algebra, package flop model).
    full_wall_s : float
    full_evaluations : ModelEvaluations
    runs : tuple of CraneRun
        In the order they were made.
    T, dt : float
        Update interval and snapshot spacing of the runs (s).
    data_methods : tuple of str
        Methods of the data file (besides ``full``).
    compared : tuple of str
        Methods of the cost and form comparison.
    options : dict
        Tolerances passed to :func:`~reducedbasis.windows.simulate_reduced`.
    """

    crane: Crane
    system: MeteredSystem
    grid: TimeGrid
    full: Trajectory
    full_flops: float
    full_wall_s: float
    full_evaluations: ModelEvaluations
    runs: tuple[CraneRun, ...]
    T: float
    dt: float
    data_methods: tuple[str, ...]
    compared: tuple[str, ...]
    options: dict

    @property
    def result(self) -> StudyResult:
        """The runs as a :class:`~reducedbasis.studies.StudyResult`."""
        return StudyResult("crane", self.system, self.grid, self.full, self.full_flops,
                           tuple((r.spec, r.run) for r in self.runs))

    @property
    def sizes(self) -> tuple[int, ...]:
        """Basis sizes of the study, ascending."""
        return tuple(sorted({r.spec.m for r in self.runs}))

    def quantities(self) -> dict[str, Callable[[np.ndarray], np.ndarray]]:
        """:func:`crane_quantities` on the study's grid."""
        return crane_quantities(self.crane, self.grid.times)

    def run(self, method: str, m: int, **settings) -> ReducedRun:
        """The run of ``method`` and ``m`` (standard form, reduced start, restart, b = 0 unless given)."""
        settings = {"form": "standard", "start": "reduced", "source": "restart", "backtrack": 0.0, **settings}
        return self.result.run(method, m, **settings)

    def frame(self) -> pd.DataFrame:
        """The data file ``crane.csv``: ``method, m, start, source, t, tip, tau_1 .. tau_N``.

        ``full`` (m = n) and the data methods for every size, standard form,
        b = 0: path derivatives and snapshots under every reading, the others
        under ``(reduced, restart)`` (``docs/outputs.md``).
        """
        result = self.result
        data_runs = tuple((spec, run) for spec, run in result.runs
                          if spec.method in self.data_methods and spec.form == "standard" and spec.backtrack == 0
                          and (spec.start, spec.source) in method_readings(spec.method))
        return tidy_frame(replace(result, runs=data_runs), self.quantities())

    def errors(self) -> pd.DataFrame:
        """One row per run: keys, errors of the tip, operation counts, wall time.

        The columns of :func:`~reducedbasis.studies.error_summary` (the tip
        is the plotted quantity) plus ``tau_err_max`` (largest LAB-force
        error, N), ``basis_eval_flops``, ``solve_eval_flops`` and
        ``full_eval_flops`` (the crane's evaluations, module docstring),
        evaluation counts, ``wall_s`` and ``wall_s_full``.
        """
        quantities = self.quantities()
        summary = error_summary(self.result, quantities["tip"])
        full_tau = [quantities[name](self.full.u) for name in quantities if name != "tip"]
        rows = []
        for record in self.runs:
            basis, solve = record.evaluations["basis"], record.evaluations["solve"]
            tau = [quantities[name](record.run.u) for name in quantities if name != "tip"]
            rows.append({
                "tau_err_max": max(err_max(r, f) for r, f in zip(tau, full_tau)),
                "basis_eval_flops": basis.flops(self.crane),
                "solve_eval_flops": solve.flops(self.crane),
                "full_eval_flops": self.full_evaluations.flops(self.crane),
                "basis_K_evals": basis.stiffness,
                "basis_p_evals": basis.load,
                "basis_derivatives": basis.stiffness_derivatives + basis.load_derivatives,
                "basis_series": len(basis.series),
                "max_derivative_order": basis.max_order,
                "solve_K_evals": solve.stiffness,
                "full_K_evals": self.full_evaluations.stiffness,
                "wall_s": record.wall_s,
                "wall_s_full": self.full_wall_s,
            })
        table = pd.concat([summary, pd.DataFrame(rows)], axis=1)
        return table[[c for c in table.columns if c != "growing_windows"] + ["growing_windows"]]

    def costs(self) -> pd.DataFrame:
        """Accuracy against cost of the compared methods (standard form, reduced start, restart, b = 0).

        ``basis_total_flops = basis_flops + basis_eval_flops`` and likewise
        for the solve; ``total_flops`` is their sum.
        """
        errors = self.errors()
        rows = errors[errors.method.isin(self.compared) & (errors.form == "standard") & (errors.start == "reduced")
                      & (errors.source == "restart") & (errors.b == 0)].copy()
        rows["basis_total_flops"] = rows.basis_flops + rows.basis_eval_flops
        rows["solve_total_flops"] = rows.solve_flops + rows.solve_eval_flops
        rows["total_flops"] = rows.basis_total_flops + rows.solve_total_flops
        rows["full_total_flops"] = rows.full_flops + rows.full_eval_flops
        columns = ["method", "m", "err_max", "err_rms", "traj_err_rel", "tau_err_max",
                   "basis_flops", "basis_eval_flops", "basis_total_flops",
                   "solve_flops", "solve_eval_flops", "solve_total_flops", "total_flops",
                   "full_total_flops", "basis_K_evals", "basis_p_evals", "basis_derivatives",
                   "basis_series", "max_derivative_order", "solve_K_evals", "full_K_evals",
                   "wall_s", "wall_s_full"]
        order = {method: index for index, method in enumerate(self.compared)}
        rows = rows.assign(_rank=rows.method.map(order)).sort_values(["_rank", "m"])
        return rows[columns].reset_index(drop=True)

    def forms(self) -> pd.DataFrame:
        """Both Galerkin forms side by side for the compared methods (reduced start, restart, b = 0).

        Columns ``method, m, err_max_standard, err_max_mass_normalized,
        traj_err_rel_standard, traj_err_rel_mass_normalized``.
        """
        errors = self.errors()
        rows = errors[errors.method.isin(self.compared) & (errors.start == "reduced")
                      & (errors.source == "restart") & (errors.b == 0)]
        wide = rows.pivot_table(index=["method", "m"], columns="form",
                                values=["err_max", "traj_err_rel"], aggfunc="first")
        wide.columns = [f"{value}_{form}" for value, form in wide.columns]
        wide = wide.reset_index()
        order = {method: index for index, method in enumerate(self.compared)}
        wide = wide.assign(_rank=wide.method.map(order)).sort_values(["_rank", "m"])
        return wide.drop(columns="_rank").reset_index(drop=True)

    def jumps(self) -> pd.DataFrame:
        """The jumps at basis updates of every run (``docs/methods.md``: new minus previous value at t0).

        One row per update (window >= 1) of every run: keys ``method, form,
        start, source, b, m, window`` (the window the update starts), ``t`` and the jumps of the tip (m), ``||u||``
        (m), ``||u'||`` (m/s), ``||u''||`` (m/s^2), the constitutive LAB
        forces ``tau_k = k_b g^T u`` and the LAB forces of the upper partition
        ``tau_k_upper`` (from the reduced acceleration, ``(G R)^T tau =
        -R^T M (u'' + x_r'')``), N. The reduced acceleration at t0 is each
        window's own: ``Q c''`` of its projected system at its state there.
        """
        crane, system = self.crane, self.system
        rows = []
        previous_phase, system.meter.phase = system.meter.phase, None
        try:
            for record in self.runs:
                spec, run = record.spec, record.run
                for window in run.windows[1:]:
                    before_basis = run.windows[window.index - 1].basis
                    states = {
                        "before": (window.u_before, window.v_before, before_basis),
                        "after": (window.u_after, window.v_after, window.basis),
                    }
                    values = {key: _update_values(crane, system, spec.form, window.t0, *state)
                              for key, state in states.items()}
                    row = {"method": spec.method, "form": spec.form, "start": spec.start, "source": spec.source,
                           "b": spec.backtrack, "m": spec.m, "window": window.index,
                           "t": round(window.t0, 10)}
                    for name in values["after"]:
                        row[f"jump_{name}"] = values["after"][name] - values["before"][name]
                    rows.append(row)
        finally:
            system.meter.phase = previous_phase
        return pd.DataFrame(rows)


def _update_values(crane: Crane, system: SecondOrderSystem, form: str, t0: float,
                   u: np.ndarray, v: np.ndarray, basis: np.ndarray) -> dict[str, float]:
    """Tip, norms and LAB forces of one window's state at ``t0``."""
    model = project(system, basis, form, u0=u, v0=v, t0=t0)
    acceleration = basis @ model.system.acceleration(t0, model.system.u0)
    tau = crane.lab_forces(t0, u)
    tau_upper = crane.lab_forces_from_upper(t0, acceleration)
    values = {"tip": crane.tip_displacement(u), "norm_u": float(np.linalg.norm(u)),
              "norm_v": float(np.linalg.norm(v)), "norm_a": float(np.linalg.norm(acceleration))}
    for k in range(crane.n_sections):
        values[f"tau_{k + 1}"] = float(tau[k])
    for k in range(crane.n_sections):
        values[f"tau_{k + 1}_upper"] = float(tau_upper[k])
    return values


def _specs(methods, sizes, T, dt, compared, forms, sources, backtracks) -> list[RunSpec]:
    specs = [RunSpec(method, m, T=T, dt=dt, start=start, source=source)
             for method in methods for m in sizes for start, source in method_readings(method)]
    specs += [RunSpec(method, m, T=T, dt=dt, form=form)
              for method in compared for form in forms for m in sizes]
    specs += [RunSpec("snapshots", m, T=T, dt=dt, backtrack=b, source=source)
              for source in sources for b in backtracks for m in sizes]
    return list(dict.fromkeys(specs))


def _check_names(values, allowed, name: str) -> tuple[str, ...]:
    values = tuple(values)
    for value in values:
        if value not in allowed:
            raise ValueError(f"{name} must hold values of {tuple(allowed)}, got {value!r}")
    return values


def crane_study(
    settings: CraneSettings = CraneSettings(),
    grid: TimeGrid = PAPER_GRID,
    *,
    forms: Sequence[str] = ("standard", "mass_normalized"),
    sources: Sequence[str] = ("restart", "reference"),
) -> CraneStudy:
    """The paper's Study 2 (Figs. 11-14) and its extensions, in one set of runs.

    Runs, each once (duplicates are made once):

    1. ``settings.methods`` x ``settings.m`` -- the data file: standard form,
       b = 0, path derivatives and snapshots under every reading of
       :data:`~reducedbasis_studies.settings.READINGS`, other methods under
       ``(reduced, restart)``;
    2. ``settings.compared`` x ``forms`` x ``settings.m`` -- accuracy, cost
       and the forms;
    3. ``snapshots`` x ``sources`` x ``settings.backtracks`` x ``settings.m``
       (standard) -- the jumps at updates.

    Parameters
    ----------
    settings : CraneSettings
        The crane (``n_sections``), the update interval ``T`` and snapshot
        spacing ``dt`` (s), the methods, basis sizes, backtrack times (s) and
        the reduced integration's ``rtol`` (with the absolute and snapshot
        tolerances of :func:`crane_run_options`).
    grid : TimeGrid
        Output grid (the paper's: 0.005 s, 0 to 2 s).
    forms, sources : sequence of str
        Galerkin forms of the comparison; snapshot sources of the jumps study.

    Returns
    -------
    CraneStudy

    Examples
    --------
    >>> settings = CraneSettings(m=(8,), compared=())
    >>> study = crane_study(settings, TimeGrid(0.005, 80), sources=())
    >>> frame = study.frame()
    >>> list(frame.columns), len(frame)
    (['method', 'm', 'start', 'source', 't', 'tip', 'tau_1', 'tau_2'], 729)
    """
    from reducedbasis.bases import BASIS_METHODS
    from reducedbasis.choices import FORMS
    from reducedbasis.windows import SOURCES

    methods = _check_names(settings.methods, BASIS_METHODS, "methods")
    compared = _check_names(settings.compared, BASIS_METHODS, "compared")
    forms = _check_names(forms, FORMS, "forms")
    sources = _check_names(sources, SOURCES, "sources")
    sizes = tuple(int(m) for m in settings.m)
    if not sizes:
        raise ValueError("m must hold at least one basis size")
    T, dt = settings.T, settings.dt
    crane = Crane(crane_parameters(settings.n_sections))
    meter = EvaluationMeter(crane)
    system = meter.system()
    options = crane_run_options(settings.rtol, settings.integration)

    counter = FlopCounter()
    meter.reset()
    meter.phase = "full"
    full, full_wall, _ = timed(lambda: simulate_full(system, grid, counter=counter,
                                                     integration=options["integration"]), 1)
    full_evaluations = meter.counts["full"]

    records = []
    for spec in _specs(methods, sizes, T, dt, compared, forms, sources, tuple(settings.backtracks)):
        meter.reset()
        meter.phase = "solve"
        run, wall, _ = timed(lambda spec=spec: run_reduced(system, grid, spec, full, **options), 1)
        records.append(CraneRun(spec, run, wall, {"basis": meter.counts["basis"],
                                                  "solve": meter.counts["solve"]}))
    meter.reset()
    meter.phase = None
    return CraneStudy(crane, system, grid, full, counter["full"], full_wall, full_evaluations,
                      tuple(records), float(T), float(dt), methods, compared, options)


