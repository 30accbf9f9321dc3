"""A-posteriori bound of the error of a windowed reduced run, in the energy norm and in its output.

For a window with basis ``Q`` the reduced solution ``u~ = Q c`` leaves the
residual ``rho = p - M u~'' - C u~' - K(t) u~`` in the unreduced equations, and
the error ``e = u - u~`` obeys ``M e'' + C e' + K(t) e = rho``. With the energy
norm ``||e||_E^2 = e'^T M e' + e^T K(t) e`` (``K(t)`` symmetric positive
definite, ``C`` symmetric positive semi-definite):

    d/dt ||e||_E^2 = 2 e'^T (rho - C e') + e^T K'(t) e
                   <= 2 ||e||_E ||rho||_{M^-1} + kappa(t) ||e||_E^2,

``||x||_{M^-1} = sqrt(x^T M^-1 x)``, ``kappa(t) = max(0, lambda_max(K'(t), K(t)))``.
So ``d||e||_E/dt <= ||rho||_{M^-1} + kappa ||e||_E / 2`` and, by Gronwall,

    ||e(t)||_E <= exp(int_{t0}^t kappa / 2) (||e(t0)||_E + int_{t0}^t ||rho||_{M^-1}).

For constant ``K`` the factor is 1: the energy error grows at most by the
integral of the residual. At a basis update the state jumps from the old
window's ``(u_-, v_-)`` to the new one's ``(u_+, v_+)``; the error jumps by
the same amount, so the bound grows by ``||(u_+ - u_-, v_+ - v_-)||_E``. The
first window starts from the projection of the initial state: its error is
known exactly. Time integrals are upper sums on the output grid: each step
takes the larger of its two end values (exact where the residual is monotone
between samples; the trapezoidal rule fell 3 % below the true error right
after a start where the residual grows concavely from zero, path
derivatives on a random system).

An output ``q = ||Y u||`` (or ``Y u`` for one row) errs by at most
``||Y e|| <= sqrt(lambda_max(Y K^-1 Y^T)) ||e||_K <= sqrt(lambda_max(Y K^-1 Y^T)) ||e||_E``.

The bound is rigorous up to the sampling of the residual but pessimistic where the
residual keeps one sign of work for long (an out-of-basis load): the true
error oscillates while the integral grows. ``docs/methods.md``, "Error bound".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from . import flops
from .flops import FlopCounter
from .linalg import as_dense, is_positive_definite
from .systems import SecondOrderSystem
from .windows import ReducedRun

__all__ = ["ErrorBound", "WindowResidual", "check_bound_assumptions", "error_bound", "energy_error", "output_factor"]

#: Semi-definiteness of ``C`` is tested as ``sym(C) + sigma M`` definite, ``sigma`` this times
#: ``max |C_ii| / max M_ii`` (as for a user's ``K`` and ``C`` read from files).
DAMPING_RTOL = 1e-10


def check_bound_assumptions(system: SecondOrderSystem) -> None:
    """``ValueError`` unless ``K(t0)`` is positive definite and ``C`` (if any) positive semi-definite.

    The bound's derivation needs both: with an indefinite ``C`` the damping
    can feed energy into the error, with a singular ``K`` the energy is no norm.
    """
    stiffness = system.stiffness_at(system.t0)
    symmetric = 0.5 * (stiffness + stiffness.T)
    if not is_positive_definite(symmetric):
        raise ValueError(f"system: K(t0 = {system.t0:g} s) is not positive definite; the error bound needs "
                         "an energy norm")
    if system.damped:
        damping = 0.5 * (system.damping + system.damping.T)
        scale = float(np.max(np.abs(damping.diagonal()))) / float(np.max(system.mass.diagonal()))
        sigma = DAMPING_RTOL * scale if scale > 0 else 1.0
        if not is_positive_definite(damping + sigma * system.mass):
            raise ValueError("system.damping: not positive semi-definite (C + C^T has a negative eigenvalue); "
                             "the error bound needs damping that takes energy out")


@dataclass(frozen=True)
class ErrorBound:
    """The bound of a run's error on its output grid.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output grid (s).
    energy : ndarray, shape (n_t,)
        Upper bound of ``||e(t)||_E`` (sqrt(J) = sqrt(kg) m/s).
    residual : ndarray, shape (n_t,)
        ``||rho(t)||_{M^-1}`` of the window owning each sample (sqrt(kg) m/s^2).
    growth : ndarray, shape (n_t,)
        The Gronwall factor ``exp(int kappa / 2)`` accumulated from t0 (1 for constant K).
    """

    t: np.ndarray
    energy: np.ndarray
    residual: np.ndarray
    growth: np.ndarray

    def output(self, factor: float | np.ndarray) -> np.ndarray:
        """Bound of the output error: ``factor * energy`` (``factor`` from :func:`output_factor`)."""
        return np.asarray(factor) * self.energy


class WindowResidual:
    """``||rho||_{M^-1}`` of one window's reduced solution, from products with its basis ``Q``.

    ``M Q``, ``C Q`` and (constant ``K``) ``K Q`` are formed once; each
    evaluation then costs ``O(n m)`` per sample (plus ``K(t) Q c`` and
    ``p(t)`` where they vary). Charged to ``counter`` under ``"solve"``.
    """

    def __init__(self, system: SecondOrderSystem, basis: np.ndarray, counter: FlopCounter) -> None:
        self.system, self.basis, self.counter = system, basis, counter
        n, m = basis.shape
        self.mass_basis = system.mass @ basis
        self.damping_basis = None if not system.damped else system.damping @ basis
        self.stiffness_basis = None
        work = flops.matvec(system.mass, m)
        if system.time_invariant:
            stiffness = system.stiffness_at(system.t0)
            self.stiffness_basis = stiffness @ basis
            work += flops.matvec(stiffness, m)
        if system.damped:
            work += flops.matvec(system.damping, m)
        counter.add("solve", work)

    def residual_norms(self, t: np.ndarray, c: np.ndarray, c_dot: np.ndarray, c_ddot: np.ndarray) -> np.ndarray:
        """``||rho||_{M^-1}`` at the times ``t`` of reduced states (columns)."""
        system = self.system
        n, m = self.basis.shape
        residual = -(self.mass_basis @ c_ddot)
        if self.stiffness_basis is not None:
            residual -= self.stiffness_basis @ c
        else:
            displacement = self.basis @ c
            for j, time in enumerate(t):
                residual[:, j] -= system.stiffness_apply(float(time), displacement[:, j])
        if self.damping_basis is not None:
            residual -= self.damping_basis @ c_dot
        if not system.load_free:
            residual += np.column_stack([system.load_at(float(time)) for time in t])
        weighted = system.mass_factor.solve(residual)
        k = t.size
        products = 2 + (self.damping_basis is not None)  # (M Q) c'', (K Q) c or Q c, (C Q) c'
        work = (products * flops.dense_matmat(n, m, k) + system.mass_factor.solve_flops(k)
                + flops.vector_op(n, 4 * k))
        if self.stiffness_basis is None:
            work += k * system.stiffness_apply_flops
        if not system.load_free:
            work += k * system.load_flops
        self.counter.add("solve", work)
        return np.sqrt(np.maximum(np.sum(residual * weighted, axis=0), 0.0))


def _energy_norm(system: SecondOrderSystem, t: float, u: np.ndarray, v: np.ndarray) -> float:
    elastic = float(u @ system.stiffness_apply(t, u))
    kinetic = float(v @ (system.mass @ v))
    return float(np.sqrt(max(elastic + kinetic, 0.0)))


def energy_error(system: SecondOrderSystem, times, u_true, v_true, u, v) -> np.ndarray:
    """``||e(t)||_E`` of the error ``(u_true - u, v_true - v)`` at each time (columns)."""
    times = np.asarray(times, dtype=float)
    du, dv = np.asarray(u_true) - np.asarray(u), np.asarray(v_true) - np.asarray(v)
    return np.array([_energy_norm(system, float(t), du[:, j], dv[:, j]) for j, t in enumerate(times)])


def output_factor(system: SecondOrderSystem, rows, t: float | None = None) -> float:
    """``sqrt(lambda_max(Y K^-1 Y^T))`` for the output rows ``Y`` (k, n) at ``t`` (default ``t0``).

    Raises
    ------
    ValueError
        If ``K(t)`` is not positive definite (an output of a free structure
        is not bounded by the energy).
    """
    t = system.t0 if t is None else float(t)
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    stiffness = as_dense(system.stiffness_at(t))
    try:
        factor = la.cho_factor(0.5 * (stiffness + stiffness.T))
    except la.LinAlgError:
        raise ValueError("output_factor: K(t) is not positive definite; the energy bounds no output") from None
    compliance = rows @ la.cho_solve(factor, rows.T)
    return float(np.sqrt(max(np.max(la.eigvalsh(0.5 * (compliance + compliance.T))), 0.0)))


def _kappa(system: SecondOrderSystem, t: float) -> float:
    """``max(0, lambda_max(K'(t), K(t)))``: how fast the stiffness can pump energy into the error."""
    derivative = as_dense(system.stiffness_derivative_at(t, 1))
    if not np.any(derivative):
        return 0.0
    stiffness = as_dense(system.stiffness_at(t))
    largest = la.eigvalsh(0.5 * (derivative + derivative.T), 0.5 * (stiffness + stiffness.T),
                          subset_by_index=[system.n - 1, system.n - 1])[0]
    return max(float(largest), 0.0)


def _reduced_accelerations(system: SecondOrderSystem, form: str, basis: np.ndarray, times, u, v) -> np.ndarray:
    """``c''`` of the window's reduced equations at the reduced states ``u = Q c``, ``v = Q c'`` (columns)."""
    force = np.column_stack([system.load_at(float(t)) - system.stiffness_apply(float(t), u[:, j])
                             for j, t in enumerate(times)])
    if system.damped:
        force = force - system.damping @ v
    if form == "mass_normalized":
        return basis.T @ system.mass_factor.solve(force)
    reduced_mass = basis.T @ (system.mass @ basis)
    return la.solve(reduced_mass, basis.T @ force, assume_a="pos")


def error_bound(system: SecondOrderSystem, run: ReducedRun) -> ErrorBound:
    """The energy-norm error bound of ``run`` (module docstring) at its output times.

    Parameters
    ----------
    system : SecondOrderSystem
        The unreduced system of the run (``K(t)`` symmetric positive
        definite; its derivative from ``stiffness_derivative_at`` when it varies).
    run : ReducedRun
        From :func:`~reducedbasis.windows.simulate_reduced`, full states
        (not an ``output``-only run), no backtracking.

    Raises
    ------
    ValueError
        For an output-only run or one with backtracking, or a system
        outside the bound's assumptions (:func:`check_bound_assumptions`).
    """
    check_bound_assumptions(system)
    if run.u.shape[0] != system.n:
        raise ValueError(f"run must hold full states (n = {system.n} rows), got {run.u.shape[0]} rows "
                         "(an output-only run)")
    if run.backtrack:
        raise ValueError(f"run.backtrack = {run.backtrack}: the bound is for runs without backtracking")
    times = run.t
    n_t = times.size
    starts = [int(np.argmin(np.abs(times - window.t0))) for window in run.windows] + [n_t]
    residual = np.zeros(n_t)
    growth_rate = np.zeros(n_t)
    energy = np.zeros(n_t)
    growth = np.ones(n_t)
    time_varying = not system.time_invariant
    first = run.windows[0]
    bound = _energy_norm(system, float(times[0]), system.u0 - first.u_after, system.v0 - first.v_after)
    factor = 1.0
    for index, window in enumerate(run.windows):
        begin, end = starts[index], starts[index + 1]
        if index:
            bound += _energy_norm(system, float(times[begin]), window.u_after - window.u_before,
                                  window.v_after - window.v_before)
        # The window's own solution on [begin, end]: its samples and, at `end`, the state it hands on.
        columns = list(range(begin, end))
        states = [(run.u[:, j], run.v[:, j]) for j in columns]
        if end < n_t:
            following = run.windows[index + 1]
            columns.append(end)
            states.append((following.u_before, following.v_before))
        u = np.column_stack([state[0] for state in states])
        v = np.column_stack([state[1] for state in states])
        at = times[columns]
        basis = window.basis
        c, c_dot = basis.T @ u, basis.T @ v
        c_ddot = _reduced_accelerations(system, run.form, basis, at, u, v)
        rates = WindowResidual(system, basis, FlopCounter()).residual_norms(at, c, c_dot, c_ddot).tolist()
        kappas = [_kappa(system, float(t)) if time_varying else 0.0 for t in at]
        for k, j in enumerate(columns):
            if j < end:
                residual[j], growth_rate[j] = rates[k], kappas[k]
        energy[begin] = bound
        growth[begin] = factor
        for k in range(len(columns) - 1):
            h = float(times[columns[k + 1]] - times[columns[k]])
            step_growth = np.exp(0.5 * h * max(kappas[k], kappas[k + 1]))
            bound = step_growth * (bound + h * max(rates[k], rates[k + 1]))
            factor *= step_growth
            if columns[k + 1] < end:
                energy[columns[k + 1]] = bound
                growth[columns[k + 1]] = factor
    return ErrorBound(times, energy, residual, growth)
