"""A companion run marched beside a controlled run, window by window, for the hierarchical bound.

The controller (:mod:`reducedbasis.controlled`) decides at every output
sample whether to rebuild, so the companion of
:func:`~reducedbasis.error_estimate.hierarchical_bound` cannot be run after
the fact: :class:`CompanionTrack` opens a companion window wherever the
controlled run opens one (the same update times), with
:func:`~reducedbasis.error_estimate.companion_size` vectors of the same
method built from the companion's own state, and marches it on demand up to
the sample the controller asks for. It carries the companion's own bound,
so that at each sample ``||w - u~||_E + B_w`` is an upper bound of the
controlled run's error. Everything it does is the bound's work.
"""

from __future__ import annotations

import numpy as np

from . import flops
from .bound_terms import BoundTerms
from .error_estimate import companion_size
from .flops import FlopCounter
from .grid import TimeGrid
from .integrators import march, relative_atol
from .projection import project
from .residual import energy_norm
from .selector import BasisRankError
from .systems import SecondOrderSystem
from .windows import basis_builder

__all__ = ["CompanionTrack"]


class CompanionTrack:
    """The companion's windows, opened and closed with the controlled run's.

    Parameters
    ----------
    system : SecondOrderSystem
    method : str
        The controlled run's basis method.
    grid : TimeGrid
    form : {"standard", "mass_normalized"}
    terms : BoundTerms
        The controlled run's estimator: the companion's bound is formed as the run's.
    rtol, atol_relative : float
        The reduced integration's tolerances (DOP853), as the controlled run's.
    builder_options : dict
        Keywords of :func:`~reducedbasis.windows.basis_builder` (``dt``, ``tol``, ...).
    reduced_integrator : optional
        The controlled run's stepwise integrator instead of DOP853 (its
        ``pieces(model, times, counter)``, e.g.
        :class:`~reducedbasis.fixed_step_windows.FixedStepWindows`).
    """

    def __init__(self, system: SecondOrderSystem, method: str, grid: TimeGrid, form: str, terms: BoundTerms,
                 rtol: float, atol_relative: float, builder_options: dict, reduced_integrator=None) -> None:
        self.system, self.method, self.grid, self.form = system, method, grid, form
        self.terms, self.rtol, self.atol_relative = terms, rtol, atol_relative
        self.builder_options, self.reduced_integrator = builder_options, reduced_integrator
        self.carrier = None  # made at the first window, once the run's terms are set up
        self.state = (system.u0, system.v0)  # the companion's state where its next window opens
        self._builders, self._atols = {}, {}
        self._samples: dict[int, tuple] = {}
        self._pieces = None
        self.active = True

    def _selection(self, index: int, t0: float, size: int, counter: FlopCounter):
        """The companion basis, from ``companion_size(size, n)`` vectors down to ``size + 1``; None if none."""
        u, v = self.state
        for wanted in range(companion_size(size, self.system.n), size, -1):
            if wanted not in self._builders:
                self._builders[wanted] = basis_builder(self.system, self.method, wanted, **self.builder_options)
            try:
                return self._builders[wanted](index, t0, t0, u, v, counter)
            except BasisRankError:
                continue
        return None

    def open(self, index: int, first: int, size: int, counter: FlopCounter) -> bool:
        """Open the companion's window at sample ``first`` beside a window of ``size`` vectors.

        Charges ``counter``. Returns False when no basis larger than ``size``
        has independent candidates: the companion then stops for the rest of
        the run (it has no state to go on from), and :meth:`bound` is inf.
        """
        self._close_pieces()
        if not self.active:
            return False
        if self.carrier is None:
            self.carrier = self.terms.carrier(counter)
        self.counter = self.carrier.counter = counter
        times = self.grid.times
        t0 = float(times[first])
        selection = self._selection(index, t0, size, counter)
        if selection is None:
            self.active = False
            return False
        u, v = self.state
        model = project(self.system, selection.orthonormal(counter), self.form, u0=u, v0=v, t0=t0, counter=counter)
        self.model, self.first, self.active = model, first, True
        self.jump = (u - model.reconstruct(model.system.u0), v - model.reconstruct(model.system.v0))
        self.window = self.terms.window(model, counter)
        self._samples = {}
        if self.reduced_integrator is not None:
            self._pieces = self.reduced_integrator.pieces(model, times[first:], counter)
            return True
        exact = model.system.time_invariant and model.system.load_free
        width = model.basis.shape[1]
        if not exact and width not in self._atols:  # sized once per size over the run, as the controlled run's
            self._atols[width] = relative_atol(model.system, float(times[-1]), self.atol_relative, counter, "solve")
        self._pieces = march(model.system, times[first:], self.rtol, self._atols.get(width), counter, "solve",
                             batch=1)
        return True

    def _advance(self) -> None:
        """March one more piece and carry the companion's bound through its samples."""
        piece = next(self._pieces)
        grid = self.grid
        samples = grid.sample_indices(piece.t, self.first)
        evaluated = self.window.evaluate(piece.t, piece.u, piece.v, piece.a)
        u, v = self.model.reconstruct(piece.u), self.model.reconstruct(piece.v)
        self.counter.add("solve", 2 * flops.dense_matmat(self.system.n, self.model.basis.shape[1], samples.size))
        for k, j in enumerate(samples):
            t = float(grid.times[j])
            if j == self.first:
                value = self.carrier.start(t, *self.jump, evaluated, k)
            else:
                value = self.carrier.step(t, evaluated, k)
            # (a DOP853 step may pass the sample the window ends at: close() goes back to it)
            self._samples[int(j)] = (u[:, k], v[:, k], value, evaluated, k, self.carrier.snapshot())

    def bound(self, j: int, u: np.ndarray, v: np.ndarray) -> float:
        """``||w - u~||_E + B_w`` at sample ``j`` for the controlled run's state ``(u, v)`` there (inf if inactive)."""
        if not self.active:
            return float("inf")
        while j not in self._samples:
            self._advance()
        companion_u, companion_v, value = self._samples[j][:3]
        system = self.system
        self.counter.add("solve", system.stiffness_apply_flops + flops.matvec(system.mass)
                         + flops.vector_op(system.n, 4))
        return energy_norm(system, float(self.grid.times[j]), companion_u - u, companion_v - v) + value

    def close(self, end: int) -> None:
        """Close the window at sample ``end`` (the controlled run's update or the run's end)."""
        if self.active:
            while end not in self._samples:
                self._advance()
            u, v, _, evaluated, k, carried = self._samples[end]
            self.carrier.restore(carried)
            self.carrier.hand_on(evaluated, k)
            self.state = (u.copy(), v.copy())
        self._close_pieces()
        self._samples = {}

    def _close_pieces(self) -> None:
        if self._pieces is not None:
            self._pieces.close()
            self._pieces = None
