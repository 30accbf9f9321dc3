"""Basis updates driven by a requested error: rebuild when the error bound would exceed the target.

:func:`simulate_controlled` marches each window's reduced system sample by
sample and carries the energy-norm error bound of
:mod:`reducedbasis.error_estimate` along: at every output sample the
residual ``rho`` of the unreduced equations at the reduced solution and the
bound ``B(t)``. A user asks for ``||e(t)||_E <= target`` over the whole run
(:func:`energy_target` turns a target on an output, e.g. the tip, into one).
The bound never decreases: what a window has let through stays. Two rules
decide when to rebuild (never sooner than ``t_min`` after the last update):

- ``"extrapolate"``: as soon as the bound, extrapolated to the end of the
  run at the current residual, ``(B(t) + ||rho(t)||_{M^-1} (t_end - t))
  exp(kappa(t) (t_end - t) / 2)``, exceeds the target;
- ``"budget"``: as soon as the bound would cross, within the next
  ``t_min``, the budget line that grows evenly from the start error
  ``B(t0)`` to the target at ``t_end``:
  ``B(t) + ||rho(t)|| t_min > B(t0) + (target - B(t0)) (t + t_min - t0) / (t_end - t0)``.

With ``period`` instead of a target it rebuilds every ``period`` (a fixed
schedule with the same integration, so that the two cost the same per step).

The guarantee is that of the bound: ``B(t)`` is an upper bound of the error
(up to the sampling of the residual on the grid), so a run whose bound stays
below the target meets it. The price is the bound's pessimism
(``docs/methods.md``, "Error bound").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import flops
from .error_estimate import WindowResidual, _energy_norm, _kappa, check_bound_assumptions, output_factor
from .flops import FlopCounter
from .grid import TimeGrid
from .integrators import march, relative_atol
from .projection import ReducedModel
from .selector import DEFAULT_TOL
from .systems import SecondOrderSystem
from .tolerances import REDUCED_ATOL_RELATIVE, REDUCED_RTOL, SNAPSHOT_ATOL_RELATIVE, SNAPSHOT_RTOL
from .windows import ReducedRun, basis_builder, check_run_arguments, run_windows

__all__ = ["ControlledRun", "RULES", "simulate_controlled", "energy_target"]

#: The rules of a target run (module docstring).
RULES = ("extrapolate", "budget")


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
    """

    run: ReducedRun
    bound: np.ndarray
    residual: np.ndarray
    target: float

    @property
    def updates(self) -> int:
        """Number of basis updates after the first basis."""
        return len(self.run.windows) - 1


def energy_target(system: SecondOrderSystem, rows, output_target: float, times=None) -> float:
    """The energy-norm target that bounds the output ``||Y u||`` error by ``output_target``.

    ``output_target / max_t sqrt(lambda_max(Y K(t)^-1 Y^T))``
    (:func:`~reducedbasis.error_estimate.output_factor`), the maximum over
    ``times`` (s): required for a time-varying ``K`` (the output grid of the
    run), ``t0`` alone for a constant one.

    Raises
    ------
    ValueError
        For a target that is not a positive number, or a time-varying ``K`` without ``times``.
    """
    if not (np.isfinite(output_target) and output_target > 0):
        raise ValueError(f"output_target must be a positive number, got {output_target!r}")
    if times is None:
        if not system.time_invariant:
            raise ValueError("times are required for a time-varying K (the output factor changes with t)")
        times = [system.t0]
    return float(output_target) / max(output_factor(system, rows, float(t)) for t in np.asarray(times).ravel())


def simulate_controlled(
    system: SecondOrderSystem,
    method: str,
    m: int,
    grid: TimeGrid,
    target: float | None = None,
    t_min: float | None = None,
    period: float | None = None,
    rule: str = "extrapolate",
    dt: float | None = None,
    form: str = "standard",
    tol: float = DEFAULT_TOL,
    basis_options: dict | None = None,
    rtol: float = REDUCED_RTOL,
    atol_relative: float = REDUCED_ATOL_RELATIVE,
    snapshot_rtol: float = SNAPSHOT_RTOL,
    snapshot_atol_relative: float = SNAPSHOT_ATOL_RELATIVE,
) -> ControlledRun:
    """A reduced run that keeps its energy-norm error bound within ``target`` (module docstring).

    Parameters
    ----------
    system, method, m, grid, dt, form, tol, basis_options, rtol, atol_relative, snapshot_rtol,
    snapshot_atol_relative :
        As for :func:`~reducedbasis.windows.simulate_reduced` (reduced start,
        restarted bases).
    target : float, optional
        Requested bound of ``||e(t)||_E`` over the run (sqrt(J)), > 0.
    t_min : float, optional
        Least interval between updates (s), a positive whole multiple of
        ``grid.step``; required with ``target``.
    period : float, optional
        Instead of ``target``: rebuild every ``period`` (s).
    rule : {"extrapolate", "budget"}
        When a ``target`` run rebuilds (module docstring).

    Raises
    ------
    ValueError
        Naming the argument: neither or both of ``target`` and ``period``, a
        bad value, or the arguments :func:`~reducedbasis.windows.simulate_reduced` checks.
    """
    check_run_arguments(system, method, m, grid, form, "restart", dt, None, "reduced")
    check_bound_assumptions(system)
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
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
    m = int(m)
    build = basis_builder(system, method, m, dt=dt, tol=tol, basis_options=basis_options,
                          snapshot_rtol=snapshot_rtol, snapshot_atol_relative=snapshot_atol_relative)
    times = grid.times
    last = int(grid.samples)
    t_end = float(times[-1])
    residual = np.zeros(last + 1)
    bound = np.zeros(last + 1)
    state = {"bound": 0.0, "previous": None, "atol": None, "start_error": None}
    t_first = float(times[0])
    horizon = float(times[min_samples] - times[0])
    time_varying = not system.time_invariant

    def integrate_window(index: int, first: int, start: int, model: ReducedModel, counter: FlopCounter):
        exact = model.system.time_invariant and model.system.load_free
        if state["atol"] is None and not exact:  # sized once, over the run (both schedules alike)
            state["atol"] = relative_atol(model.system, t_end, atol_relative, counter, "solve")
        u_start, v_start = model.reconstruct(model.system.u0), model.reconstruct(model.system.v0)
        if state["previous"] is None:
            jump = _energy_norm(system, float(times[first]), system.u0 - u_start, system.v0 - v_start)
        else:
            u_before, v_before = state["previous"]
            jump = _energy_norm(system, float(times[first]), u_start - u_before, v_start - v_before)
        value = state["bound"] + jump
        if state["start_error"] is None:
            state["start_error"] = value
        window = WindowResidual(system, model.basis, counter)
        u_window = np.full((system.n, last + 1 - first), np.nan)
        v_window = np.full_like(u_window, np.nan)
        rate_before = kappa_before = None
        for piece in march(model.system, times[first:], rtol, state["atol"], counter, "solve", batch=1):
            samples = first + np.searchsorted(times[first:], piece.t - 1e-12 * grid.step)
            rates = window.residual_norms(piece.t, piece.u, piece.v, piece.a)
            cut = None
            for k, j in enumerate(samples):
                rate = float(rates[k])
                kappa = 0.0
                if time_varying:
                    kappa = _kappa(system, float(times[j]))
                    counter.add("solve", flops.symmetric_eig(system.n))  # the pencil (K'(t), K(t))
                if rate_before is not None:
                    h = float(times[j] - times[j - 1])
                    value = np.exp(0.5 * h * max(kappa, kappa_before)) * (value + h * max(rate, rate_before))
                rate_before, kappa_before = rate, kappa
                residual[j], bound[j] = rate, value
                due = j - first >= min_samples and j < last
                if every is not None:
                    triggered = due and (j - first) % every == 0
                elif rule == "extrapolate":
                    remaining = t_end - float(times[j])
                    projected = (value + rate * remaining) * np.exp(0.5 * kappa * remaining)
                    triggered = due and projected > target
                else:
                    ahead = min(float(times[j]) + horizon, t_end)
                    start_error = state["start_error"]
                    line = start_error + (target - start_error) * (ahead - t_first) / (t_end - t_first)
                    projected = (value + rate * (ahead - float(times[j]))) * np.exp(
                        0.5 * kappa * (ahead - float(times[j])))
                    triggered = due and projected > line
                if triggered or j == last:
                    cut = k
                    break
            keep = slice(0, samples.size if cut is None else cut + 1)
            span = samples[keep]
            u_window[:, span - first] = model.reconstruct(piece.u[:, keep])
            v_window[:, span - first] = model.reconstruct(piece.v[:, keep])
            counter.add("solve", 2 * flops.dense_matmat(system.n, m, span.size))
            if cut is not None:
                end = int(span[-1])
                state["bound"] = value
                state["previous"] = (u_window[:, end - first].copy(), v_window[:, end - first].copy())
                return end, u_window[:, : end - first + 1], v_window[:, : end - first + 1]
        raise RuntimeError("the reduced integration stopped before the end of the run")

    u_out, v_out, records = run_windows(system, grid, form, build, integrate_window, 0, method)
    run = ReducedRun(
        t=times, u=u_out, v=v_out, windows=tuple(records), method=method, m=m, form=form,
        T=float(period if period is not None else t_min), dt=None if dt is None else float(dt), backtrack=0.0,
        source="restart", basis_flops=sum(r.basis_flops for r in records),
        solve_flops=sum(r.solve_flops for r in records), start="reduced",
    )
    return ControlledRun(run, bound, residual, float("inf") if target is None else float(target))
