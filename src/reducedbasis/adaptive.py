"""Residual-triggered basis updates: rebuild the basis when it stops fitting.

The paper updates the basis on a clock (every ``T``) and shows (Eqs. 7-10)
that the reduced solution is the unreduced system's response to only the
in-basis part of the load. Here the basis is rebuilt when the *residual* of
the unreduced equations at the reduced solution grows too large.

The indicator (:func:`residual_indicator`) at a grid time ``t`` is::

    rho(t) = p(t) - M Q c''(t) - C Q c'(t) - K(t) Q c(t)
    eta(t) = ||rho||_{M^-1} / (||p||_{M^-1} + ||K Q c||_{M^-1}),
    ||x||_{M^-1} = sqrt(x^T M^{-1} x).

Relation to the true error ``e = u - Q c``: subtracting the reduced from the
unreduced equations gives ``M e'' + C e' + K(t) e = rho(t)`` (``C = 0`` without
damping), so the error is the
unreduced system's response to the residual force (plus the state-transfer
error at the last update). ``rho`` is the cause of the error, not the error
itself: the error follows it with the lag of the structure's response and
keeps what it accumulated when ``rho`` falls again. For the free-vibration
spring-mass chain the out-of-basis load ``(I - P) M^{-1} p`` is zero, but
``rho`` is not: it holds the inertial and elastic forces the basis cannot
represent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import flops
from .flops import FlopCounter
from .integrators import Trajectory
from .projection import ReducedModel
from .run_options import RunOptions
from .systems import SecondOrderSystem
from .window_march import Cut, Stepwise
from .windows import ReducedRun, TimeGrid, basis_builder, check_run_arguments, run_windows

__all__ = ["ResidualIndicator", "ResidualTrigger", "residual_indicator", "simulate_adaptive", "AdaptiveRun"]


class ResidualIndicator:
    """Relative residual ``eta(t)`` of the unreduced equations at the reduced solution.

    Set up once per basis (window); call it on pieces of the reduced
    trajectory.

    Parameters
    ----------
    system : SecondOrderSystem
        The unreduced system.
    model : ReducedModel
        The projected system and its orthonormal basis ``Q``.
    counter : FlopCounter, optional
        Charged under ``"solve"``, for the set-up and for every evaluation.

    Notes
    -----
    Cost, by the flop model. Set-up: ``M Q`` and, for constant ``K``,
    ``B = [M Q, K Q]`` and ``W = M^{-1} B`` (``2 m`` solves with the factors
    of ``M``). Per grid time, constant ``K``: ``8 n m`` for ``B z``, ``W z``
    (``z = [c'', c]``) and a few dot products -- comparable to
    reconstructing ``Q c`` and ``Q c'``; time-varying ``K``: one product with
    ``K(t)``, ``4 n m`` for ``Q c`` and ``(M Q) c''``, three solves with
    ``M`` -- about one unreduced right-hand-side evaluation per checked
    sample (not per integrator step). ``||x||^2_{M^-1}`` is computed as
    ``x . (M^{-1} x)`` of two accurately formed vectors, so ``eta`` is zero
    to round-off when the basis holds the exact solution.
    """

    def __init__(self, system: SecondOrderSystem, model: ReducedModel,
                 counter: FlopCounter | None = None) -> None:
        self.system, self.model, self.counter = system, model, counter
        basis = model.basis
        n, m = basis.shape
        factor = system.mass_factor
        self.mass_basis = system.mass @ basis
        work = flops.matvec(system.mass, m)
        if system.time_invariant:
            stiffness = system.stiffness_at(system.t0)
            self.stiffness_basis = stiffness @ basis
            self.inertial_weighted = factor.solve(self.mass_basis)
            self.elastic_weighted = factor.solve(self.stiffness_basis)
            work += flops.matvec(stiffness, m) + factor.solve_flops(2 * m)
        if system.damped:
            self.damping_basis = system.damping @ basis
            work += flops.matvec(system.damping, m)
            if system.time_invariant:
                self.damping_weighted = factor.solve(self.damping_basis)
                work += factor.solve_flops(m)
        self._charge(work)

    def _charge(self, amount: float) -> None:
        if self.counter is not None:
            self.counter.add("solve", amount)

    def __call__(self, reduced: Trajectory) -> np.ndarray:
        """``eta`` at each time of ``reduced`` (coordinates ``c`` with ``c''``).

        Zero where both ``p`` and ``K Q c`` vanish.
        """
        if reduced.a is None:
            raise ValueError("reduced must carry accelerations (reduced.a)")
        system, basis = self.system, self.model.basis
        n, m = basis.shape
        k = reduced.t.size
        factor = system.mass_factor
        if system.time_invariant:
            elastic = self.stiffness_basis @ reduced.u
            elastic_weighted = self.elastic_weighted @ reduced.u
            residual = -(self.mass_basis @ reduced.a) - elastic
            residual_weighted = -(self.inertial_weighted @ reduced.a) - elastic_weighted
            work = 4 * flops.dense_matmat(n, m, k)
            if system.damped:
                residual = residual - self.damping_basis @ reduced.v
                residual_weighted = residual_weighted - self.damping_weighted @ reduced.v
                work += 2 * flops.dense_matmat(n, m, k) + flops.vector_op(n, 2 * k)
            load = weighted_load = None
            if not system.load_free:
                load = np.column_stack([system.load_at(float(t)) for t in reduced.t])
                weighted_load = factor.solve(load)
                residual = residual + load
                residual_weighted = residual_weighted + weighted_load
                work += factor.solve_flops(k) + flops.vector_op(n, 2 * k)
        else:
            displacement = basis @ reduced.u
            elastic = np.empty((n, k))
            work = 0.0
            for j, t in enumerate(reduced.t):  # (affine terms: K(t) Q c without assembling K(t))
                elastic[:, j] = system.stiffness_apply(float(t), displacement[:, j])
            work += k * system.stiffness_apply_flops
            load = np.column_stack([system.load_at(float(t)) for t in reduced.t])
            residual = load - self.mass_basis @ reduced.a - elastic
            if system.damped:
                residual = residual - self.damping_basis @ reduced.v
                work += flops.dense_matmat(n, m, k) + flops.vector_op(n, k)
            weighted = factor.solve(np.hstack([residual, load, elastic]))
            residual_weighted, weighted_load, elastic_weighted = np.split(weighted, 3, axis=1)
            work += (2 * flops.dense_matmat(n, m, k) + factor.solve_flops(3 * k)
                     + flops.vector_op(n, 2 * k))
        scale = _weighted_norm(elastic, elastic_weighted)
        if load is not None:
            scale = scale + _weighted_norm(load, weighted_load)
        work += flops.vector_op(n, 3 * k)
        self._charge(work)
        return np.divide(_weighted_norm(residual, residual_weighted), scale, out=np.zeros(k),
                         where=scale > 0)


def _weighted_norm(vectors: np.ndarray, weighted: np.ndarray) -> np.ndarray:
    """``sqrt(x . M^{-1} x)`` per column, from ``x`` and ``M^{-1} x``."""
    return np.sqrt(np.maximum(np.sum(vectors * weighted, axis=0), 0.0))


def residual_indicator(system: SecondOrderSystem, model: ReducedModel, reduced: Trajectory,
                       counter: FlopCounter | None = None) -> np.ndarray:
    """``eta`` at each time of ``reduced``: :class:`ResidualIndicator` set up and called once.

    Examples
    --------
    >>> import numpy as np
    >>> from reducedbasis.integrators import propagate_exact
    >>> from reducedbasis.models.spring_mass import spring_mass_system
    >>> from reducedbasis.projection import project
    >>> system = spring_mass_system()
    >>> model = project(system, np.eye(7))  # the whole space: no residual
    >>> eta = residual_indicator(system, model, propagate_exact(model.system, [0.0, 0.5]))
    >>> bool(np.all(eta < 1e-13))
    True
    """
    return ResidualIndicator(system, model, counter)(reduced)


@dataclass(frozen=True)
class AdaptiveRun:
    """An adaptively scheduled reduced run.

    Attributes
    ----------
    run : ReducedRun
        The reconstructed response and the window records (``run.T`` is
        ``t_min``, the shortest interval allowed).
    indicator_times : ndarray
        Grid times at which the indicator was evaluated (s).
    indicator : ndarray
        ``eta`` there (at an update time: the new window's value).
    tolerance : float
        Update when ``eta`` exceeds this.
    t_min, t_check : float
        Least time between updates, and spacing of the indicator checks (s).
    """

    run: ReducedRun
    indicator_times: np.ndarray
    indicator: np.ndarray
    tolerance: float
    t_min: float
    t_check: float

    @property
    def updates(self) -> int:
        """Number of basis updates after the first basis."""
        return len(self.run.windows) - 1

    @property
    def update_times(self) -> list[float]:
        """Times of the updates (s)."""
        return [w.t0 for w in self.run.windows[1:]]


class ResidualTrigger:
    """Update at the first checked sample, ``min_samples`` or more after the last update, where ``eta > tolerance``.

    A trigger of :func:`~reducedbasis.window_march.march_window`: the
    indicator (:class:`ResidualIndicator`) is set up for each window and
    evaluated every ``check_samples`` from its first sample; every check
    up to the update is recorded (``checked_at``, ``checked_eta``).
    """

    def __init__(self, system: SecondOrderSystem, tolerance: float, min_samples: int, check_samples: int,
                 last: int) -> None:
        self.system, self.tolerance, self.last = system, tolerance, last
        self.min_samples, self.check_samples = min_samples, check_samples
        self.checked_at: list[int] = []
        self.checked_eta: list[float] = []

    def horizon(self, first: int) -> int:
        """The run's end: a window goes on until the indicator fires."""
        return self.last

    def open(self, index: int, first: int, begin: int, model: ReducedModel, counter: FlopCounter) -> None:
        """The window's indicator, charged to ``counter``."""
        self.first = first
        self.indicator = ResidualIndicator(self.system, model, counter)

    def inspect(self, piece: Trajectory, samples: np.ndarray) -> Cut:
        """Check the due samples of ``piece``; cut at the first that fires."""
        first = self.first
        due = (samples - first) % self.check_samples == 0
        cut = None
        if np.any(due):
            checked = Trajectory(piece.t[due], piece.u[:, due], piece.v[:, due], piece.a[:, due], piece.method, 0.0)
            eta = self.indicator(checked)
            if not np.all(np.isfinite(eta)):
                raise FloatingPointError(f"the residual indicator is not finite at t = {checked.t}")
            triggered = (samples[due] >= first + self.min_samples) & (eta > self.tolerance)
            keep_checks = eta.size if not np.any(triggered) else int(np.argmax(triggered)) + 1
            self.checked_at.extend(samples[due][:keep_checks].tolist())
            self.checked_eta.extend(eta[:keep_checks].tolist())
            if np.any(triggered):
                cut = int(samples[due][keep_checks - 1])
        keep = samples <= cut if cut is not None else np.ones(samples.size, bool)
        return Cut(keep, cut)

    def close(self, end: int, states) -> None:
        """Nothing to hand on."""

    def checks(self) -> tuple[np.ndarray, np.ndarray]:
        """The checked samples and ``eta`` there; at an update time the new window's value."""
        values = dict(zip(self.checked_at, self.checked_eta))
        indices = np.array(sorted(values), dtype=int)
        return indices, np.array([values[i] for i in indices])


def simulate_adaptive(
    system: SecondOrderSystem,
    method: str,
    m: int,
    grid: TimeGrid,
    tolerance: float,
    t_min: float,
    t_check: float | None = None,
    *,
    source: str = "restart",
    reference: Trajectory | None = None,
    start: str = "reduced",
    **options,
) -> AdaptiveRun:
    """Reduced run whose basis is rebuilt when the residual indicator says so.

    The basis is rebuilt at the first checked grid sample, at least ``t_min``
    after the last update, where ``eta > tolerance``
    (:func:`residual_indicator`, :class:`ResidualTrigger`), from the reduced
    state reached there (the state is carried as in
    :func:`~reducedbasis.windows.simulate_reduced`).
    The indicator is evaluated every ``t_check`` from each update on; its
    cost is charged to ``solve_flops``. The reduced system is marched step by
    step (:func:`~reducedbasis.integrators.march`), so no work is spent past
    an update.

    Parameters
    ----------
    system, method, m, grid, source, reference, start :
        As for :func:`~reducedbasis.windows.simulate_reduced`.
    tolerance : float
        Relative residual that triggers an update, >= 0 (``inf``: never).
    t_min : float
        Least interval between updates (s), a positive whole multiple of
        ``grid.step``.
    t_check : float, optional
        Spacing of the indicator checks (s), a positive whole multiple of
        ``grid.step`` dividing ``t_min``; every grid sample by default.
    **options
        The fields of :class:`~reducedbasis.run_options.RunOptions` (``dt``,
        ``form``, ``tol``, ``basis_options``, ``rtol``, ``atol_relative``,
        ``snapshot_rtol``, ``snapshot_atol_relative``).

    Returns
    -------
    AdaptiveRun

    Examples
    --------
    >>> from reducedbasis.models.spring_mass import spring_mass_system
    >>> result = simulate_adaptive(spring_mass_system(), "modal", 4, TimeGrid(0.005, 400),
    ...                            tolerance=float("inf"), t_min=0.1)
    >>> result.updates
    0
    """
    options = RunOptions(**options)
    check_run_arguments(system, method, m, grid, options.form, source, options.dt, reference, start)
    if np.isnan(tolerance) or tolerance < 0:
        raise ValueError(f"tolerance must be >= 0, got {tolerance}")
    min_samples = grid.count(t_min, "t_min")
    if min_samples < 1 or min_samples > grid.samples:
        raise ValueError(f"t_min must be positive and not longer than the run, got {t_min}")
    t_check = grid.step if t_check is None else t_check
    check_samples = grid.count(t_check, "t_check")
    if check_samples < 1 or min_samples % check_samples:
        raise ValueError(f"t_check must be positive and divide t_min = {t_min}, got {t_check}")
    build = basis_builder(system, method, int(m), source=source, reference=reference, **options.builder_options)
    times = grid.times
    # the absolute tolerance is sized once, on the first window's first t_min
    integrator = Stepwise(options.rtol, options.atol_relative, float(times[min_samples]), batch=check_samples)
    trigger = ResidualTrigger(system, tolerance, min_samples, check_samples, int(grid.samples))
    u_out, v_out, records = run_windows(system, grid, options.form, build, integrator, trigger, 0, method,
                                        start=start, source=source, reference=reference)
    run = ReducedRun.from_windows(grid, u_out, v_out, records, method, m, options, t_min, 0.0, source, start)
    indices, eta = trigger.checks()
    return AdaptiveRun(run, times[indices], eta, float(tolerance), float(t_min), float(t_check))
