"""Time integrators for :class:`~reducedbasis.systems.SecondOrderSystem`.

Three integrators, one result type (:class:`Trajectory`, time on the last
axis as in ``solve_ivp``):

- :func:`propagate_exact` -- closed-form propagation of a constant,
  load-free system (generalised eigendecomposition; matrix exponential when
  ``K`` is not symmetric, as in the mass-normalised reduced form).
- :func:`newmark` -- Newmark's average-acceleration method, fixed step,
  sparse throughout; factorises once when ``K`` is constant.
- :func:`integrate_adaptive` -- ``scipy.integrate.solve_ivp`` on the
  first-order form (DOP853 for accuracy, BDF as the analogue of Gear's
  method), with output at requested times.

Every integrator charges a :class:`~reducedbasis.flops.FlopCounter` under a
category chosen by the caller (``"full"``, ``"basis"``, ``"solve"``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.integrate import DOP853, solve_ivp

from . import flops
from .choices import INTEGRATIONS
from .collocation import collocate
from .flops import FlopCounter
from .linalg import as_dense, symmetry_defect
from .systems import SecondOrderSystem
from .tolerances import IVP_ATOL_RELATIVE, IVP_RTOL, REDUCED_RTOL, SYMMETRY_TOL
from .trajectory import Trajectory, check_finite, check_times

__all__ = ["Trajectory", "ExactPropagator", "IVP_METHODS", "propagate_exact", "march", "relative_atol",
           "integrate", "integrate_adaptive", "check_times", "first_order_rhs", "INTEGRATIONS"]


def _charge(counter: FlopCounter | None, category: str, amount: float) -> None:
    if counter is not None:
        counter.add(category, amount)


class ExactPropagator:
    """Closed-form propagation of a constant-coefficient, load-free system.

    The decomposition is computed once at construction; each call evaluates
    the response at the given times, so a run evaluated a chunk at a time
    costs no more than one evaluated at once.

    For symmetric ``K`` and no damping the generalised eigenproblem
    ``K phi = lambda M phi`` (``Phi^T M Phi = I``) decouples the system; each
    modal coordinate is propagated in closed form (``cos``/``sin``,
    ``cosh``/``sinh`` for ``lambda < 0``, linear for ``lambda = 0``), so there
    is no accumulation of error over time. For non-symmetric ``K`` (the
    mass-normalised reduced form) the first-order form is propagated by
    matrix exponentials. A damped system ``M u'' + C u' + K u = 0`` is the
    first-order system ``y' = A y``, ``A = [[0, I], [-M^{-1} K, -M^{-1} C]]``:
    it is advanced from output time to output time by ``exp(A delta)``, one
    matrix exponential per distinct increment ``delta`` (one on a uniform
    grid), so the only error is the round-off of the products (no
    truncation error; any damping, proportional or not).

    Parameters
    ----------
    system : SecondOrderSystem
        Must have constant ``K`` and no load.
    counter : FlopCounter, optional
        Charged under ``category`` (decomposition at construction, then per
        evaluated time).
    """

    def __init__(self, system: SecondOrderSystem, counter: FlopCounter | None = None,
                 category: str = "full") -> None:
        if not system.time_invariant or not system.load_free:
            raise ValueError(
                "system must have constant stiffness and no load for exact propagation, "
                f"got {system!r}"
            )
        self.system, self.counter, self.category = system, counter, category
        n = system.n
        mass = as_dense(system.mass)
        stiffness = as_dense(system.stiffness_at(system.t0))
        self.damped = system.damped
        self.symmetric = symmetry_defect(stiffness) <= SYMMETRY_TOL and not self.damped
        if self.damped:
            damping = as_dense(system.damping)
            coupling = -system.mass_factor.solve(np.hstack([stiffness, damping]))
            self.first_order = np.block([[np.zeros((n, n)), np.eye(n)], [coupling]])
            # exp(A delta) by increment delta; A is constant, so restarts of the system share them.
            self._steps: dict[float, np.ndarray] = system.shared("first_order_exponentials", dict)[0]
            self._cursor = (0.0, np.concatenate([system.u0, system.v0]))
            work = system.mass_factor.solve_flops(2 * n)
        elif self.symmetric:
            symmetric = 0.5 * (stiffness + stiffness.T)
            # K and M are constant: every restart of the same system shares one decomposition.
            (self.eigenvalues, self.modes), computed = system.shared(
                "generalized_eigh", lambda: la.eigh(symmetric, mass))
            self.eta0 = self.modes.T @ (mass @ system.u0)
            self.eta_dot0 = self.modes.T @ (mass @ system.v0)
            self.scale = max(np.max(np.abs(self.eigenvalues)), np.finfo(float).tiny)
            work = (flops.symmetric_eig(n) if computed else 0.0) + 4 * flops.dense_matvec(n, n)
        else:
            self.first_order = np.block(
                [[np.zeros((n, n)), np.eye(n)], [-la.solve(mass, stiffness), np.zeros((n, n))]]
            )
            work = flops.dense_lu(n) + flops.dense_solve(n, n)
        self.work = work
        _charge(counter, category, work)

    def __call__(self, times) -> Trajectory:
        """The response at ``times`` (s), non-decreasing, not before ``t0``."""
        system = self.system
        times = check_times(times, system.t0)
        n, n_t = system.n, times.size
        elapsed = times - system.t0
        if self.damped:
            states, work = self._advance(elapsed)
            u, v = states[:n], states[n:]
            a = self.first_order[n:] @ states
            work += flops.dense_matmat(n, 2 * n, n_t)
        elif self.symmetric:
            position, velocity = _modal_closed_form(
                self.eigenvalues, self.eta0, self.eta_dot0, elapsed, self.scale)
            u = self.modes @ position
            v = self.modes @ velocity
            a = -(self.modes * self.eigenvalues) @ position
            work = 3 * flops.dense_matmat(n, n, n_t)
        else:
            y0 = np.concatenate([system.u0, system.v0])
            states = np.empty((2 * n, n_t))
            for j, tau in enumerate(elapsed):
                states[:, j] = la.expm(self.first_order * tau) @ y0
            u, v = states[:n], states[n:]
            a = self.first_order[n:, :n] @ u
            work = (n_t * (flops.matrix_exponential(2 * n) + flops.dense_matvec(2 * n, 2 * n))
                    + flops.dense_matmat(n, n, n_t))
        check_finite(u, v, "propagate_exact")
        _charge(self.counter, self.category, work)
        self.work += work
        return Trajectory(times, u, v, a, "exact", work)

    def _advance(self, elapsed: np.ndarray) -> tuple[np.ndarray, float]:
        """First-order states at ``elapsed`` times after ``t0`` (damped systems), and their flops.

        Steps on from the last state computed (from ``t0`` again if a time lies before it).
        """
        size = self.first_order.shape[0]
        last, state = self._cursor
        if elapsed.size and elapsed[0] < last:
            last, state = 0.0, np.concatenate([self.system.u0, self.system.v0])
        states = np.empty((size, elapsed.size))
        work = 0.0
        for j, tau in enumerate(elapsed):
            delta = float(tau - last)
            if delta > 0:
                # Increments equal to round-off share one exponential.
                key = float(f"{delta:.12e}")
                if key not in self._steps:
                    self._steps[key] = la.expm(self.first_order * delta)
                    work += flops.matrix_exponential(size)
                state = self._steps[key] @ state
                work += flops.dense_matvec(size, size)
                last = float(tau)
            states[:, j] = state
        self._cursor = (last, state)
        return states, work


def propagate_exact(
    system: SecondOrderSystem,
    times,
    counter: FlopCounter | None = None,
    category: str = "full",
) -> Trajectory:
    """Exact response of a constant-coefficient, load-free system at ``times``.

    See :class:`ExactPropagator`.

    Parameters
    ----------
    system : SecondOrderSystem
        Must have constant ``K`` and no load.
    times : array_like
        Output times (s), non-decreasing, not before ``system.t0``.
    counter : FlopCounter, optional
        Charged under ``category``.

    Returns
    -------
    Trajectory
        With accelerations; ``flops`` includes the decomposition.

    Examples
    --------
    >>> import numpy as np
    >>> system = SecondOrderSystem(np.eye(1), np.array([[4.0]]), u0=[1.0])
    >>> float(propagate_exact(system, [np.pi / 2]).u[0, 0])  # cos(2 t)
    -1.0
    """
    propagator = ExactPropagator(system, counter, category)
    trajectory = propagator(times)
    return Trajectory(trajectory.t, trajectory.u, trajectory.v, trajectory.a, "exact",
                      propagator.work)


def _modal_closed_form(eigenvalues, eta0, eta_dot0, elapsed, scale):
    """Modal coordinates and their rates at ``elapsed`` times (n x n_t)."""
    tau = elapsed[None, :]
    omega = np.sqrt(np.abs(eigenvalues))[:, None]
    position = np.empty((eigenvalues.size, elapsed.size))
    velocity = np.empty_like(position)
    zero = np.abs(eigenvalues) <= 1e-14 * scale
    positive = (eigenvalues > 0) & ~zero
    negative = (eigenvalues < 0) & ~zero
    e0, ed0 = eta0[:, None], eta_dot0[:, None]
    for mask, cos, sin, sign in (
        (positive, np.cos, np.sin, -1.0),
        (negative, np.cosh, np.sinh, 1.0),
    ):
        if np.any(mask):
            w = omega[mask]
            phase = w * tau
            position[mask] = e0[mask] * cos(phase) + ed0[mask] / w * sin(phase)
            velocity[mask] = sign * e0[mask] * w * sin(phase) + ed0[mask] * cos(phase)
    if np.any(zero):
        position[zero] = e0[zero] + ed0[zero] * tau
        velocity[zero] = np.broadcast_to(ed0[zero], (int(zero.sum()), elapsed.size))
    return position, velocity


def _jacobian(system: SecondOrderSystem):
    """Jacobian ``[[0, I], [-M^{-1} K(t), -M^{-1} C]]`` of the first-order form."""
    n = system.n
    mass = system.mass
    diagonal_mass = sp.issparse(mass) and mass.nnz == n and np.all(mass.diagonal() != 0)
    damping = system.damping
    if damping is not None:  # constant: M^{-1} C once
        damping_block = (-sp.diags(1.0 / mass.diagonal()) @ sp.csr_matrix(damping) if diagonal_mass
                         else -system.mass_factor.solve(as_dense(damping)))

    def jac(t, y):
        stiffness = system.stiffness_at(t)
        if diagonal_mass:
            coupling = -sp.diags(1.0 / mass.diagonal()) @ sp.csr_matrix(stiffness)
            lower_right = None if damping is None else damping_block
            return sp.bmat([[None, sp.eye(n)], [coupling, lower_right]], format="csc")
        coupling = -system.mass_factor.solve(as_dense(stiffness))
        lower_right = np.zeros((n, n)) if damping is None else damping_block
        return np.block([[np.zeros((n, n)), np.eye(n)], [coupling, lower_right]])

    return jac


def integrate_adaptive(
    system: SecondOrderSystem,
    times,
    method: str = "DOP853",
    rtol: float = IVP_RTOL,
    atol: float | None = None,
    atol_relative: float = IVP_ATOL_RELATIVE,
    dense_output: bool = False,
    counter: FlopCounter | None = None,
    category: str = "full",
):
    """Adaptive integration of the first-order form with ``solve_ivp``.

    Integrates ``y = [u, v]``, ``y' = [v, M^{-1}(p(t) - K(t) u)]`` from
    ``system.t0`` to ``times[-1]``.

    Parameters
    ----------
    system : SecondOrderSystem
    times : array_like
        Output times (s), non-decreasing, not before ``system.t0``.
    method : {"DOP853", "RK45", "Radau", "BDF", "LSODA"}
        ``solve_ivp`` method. Implicit ones get the analytic Jacobian.
    rtol : float
        Relative tolerance, > 0.
    atol : float or array_like of shape (2 n,), optional
        Absolute tolerance (displacements first, then velocities). If not given it is set *relative to the
        solution*: ``atol_relative`` times the largest ``|u|`` (for the
        displacement components) and the largest ``|v|`` (for the
        velocities) found by a first pass at ``rtol = 1e-6``. This is the
        error control ``docs/methods.md`` asks of snapshot segments, whose
        magnitude is not known in advance (1e-5 m from rest).
    atol_relative : float
        See ``atol``.
    dense_output : bool
        Also return the ``OdeSolution`` (second return value).

    Returns
    -------
    Trajectory, or (Trajectory, OdeSolution) if ``dense_output``
        With accelerations ``M^{-1}(p - K u)`` at the output times. Flops
        count every right-hand-side evaluation (both passes), Jacobians and
        LU factorisations.

    Raises
    ------
    ValueError
        For bad arguments.
    RuntimeError
        If ``solve_ivp`` fails.
    FloatingPointError
        If the run blows up (a state or a right-hand side that is not finite).
    """
    atol = _checked_ivp_arguments(system, method, rtol, atol, atol_relative)
    times = check_times(times, system.t0)
    n = system.n
    t_span = (system.t0, float(times[-1]))
    y0 = np.concatenate([system.u0, system.v0])
    rhs_work = system.acceleration_flops() + flops.vector_op(n)
    rhs = first_order_rhs(system)
    options = {}
    if method in ("Radau", "BDF", "LSODA"):
        options["jac"] = _jacobian(system)
    work = 0.0

    if t_span[1] == t_span[0]:
        u = np.repeat(system.u0[:, None], times.size, axis=1)
        v = np.repeat(system.v0[:, None], times.size, axis=1)
        solution = None
        nfev = 0
    else:
        try:  # a solve inside the run that meets an overflowed state raises FloatingPointError: name the run
            if atol is None:
                atol_vector = _relative_atol(
                    system, rhs, t_span, times, method, options, atol_relative, n
                )
                work += atol_vector[1] * rhs_work
                atol_vector = atol_vector[0]
            else:
                atol_vector = atol
            result = solve_ivp(
                rhs, t_span, y0, method=method, t_eval=times, rtol=rtol, atol=atol_vector,
                dense_output=dense_output, **options,
            )
        except FloatingPointError as error:
            raise FloatingPointError(f"solve_ivp ({method}): {error}") from error
        if not result.success:
            raise RuntimeError(f"solve_ivp ({method}) failed: {result.message}")
        nfev = int(result.nfev)
        work += nfev * rhs_work + _implicit_work(result, n)
        u, v = result.y[:n], result.y[n:]
        solution = result.sol
    check_finite(u, v, f"solve_ivp ({method})")
    a = np.column_stack([system.acceleration(t, u[:, j], v[:, j]) for j, t in enumerate(times)])
    work += times.size * system.acceleration_flops()
    _charge(counter, category, work)
    trajectory = Trajectory(times, u, v, a, method, work, nfev)
    if dense_output:
        return trajectory, solution
    return trajectory


IVP_METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")


def _checked_ivp_arguments(system: SecondOrderSystem, method: str, rtol: float, atol, atol_relative: float):
    """``atol`` as an array (or None) after checking the arguments of :func:`integrate_adaptive` (``ValueError``)."""
    if method not in IVP_METHODS:
        raise ValueError(f"method must be one of {IVP_METHODS}, got {method!r}")
    if not (np.isfinite(rtol) and rtol > 0):
        raise ValueError(f"rtol must be a positive number, got {rtol}")
    if atol is not None:
        atol = np.asarray(atol, dtype=float)
        if atol.shape not in ((), (2 * system.n,)) or not np.all(np.isfinite(atol) & (atol > 0)):
            raise ValueError(
                f"atol must be a positive number or {2 * system.n} positive numbers, got {atol}"
            )
    if not (np.isfinite(atol_relative) and atol_relative > 0):
        raise ValueError(f"atol_relative must be a positive number, got {atol_relative}")
    return atol


def first_order_rhs(system: SecondOrderSystem) -> Callable[[float, np.ndarray], np.ndarray]:
    """The first-order right-hand side ``y' = [v, a(t, u, v)]`` of ``system`` for ``y = [u, v]``."""
    n = system.n

    def rhs(t, y):
        return np.concatenate([y[n:], system.acceleration(t, y[:n], y[n:])])

    return rhs


def _implicit_work(result, n: int) -> float:
    """Flops of Jacobians and LU factorisations of an implicit solve_ivp run."""
    return result.njev * flops.dense_matmat(n, n, n) + result.nlu * flops.dense_lu(2 * n)


def _relative_atol(system, rhs, t_span, times, method, options, atol_relative, n):
    """First pass at loose tolerance to size the absolute tolerance.

    Returns ``(atol_vector, nfev_first_pass)``.
    """
    span = t_span[1] - t_span[0]
    a0 = system.acceleration(system.t0, system.u0, system.v0)
    scale_u = max(np.max(np.abs(system.u0)), np.max(np.abs(system.v0)) * span,
                  np.max(np.abs(a0)) * span**2 / 2)
    scale_v = max(np.max(np.abs(system.v0)), np.max(np.abs(a0)) * span)
    if scale_u == 0 and scale_v == 0:
        # At rest under a load that starts at zero (e.g. a sine): the size the load gives the
        # acceleration over the span (no scale at all would make the first pass crawl).
        zero = np.zeros(n)
        a_load = max(np.max(np.abs(system.acceleration(t, zero, zero)))
                     for t in np.linspace(t_span[0], t_span[1], 17))
        scale_u, scale_v = a_load * span**2 / 2, a_load * span
    if scale_u == 0 and scale_v == 0:
        scale_u = scale_v = 1e-30
    scale_u = scale_u or scale_v * span
    scale_v = scale_v or scale_u / span
    first_atol = np.concatenate([np.full(n, 1e-8 * scale_u), np.full(n, 1e-8 * scale_v)])
    probe_times = np.union1d(times, np.linspace(t_span[0], t_span[1], 17))
    first = solve_ivp(rhs, t_span, np.concatenate([system.u0, system.v0]), method=method,
                      t_eval=probe_times, rtol=1e-6, atol=first_atol, **options)
    if not first.success:
        raise RuntimeError(f"solve_ivp ({method}) failed in the tolerance pass: {first.message}")
    peak_u = np.max(np.abs(first.y[:n])) or scale_u
    peak_v = np.max(np.abs(first.y[n:])) or scale_v
    atol_vector = np.concatenate(
        [np.full(n, atol_relative * peak_u), np.full(n, atol_relative * peak_v)]
    )
    return atol_vector, int(first.nfev)


def relative_atol(system: SecondOrderSystem, t_end: float, atol_relative: float = IVP_ATOL_RELATIVE,
                  counter: FlopCounter | None = None, category: str = "full") -> np.ndarray:
    """Absolute tolerances sized to the solution, from a loose first pass to ``t_end``.

    ``atol_relative`` times the largest ``|u|`` (displacement components)
    and ``|v|`` (velocity components) of a DOP853 run at ``rtol = 1e-6``;
    the rule :func:`integrate_adaptive` applies when no ``atol`` is given.
    Returns a vector of length ``2 n``.
    """
    n = system.n
    atol_vector, nfev = _relative_atol(system, first_order_rhs(system), (system.t0, float(t_end)),
                                       np.array([float(t_end)]), "DOP853", {}, atol_relative, n)
    _charge(counter, category, nfev * (system.acceleration_flops() + flops.vector_op(n)))
    return atol_vector


def march(system: SecondOrderSystem, times, rtol: float = REDUCED_RTOL, atol=None,
          counter: FlopCounter | None = None, category: str = "solve", batch: int = 1):
    """Step through the output ``times``, yielding the samples as they are reached.

    A generator of :class:`Trajectory` pieces (with accelerations) that
    together cover ``times``: one piece per DOP853 step that passes output
    times (the step's dense output evaluated there), or one per time for a
    constant load-free system (exact propagation). The caller may stop early
    (``close()`` or ``break``); only the steps taken are charged. Same error
    control as :func:`integrate_adaptive` with the same ``atol``.
    Exact propagation yields ``batch`` times at a time.

    Parameters
    ----------
    system : SecondOrderSystem
    times : array_like
        Output times (s), non-decreasing, not before ``system.t0``.
    rtol : float
        Relative tolerance of DOP853.
    atol : float or array_like of shape (2 n,)
        Absolute tolerance (required unless the propagation is exact); see
        :func:`relative_atol`.
    """
    times = check_times(times, system.t0)
    if system.time_invariant and system.load_free:
        propagator = ExactPropagator(system, counter, category)
        for j in range(0, times.size, batch):
            yield propagator(times[j:j + batch])
        return
    if atol is None:
        raise ValueError("atol is required to march a system that is not propagated exactly")
    n = system.n
    rhs_work = system.acceleration_flops() + flops.vector_op(n)
    rhs = first_order_rhs(system)

    def piece(sample_times, states):
        u, v = states[:n], states[n:]
        check_finite(u, v, "march (DOP853)")
        a = np.column_stack([system.acceleration(float(t), u[:, j], v[:, j])
                             for j, t in enumerate(sample_times)])
        _charge(counter, category, sample_times.size * system.acceleration_flops())
        return Trajectory(sample_times, u, v, a, "DOP853", 0.0)

    y0 = np.concatenate([system.u0, system.v0])
    index = int(np.searchsorted(times, system.t0, side="right"))
    if index:
        yield piece(times[:index], np.repeat(y0[:, None], index, axis=1))
    if index == times.size:
        return
    solver = DOP853(rhs, system.t0, y0, float(times[-1]), rtol=rtol, atol=atol)
    charged = 0
    while index < times.size:
        message = solver.step()
        if solver.status == "failed":
            raise RuntimeError(f"DOP853 failed: {message}")
        _charge(counter, category, (solver.nfev - charged) * rhs_work)
        charged = solver.nfev
        stop = times.size if solver.status == "finished" else int(
            np.searchsorted(times, solver.t, side="right"))
        if stop > index:
            yield piece(times[index:stop], solver.dense_output()(times[index:stop]))
            index = stop


def integrate(system: SecondOrderSystem, times, rtol: float, atol_relative: float, atol=None,
              counter: FlopCounter | None = None, category: str = "full",
              integration: str = "dop853") -> Trajectory:
    """The most accurate integrator that applies to ``system``.

    Exact propagation for a constant load-free system, otherwise DOP853 at
    ``rtol`` (absolute tolerance ``atol``, or ``atol_relative`` times the
    solution's size), or with ``integration="gauss"`` Gauss--Legendre
    collocation (:func:`~reducedbasis.collocation.collocate`, its defaults;
    ``rtol`` and ``atol`` are then not used).
    """
    if integration not in INTEGRATIONS:
        raise ValueError(f"integration must be one of {INTEGRATIONS}, got {integration!r}")
    if system.time_invariant and system.load_free:
        return propagate_exact(system, times, counter=counter, category=category)
    if integration == "gauss":
        return collocate(system, times, counter=counter, category=category)
    return integrate_adaptive(system, times, method="DOP853", rtol=rtol, atol=atol,
                              atol_relative=atol_relative, counter=counter, category=category)
