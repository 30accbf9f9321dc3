"""Basis updates driven by a requested error: rebuild when the error bound would exceed the target.

:func:`simulate_controlled` marches each window's reduced system sample by
sample and carries the energy-norm error bound of
:mod:`reducedbasis.error_estimate` along: at every output sample the
residual ``rho`` of the unreduced equations at the reduced solution and the
bound ``B(t)``. A user asks for ``||e(t)||_E <= target`` over the whole run
(:func:`energy_target` turns a target on an output, e.g. the tip, into one).
What a window has let through stays (the bound is carried across updates). Two rules
decide when to rebuild (never sooner than ``t_min`` after the last update):

- ``"extrapolate"``: as soon as the bound, extrapolated to the end of the
  run at its current rate ``r(t)`` (the smaller of the two bounds' rates,
  :meth:`~reducedbasis.error_estimate.BoundCarrier.rate`),
  ``(B(t) + r(t) (t_end - t)) exp(kappa(t) (t_end - t) / 2)``, exceeds the target;
- ``"budget"``: as soon as the bound would cross, within the next
  ``t_min``, the budget line that grows evenly from the start error
  ``B(t0)`` to the target at ``t_end``:
  ``B(t) + r(t) t_min > B(t0) + (target - B(t0)) (t + t_min - t0) / (t_end - t0)``.

With ``m_max`` the basis also grows: at each update that comes within
``t_grow`` of the last one (the cadence barely keeps up; default
``3 t_min``) its size doubles, up to ``m_max`` (with ``m_max <= 2 m``: the
switch to ``m_max`` at the first such update; with ``m_max = n``: the size
chosen by the controller). A window whose bound
exceeds the target before an update is allowed is cut back to its first
step, and the bases grow from there (the only update sooner than
``t_min``): what the window let through in one step stays, not what it let
through until ``t_min``. (The growth rule chosen on the tuning
set of ``reducedbasis_studies.error_control``: the switch to ``m_max`` over
growing by one or two vectors at each such update, rule "budget": 66 % of
its grown cases within 1.2x the cheapest fixed schedule's flops, against
47 % and 53 %, the same targets met; ``t_grow``, rule "extrapolate",
``t_min`` = 0.05 s: 76 % at ``t_grow = t_min``, 87 % at ``2 t_min``, 89 % at
``3 t_min`` and ``4 t_min``, the same targets met; with the cut back, at
``t_grow = 3 t_min``: 95 % within 1.2x (89 % without) and every target met
(95 % without).)

With ``t_shrink`` a grown window that goes that long without an update
ends there and the next has half its size, at least ``m`` (chosen on the
tuning set: never; each shrink costs an update a basis of n <= 8 does not
repay, ``docs/methods.md``).

With ``period`` instead of a target it rebuilds every ``period`` (a fixed
schedule with the same integration, so that the two cost the same per step).

With ``restart="corrected"`` each window after the first starts from the
reduced state plus its quasi-static correction
(:mod:`reducedbasis.static_correction`); the bound carries the jump. It
removes the lag whose release at updates loosens the bound on large cranes,
and errs more where the error is not quasi-static (the tuning set's choice:
``"reduced"``; ``docs/methods.md``, "Corrected restarts").

With ``companion=True`` the carried bound is also capped, at every sample,
by the hierarchical bound of a companion run with two more vectors
(:mod:`reducedbasis.companion`): tighter where the companion catches most of
the error, at 2.6 times the bound's work (held-out median).

The guarantee is that of the bound: ``B(t)`` is an upper bound of the error
(up to the sampling of the residual on the grid), so a run whose bound stays
below the target meets it. The price is the bound's pessimism
(``docs/methods.md``, "Error bound").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .bound_terms import BoundTerms
from .bound_trigger import BoundTrigger, GrowingBasis
from .choices import ESTIMATORS, RESTARTS, RULES
from .companion import CompanionTrack
from .error_estimate import check_bound_assumptions, output_factor
from .grid import TimeGrid
from .integrators import Trajectory
from .projected_residual import projectable, same_bound_projected
from .run_options import RunOptions
from .static_correction import StaticCorrection
from .systems import SecondOrderSystem
from .tolerances import T_GROW_FACTOR
from .window_march import Stepwise
from .windows import ReducedRun, check_run_arguments, run_windows

__all__ = ["ControlledRun", "ESTIMATORS", "RESTARTS", "RULES", "T_GROW_FACTOR", "default_estimator",
           "simulate_controlled", "energy_target", "largest_output_factor"]

@dataclass(frozen=True)
class ControlledRun:
    """A reduced run with its error bound.

    Attributes
    ----------
    run : ReducedRun
    bound : ndarray, shape (n_t,)
        Upper bound of ``||e(t)||_E`` on the grid.
    residual : ndarray, shape (n_t,)
        ``||rho(t)||_{M^-1}`` of the window owning each sample.
    target : float
        The requested bound (``inf`` for a fixed period).
    estimate_flops : float
        The part of ``run.solve_flops`` spent on the bound (residuals, their
        quasi-static parts, the Gronwall factor).
    estimator : {"projected", "integral", "direct"}
        How the bound was formed (:func:`simulate_controlled`).
    restart : {"reduced", "corrected"}
        What each window after the first started from (:func:`simulate_controlled`).
    """

    run: ReducedRun
    bound: np.ndarray
    residual: np.ndarray
    target: float
    estimate_flops: float
    estimator: str = "direct"
    restart: str = "reduced"

    @property
    def sizes(self) -> tuple[int, ...]:
        """The basis size of each window (they grow with ``m_max``)."""
        return tuple(int(window.basis.shape[1]) for window in self.run.windows)

    @property
    def updates(self) -> int:
        """Number of basis updates after the first basis."""
        return len(self.run.windows) - 1


def largest_output_factor(system: SecondOrderSystem, rows, times=None) -> float:
    """``max_t sqrt(lambda_max(Y K(t)^-1 Y^T))`` over ``times`` (s).

    Each term is an :func:`~reducedbasis.error_estimate.output_factor`; the
    output ``||Y u||`` errs by at most this times the energy norm of the
    error. ``times`` is required for a time-varying ``K`` (the output grid of
    the run); a constant one takes ``t0`` alone.

    Raises
    ------
    ValueError
        For a time-varying ``K`` without ``times``.
    """
    if system.time_invariant:
        times = [system.t0]
    elif times is None:
        raise ValueError("times are required for a time-varying K (the output factor changes with t)")
    return max(output_factor(system, rows, float(t)) for t in np.asarray(times).ravel())


def energy_target(system: SecondOrderSystem, rows, output_target: float, times=None) -> float:
    """The energy-norm target that bounds the output ``||Y u||`` error by ``output_target``.

    ``output_target / largest_output_factor(system, rows, times)``.

    Raises
    ------
    ValueError
        For a target that is not a positive number, or a time-varying ``K`` without ``times``.
    """
    if not (np.isfinite(output_target) and output_target > 0):
        raise ValueError(f"output_target must be a positive number, got {output_target!r}")
    return float(output_target) / largest_output_factor(system, rows, times)


def simulate_controlled(
    system: SecondOrderSystem,
    method: str,
    m: int,
    grid: TimeGrid,
    target: float | None = None,
    t_min: float | None = None,
    period: float | None = None,
    rule: str = "extrapolate",
    *,
    m_max: int | None = None,
    companion: bool = False,
    t_grow: float | None = None,
    t_shrink: float | None = None,
    estimator: str | None = None,
    restart: str = "reduced",
    segment_integrator: Callable[..., Trajectory] | None = None,
    reduced_integrator=None,
    **options,
) -> ControlledRun:
    """A reduced run that keeps its energy-norm error bound within ``target`` (module docstring).

    Parameters
    ----------
    system, method, m, grid :
        As for :func:`~reducedbasis.windows.simulate_reduced` (reduced start,
        restarted bases).
    target : float, optional
        Requested bound of ``||e(t)||_E`` over the run (sqrt(J)), > 0.
    t_min : float, optional
        Least interval between updates (s), a positive whole multiple of
        ``grid.step``; required with ``target``. (With ``m_max``, a window
        cut back comes sooner: module docstring.)
    period : float, optional
        Instead of ``target``: rebuild every ``period`` (s).
    rule : {"extrapolate", "budget"}
        When a ``target`` run rebuilds (module docstring).
    m_max : int, optional
        With ``target``: at each update that comes within ``t_grow`` of the
        last one (the schedule alone barely keeps the bound within the target
        at this size) the size of the bases doubles, up to ``m_max`` or the
        largest size below it whose candidates are independent
        (``BasisRankError``); a window whose bound exceeds the target before
        ``t_min`` is cut back to its first step and the next has twice its
        size. Default: ``m`` throughout.
    t_grow : float, optional
        With ``m_max``: an update that comes at most ``t_grow`` (s) after the
        last one doubles the size; a whole multiple of ``grid.step``,
        from ``t_min`` to the run's length. Default ``3 t_min``.
    t_shrink : float, optional
        With ``m_max``: a window above ``m`` vectors that has gone
        ``t_shrink`` (s) without an update ends there, and the next has
        half its size (at least ``m``); a whole multiple of ``grid.step``,
        longer than ``t_grow``. Default: never (module docstring: the tuning
        set).
    companion : bool
        Sharpen the bound with a companion run of
        :func:`~reducedbasis.error_estimate.companion_size` vectors marched
        beside each window (:class:`~reducedbasis.companion.CompanionTrack`;
        the hierarchical bound). Its work is the bound's.
    estimator : {"projected", "integral", "direct"}, optional
        How the bound is formed: ``"projected"``, from quantities projected
        once per window, ``O(r^2)`` per sample for the ``r`` affine directions
        of the residual and none of order ``n``
        (:mod:`reducedbasis.projected_residual`; the Gronwall rate on the
        active DOF, :mod:`reducedbasis.active_growth`); ``"integral"``, the
        same without the quasi-static part (the residual integral alone,
        cheaper); ``"direct"``, products and solves of order ``n`` at every
        sample (``docs/methods.md``, "Error bound"). ``"projected"`` gives the
        direct form's bound but for round-off where
        :func:`~reducedbasis.projected_residual.same_bound_projected`; elsewhere
        (matrix terms, non-symmetric rank-one terms, derivative callables) the
        residual integral alone, as ``"integral"`` does everywhere.
        Default: :func:`default_estimator`.
    restart : {"reduced", "corrected"}
        What each window after the first starts from, and builds its basis
        from: the reduced state at the update (the paper's restart), or that
        state plus its quasi-static correction ``(s, s')``,
        ``s = K(t)^-1 rho``: the bound's own quasi-static part at the
        update sample (no work of its own), or, where the bound does not
        split the error (``"integral"``), one residual sample of order ``n``
        per update (:mod:`reducedbasis.static_correction`), charged to the
        basis work. The bound carries the error's jump at the update either way.
    segment_integrator : callable, optional
        As for :func:`~reducedbasis.windows.simulate_reduced`: what steps the
        restarted snapshot segments (e.g.
        :func:`~reducedbasis.fixed_step_windows.fixed_step_segments`, for a
        stiff system DOP853 would crawl through). The companion's too.
    reduced_integrator : optional
        What marches each window's reduced system (and the companion's) step
        by step: an object with ``pieces(model, times, counter)`` and
        ``whole = False``, e.g.
        :func:`~reducedbasis.fixed_step_windows.fixed_step_windows`' (the
        ``reduced_integrator`` of :func:`~reducedbasis.windows.simulate_reduced`
        too). Default DOP853 (:class:`~reducedbasis.window_march.Stepwise`).
    **options
        The fields of :class:`~reducedbasis.run_options.RunOptions` (``dt``,
        ``form``, ``tol``, ``basis_options``, ``rtol``, ``atol_relative``,
        ``snapshot_rtol``, ``snapshot_atol_relative``).

    Raises
    ------
    ValueError
        Naming the argument: neither or both of ``target`` and ``period``, a
        bad value, or the arguments :func:`~reducedbasis.windows.simulate_reduced` checks;
        ``restart = "corrected"`` for a system without the derivatives of ``K(t)`` and ``p(t)``.
    """
    options = RunOptions(**options)
    check_run_arguments(system, method, m, grid, options.form, "restart", options.dt, None, "reduced")
    check_bound_assumptions(system)
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    if not isinstance(companion, (bool, np.bool_)):
        raise ValueError(f"companion must be True or False, got {companion!r}")
    min_samples, every, grow_samples = _schedule_samples(grid, target, t_min, period, t_grow)
    shrink_samples = _shrink_samples(grid, t_shrink, grow_samples, m_max)
    m = int(m)
    if m_max is not None:
        if target is None:
            raise ValueError(f"m_max = {m_max!r} applies to a target run, not to a fixed period")
        if not (isinstance(m_max, (int, np.integer)) and m <= m_max <= system.n):
            raise ValueError(f"m_max must be a whole number from m = {m} to n = {system.n}, got {m_max!r}")
    builder_options = options.builder_options
    if segment_integrator is not None:
        builder_options["snapshot_integrator"] = segment_integrator
    if reduced_integrator is not None and (getattr(reduced_integrator, "whole", None) is not False
                                      or not callable(getattr(reduced_integrator, "pieces", None))):
        raise ValueError(f"reduced_integrator must march step by step (pieces(model, times, counter), whole = False), "
                         f"got {reduced_integrator!r}")
    estimator = _estimator(system, estimator)
    if restart not in RESTARTS:
        raise ValueError(f"restart must be one of {RESTARTS}, got {restart!r}")
    correction = StaticCorrection(system, options.form) if restart == "corrected" else None
    bases = GrowingBasis(system, method, m, m if m_max is None else int(m_max), builder_options)
    terms = BoundTerms(system, estimator, options.form)
    track = None
    if companion:
        track = CompanionTrack(system, method, grid, options.form, terms, options.rtol, options.atol_relative,
                               builder_options, reduced_integrator)
    trigger = BoundTrigger(system, grid, terms, target, rule, (min_samples, grow_samples, every, shrink_samples),
                           bases, track, correction)
    # the absolute tolerance is sized over the run (both schedules alike), again when the basis grows
    integrator = reduced_integrator
    if integrator is None:
        integrator = Stepwise(options.rtol, options.atol_relative, float(grid.times[-1]))
    u_out, v_out, records = run_windows(system, grid, options.form, bases, integrator, trigger, 0, method,
                                        restart_state=trigger.restart_state)
    run = ReducedRun.from_windows(grid, u_out, v_out, records, method, m, options,
                                  period if period is not None else t_min)
    return ControlledRun(run, trigger.bound, trigger.residual, float("inf") if target is None else float(target),
                         trigger.estimate_flops, estimator, restart)


def default_estimator(system: SecondOrderSystem) -> str:
    """The estimator :func:`simulate_controlled` uses unless told: the direct form's bound at the least cost.

    ``"projected"`` where it forms the same bound as the direct form
    (:func:`~reducedbasis.projected_residual.projectable`, and the quasi-static
    part projected with it: a constant ``K`` or rank-one terms alone), else
    ``"direct"`` (a callable ``K(t)`` or ``p(t)``; matrix terms, e.g. the
    space crane's, whose quasi-static part the projection leaves out).
    """
    return "projected" if projectable(system) and same_bound_projected(system) else "direct"


def _estimator(system: SecondOrderSystem, estimator: str | None) -> str:
    """The estimator asked for, or the default for ``system``, checked (:func:`simulate_controlled`)."""
    if estimator is None:
        return default_estimator(system)
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {ESTIMATORS}, got {estimator!r}")
    if estimator != "direct" and not projectable(system):
        raise ValueError(f"estimator = {estimator!r} needs a constant or affine K and a zero, constant or affine "
                         f"load (reducedbasis.projected_residual.projectable), got {system!r}; use 'direct'")
    return estimator


def _shrink_samples(grid: TimeGrid, t_shrink, grow_samples: int, m_max) -> int | None:
    """``t_shrink`` in grid samples (None: never), checked: longer than ``t_grow``, with ``m_max``."""
    if t_shrink is None:
        return None
    if m_max is None:
        raise ValueError(f"t_shrink = {t_shrink!r} applies to a growing basis (m_max), not to a kept size")
    samples = grid.count(t_shrink, "t_shrink")
    if not grow_samples < samples <= grid.samples:
        raise ValueError(f"t_shrink must be longer than t_grow = {float(grid.times[grow_samples] - grid.times[0])!r} s "
                         f"and not longer than the run, got {t_shrink!r}")
    return samples


def _schedule_samples(grid: TimeGrid, target, t_min, period, t_grow) -> tuple[int, int | None, int]:
    """``t_min``, the fixed period (None for a target run) and ``t_grow`` in grid samples, checked."""
    if (target is None) == (period is None):
        raise ValueError(f"give target or period, not both or neither (target={target!r}, period={period!r})")
    if target is not None:
        if not (np.isfinite(target) and target > 0):
            raise ValueError(f"target must be a positive number, got {target!r}")
        if t_min is None:
            raise ValueError("t_min is required with target")
        min_samples = grid.count(t_min, "t_min")
        if min_samples < 1 or min_samples > grid.samples:
            raise ValueError(f"t_min must be positive and not longer than the run, got {t_min!r}")
        every = None
    else:
        if t_min is not None:
            raise ValueError(f"t_min = {t_min!r} applies to a target run, not to a fixed period")
        every = grid.count(period, "period")
        if every < 1 or every > grid.samples:
            raise ValueError(f"period must be positive and not longer than the run, got {period!r}")
        min_samples = every
    if t_grow is None:
        return min_samples, every, min(T_GROW_FACTOR * min_samples, grid.samples)
    if target is None:
        raise ValueError(f"t_grow = {t_grow!r} applies to a target run, not to a fixed period")
    grow_samples = grid.count(t_grow, "t_grow")
    if not min_samples <= grow_samples <= grid.samples:
        raise ValueError(f"t_grow must be from t_min = {t_min!r} to the run's length, got {t_grow!r}")
    return min_samples, every, grow_samples
