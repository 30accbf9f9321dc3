"""Study 2: the planar adaptive crane (paper Figs. 9-14), unreduced and reduced.

What the crane notebook calls. :func:`crane_study` makes every run of the
study on one time grid -- the unreduced ("actual") run, the runs of the data
file (``results/data/crane.csv``: snapshots for m = 4..7, T = 0.4 s,
dt = 0.01 s, standard form, restart), the path-derivative runs and both
Galerkin forms for the cost comparison, and the restart/reference snapshot
runs with and without backtracking for the jumps at basis updates -- and
returns a :class:`CraneStudy` whose methods turn them into the tables of the
pipeline:

- :meth:`CraneStudy.frame` -- ``method, m, t, tip, tau_1, ..., tau_N``
  (``outputs.md``);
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

Cost of the crane's evaluations
-------------------------------
The package's counters (``basis_flops``, ``solve_flops``) charge the linear
algebra: products with ``K(t)`` and ``M``, solves, Gram-Schmidt, projections.
They do not charge *building* ``K(q(t))``, ``p(t)`` or their time
derivatives, which is where path derivatives and snapshots differ most for a
time-varying system. Every run of this module therefore goes through a
metered copy of the crane that counts each evaluation and the phase it
belongs to -- ``basis`` (snapshot segments, ``K(t0)``, ``p(t0)`` and every
derivative a basis asks for), ``solve`` (the reduced system's projected
``K(t)``, ``p(t)``) or ``full`` (the unreduced run) -- and charges it by the
model below, counting each real addition, multiplication, division, square
root, sine or cosine as one flop (a complex product 6, a complex sum 2):

=========================================  ===================================
evaluation                                 flops
=========================================  ===================================
``K(q(t))`` (rigid nodes, bar directions,  ``15 N + 11 n_bars + 2 s``
``g g^T``, scatter into CSR)               (``s`` = entries scattered,
                                           ``sum_b (free DOF of bar b)^2``)
``p(t) = -M x_r''(t)``                     ``30 N + 2 nnz(M) + n``
Taylor series of the rigid nodes to        ``(J+1)(1 + 9 N) + 5 N J (J+1)``
order J (complex ``exp`` of ``i theta``)
Taylor series of ``K`` to order J          ``n_bars (4 J (J+1) + 13 (J+1))
(bar vectors, ``d / conj(d)``, scatter)    + 2 s (J+1)``
one ``K^(i)`` from the series              ``nnz(K)``
one ``p^(j)`` from the series              ``2 nnz(M) + 2 n``
=========================================  ===================================

The series are computed once per expansion time, to the highest order asked
there (nodes: the load's order + 2 and the stiffness's order), and shared by
all the derivatives taken at that time; that is what an implementation needs,
whatever order the model's cache computes ahead. Evaluations that ``ritz``,
``modal`` and ``guyan`` make of ``K(t0)`` (one per window) are counted as
``solve``, since they go through the system itself; every other attribution
is exact.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from .bases import KEPT
from .flops import FlopCounter
from .integrators import Trajectory
from .metrics import err_max, err_rms, norm_over_time, traj_err_rel
from .models.crane import Crane, CraneParameters
from .models.crane_exact import simulate_exact
from .projection import project
from .studies import RunSpec, StudyResult, error_summary, tidy_frame
from .systems import SecondOrderSystem
from .windows import ReducedRun, TimeGrid, simulate_full, simulate_reduced

__all__ = [
    "PAPER_GRID",
    "REDUCED_RTOL",
    "REDUCED_ATOL_RELATIVE",
    "SNAPSHOT_RTOL",
    "SNAPSHOT_ATOL_RELATIVE",
    "crane_parameters",
    "crane_run_options",
    "crane_quantities",
    "ModelEvaluations",
    "EvaluationMeter",
    "CraneRun",
    "CraneStudy",
    "crane_study",
    "snapshot_tolerance_table",
    "integration_check",
    "exact_vs_linear",
]

#: The paper's output grid: 0.005 s, 0 to 2 s.
PAPER_GRID = TimeGrid(0.005, 400)
#: Error control of the reduced integration (DOP853). Measured on the paper
#: case against rtol 3e-14: the tip moves by at most 5e-8 m at rtol 1e-12
#: (snapshots, m = 6, whose last basis directions amplify any change of the
#: state) and by 3e-7 m at rtol 1e-11, so 1e-12 is the loosest decade that
#: keeps the integrator's share of the tip error below 1e-7 m.
REDUCED_RTOL = 1e-12
#: Absolute tolerance of the reduced integration, relative to the response.
REDUCED_ATOL_RELATIVE = 1e-11
#: Error control of restarted snapshot segments. ``crane-model.md`` asks for
#: rtol <= 1e-12 and atol <= 1e-8 times the segment's largest ``|u|``; the
#: bound on atol is not tight enough: measured on the paper case (dt = 0.01,
#: m = 6), atol_relative 1e-8 moves the reduced tip by 1.6e-3 m against
#: 1e-17, 1e-11 by 4e-6 m, 1e-14 by 1e-8 m (the first window starts from
#: rest, where the first snapshots are 1/m^2 of the segment's peak and the
#: last kept direction has a residual ratio near 1e-6).
SNAPSHOT_RTOL = 1e-12
SNAPSHOT_ATOL_RELATIVE = 1e-14

PHASES = ("full", "basis", "solve")


def crane_parameters(n_sections: int = 2) -> CraneParameters:
    """The crane of ``crane-model.md`` with ``n_sections`` sections.

    ``n_sections = 2`` is the paper's crane; larger ``N`` the "large crane"
    family of :meth:`~reducedbasis.models.crane.CraneParameters.scaled`
    (which is the paper case for ``N = 2``).
    """
    if isinstance(n_sections, bool) or int(n_sections) != n_sections or n_sections < 2:
        raise ValueError(f"n_sections must be an integer >= 2, got {n_sections!r}")
    return CraneParameters.scaled(int(n_sections))


def crane_run_options(rtol: float = REDUCED_RTOL) -> dict[str, float]:
    """Tolerances of :func:`~reducedbasis.windows.simulate_reduced` for crane runs.

    The reduced integration at ``rtol`` (absolute tolerance relative to the
    response, in the ratio of :data:`REDUCED_ATOL_RELATIVE` to
    :data:`REDUCED_RTOL`) and the snapshot segments at
    :data:`SNAPSHOT_RTOL`, :data:`SNAPSHOT_ATOL_RELATIVE`: every crane run
    of the pipeline (data file, summary, sweeps) uses these, so that their
    numbers agree.
    """
    if not (np.isfinite(rtol) and rtol > 0):
        raise ValueError(f"rtol must be a positive number, got {rtol!r}")
    return {"rtol": float(rtol), "atol_relative": float(rtol) * REDUCED_ATOL_RELATIVE / REDUCED_RTOL,
            "snapshot_rtol": SNAPSHOT_RTOL, "snapshot_atol_relative": SNAPSHOT_ATOL_RELATIVE}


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


# ------------------------------------------------------------ evaluation cost
@dataclass
class ModelEvaluations:
    """Evaluations of the crane's ``K``, ``p`` and their derivatives in one phase.

    Attributes
    ----------
    stiffness, load : int
        Evaluations of ``K(q(t))`` and ``p(t)``.
    stiffness_derivatives, load_derivatives : int
        Derivatives ``K^(i)`` (i >= 1) and ``p^(j)`` (j >= 1) taken.
    series : dict
        Per expansion time: ``[highest node order, highest stiffness order]``
        of the Taylor series needed there.
    """

    stiffness: int = 0
    load: int = 0
    stiffness_derivatives: int = 0
    load_derivatives: int = 0
    series: dict[float, list[int]] = field(default_factory=dict)

    @property
    def max_order(self) -> int:
        """Highest derivative order of ``K`` or ``p`` asked for (0 if none)."""
        orders = [max(nodes - 2, stiffness) for nodes, stiffness in self.series.values()]
        return max(orders, default=0)

    def flops(self, crane: Crane) -> float:
        """Operations of these evaluations by the model of the module docstring."""
        costs = evaluation_costs(crane)
        total = (self.stiffness * costs["stiffness"] + self.load * costs["load"]
                 + self.stiffness_derivatives * costs["stiffness_derivative"]
                 + self.load_derivatives * costs["load_derivative"])
        for nodes_order, stiffness_order in self.series.values():
            total += _node_series_flops(crane, max(nodes_order, stiffness_order))
            if stiffness_order > 0:
                total += _stiffness_series_flops(crane, stiffness_order)
        return float(total)


def _scattered_entries(crane: Crane) -> int:
    """``sum_b (free DOF of bar b)^2``: entries of ``k_b g g^T`` blocks on free DOF."""
    per_bar = np.diff(crane.incidence.tocsc().indptr).reshape(-1, 2).sum(axis=1)
    return int(np.sum(per_bar**2))


def evaluation_costs(crane: Crane) -> dict[str, float]:
    """Flops of one ``K(t)``, one ``p(t)``, and one derivative taken from a series."""
    n_sections, n_bars, n = crane.n_sections, crane.n_bars, crane.n
    scattered = _scattered_entries(crane)
    stiffness_nnz = crane.stiffness(0.0).nnz
    mass_nnz = crane.mass.nnz
    return {
        "stiffness": 15.0 * n_sections + 11.0 * n_bars + 2.0 * scattered,
        "load": 30.0 * n_sections + 2.0 * mass_nnz + n,
        "stiffness_derivative": float(stiffness_nnz),
        "load_derivative": 2.0 * mass_nnz + 2.0 * n,
    }


def _node_series_flops(crane: Crane, order: int) -> float:
    terms = order + 1
    return terms * (1.0 + 9.0 * crane.n_sections) + 5.0 * crane.n_sections * order * terms


def _stiffness_series_flops(crane: Crane, order: int) -> float:
    terms = order + 1
    return crane.n_bars * (4.0 * order * terms + 13.0 * terms) + 2.0 * _scattered_entries(crane) * terms


class EvaluationMeter:
    """Counts the crane's evaluations by phase (see the module docstring).

    Parameters
    ----------
    crane : Crane

    Attributes
    ----------
    phase : str
        Phase charged for evaluations made through the system itself
        (``"full"`` during the unreduced run, ``"solve"`` during reduced
        runs, ``None`` to not count).
    """

    def __init__(self, crane: Crane) -> None:
        self.crane = crane
        self.phase: str | None = None
        self.reset()

    def reset(self) -> None:
        """Start counting afresh."""
        self.counts = {phase: ModelEvaluations() for phase in PHASES}

    def _current(self, phase: str | None) -> ModelEvaluations | None:
        return None if phase is None else self.counts[phase]

    def stiffness(self, t, phase: str | None = "current"):
        """``K(q(t))``, counted under ``phase`` (the meter's current one by default)."""
        counts = self._current(self.phase if phase == "current" else phase)
        if counts is not None:
            counts.stiffness += 1
        return self.crane.stiffness(t)

    def load(self, t, phase: str | None = "current"):
        """``p(t)``, counted under ``phase`` (the meter's current one by default)."""
        counts = self._current(self.phase if phase == "current" else phase)
        if counts is not None:
            counts.load += 1
        return self.crane.load(t)

    def _need(self, counts: ModelEvaluations, t: float, nodes: int, stiffness: int) -> None:
        orders = counts.series.setdefault(float(t), [0, 0])
        orders[0] = max(orders[0], nodes)
        orders[1] = max(orders[1], stiffness)

    def stiffness_derivative(self, t, order: int):
        """``K^(order)(t)``, counted under ``"basis"`` (with the series it needs)."""
        if order == 0:
            return self.stiffness(t, "basis")
        counts = self.counts["basis"]
        counts.stiffness_derivatives += 1
        self._need(counts, t, 0, int(order))
        return self.crane.stiffness_derivative(t, order)

    def load_derivative(self, t, order: int):
        """``p^(order)(t)``, counted under ``"basis"`` (with the series it needs)."""
        if order == 0:
            return self.load(t, "basis")
        counts = self.counts["basis"]
        counts.load_derivatives += 1
        self._need(counts, t, int(order) + 2, 0)
        return self.crane.load_derivative(t, order)

    def system(self) -> "MeteredSystem":
        """The crane's lower-partition system, evaluated through this meter."""
        return MeteredSystem(self)


class MeteredSystem(SecondOrderSystem):
    """``crane.system()`` whose evaluations an :class:`EvaluationMeter` counts.

    Evaluations made through the system (``stiffness_at``, ``load_at``,
    ``acceleration``) go to the meter's current phase; derivatives
    (``stiffness_derivative_at``, ``load_derivative_at``, order 0 included)
    and every evaluation of a copy made by :meth:`with_state` (the restarted
    snapshot segments) go to ``"basis"``.
    """

    def __init__(self, meter: EvaluationMeter) -> None:
        self.meter = meter
        crane = meter.crane
        super().__init__(
            crane.mass, meter.stiffness, meter.load, u0=np.zeros(crane.n), v0=np.zeros(crane.n),
            t0=0.0, load_derivative=meter.load_derivative,
            stiffness_derivative=meter.stiffness_derivative,
        )

    def stiffness_derivative_at(self, t: float, order: int):
        return self.meter.stiffness_derivative(t, order)

    def load_derivative_at(self, t: float, order: int) -> np.ndarray:
        return np.asarray(self.meter.load_derivative(t, order), dtype=float)

    def with_state(self, u0, v0, t0: float | None = None) -> SecondOrderSystem:
        meter = self.meter
        return SecondOrderSystem(
            self.mass,
            lambda t: meter.stiffness(t, "basis"),
            lambda t: meter.load(t, "basis"),
            u0=u0, v0=v0, t0=self.t0 if t0 is None else t0,
            load_derivative=meter.load_derivative,
            stiffness_derivative=meter.stiffness_derivative,
            _mass_factor=self.mass_factor,
        )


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
        """The run of ``method`` and ``m`` (standard form, restart, b = 0 unless given)."""
        settings = {"form": "standard", "source": "restart", "backtrack": 0.0, **settings}
        return self.result.run(method, m, **settings)

    def frame(self) -> pd.DataFrame:
        """The data file ``crane.csv``: ``method, m, t, tip, tau_1 .. tau_N``.

        ``full`` (m = n) and the data methods for every size: standard form,
        restart snapshots, b = 0 (``outputs.md``).
        """
        result = self.result
        data_runs = tuple((spec, run) for spec, run in result.runs
                          if spec.method in self.data_methods)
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
        return pd.concat([summary, pd.DataFrame(rows)], axis=1)

    def costs(self) -> pd.DataFrame:
        """Accuracy against cost of the compared methods (standard form, restart, b = 0).

        ``basis_total_flops = basis_flops + basis_eval_flops`` and likewise
        for the solve; ``total_flops`` is their sum.
        """
        errors = self.errors()
        rows = errors[errors.method.isin(self.compared) & (errors.form == "standard")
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
        """Both Galerkin forms side by side for the compared methods (restart, b = 0).

        Columns ``method, m, err_max_standard, err_max_mass_normalized,
        traj_err_rel_standard, traj_err_rel_mass_normalized``.
        """
        errors = self.errors()
        rows = errors[errors.method.isin(self.compared) & (errors.source == "restart")
                      & (errors.b == 0)]
        wide = rows.pivot_table(index=["method", "m"], columns="form",
                                values=["err_max", "traj_err_rel"], aggfunc="first")
        wide.columns = [f"{value}_{form}" for value, form in wide.columns]
        wide = wide.reset_index()
        order = {method: index for index, method in enumerate(self.compared)}
        wide = wide.assign(_rank=wide.method.map(order)).sort_values(["_rank", "m"])
        return wide.drop(columns="_rank").reset_index(drop=True)

    def jumps(self) -> pd.DataFrame:
        """The jumps at basis updates of every run (``outputs.md``: new minus previous value at t0).

        One row per update (window >= 1) of every run: keys ``method, form,
        source, b, m, window`` (the window the update starts), ``t`` and the jumps of the tip (m), ``||u||``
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
                    row = {"method": spec.method, "form": spec.form, "source": spec.source,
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
    specs = [RunSpec(method, m, T=T, dt=dt) for method in methods for m in sizes]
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
    methods: Sequence[str] = ("snapshots",),
    sizes: Sequence[int] = (4, 5, 6, 7),
    T: float = 0.4,
    dt: float = 0.01,
    *,
    compared: Sequence[str] = ("path_derivatives", "snapshots"),
    forms: Sequence[str] = ("standard", "mass_normalized"),
    sources: Sequence[str] = ("restart", "reference"),
    backtracks: Sequence[float] = (0.0, 0.01, 0.02),
    n_sections: int = 2,
    grid: TimeGrid = PAPER_GRID,
    rtol: float = REDUCED_RTOL,
    atol_relative: float = REDUCED_ATOL_RELATIVE,
    snapshot_rtol: float = SNAPSHOT_RTOL,
    snapshot_atol_relative: float = SNAPSHOT_ATOL_RELATIVE,
) -> CraneStudy:
    """The paper's Study 2 (Figs. 11-14) and its extensions, in one set of runs.

    Runs, each once (duplicates are made once):

    1. ``methods`` x ``sizes`` -- the data file: standard form, restart, b = 0;
    2. ``compared`` x ``forms`` x ``sizes`` -- accuracy, cost and the forms;
    3. ``snapshots`` x ``sources`` x ``backtracks`` x ``sizes`` (standard)
       -- the jumps at updates.

    Parameters
    ----------
    methods : sequence of str
        Basis methods of the data file (``crane.csv``), besides ``full``.
    sizes : sequence of int
        Basis sizes ``m`` (each <= 4 n_sections).
    T, dt : float
        Update interval and snapshot spacing (s).
    compared, forms, sources, backtracks :
        Methods compared for cost and form; Galerkin forms; snapshot
        sources and backtrack times (s) of the jumps study.
    n_sections : int
        Number of crane sections (2: the paper's crane); see
        :func:`crane_parameters`.
    grid : TimeGrid
        Output grid (the paper's: 0.005 s, 0 to 2 s).
    rtol, atol_relative : float
        Error control of the reduced integration (see :data:`REDUCED_RTOL`).
    snapshot_rtol, snapshot_atol_relative : float
        Error control of restarted snapshot segments.

    Returns
    -------
    CraneStudy

    Examples
    --------
    >>> study = crane_study(sizes=[8], compared=[], sources=[], grid=TimeGrid(0.005, 80))
    >>> frame = study.frame()
    >>> list(frame.columns), len(frame)
    (['method', 'm', 't', 'tip', 'tau_1', 'tau_2'], 162)
    """
    from .bases import BASIS_METHODS
    from .projection import FORMS
    from .windows import SOURCES

    methods = _check_names(methods, BASIS_METHODS, "methods")
    compared = _check_names(compared, BASIS_METHODS, "compared")
    forms = _check_names(forms, FORMS, "forms")
    sources = _check_names(sources, SOURCES, "sources")
    sizes = tuple(int(m) for m in sizes)
    if not sizes:
        raise ValueError("sizes must hold at least one basis size")
    crane = Crane(crane_parameters(n_sections))
    meter = EvaluationMeter(crane)
    system = meter.system()
    options = {"rtol": rtol, "atol_relative": atol_relative, "snapshot_rtol": snapshot_rtol,
               "snapshot_atol_relative": snapshot_atol_relative}

    counter = FlopCounter()
    meter.reset()
    meter.phase = "full"
    start = time.perf_counter()
    full = simulate_full(system, grid, counter=counter)
    full_wall = time.perf_counter() - start
    full_evaluations = meter.counts["full"]

    records = []
    for spec in _specs(methods, sizes, T, dt, compared, forms, sources, tuple(backtracks)):
        meter.reset()
        meter.phase = "solve"
        basis_options = {"snapshot_matrix": full.u} if spec.method == "pod" else None
        start = time.perf_counter()
        run = simulate_reduced(
            system, spec.method, spec.m, grid, T=spec.T, dt=spec.dt, form=spec.form,
            backtrack=spec.backtrack, source=spec.source,
            reference=full if spec.source == "reference" else None,
            basis_options=basis_options, **options,
        )
        wall = time.perf_counter() - start
        records.append(CraneRun(spec, run, wall, {"basis": meter.counts["basis"],
                                                  "solve": meter.counts["solve"]}))
    meter.reset()
    meter.phase = None
    return CraneStudy(crane, system, grid, full, counter["full"], full_wall, full_evaluations,
                      tuple(records), float(T), float(dt), methods, compared, options)


# ------------------------------------------------------- sensitivity studies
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
    form, the study's T and reduced tolerances) with the segments'
    ``atol = atol_relative * max |u|`` of the segment, for each
    ``atol_relative`` (rtol stays the study's).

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
                    options = dict(study.options, snapshot_atol_relative=atol)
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
    """How much of the data runs' tip is the reduced integrator's.

    Reruns every data run (``data_methods`` x sizes) at each of ``rtols``
    (``atol_relative`` scaled with rtol as in the study) and compares the tip
    with the run at the smallest rtol (the study's own included).

    Returns
    -------
    pandas.DataFrame
        Columns ``method, m, rtol, tip_change_max`` (m, against the tightest
        run), ``err_max`` (tip against the unreduced run), ``wall_s``.
    """
    crane, grid = study.crane, study.grid
    tip_full = crane.tip_displacement(study.full.u)
    base_rtol = study.options["rtol"]
    ratio = study.options["atol_relative"] / base_rtol
    all_rtols = sorted(set(float(r) for r in rtols) | {float(base_rtol)})
    rows = []
    previous_phase, study.system.meter.phase = study.system.meter.phase, None
    try:
        for method in study.data_methods:
            for m in study.sizes:
                spec = RunSpec(method, m, T=study.T, dt=study.dt)
                tips, walls = {}, {}
                for rtol in all_rtols:
                    if rtol == base_rtol:
                        record = next(r for r in study.runs if r.spec == spec)
                        tips[rtol], walls[rtol] = crane.tip_displacement(record.run.u), record.wall_s
                        continue
                    options = dict(study.options, rtol=rtol, atol_relative=ratio * rtol)
                    basis_options = {"snapshot_matrix": study.full.u} if method == "pod" else None
                    start = time.perf_counter()
                    run = simulate_reduced(study.system, method, m, grid, T=spec.T, dt=spec.dt,
                                           basis_options=basis_options, **options)
                    walls[rtol] = time.perf_counter() - start
                    tips[rtol] = crane.tip_displacement(run.u)
                tightest = tips[all_rtols[0]]
                for rtol in all_rtols:
                    rows.append({"method": method, "m": m, "rtol": rtol,
                                 "tip_change_max": float(np.max(np.abs(tips[rtol] - tightest))),
                                 "err_max": err_max(tips[rtol], tip_full), "wall_s": walls[rtol]})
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
