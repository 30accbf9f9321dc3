"""Generalized-alpha integrators for the windowed reduced runs of a large or stiff system.

:func:`~reducedbasis.windows.simulate_reduced` integrates restarted snapshot
segments of the unreduced system and each window's reduced system with
exact propagation or DOP853 by default. Neither fits a large sparse
finite-element model: exact propagation diagonalises the dense pencil
(``O(n^3)``), and DOP853 is explicit, its step set by the highest frequency.
The two factories here give the ``segment_integrator`` and
``reduced_integrator`` of ``simulate_reduced`` (and the ``integrator`` of
:func:`~reducedbasis.bases.snapshots`) as fixed-step generalized-alpha runs:
one sparse factorisation per segment for the unreduced system (constant
``K``), ``m x m`` work per step for the reduced one; damping included.
Both may step another system of the same structure, through the operator
interface: the segments a fast evaluation of the unreduced system (e.g. an
:class:`~reducedbasis.affine.AffineSystem`) restarted at each segment's
state, the windows that system projected onto each window's basis
(:func:`reprojected`). The window integrator also steps a window piece by
piece, for the schedules that end a window where a trigger says (the
``reduced_integrator`` of :func:`~reducedbasis.controlled.simulate_controlled`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace

import numpy as np

from .fixed_step import generalized_alpha
from .flops import FlopCounter
from .grid import steps_in
from .integrators import Trajectory
from .projection import ReducedModel, project
from .tolerances import RHO_INF

__all__ = ["FixedStepWindows", "fixed_step_segments", "fixed_step_windows", "reprojected"]


def _check(step: float, rho_inf: float) -> None:
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"step must be a positive number (s), got {step!r}")
    if not (np.isfinite(rho_inf) and 0.0 <= rho_inf <= 1.0):
        raise ValueError(f"rho_inf must lie in [0, 1], got {rho_inf!r}")


def _check_times(times: np.ndarray, step: float, start: float | None = None) -> None:
    """``ValueError`` unless ``times`` are evenly spaced (and begin at ``start``, if given)."""
    spacing = np.diff(times)
    if start is not None and times.size and abs(float(times[0]) - start) > 1e-9 * max(1.0, abs(start)):
        raise ValueError(f"times[0] = {float(times[0])!r} s must be the window's start t0 = {start!r} s")
    if spacing.size and np.max(np.abs(spacing - spacing[0])) > 1e-9 * step:
        raise ValueError(f"times must be evenly spaced, got spacings from {spacing.min():g} to {spacing.max():g} s")


def fixed_step_segments(step: float, rho_inf: float = RHO_INF, system=None) -> Callable[..., Trajectory]:
    """Restarted snapshot segments by generalized-alpha with step ``step`` (s).

    Returns ``integrate(segment, times, counter)``: the unreduced ``segment``
    (restarted at its ``t0``) stepped to the snapshot ``times``, which must be
    whole multiples of ``step`` after ``t0`` and evenly spaced; displacements
    and velocities at ``times`` (not ``t0``), work charged under ``"basis"``.
    With ``system`` (the same ``M``, ``C``, ``K(t)``, ``p(t)`` behind the
    operator interface, with ``with_state``), that system is stepped from the
    segment's state instead.
    """
    _check(step, rho_inf)

    def integrate(segment, times, counter: FlopCounter | None) -> Trajectory:
        times = np.asarray(times, dtype=float)
        _check_times(times, step)
        every = steps_in(float(times[0]) - float(segment.t0), step, "segment step")
        if times.size > 1 and abs(float(times[1] - times[0]) - every * step) > 1e-9 * step:
            raise ValueError(f"times must be spaced like their first, {every} steps of {step:g} s after t0")
        stepped = segment if system is None else system.with_state(segment.u0, segment.v0, float(segment.t0))
        run = generalized_alpha(stepped, step, every * times.size, rho_inf=rho_inf, output_every=every,
                                counter=counter, category="basis", keep=("u", "v"))
        return Trajectory(run.t[1:], run.u[:, 1:], run.v[:, 1:], None, run.method, run.flops)

    return integrate


def fixed_step_windows(step: float, rho_inf: float = RHO_INF, batch: int = 1) -> "FixedStepWindows":
    """Each window's reduced system by generalized-alpha with step ``step`` (s): :class:`FixedStepWindows`."""
    return FixedStepWindows(step, rho_inf, batch)


class FixedStepWindows:
    """Each window's reduced system by generalized-alpha: whole, or ``batch`` output samples at a time.

    Called as ``integrate(model, times, counter)`` (the ``reduced_integrator``
    of :func:`~reducedbasis.windows.simulate_reduced`): ``model.system`` (a
    :class:`~reducedbasis.projection.ReducedModel`'s, starting at
    ``times[0]``) stepped over the evenly spaced ``times`` (spacing a whole
    multiple of ``step``); reduced coordinates and rates at ``times``, work
    charged under ``"solve"``.

    :meth:`pieces` yields the same run piece by piece, as
    :func:`~reducedbasis.window_march.march_window` asks of a stepwise
    integrator (the ``reduced_integrator`` of
    :func:`~reducedbasis.controlled.simulate_controlled`: no work past the
    sample a trigger ends the window at, up to ``batch - 1`` samples). Each
    piece restarts generalized-alpha from the displacement, velocity and
    acceleration its last step reached, so the pieces together are the whole
    run (up to round-off). The accelerations a piece carries are the reduced
    equations' own, ``M_r^-1 (f_r(t) - K_r(t) c - C_r c')``, as DOP853's are:
    the residual of the error bound is formed from them (generalized-alpha's
    own acceleration satisfies the equations at its shifted times only), so
    the bound is that of the reduced solution the steps sample, not of their
    time-discretisation error.

    Parameters
    ----------
    step : float
        Time step (s); the output spacing must be a whole multiple of it.
    rho_inf : float
        Spectral radius at infinity, in [0, 1].
    batch : int
        Output samples per piece, >= 1.
    """

    #: :meth:`pieces` yields the window step by step.
    whole = False

    def __init__(self, step: float, rho_inf: float = RHO_INF, batch: int = 1) -> None:
        _check(step, rho_inf)
        if not (isinstance(batch, (int, np.integer)) and batch >= 1):
            raise ValueError(f"batch must be a whole number >= 1, got {batch!r}")
        self.step, self.rho_inf, self.batch = step, rho_inf, int(batch)

    def __call__(self, model: ReducedModel, times, counter: FlopCounter | None) -> Trajectory:
        """The whole window at ``times`` (s) in one run."""
        step, rho_inf = self.step, self.rho_inf
        times, every = self._sampled(model, times)
        n_steps = every * (times.size - 1)
        if n_steps == 0:
            state = model.system
            return Trajectory(times, state.u0[:, None], state.v0[:, None], None, "generalized_alpha", 0.0)
        return generalized_alpha(model.system, step, n_steps, rho_inf=rho_inf, output_every=every,
                                 counter=counter, category="solve", keep=("u", "v"))

    def pieces(self, model: ReducedModel, times, counter: FlopCounter | None) -> Iterator[Trajectory]:
        """``model.system`` (starting at ``times[0]``) over the evenly spaced ``times`` (s), piece by piece."""
        times, every = self._sampled(model, times)
        system = model.system
        yield self._piece(system, times[:1], system.u0[:, None], system.v0[:, None], counter)
        a = None
        for first in range(1, times.size, self.batch):
            stop = min(first + self.batch, times.size)
            run = generalized_alpha(system, self.step, every * (stop - first), rho_inf=self.rho_inf,
                                    output_every=every, a0=a, counter=counter, category="solve",
                                    keep=("u", "v", "a"))
            yield self._piece(system, times[first:stop], run.u[:, 1:], run.v[:, 1:], counter)
            a = run.a[:, -1]
            system = system.with_state(run.u[:, -1], run.v[:, -1], float(times[stop - 1]))

    def _sampled(self, model: ReducedModel, times) -> tuple[np.ndarray, int]:
        """``times`` (s) checked (evenly spaced from the window's start), and the steps between samples."""
        times = np.asarray(times, dtype=float)
        _check_times(times, self.step, float(model.system.t0))
        return times, steps_in(float(times[1] - times[0]), self.step, "reduced step") if times.size > 1 else 1

    @staticmethod
    def _piece(system, times: np.ndarray, u: np.ndarray, v: np.ndarray, counter: FlopCounter | None) -> Trajectory:
        """The samples ``u``, ``v`` at ``times`` with the reduced equations' accelerations there."""
        a = np.column_stack([system.acceleration(float(t), u[:, j], v[:, j]) for j, t in enumerate(times)])
        if counter is not None:
            counter.add("solve", times.size * system.acceleration_flops())
        return Trajectory(times, u, v, a, "generalized_alpha", 0.0)


def reprojected(system, model: ReducedModel, t0: float, counter: FlopCounter | None = None) -> ReducedModel:
    """``model`` with ``system`` projected onto its basis, starting from ``model``'s state at ``t0`` (s).

    ``system`` has the unreduced structure ``model`` was projected from (e.g.
    its :class:`~reducedbasis.affine.AffineSystem`, whose projection is again
    affine: ``O(m^2)`` per step). ``model.basis`` is orthonormal (the
    projection's own), so no QR is charged; the projection is, to ``counter``
    under ``"solve"``.
    """
    reduced = project(system, model.basis, counter=counter).system
    return replace(model, system=reduced.with_state(model.system.u0, model.system.v0, float(t0)))
