"""The error bound as an update trigger, and the growing basis of a controlled run.

:class:`BoundTrigger` is the trigger of :func:`~reducedbasis.controlled.simulate_controlled`
in :func:`~reducedbasis.window_march.march_window`: it carries the bound
of :mod:`reducedbasis.error_estimate` sample by sample and ends a window by
the run's rule (``reducedbasis.controlled``, module docstring), or cuts it
back to its first step. :class:`GrowingBasis` builds each window's basis at
the size the trigger asks for.
"""

from __future__ import annotations

import numpy as np

from . import flops
from .bound_terms import BoundTerms
from .error_estimate import BoundCarrier
from .flops import FlopCounter
from .grid import TimeGrid
from .integrators import Trajectory
from .projection import ReducedModel
from .selector import BasisRankError
from .static_correction import StaticCorrection
from .systems import SecondOrderSystem
from .window_march import Cut
from .windows import basis_builder

__all__ = ["BoundTrigger", "GrowingBasis"]


class GrowingBasis:
    """The bases of a controlled run: ``m`` vectors, doubled by :meth:`grow`, halved by :meth:`shrink`.

    The size stays from ``m`` to ``largest``.

    A size beyond the independent candidates (``BasisRankError``) falls back
    one vector and stays the largest; at ``m`` itself the error is raised.
    Called as the ``build`` of :func:`~reducedbasis.windows.run_windows`.
    """

    def __init__(self, system: SecondOrderSystem, method: str, m: int, largest: int, builder_options: dict) -> None:
        self.system, self.method, self.m, self.builder_options = system, method, m, builder_options
        self.now, self.largest = m, largest
        self._builders: dict = {}

    def grow(self) -> None:
        """From the next window on, twice the size, at most the largest (the switch to it when that is within 2m)."""
        self.now = min(self.largest, 2 * self.now)

    def shrink(self) -> None:
        """From the next window on, half the size, at least the starting ``m``."""
        self.now = max(self.m, self.now // 2)

    def __call__(self, index, t0, t_start, u, v, counter):
        """The basis of window ``index`` (:func:`~reducedbasis.windows.basis_builder`) at the current size."""
        while True:
            size = self.now
            if size not in self._builders:
                self._builders[size] = basis_builder(self.system, self.method, size, **self.builder_options)
            try:
                return self._builders[size](index, t0, t_start, u, v, counter)
            except BasisRankError:
                if size == self.m:
                    raise
                self.now = self.largest = size - 1  # no independent candidates beyond: stop growing


class BoundTrigger:
    """Carry the error bound through each window and end it by the run's rule.

    Parameters
    ----------
    system : SecondOrderSystem
    grid : TimeGrid
    terms : BoundTerms
        The run's estimator and what it forms once, shared with the companion.
    target : float or None
        The requested bound (None: every ``period`` samples).
    rule : {"extrapolate", "budget"}
    samples : (int, int, int or None, int or None)
        ``t_min``, ``t_grow``, a fixed schedule's period (None with a
        ``target``) and ``t_shrink`` (None: never) in grid samples.
    bases : GrowingBasis
        Told to grow at an update within ``t_grow`` and at a cut back, to
        shrink at an update ``t_shrink`` or more after the last one.
    track : CompanionTrack or None
        The companion whose hierarchical bound caps the carried one.
    correction : StaticCorrection or None
        With one, each update hands the next window the reduced state plus
        its quasi-static correction (:meth:`restart_state`).

    Attributes
    ----------
    bound, residual : ndarray, shape (n_t,)
        The bound and ``||rho||_{M^-1}`` at each sample (of the window that owns it).
    estimate_flops : float
        The bound's work over the run (also charged to the windows' solve).
    """

    def __init__(self, system: SecondOrderSystem, grid: TimeGrid, terms: BoundTerms, target: float | None,
                 rule: str, samples: tuple[int, int, int | None, int | None], bases: GrowingBasis,
                 track, correction: StaticCorrection | None = None) -> None:
        self.system, self.terms, self.target, self.rule = system, terms, target, rule
        self.min_samples, self.grow_samples, self.period, self.shrink_samples = samples
        self.bases, self.track, self.correction = bases, track, correction
        self.times = grid.times
        self.last = int(grid.samples)
        self.t_end, self.t_first = float(self.times[-1]), float(self.times[0])
        self.horizon_time = float(self.times[self.min_samples] - self.times[0])
        self.residual = np.zeros(self.last + 1)
        self.bound = np.zeros(self.last + 1)
        self.carrier: BoundCarrier | None = None
        self.previous = None  # the state the last window ended with
        self.start_error = None
        self.estimate_flops = 0.0

    def horizon(self, first: int) -> int:
        """The run's end: a window goes on until the rule ends it."""
        return self.last

    def open(self, index: int, first: int, begin: int, model: ReducedModel, counter: FlopCounter) -> None:
        """Set up the window's residual, its start jump and the companion's window."""
        system = self.system
        self.estimate = estimate = FlopCounter()  # the bound's work, charged to the window's solve at its end
        if self.carrier is None:
            self.terms.set_up(estimate)
            self.carrier = self.terms.carrier(estimate)
        self.carrier.counter = estimate
        self.model, self.first, self.counter = model, first, counter
        u_start, v_start = model.reconstruct(model.system.u0), model.reconstruct(model.system.v0)
        u_before, v_before = (system.u0, system.v0) if self.previous is None else self.previous
        self.jump = (u_before - u_start, v_before - v_start)
        self.window = self.terms.window(model, estimate)
        self.size = model.basis.shape[1]
        if self.track is not None:
            self.track.open(index, first, self.size, estimate)
        self.can_grow = self.period is None and self.size < self.bases.largest
        self.can_shrink = self.period is None and self.shrink_samples is not None and self.size > self.bases.m
        self.first_step = None  # (residual samples, index, carried bound, reduced state) after the first step

    def _sample_bound(self, j: int, k: int, piece: Trajectory, evaluated) -> float:
        """The carried bound at sample ``j`` (the piece's ``k``-th), capped by the companion's."""
        t = float(self.times[j])
        if j == self.first:
            value = self.carrier.start(t, *self.jump, evaluated, k)
        else:
            value = self.carrier.step(t, evaluated, k)
        if self.track is not None and self.track.active:
            model = self.model
            u_here, v_here = model.reconstruct(piece.u[:, k]), model.reconstruct(piece.v[:, k])
            self.estimate.add("solve", 2 * flops.dense_matvec(self.system.n, self.size))
            value = self.carrier.cap(self.track.bound(int(j), u_here, v_here))
        return value

    def _triggered(self, j: int, value: float, evaluated, k: int) -> bool:
        """Whether the rule updates at sample ``j`` with the bound ``value`` there."""
        first = self.first
        due = j - first >= self.min_samples and j < self.last
        if self.period is not None:
            return due and (j - first) % self.period == 0
        t = float(self.times[j])
        rate, kappa = self.carrier.rate(evaluated, k), self.carrier.kappa
        if self.rule == "extrapolate":
            remaining = self.t_end - t
            projected = (value + rate * remaining) * np.exp(0.5 * kappa * remaining)
            return due and projected > self.target
        ahead = min(t + self.horizon_time, self.t_end)
        start_error = self.start_error
        line = start_error + (self.target - start_error) * (ahead - self.t_first) / (self.t_end - self.t_first)
        projected = (value + rate * (ahead - t)) * np.exp(0.5 * kappa * (ahead - t))
        return due and projected > line

    def inspect(self, piece: Trajectory, samples: np.ndarray) -> Cut:
        """Carry the bound through ``piece``; end the window by the rule, or cut it back."""
        first = self.first
        evaluated = self.window.evaluate(piece.t, piece.u, piece.v, piece.a)
        for k, j in enumerate(samples):
            value = self._sample_bound(j, k, piece, evaluated)
            if self.start_error is None:
                self.start_error = value
            if self.can_grow and j == first + 1 and j < self.last:
                self.first_step = (evaluated, k, self.carrier.snapshot(), _reduced_state(piece, k))
            if self.can_grow and self.first_step is not None and j - first < self.min_samples \
                    and value > self.target:
                # the target is lost before an update is allowed: grow from the first step
                self.ended, self.ended_at, carried, self.ended_state = self.first_step
                self.carrier.restore(carried)
                self.bases.grow()
                return Cut(slice(0, int(np.searchsorted(samples, first + 1, side="right"))), first + 1)
            self.residual[j], self.bound[j] = evaluated.rate[k], value
            triggered = self._triggered(j, value, evaluated, k)
            slack = self.can_shrink and j - first >= self.shrink_samples and j < self.last
            if triggered or slack or j == self.last:
                if triggered and self.period is None and j - first <= self.grow_samples:
                    self.bases.grow()  # an update this soon: the cadence barely keeps up
                elif slack:
                    self.bases.shrink()  # this long without an update: a smaller basis may do
                self.ended, self.ended_at, self.ended_state = evaluated, k, _reduced_state(piece, k)
                return Cut(slice(0, k + 1), int(j))
        return Cut(slice(0, samples.size))

    def close(self, end: int, states) -> None:
        """Charge the window's bound work, hand the bound on and keep the state at ``end``."""
        if self.track is not None:
            self.track.close(end)
        work = sum(self.estimate.totals.values())  # (the companion's bases included)
        self.counter.add("solve", work)
        self.estimate_flops += work
        self.carrier.hand_on(self.ended, self.ended_at)
        u, v = states.state(end - self.first)
        self.previous = (u.copy(), v.copy())

    def restart_state(self, u: np.ndarray, v: np.ndarray, counter: FlopCounter) -> tuple[np.ndarray, np.ndarray]:
        """The state the next window starts from: the ended window's ``(u, v)``, plus its correction if any.

        The correction is the bound's own quasi-static part at the update sample where the bound
        splits the error (its work already done); else formed directly, charged to ``counter``
        (the next window's update work, under ``"basis"``).
        """
        if self.correction is None:
            return u, v
        if self.ended.split:
            s, s_dot = self.ended.state(self.ended_at)
        else:
            work = FlopCounter()
            s, s_dot = self.correction(self.model, *self.ended_state, work)
            counter.add("basis", sum(work.totals.values()))
        return u + s, v + s_dot


def _reduced_state(piece: Trajectory, k: int) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """``(t, c, c', c'')`` of ``piece`` at its ``k``-th time."""
    return float(piece.t[k]), piece.u[:, k].copy(), piece.v[:, k].copy(), piece.a[:, k].copy()
