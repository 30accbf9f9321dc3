"""Large cranes: unreduced and reduced solvers and the scaling benchmark.

The family (``crane-model.md``, :meth:`CraneParameters.scaled`): N sections,
n = 4N DOF, ``k_b = 1500 (N/2)^4``, ``alpha = (0.1, -0.1, 0, ...)``. Every
solver produces the tip displacement on the output grid ``t_j = 0.005 j``,
j = 0..400, and is compared with a reference run of the same (unreduced)
equations. The solvers (:data:`SOLVERS`):

``full``
    Generalized-alpha (Chung-Hulbert, ``rho_inf`` 0.8 by default) on the
    affine form of :func:`~reducedbasis.models.crane_affine.crane_affine_system`:
    ``K(q(t))`` changes only in the five bars of section 1 and LABs 1, 2
    (six active DOF), so the effective matrix ``(1 - alpha_m) M + (1 - alpha_f)
    beta h^2 K(t)`` is factorised once (banded Cholesky of its inactive
    block) and only the 6 x 6 Schur complement on the active DOF is
    refreshed per step; ``K(t) u`` is one sparse product with the constant
    part plus a rank-5 term. O(n) per step, no per-bar loops, no
    refactorisation. Timed at the largest step (from ``steps``) whose tip
    error is at most ``full_tol``.
``full_solve_ivp``
    ``scipy.integrate.solve_ivp`` with BDF and a sparse Jacobian, what a
    user would write instead. The consistent mass matrix makes the Jacobian
    ``[[0, I], [-M^{-1} K, 0]]`` dense, so the run uses the *mass-matrix
    trick*: scipy's own BDF class, subclassed only so that its Newton
    matrix is ``diag(I, M) - c [[0, I], [-K, 0]]`` (sparse) and its
    right-hand sides are multiplied by ``diag(I, M)``
    (:class:`MassMatrixBDF`) -- the exact Newton iteration of the ODE,
    never forming ``M^{-1} K``. Tolerances (``rtol``, ``atol = rtol`` times
    the largest ``|u|``, ``|v|``) are the loosest of ``ivp_rtols`` whose tip
    error is at most ``full_tol``. BDF of order 3-5 is not A-stable: for an
    undamped structure with frequencies up to ``omega_max ~ N^2`` it must
    keep ``omega_max h`` small, so its cost grows like ``n^3``; above
    ``ivp_full_span_max_sections`` it is run over the first ``ivp_span``
    seconds only and reported per simulated second (``span_s`` < 2).
``full_solve_ivp_radau``
    The same with Radau IIA (L-stable, order 5): what the user should
    write; for comparison.
``reduced_snapshots``
    The paper's windowed snapshot method (T = 0.4 s, snapshots dt = 0.01 s
    apart from the unreduced system restarted at the reduced state), through
    :func:`~reducedbasis.windows.simulate_reduced` with a generalized-alpha
    segment integrator (step ``min(h_full, dt)``) and a reduced integrator
    that projects each window's affine pieces once (``O(n m^2)``) and steps
    the reduced system in ``O(m^2)`` at ``reduced_step``. Smallest
    ``m <= max_m`` with tip error at most ``reduced_tol``; all costs
    included.
``reduced_global``, ``reduced_global_offline``
    Offline: a training run of the unreduced system on another manoeuvre
    (amplitudes times ``training_scale``), its POD (thin SVD of the grid
    deflections) and the projection of the affine pieces onto the leading
    ``m`` vectors: ``Q^T M Q``, ``Q^T K_c Q`` (m x m), ``Q^T R_j``, ``Q^T P``
    (m-vectors) and the tip rows of ``Q``. Online: only the scalar functions
    of time (bar directions, load weights) of the actual manoeuvre and the
    reduced generalized-alpha steps (Woodbury on a factorisation kept for
    the run), ``O(m^2)`` per step, nothing of size n.
``reference``
    The unreduced run at ``reference_step``; its accuracy is estimated by
    step halving (the run at twice the step).
``roundoff_floor``
    The float64 ``full`` run against the same run in extended precision
    (``np.longdouble``: every matrix, direction and load in 64-bit-mantissa
    arithmetic, solves by iterative refinement): the round-off part of every
    float64 error at that size.

Wall times are medians of ``repeats`` runs, each from scratch (no cached
factorisation); ``full`` and the reduced solvers are timed in alternation,
round after round, so that load from other processes hits them alike. Flops
follow :mod:`reducedbasis.flops`.
"""

from __future__ import annotations

import cProfile
import io
import pstats
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
import scipy.linalg as la
import scipy.sparse as sp
from scipy.integrate import solve_ivp
from scipy.integrate._ivp.bdf import BDF
from scipy.integrate._ivp.radau import Radau

from . import flops
from .affine import AffineSystem, BandedCholesky
from .bases import BasisRankError
from .genalpha import generalized_alpha
from .integrators import Trajectory
from .models.crane import Crane, CraneParameters
from .models.crane_affine import crane_affine_system
from .windows import TimeGrid, simulate_reduced

__all__ = [
    "SOLVERS",
    "ScalingSettings",
    "CraneCase",
    "SolverRun",
    "MassMatrixBDF",
    "MassMatrixRadau",
    "GlobalReducedModel",
    "reference_run",
    "full_run",
    "solve_ivp_run",
    "snapshot_run",
    "global_offline",
    "global_online",
    "roundoff_floor",
    "timed",
    "tip_error",
    "scaling_study",
    "fit_slope",
    "slopes",
    "profile_run",
    "settings_from_config",
    "evaluate_targets",
    "run_size",
    "TABLE_COLUMNS",
]

SOLVERS = (
    "reference", "roundoff_floor", "full", "full_solve_ivp", "full_solve_ivp_radau",
    "reduced_snapshots", "reduced_global", "reduced_global_offline",
)
TABLE_COLUMNS = ["solver", "N", "n", "m", "steps", "wall_s", "wall_per_step_s", "flops",
                 "tip_err_rel", "step_s", "span_s", "wall_per_sim_s", "unreduced_steps", "rtol",
                 "extrapolated", "note"]


@dataclass(frozen=True)
class ScalingSettings:
    """Settings of the scaling study (the ``scaling:`` section of the config).

    Attributes
    ----------
    grid_step : float
        Output grid spacing (s); ``samples`` intervals.
    samples : int
    rho_inf : float
        Generalized-alpha spectral radius at infinity (all fixed-step runs).
    steps : tuple of float
        Candidate steps of ``full`` (s), each dividing ``grid_step``.
    full_tol, reduced_tol : float
        Tip-error targets of the unreduced and the reduced solvers.
    reference_step : float
        Step of the reference run (s); halving check at twice it.
    reference_tol : float
        Accuracy wanted of the reference tip.
    extended_reference : {"auto", "always", "never"}
        Integrate the reference in extended precision; ``"auto"``: when the
        measured round-off floor exceeds a tenth of ``reference_tol``.
    T, dt : float
        Update interval and snapshot spacing of ``reduced_snapshots`` (s).
    max_m : int
        Largest basis size tried.
    reduced_step : float
        Step of every reduced integration (s), dividing ``grid_step``.
    training_scale : float
        ``reduced_global`` trains on the amplitudes times this factor.
    ivp_rtols : tuple of float
        ``rtol`` candidates of the solve_ivp runs, loosest first.
    ivp_full_span_max_sections : int
        BDF runs the whole span up to this N, a short span above.
    ivp_span : float
        That short span (s), a whole multiple of ``grid_step``.
    radau : bool
        Also run ``full_solve_ivp_radau``.
    floor : bool
        Measure the round-off floor (extended precision) at every size.
    repeats : int
        Timed runs per solver (median), >= 1.
    """

    grid_step: float = 0.005
    samples: int = 400
    rho_inf: float = 0.8
    steps: tuple[float, ...] = (0.005, 0.0025, 0.00125, 0.001, 0.0005, 0.00025)
    full_tol: float = 1e-3
    reduced_tol: float = 1e-2
    reference_step: float = 1e-4
    reference_tol: float = 1e-4
    extended_reference: str = "auto"
    T: float = 0.4
    dt: float = 0.01
    max_m: int = 16
    reduced_step: float = 0.0025
    training_scale: float = 0.5
    ivp_rtols: tuple[float, ...] = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5)
    ivp_full_span_max_sections: int = 20
    ivp_span: float = 0.05
    radau: bool = True
    floor: bool = True
    repeats: int = 3

    def __post_init__(self) -> None:
        for name in ("grid_step", "full_tol", "reduced_tol", "reference_step", "reference_tol", "T", "dt",
                     "reduced_step", "training_scale", "ivp_span"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if self.extended_reference not in ("auto", "always", "never"):
            raise ValueError(f"extended_reference must be auto, always or never, got {self.extended_reference!r}")
        if not 0.0 <= self.rho_inf <= 1.0:
            raise ValueError(f"rho_inf must be in [0, 1], got {self.rho_inf}")
        for name in ("samples", "max_m", "repeats", "ivp_full_span_max_sections"):
            value = getattr(self, name)
            if int(value) != value or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        object.__setattr__(self, "steps", tuple(sorted((float(s) for s in self.steps), reverse=True)))
        object.__setattr__(self, "ivp_rtols", tuple(sorted((float(r) for r in self.ivp_rtols), reverse=True)))
        if not self.steps or not self.ivp_rtols:
            raise ValueError("steps and ivp_rtols must not be empty")
        for name, value in [("steps", s) for s in self.steps] + [
                ("reference_step", self.reference_step), ("reduced_step", self.reduced_step)]:
            _steps_per(self.grid_step, value, name)
        _steps_per(self.T, self.grid_step, "T")
        _steps_per(self.ivp_span, self.grid_step, "ivp_span")

    @property
    def grid(self) -> TimeGrid:
        """The output grid."""
        return TimeGrid(self.grid_step, int(self.samples))

    @property
    def duration(self) -> float:
        """Simulated span (s)."""
        return self.grid_step * int(self.samples)


def _steps_per(span: float, step: float, name: str) -> int:
    """``span / step`` as an integer (``ValueError`` naming ``name`` otherwise)."""
    ratio = span / step
    whole = int(round(ratio))
    if whole < 1 or abs(ratio - whole) > 1e-9 * max(1.0, ratio):
        raise ValueError(f"{name} = {step} must divide {span} a whole number of times")
    return whole


class CraneCase:
    """One crane of the large family with its affine form and output.

    Parameters
    ----------
    n_sections : int
        N >= 2.
    settings : ScalingSettings

    Attributes
    ----------
    crane : Crane
    affine : AffineSystem
        float64 affine form (sparse).
    n : int
    """

    def __init__(self, n_sections: int, settings: ScalingSettings | None = None,
                 amplitude_scale: float = 1.0) -> None:
        self.settings = settings or ScalingSettings()
        params = CraneParameters.scaled(n_sections)
        if amplitude_scale != 1.0:
            params = replace(params, amplitudes=tuple(amplitude_scale * a for a in params.amplitudes))
        self.n_sections = int(n_sections)
        self.crane = Crane(params)
        self.affine = crane_affine_system(self.crane)
        self.n = self.crane.n

    def tip(self, u: np.ndarray) -> np.ndarray:
        """Tip displacement ``||u_{T_N}||`` (m) of deflections ``u`` (n x n_t)."""
        return self.crane.tip_displacement(np.asarray(u, dtype=float))


@dataclass(frozen=True)
class SolverRun:
    """One run of one solver.

    Attributes
    ----------
    solver : str
    n_sections, n, m : int
        Size of the crane and of the (reduced) system (``m = n`` unreduced).
    steps : int
        Time steps taken (all of them: reduced and unreduced segments).
    flops : float
    tip : ndarray
        Tip displacement (m) on the output grid (or its first part, ``span``).
    wall_s : float
        Wall time of this run (s).
    span : float
        Simulated span (s).
    step : float or None
        Fixed time step (s), None for adaptive runs.
    extra : dict
        Solver-specific details (``rtol``, ``unreduced_steps``, breakdowns).
    """

    solver: str
    n_sections: int
    n: int
    m: int
    steps: int
    flops: float
    tip: np.ndarray
    wall_s: float
    span: float
    step: float | None = None
    extra: dict = field(default_factory=dict)


def timed(function: Callable[[], object], repeats: int) -> tuple[object, float, list[float]]:
    """Run ``function`` ``repeats`` times; return the last result, the median wall time and all times."""
    walls = []
    result = None
    for _ in range(int(repeats)):
        start = time.perf_counter()
        result = function()
        walls.append(time.perf_counter() - start)
    return result, float(np.median(walls)), walls


def tip_error(tip: np.ndarray, reference: np.ndarray) -> float:
    """``max |tip - tip_ref| / max |tip_ref|`` over the samples ``tip`` covers."""
    tip = np.asarray(tip, dtype=float)
    reference = np.asarray(reference, dtype=float)
    return float(np.max(np.abs(tip - reference[: tip.size])) / np.max(np.abs(reference)))


# -------------------------------------------------------------------- full
def _full_trajectory(system: AffineSystem, step: float, span: float, grid_step: float,
                     rho_inf: float) -> Trajectory:
    n_steps = _steps_per(span, step, "step")
    every = _steps_per(grid_step, step, "step")
    return generalized_alpha(system, step, n_steps, rho_inf=rho_inf, output_every=every)


def full_run(case: CraneCase, step: float, *, solver: str = "full", system: AffineSystem | None = None,
             keep_states: bool = False) -> SolverRun:
    """The ``full`` solver at ``step``: generalized-alpha on the affine form, from scratch.

    Parameters
    ----------
    case : CraneCase
    step : float
        Time step (s), dividing the grid step.
    system : AffineSystem, optional
        Another system of the same crane (e.g. the extended-precision one).
    keep_states : bool
        Keep the trajectory in ``extra["trajectory"]``.
    """
    settings = case.settings
    system = (case.affine if system is None else system).fresh()
    start = time.perf_counter()
    run = _full_trajectory(system, step, settings.duration, settings.grid_step, settings.rho_inf)
    wall = time.perf_counter() - start
    extra = {"trajectory": run} if keep_states else {}
    return SolverRun(solver, case.n_sections, case.n, case.n, _steps_per(settings.duration, step, "step"),
                     run.flops, case.tip(run.u), wall, settings.duration, step, extra)


def reference_run(case: CraneCase, extended: bool = False) -> tuple[SolverRun, float]:
    """The reference (``reference_step``) and its estimated tip accuracy.

    Parameters
    ----------
    case : CraneCase
    extended : bool
        Integrate in extended precision (``np.longdouble`` data and
        arithmetic), below the float64 round-off floor of the large sizes.

    Returns
    -------
    (SolverRun, float)
        The reference run, and ``max|tip_h - tip_2h| / max|tip_h| / 3``: the
        error estimate of a second-order method from one step halving
        (``extra["halving_difference"]`` holds the raw difference).
    """
    step = case.settings.reference_step
    system = crane_affine_system(case.crane, np.longdouble) if extended else None
    fine = full_run(case, step, solver="reference", system=system)
    coarse = full_run(case, 2 * step, solver="reference", system=system)
    difference = tip_error(coarse.tip, fine.tip)
    extra = {"halving_difference": difference, "coarse_step": 2 * step, "extended": extended}
    return replace(fine, extra=extra), difference / 3.0


def roundoff_floor(case: CraneCase, step: float, split: bool = False):
    """Round-off floor of float64 ``full`` runs at this size.

    The same generalized-alpha run at ``step`` in float64 and in extended
    precision (``np.longdouble``: matrices, bar directions and loads
    evaluated in 64-bit-mantissa arithmetic, solves refined); their tip
    difference relative to the peak is the part of any float64 result that
    no step refinement removes.

    Parameters
    ----------
    split : bool
        Also run extended arithmetic on the float64-rounded data: the part
        of the floor due to the arithmetic alone (the rest is the rounding
        of ``K``, ``M``, ``p`` to float64).

    Returns
    -------
    (float, SolverRun) or (float, SolverRun, float)
        The floor, the extended-precision run and (``split``) the
        arithmetic-only part.
    """
    extended = crane_affine_system(case.crane, np.longdouble)
    precise = full_run(case, step, solver="roundoff_floor", system=extended)
    double = full_run(case, step)
    floor = tip_error(double.tip, precise.tip)
    if not split:
        return floor, precise
    rounded = _extended_copy(case.affine)
    arithmetic = tip_error(double.tip, full_run(case, step, system=rounded).tip)
    return floor, precise, arithmetic


def _extended_copy(system: AffineSystem) -> AffineSystem:
    """``system``'s float64 data (matrices, directions, loads) in extended precision."""
    ld = np.longdouble
    return AffineSystem(
        system.mass.astype(ld), system.stiffness_constant.astype(ld),
        system.stiffness_vectors.astype(ld), system.stiffness_weights.astype(ld),
        lambda t: np.asarray(system.directions(np.asarray(t, dtype=float)), dtype=ld),
        system.load_vectors.astype(ld),
        lambda t: np.asarray(system.load_weights(np.asarray(t, dtype=float)), dtype=ld), dtype=ld,
    )


# ------------------------------------------------------------ solve_ivp
class _MassMatrixMixin:
    """Turns a scipy implicit solver for ``y' = F(t, y)`` into one for
    ``B y' = f(t, y)`` with ``F = B^{-1} f``, given ``jac`` = ``df/dy`` (sparse).

    scipy's BDF and Radau factorise ``shift I - J`` (``J = dF/dy``) and solve
    with it; with ``J = B^{-1} J_f`` that is ``B^{-1} (shift B - J_f)``, so
    the factorised matrix becomes ``shift B - J_f`` (``self.I = B``) and
    every right-hand side is multiplied by ``B`` first. Exact Newton, sparse
    throughout. Pass ``mass_matrix=B`` (sparse) to ``solve_ivp``.
    """

    def __init__(self, fun, t0, y0, t_bound, mass_matrix=None, step_counter=None, **options):
        if mass_matrix is None:
            raise ValueError("mass_matrix is required")
        super().__init__(fun, t0, y0, t_bound, **options)
        big = sp.csc_matrix(mass_matrix)
        self.I = big
        self.solve_lu = lambda LU, b: LU.solve(big @ b)
        self._step_counter = step_counter

    def _step_impl(self):
        success, message = super()._step_impl()
        if success and self._step_counter is not None:
            self._step_counter.append(1)
        return success, message


class MassMatrixBDF(_MassMatrixMixin, BDF):
    """scipy's BDF for ``B y' = f(t, y)`` (see :class:`_MassMatrixMixin`)."""


class MassMatrixRadau(_MassMatrixMixin, Radau):
    """scipy's Radau IIA for ``B y' = f(t, y)`` (see :class:`_MassMatrixMixin`)."""


def _first_order_problem(system: AffineSystem):
    """``fun`` (``y' = F``), ``jac`` (``df/dy``, sparse) and ``B`` for ``y = [u, v]``."""
    n = system.n
    mass_factor = BandedCholesky(system.mass)

    def fun(t, y):
        return np.concatenate([y[n:], mass_factor.solve(system.load(t) - system.stiffness_apply(t, y[:n]))])

    identity = sp.eye(n, format="csr")

    def jac(t, y):
        return sp.bmat([[None, identity], [-system.stiffness(t), None]], format="csc")

    big = sp.block_diag([identity, system.mass], format="csc")
    rhs_flops = (system.stiffness_apply_flops + mass_factor.solve_flops() + system.load_flops
                 + system.per_time_flops + system.directions_flops + system.load_weights_flops
                 + flops.vector_op(n))
    return fun, jac, big, rhs_flops, mass_factor.half_band


def solve_ivp_run(case: CraneCase, method: str, rtol: float, scale: tuple[float, float],
                  span: float | None = None) -> SolverRun:
    """``solve_ivp`` (``"BDF"`` or ``"Radau"``, mass-matrix form, sparse Jacobian).

    Parameters
    ----------
    case : CraneCase
    method : {"BDF", "Radau"}
    rtol : float
        Relative tolerance; ``atol = rtol * scale`` for the ``u`` and ``v`` parts.
    scale : (float, float)
        Largest ``|u|`` (m) and ``|v|`` (m/s) of the response (from the reference).
    span : float, optional
        Integrate ``[0, span]`` only (a whole multiple of the grid step).

    Notes
    -----
    Flop model: each right-hand side (``K u``, ``M`` solve, load), each
    Newton solve and each LU of the ``2n x 2n`` Newton matrix, modelled as
    banded with half-bandwidth ``2 w + 1`` (``w`` that of ``K``; the
    ordering interleaves ``u`` and ``v``); Radau's complex LU and solves
    are charged by :func:`reducedbasis.flops.complex_op`.
    """
    classes = {"BDF": MassMatrixBDF, "Radau": MassMatrixRadau}
    if method not in classes:
        raise ValueError(f"method must be one of {tuple(classes)}, got {method!r}")
    settings = case.settings
    span = settings.duration if span is None else float(span)
    samples = _steps_per(span, settings.grid_step, "span")
    times = settings.grid_step * np.arange(samples + 1)
    system = case.affine.fresh()
    n = case.n
    start = time.perf_counter()
    fun, jac, big, rhs_flops, half_band = _first_order_problem(system)
    atol = np.concatenate([np.full(n, rtol * scale[0]), np.full(n, rtol * scale[1])])
    counter: list[int] = []
    result = solve_ivp(fun, (0.0, span), np.zeros(2 * n), method=classes[method], t_eval=times,
                       rtol=rtol, atol=atol, jac=jac, mass_matrix=big, step_counter=counter)
    wall = time.perf_counter() - start
    if not result.success:
        raise RuntimeError(f"solve_ivp ({method}) failed: {result.message}")
    band = 2 * half_band + 1
    lu_cost = flops.banded_factor(2 * n, band)
    solve_cost = flops.banded_solve(2 * n, band) + flops.matvec(big)
    if method == "Radau":  # per Newton iteration: 3 stages, a real and a complex solve
        pairs, iterations = result.nlu / 2, result.nfev / 3
        work = (result.nfev * rhs_flops + pairs * (lu_cost + flops.complex_op(lu_cost))
                + iterations * (solve_cost + flops.complex_op(solve_cost)))
    else:
        work = result.nfev * (rhs_flops + solve_cost) + result.nlu * lu_cost
    name = "full_solve_ivp" if method == "BDF" else "full_solve_ivp_radau"
    # Cost of one right-hand side (a lower bound of the cost of a step).
    y_end = result.y[:, -1]
    rhs_walls = []
    for _ in range(7):
        begin = time.perf_counter()
        fun(span, y_end)
        rhs_walls.append(time.perf_counter() - begin)
    extra = {"rtol": rtol, "nfev": int(result.nfev), "nlu": int(result.nlu), "njev": int(result.njev),
             "rhs_seconds": float(np.median(rhs_walls))}
    return SolverRun(name, case.n_sections, n, n, len(counter), work, case.tip(result.y[:n]), wall,
                     span, None, extra)


# ------------------------------------------------------- reduced runs
def _segment_integrator(system: AffineSystem, step: float, rho_inf: float, clock: dict):
    """Fixed-step unreduced snapshot segments for :func:`~reducedbasis.bases.snapshots`."""

    def integrate(segment, times, counter):
        begin = time.perf_counter()
        start = float(segment.t0)
        spacing = float(times[0]) - start
        every = _steps_per(spacing, step, "segment step")
        n_steps = every * len(times)
        run = generalized_alpha(system.with_state(segment.u0, segment.v0, start), step, n_steps,
                                rho_inf=rho_inf, output_every=every, counter=counter, category="basis")
        clock["segments"] += time.perf_counter() - begin
        clock["unreduced_steps"] += n_steps
        return Trajectory(run.t[1:], run.u[:, 1:], run.v[:, 1:], run.a[:, 1:], run.method, run.flops)

    return integrate


def _reduced_integrator(system: AffineSystem, step: float, rho_inf: float, clock: dict):
    """Each window's reduced system from the projected affine pieces (O(m^2) per step)."""

    def integrate(model, times, counter):
        begin = time.perf_counter()
        reduced, cost = system.project(model.basis)
        counter.add("solve", cost)
        reduced = reduced.with_state(model.system.u0, model.system.v0, float(times[0]))
        clock["projection"] += time.perf_counter() - begin
        begin = time.perf_counter()
        every = _steps_per(float(times[1] - times[0]), step, "reduced_step")
        n_steps = every * (len(times) - 1)
        run = generalized_alpha(reduced, step, n_steps, rho_inf=rho_inf, output_every=every,
                                counter=counter, category="solve")
        clock["reduced_steps"] += time.perf_counter() - begin
        clock["steps"] += n_steps
        return run

    return integrate


def snapshot_run(case: CraneCase, m: int, step: float) -> SolverRun:
    """``reduced_snapshots``: the windowed snapshot method with fixed-step integrators.

    Parameters
    ----------
    case : CraneCase
    m : int
        Basis size.
    step : float
        Step of ``full``; the unreduced segments use ``min(step, dt)``.
    """
    settings = case.settings
    system = case.affine.fresh()
    segment_step = min(step, settings.dt)
    clock = {"segments": 0.0, "projection": 0.0, "reduced_steps": 0.0, "steps": 0, "unreduced_steps": 0}
    start = time.perf_counter()
    run = simulate_reduced(
        system.second_order_system(), "snapshots", int(m), settings.grid, T=settings.T,
        dt=settings.dt,
        segment_integrator=_segment_integrator(system, segment_step, settings.rho_inf, clock),
        reduced_integrator=_reduced_integrator(system, settings.reduced_step, settings.rho_inf, clock),
    )
    wall = time.perf_counter() - start
    clock["other"] = wall - clock["segments"] - clock["projection"] - clock["reduced_steps"]
    extra = {"unreduced_steps": clock["unreduced_steps"], "breakdown": dict(clock),
             "windows": len(run.windows)}
    return SolverRun("reduced_snapshots", case.n_sections, case.n, int(m),
                     clock["steps"] + clock["unreduced_steps"], run.total_flops, case.tip(run.u), wall,
                     settings.duration, settings.reduced_step, extra)


@dataclass(frozen=True)
class GlobalReducedModel:
    """The offline product of ``reduced_global``.

    Attributes
    ----------
    reduced : AffineSystem
        The ``m``-dimensional affine system (dense).
    tip_rows : ndarray, shape (2, m)
        Rows of the basis at the tip DOF: ``u_tip = tip_rows c``.
    m : int
    """

    reduced: AffineSystem
    tip_rows: np.ndarray
    m: int


def _training_basis(case: CraneCase, training: CraneCase, step: float) -> tuple[np.ndarray, np.ndarray, float, int]:
    """POD of a training run: left singular vectors, singular values, flops, steps."""
    run = full_run(training, step, keep_states=True)
    snapshots = np.asarray(run.extra["trajectory"].u, dtype=float)
    left, singular, _ = la.svd(snapshots, full_matrices=False, check_finite=False)
    return left, singular, run.flops + flops.thin_svd(*snapshots.shape), run.steps


def global_offline(case: CraneCase, m: int, step: float, training: CraneCase | None = None,
                   pod: tuple[np.ndarray, float, int] | None = None) -> tuple[GlobalReducedModel, SolverRun]:
    """``reduced_global_offline``: training run, POD, projection of the affine pieces.

    Parameters
    ----------
    case : CraneCase
        The crane whose manoeuvre runs online.
    m : int
        Basis size.
    step : float
        Step of the training run (that of ``full``).
    training : CraneCase, optional
        The training manoeuvre; by default the same crane with the
        amplitudes times ``settings.training_scale``.
    pod : (left, flops, steps), optional
        A POD already computed (for a sweep over ``m``; the returned run then
        charges its flops but not its wall time).
    """
    settings = case.settings
    if training is None:
        training = CraneCase(case.n_sections, settings, amplitude_scale=settings.training_scale)
    start = time.perf_counter()
    if pod is None:
        left, _, pod_flops, steps = _training_basis(case, training, step)
    else:
        left, pod_flops, steps = pod
    basis = np.ascontiguousarray(left[:, : int(m)])
    reduced, projection_flops = case.affine.project(basis)
    tip_rows = np.ascontiguousarray(basis[-2:])
    wall = time.perf_counter() - start
    model = GlobalReducedModel(reduced, tip_rows, int(m))
    run = SolverRun("reduced_global_offline", case.n_sections, case.n, int(m), steps,
                    pod_flops + projection_flops, np.zeros(0), wall, settings.duration, step,
                    {"training_scale": settings.training_scale})
    return model, run


def global_online(case: CraneCase, model: GlobalReducedModel) -> SolverRun:
    """``reduced_global``: the online run, ``O(m^2)`` per step, nothing of size n.

    Tabulates the manoeuvre's scalar functions at the step times, steps the
    reduced system and evaluates the tip ``||tip_rows c||`` on the grid.
    """
    settings = case.settings
    reduced = model.reduced.fresh()
    start = time.perf_counter()
    run = _full_trajectory(reduced, settings.reduced_step, settings.duration, settings.grid_step,
                           settings.rho_inf)
    tip_vectors = model.tip_rows @ run.u
    tip = np.hypot(tip_vectors[0], tip_vectors[1])
    wall = time.perf_counter() - start
    work = run.flops + flops.dense_matmat(2, model.m, run.t.size) + flops.vector_op(run.t.size, 2)
    return SolverRun("reduced_global", case.n_sections, case.n, model.m,
                     _steps_per(settings.duration, settings.reduced_step, "reduced_step"), work, tip,
                     wall, settings.duration, settings.reduced_step)


# ---------------------------------------------------------------- study
def _row(run: SolverRun, wall: float, error: float, note: str = "") -> dict:
    return {
        "solver": run.solver, "N": run.n_sections, "n": run.n, "m": run.m, "steps": int(run.steps),
        "wall_s": wall, "wall_per_step_s": wall / run.steps if run.steps else np.nan,
        "flops": float(run.flops), "tip_err_rel": error,
        "step_s": np.nan if run.step is None else float(run.step), "span_s": float(run.span),
        "wall_per_sim_s": wall / run.span if run.span else np.nan,
        "unreduced_steps": int(run.extra.get("unreduced_steps", run.steps if run.m == run.n else 0)),
        "rtol": float(run.extra.get("rtol", np.nan)), "extrapolated": False, "note": note,
    }


def _smallest_m(trial: Callable[[int], float], max_m: int, tol: float) -> tuple[int, float, dict]:
    """Smallest m in 1..max_m with ``trial(m) <= tol`` (else the most accurate), and
    every error tried (``inf`` where the basis has fewer than m independent vectors
    or the run blew up)."""
    errors = {}
    for m in range(1, max_m + 1):
        try:
            errors[m] = trial(m)
        except (BasisRankError, FloatingPointError):
            errors[m] = float("inf")
        if errors[m] <= tol:
            return m, errors[m], errors
    best = min(errors, key=errors.get)
    return best, errors[best], errors


def run_size(n_sections: int, settings: ScalingSettings, log: Callable[[str], None] | None = None,
             state: dict | None = None) -> tuple[list[dict], dict]:
    """Every solver on one crane of the family; returns table rows and details.

    ``state`` carries what the next (larger) size starts from: the tolerances
    found so far (the searches start there) and the BDF step rates (for the
    extrapolation of BDF above ``ivp_full_span_max_sections``).
    """
    say = log or (lambda message: None)
    state = {} if state is None else state
    case = CraneCase(n_sections, settings)
    rows: list[dict] = []
    details: dict = {"N": n_sections}

    # Round-off floor first (it is step-independent: the rounding of K, M, p to
    # float64 dominates); it decides the precision of the reference.
    floor_quick = roundoff_floor(case, settings.steps[0])[0] if settings.floor else 0.0
    extended = {"always": True, "never": False}.get(
        settings.extended_reference, floor_quick > 0.1 * settings.reference_tol)
    reference, accuracy = reference_run(case, extended=extended)
    tip_ref = reference.tip
    details["reference"] = {"step": reference.step, "estimated_error": accuracy,
                            "halving_difference": reference.extra["halving_difference"],
                            "extended_precision": extended, "peak_tip": float(tip_ref.max()),
                            "peak_time": float(settings.grid.times[int(np.argmax(tip_ref))])}
    rows.append(_row(reference, reference.wall_s, accuracy,
                     f"{'extended precision; ' if extended else ''}tip error estimated by step "
                     f"halving (vs h = {2 * reference.step:g} s)"))
    say(f"N={n_sections}: reference ({'longdouble' if extended else 'float64'}) done, "
        f"halving estimate {accuracy:.2e}")

    # full: the largest step meeting full_tol.
    trials = {}
    chosen = settings.steps[-1]
    for step in settings.steps:
        trials[step] = tip_error(full_run(case, step).tip, tip_ref)
        if trials[step] <= settings.full_tol:
            chosen = step
            break
    details["full_trials"] = trials
    say(f"N={n_sections}: full h = {chosen:g} (error {trials[chosen]:.2e})")

    if settings.floor:
        floor, precise, arithmetic = roundoff_floor(case, chosen, split=True)
        details["floor"] = {"total": floor, "arithmetic": arithmetic, "at_coarsest_step": floor_quick}
        rows.append(_row(precise, precise.wall_s, floor,
                         "float64 full vs the same run in extended precision; arithmetic alone "
                         f"(float64 data, extended arithmetic): {arithmetic:.2g}"))
        say(f"N={n_sections}: round-off floor {floor:.2e} (arithmetic {arithmetic:.2e})")

    scale = _response_scale(case, chosen)

    # solve_ivp: BDF (what a user writes) and Radau (what a user should write).
    methods = ["BDF"] + (["Radau"] if settings.radau else [])
    for method in methods:
        partial = method == "BDF" and n_sections > settings.ivp_full_span_max_sections
        span = settings.ivp_span if partial else None
        # Start one step looser than the previous size's choice (saves the
        # loosest, failing trials at large n).
        # A short BDF span cannot validate a tolerance over 2 s: it keeps the one
        # chosen at the largest fully measured size.
        previous = state.get(f"rtol_{method}")
        first = 0 if previous is None else max(0, settings.ivp_rtols.index(previous) - (0 if partial else 1))
        candidates = [previous] if partial and previous is not None else list(settings.ivp_rtols[first:])
        tried = {}
        chosen_rtol = None
        run = None
        for rtol in candidates:
            run = solve_ivp_run(case, method, rtol, scale, span)
            tried[rtol] = tip_error(run.tip, tip_ref)
            if tried[rtol] <= settings.full_tol:
                chosen_rtol = rtol
                break
        if chosen_rtol is None:
            chosen_rtol = min(tried, key=tried.get)
        if not partial:
            state[f"rtol_{method}"] = chosen_rtol
        details[f"ivp_{method}_trials"] = tried
        walls = [run.wall_s] if run.extra["rtol"] == chosen_rtol else []
        for _ in range(settings.repeats - len(walls)):
            run = solve_ivp_run(case, method, chosen_rtol, scale, span)
            walls.append(run.wall_s)
        wall = float(np.median(walls))
        error = tip_error(run.tip, tip_ref)
        note = f"mass-matrix {method}, sparse Jacobian, atol = rtol * (max|u|, max|v|)"
        if partial:
            row, details["bdf_extrapolation"] = _extrapolated_bdf_row(run, wall, error, state,
                                                                      settings, note)
            rows.append(row)
            say(f"N={n_sections}: solve_ivp BDF extrapolated to {row['wall_s']:.3g} s "
                f"({run.steps} steps measured over {run.span:g} s)")
            continue
        if method == "BDF":
            state.setdefault("bdf_rates", []).append((n_sections, run.steps / run.span))
        rows.append(_row(run, wall, error, note))
        say(f"N={n_sections}: solve_ivp {method} rtol {chosen_rtol:g}, {wall:.3f} s")

    # reduced_snapshots and reduced_global: the smallest m meeting reduced_tol.
    m_snap, _, snap_errors = _smallest_m(
        lambda m: tip_error(snapshot_run(case, m, chosen).tip, tip_ref), settings.max_m,
        settings.reduced_tol)
    details["snapshot_trials"] = snap_errors
    training = CraneCase(n_sections, settings, amplitude_scale=settings.training_scale)
    left, singular, pod_flops, pod_steps = _training_basis(case, training, chosen)
    pod = (left, pod_flops, pod_steps)
    m_global, _, global_errors = _smallest_m(
        lambda m: tip_error(global_online(case, global_offline(case, m, chosen, training, pod)[0]).tip,
                            tip_ref),
        settings.max_m, settings.reduced_tol)
    details["global_trials"] = global_errors
    details["singular_values"] = singular[: settings.max_m + 1]

    # The timed runs of full and of the reduced solvers, in alternation (round
    # after round), so that load from other processes hits them alike; medians.
    walls: dict[str, list[float]] = {"full": [], "reduced_snapshots": [], "reduced_global_offline": [],
                                     "reduced_global": []}
    for _ in range(settings.repeats):
        full, time_full, _ = timed(lambda: full_run(case, chosen), 1)
        snap, time_snap, _ = timed(lambda: snapshot_run(case, m_snap, chosen), 1)
        (model, offline), time_offline, _ = timed(
            lambda: global_offline(case, m_global, chosen, training), 1)
        online, time_online, _ = timed(lambda: global_online(case, model), 1)
        for name, value in (("full", time_full), ("reduced_snapshots", time_snap),
                            ("reduced_global_offline", time_offline), ("reduced_global", time_online)):
            walls[name].append(value)
    details["walls"] = walls
    wall = {name: float(np.median(values)) for name, values in walls.items()}
    full_error = tip_error(full.tip, tip_ref)
    rows.append(_row(full, wall["full"], full_error, f"generalized-alpha rho_inf = {settings.rho_inf}, "
                     "one factorisation + 6 x 6 Schur update per step"))
    rows.append(_row(snap, wall["reduced_snapshots"], tip_error(snap.tip, tip_ref),
                     f"T = {settings.T:g} s, dt = {settings.dt:g} s, segments h = "
                     f"{min(chosen, settings.dt):g} s, reduced h = {settings.reduced_step:g} s"))
    details["snapshot_breakdown"] = snap.extra["breakdown"]
    online_error = tip_error(online.tip, tip_ref)
    rows.append(_row(online, wall["reduced_global"], online_error,
                     f"online only; POD of a training run at {settings.training_scale:g} x the amplitudes"))
    rows.append(_row(offline, wall["reduced_global_offline"], online_error,
                     "training run + SVD + projection of the affine pieces"))
    say(f"N={n_sections}: full {wall['full']:.3f} s (error {full_error:.2e}); reduced_snapshots "
        f"m = {m_snap}, {wall['reduced_snapshots']:.3f} s; reduced_global m = {m_global}, online "
        f"{wall['reduced_global']:.4f} s, offline {wall['reduced_global_offline']:.3f} s")
    return rows, details


def _extrapolated_bdf_row(run: SolverRun, wall: float, error: float, state: dict,
                          settings: ScalingSettings, note: str) -> tuple[dict, dict]:
    """BDF above the full-span limit: extrapolated step count, measured cost per step.

    The steps per simulated second of the fully measured sizes grow like
    ``N^p`` (fitted on the two largest; p ~ 2: BDF orders 3-5 must keep
    ``omega_max h`` small and ``omega_max ~ N^2``). The estimate is that many
    steps at the cost per step measured here over the first ``ivp_span``
    seconds (start-up steps, with more LU factorisations than the later
    ones: an overestimate of up to a few times); the note also gives a
    lower bound, one right-hand side per step at its measured cost.
    """
    rates = state.get("bdf_rates", [])
    per_step = wall / run.steps
    if not rates:
        row = _row(run, wall, error, note + f"; first {run.span:g} s only")
        return row, {}
    if len(rates) >= 2:
        (n1, r1), (n2, r2) = rates[-2], rates[-1]
        exponent = float(np.log(r2 / r1) / np.log(n2 / n1))
    else:
        (n2, r2), exponent = rates[-1], 2.0
    rate = r2 * (run.n_sections / n2) ** exponent
    steps = int(round(rate * settings.duration))
    estimated = per_step * steps
    lower_bound = steps * run.extra.get("rhs_seconds", 0.0)
    extrapolated = replace(run, steps=steps, flops=run.flops / run.steps * steps,
                           span=settings.duration)
    row = _row(extrapolated, estimated, error,
               note + f"; EXTRAPOLATED: {rate:.3g} steps per simulated s (~ N^{exponent:.2f} from "
               f"N = {n2}) x {per_step:.3g} s per step measured over the first {run.span:g} s; "
               f"lower bound (one right-hand side per step) {lower_bound:.3g} s; tip error over "
               f"that span")
    row["extrapolated"] = True
    info = {"steps_per_second": rate, "exponent": exponent, "from_N": n2, "per_step_s": per_step,
            "estimate_s": estimated, "lower_bound_s": lower_bound, "measured_span_s": run.span,
            "measured_steps": run.steps}
    return row, info


def _response_scale(case: CraneCase, step: float) -> tuple[float, float]:
    """Largest ``|u|`` and ``|v|`` of the response (for absolute tolerances)."""
    run = full_run(case, step, keep_states=True).extra["trajectory"]
    return float(np.max(np.abs(run.u))), float(np.max(np.abs(run.v)))


def scaling_study(sizes: Sequence[int], settings: ScalingSettings | None = None,
                  log: Callable[[str], None] | None = None) -> tuple[pd.DataFrame, list[dict]]:
    """Run every solver for every N of ``sizes``.

    Returns
    -------
    (DataFrame, list of dict)
        The table (columns :data:`TABLE_COLUMNS`, rows by N then in the
        order of :data:`SOLVERS`) and per-size details (step and tolerance
        trials, errors per m, reference accuracy, time breakdowns).
    """
    settings = settings or ScalingSettings()
    rows, details = [], []
    state: dict = {}
    for n_sections in sorted(int(size) for size in sizes):
        size_rows, size_details = run_size(n_sections, settings, log, state)
        rows += size_rows
        details.append(size_details)
    table = pd.DataFrame(rows, columns=TABLE_COLUMNS)
    order = {name: i for i, name in enumerate(SOLVERS)}
    table["_order"] = table["solver"].map(order)
    table = table.sort_values(["N", "_order"], kind="stable").drop(columns="_order").reset_index(drop=True)
    for column in ("N", "n", "m", "steps", "unreduced_steps"):
        table[column] = table[column].astype(np.int64)
    return table, details


def fit_slope(n: Sequence[float], values: Sequence[float]) -> float:
    """Least-squares slope of ``log(values)`` against ``log(n)``."""
    n = np.asarray(n, dtype=float)
    values = np.asarray(values, dtype=float)
    keep = np.isfinite(values) & (values > 0)
    if keep.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(n[keep]), np.log(values[keep]), 1)[0])


def slopes(table: pd.DataFrame, n_min: int = 400, n_max: int = 4000,
           column: str = "wall_per_sim_s") -> dict[str, float]:
    """Fitted log-log slope of ``column`` against n per solver, over ``n_min <= n <= n_max``
    (all sizes if fewer than two lie in that range)."""
    out = {}
    for solver, group in table.groupby("solver", sort=False):
        inside = group[(group.n >= n_min) & (group.n <= n_max)]
        use = inside if len(inside) >= 2 else group
        out[solver] = fit_slope(use.n, use[column])
    return out


def profile_run(function: Callable[[], object], top: int = 12) -> pd.DataFrame:
    """cProfile of ``function()``: the ``top`` functions by own time.

    Returns a frame with columns ``function, calls, own_s, cumulative_s``.
    """
    profiler = cProfile.Profile()
    profiler.enable()
    function()
    profiler.disable()
    stream = io.StringIO()
    stats = pstats.Stats(profiler, stream=stream)
    rows = []
    for (filename, line, name), (_, calls, own, cumulative, _) in stats.stats.items():
        short = filename.split("site-packages/")[-1].split("src/")[-1]
        rows.append({"function": f"{short}:{line}({name})", "calls": int(calls), "own_s": own,
                     "cumulative_s": cumulative})
    frame = pd.DataFrame(rows).sort_values("own_s", ascending=False).head(top)
    return frame.reset_index(drop=True)


# ----------------------------------------------------------- config, targets
#: Keys of the ``scaling:`` config section that are not ScalingSettings fields.
CONFIG_ONLY = ("sizes", "slope_range")


def settings_from_config(config: dict) -> tuple[list[int], ScalingSettings, tuple[int, int]]:
    """Sizes, settings and slope range from the workflow config (``grid`` and ``scaling``).

    Raises
    ------
    ValueError
        Naming ``config key scaling.<name>`` for a value the settings reject
        (e.g. a step that does not divide ``grid.step``).
    """
    section = dict(config["scaling"])
    sizes = [int(size) for size in section.pop("sizes")]
    low, high = (int(x) for x in section.pop("slope_range"))
    if any(size < 2 for size in sizes) or len(set(sizes)) != len(sizes):
        raise ValueError(f"config key scaling.sizes = {sizes!r}: distinct integers >= 2 expected")
    if not 0 < low < high:
        raise ValueError(f"config key scaling.slope_range = {[low, high]!r}: 0 < low < high expected")
    for key in ("steps", "ivp_rtols"):
        if key in section:
            section[key] = tuple(section[key])
    try:
        settings = ScalingSettings(grid_step=float(config["grid"]["step"]),
                                   samples=int(config["grid"]["samples"]), **section)
    except (TypeError, ValueError) as error:
        raise ValueError(f"config key scaling: {error}") from error
    return sizes, settings, (low, high)


def evaluate_targets(table: pd.DataFrame, slope_range: tuple[int, int] = (400, 4000),
                     full_tol: float = 1e-3, reduced_tol: float = 1e-2) -> pd.DataFrame:
    """The issue's targets, measured in ``table``: one row per target.

    Columns ``target, measured, threshold, met, factor, note``; ``factor`` is
    how far inside (> 1) or outside (< 1) the threshold the measurement lies
    (threshold / measured for upper bounds, measured / threshold for lower
    bounds). Speed-ups and errors are read at the largest n of the table.
    """
    fitted = slopes(table, *slope_range)
    n_max = int(table["n"].max())
    at = table[table["n"] == n_max].set_index("solver")
    rows = []

    def upper(name, value, threshold, note=""):
        rows.append({"target": name, "measured": value, "threshold": threshold,
                     "met": bool(value <= threshold),
                     "factor": threshold / value if value > 0 else np.inf, "note": note})

    def lower(name, value, threshold, note=""):
        rows.append({"target": name, "measured": value, "threshold": threshold,
                     "met": bool(value >= threshold), "factor": value / threshold, "note": note})

    inside = sorted(table[(table.n >= slope_range[0]) & (table.n <= slope_range[1])].n.unique())
    span = f"n = {inside[0]}..{inside[-1]}" if len(inside) >= 2 else "all sizes (fewer than 2 in range)"
    upper("full: slope of wall time vs n", fitted.get("full", np.nan), 1.1, span)
    upper("reduced_global online: slope vs n", fitted.get("reduced_global", np.nan), 0.2, span)

    def wall(solver):
        return float(at.loc[solver, "wall_per_sim_s"]) if solver in at.index else np.nan

    full = wall("full")
    lower(f"reduced_snapshots speed-up over full at n = {n_max}", full / wall("reduced_snapshots"), 3.0)
    lower(f"reduced_global online speed-up over full at n = {n_max}", full / wall("reduced_global"), 10.0)
    if "full_solve_ivp" in at.index:
        extrapolated = bool(at.loc["full_solve_ivp", "extrapolated"])
        lower(f"reduced_global online speed-up over full_solve_ivp (BDF) at n = {n_max}",
              wall("full_solve_ivp") / wall("reduced_global"), 100.0,
              "BDF wall time extrapolated (see its note)" if extrapolated else "measured")
    if "full_solve_ivp_radau" in at.index:
        rows.append({"target": f"(for reference) reduced_global online speed-up over Radau at n = {n_max}",
                     "measured": wall("full_solve_ivp_radau") / wall("reduced_global"),
                     "threshold": np.nan, "met": True, "factor": np.nan, "note": "no target"})
    for solver, tol in (("full", full_tol), ("full_solve_ivp", full_tol),
                        ("full_solve_ivp_radau", full_tol), ("reduced_snapshots", reduced_tol),
                        ("reduced_global", reduced_tol)):
        if solver in at.index:
            partial = bool(at.loc[solver, "extrapolated"]) or at.loc[solver, "span_s"] < table["span_s"].max()
            upper(f"{solver}: tip_err_rel at n = {n_max}", float(at.loc[solver, "tip_err_rel"]), tol,
                  "over the measured (short) span only" if partial else "")
    references = table[table.solver == "reference"]
    if len(references):
        worst = references.loc[references.tip_err_rel.idxmax()]
        upper("reference: tip accuracy by step halving (worst size)", float(worst.tip_err_rel), 1e-4,
              f"N = {int(worst.N)}")
    floors = table[table.solver == "roundoff_floor"]
    if len(floors):
        largest = floors.loc[floors.n.idxmax()]
        upper(f"round-off floor at n = {int(largest.n)} below the solvers' targets",
              float(largest.tip_err_rel), full_tol, "float64 vs extended precision")
    return pd.DataFrame(rows)
