"""The one window march: integrate a window's reduced system and cut it where a trigger says.

Every schedule of :mod:`reducedbasis.windows` (a fixed period),
:mod:`reducedbasis.adaptive` (the residual indicator) and
:mod:`reducedbasis.controlled` (the error bound) marches its windows
through :func:`march_window`, as ``solve_ivp`` runs to its ``events``:

- an *integrator* yields the window's reduced solution in pieces
  (:class:`WholeWindow`: one piece over the whole window, exactly propagated
  or by DOP853; :class:`Stepwise`: one piece per step of
  :func:`~reducedbasis.integrators.march`, so no work is spent past an
  update);
- a *trigger* says how far a window may go, opens it, inspects every piece
  and says how much of it the window keeps and where the window ends
  (:class:`Cut`), and closes the window (:class:`FixedPeriod` here, the
  residual and the bound triggers beside their schedules);
- the window's states are reconstructed as they come (``Q c``), or, with an
  output matrix ``C``, kept as coordinates and reconstructed only where asked
  (:class:`ReducedStates`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from . import flops
from .flops import FlopCounter
from .grid import TimeGrid
from .integrators import Trajectory, integrate, march, relative_atol
from .projection import ReducedModel

__all__ = ["Cut", "FixedPeriod", "FullStates", "ReducedStates", "Stepwise", "Trigger", "WholeWindow",
           "march_window"]


@dataclass(frozen=True)
class Cut:
    """What a trigger makes of one piece of a window's reduced solution.

    Attributes
    ----------
    keep : slice or ndarray of bool
        The piece's samples the window keeps.
    end : int or None
        The sample the window ends at (the next one starts there), if it ends in this piece.
    """

    keep: slice | np.ndarray
    end: int | None = None


#: Keep the whole piece and go on.
GO_ON = Cut(slice(None))


class Trigger(Protocol):
    """Decides where windows end (:func:`march_window`)."""

    def horizon(self, first: int) -> int:
        """The furthest sample a window that starts at sample ``first`` may reach."""

    def open(self, index: int, first: int, begin: int, model: ReducedModel, counter: FlopCounter) -> None:
        """Set up window ``index`` (owning samples from ``first``, solved from ``begin``)."""

    def inspect(self, piece: Trajectory, samples: np.ndarray) -> Cut:
        """What the window keeps of ``piece`` (at grid ``samples``) and whether it ends there."""

    def close(self, end: int, states) -> None:
        """The window ends at sample ``end``; ``states`` are its states from ``begin`` on."""


class FixedPeriod:
    """Rebuild every ``samples`` grid steps (the paper's fixed ``T``); the last window ends at ``last``."""

    def __init__(self, samples: int, last: int) -> None:
        self.samples, self.last = samples, last

    def horizon(self, first: int) -> int:
        """``samples`` after ``first``, or the run's end."""
        return min(first + self.samples, self.last)

    def open(self, index, first, begin, model, counter) -> None:
        """Nothing to set up."""

    def inspect(self, piece, samples) -> Cut:
        """Keep everything: the window ends at its furthest sample."""
        return GO_ON

    def close(self, end, states) -> None:
        """Nothing to hand on."""


class WholeWindow:
    """One piece over the whole window: exact propagation or DOP853, or the caller's integrator.

    Parameters
    ----------
    rtol, atol_relative : float
        DOP853's error control. The absolute tolerance is ``atol_relative``
        times the largest ``|c|`` and ``|c'|`` of the windows so far, which
        spares later windows the tolerance-sizing first pass of
        :func:`~reducedbasis.integrators.integrate_adaptive` (``Q`` is
        orthonormal, so coordinates keep the size of the deflections).
    reduced_integrator : callable, optional
        ``(model, times, counter) -> Trajectory`` instead (the ``reduced_integrator``
        of :func:`~reducedbasis.windows.simulate_reduced`).
    integration : {"dop853", "gauss"}
        The ``integration`` of :func:`~reducedbasis.integrators.integrate`
        (``"gauss"``: collocation, the tolerances unused).
    """

    def __init__(self, rtol: float, atol_relative: float,
                 reduced_integrator: Callable[..., Trajectory] | None = None, integration: str = "dop853") -> None:
        self.rtol, self.atol_relative, self.reduced_integrator = rtol, atol_relative, reduced_integrator
        self.integration = integration
        self.scale: tuple[float, float] | None = None  # largest |c|, |c'| so far

    #: The whole window comes in one piece.
    whole = True

    def pieces(self, model: ReducedModel, times: np.ndarray, counter: FlopCounter) -> Iterator[Trajectory]:
        """The reduced solution at ``times`` (s) in one piece, charged to ``counter``."""
        if self.reduced_integrator is not None:
            reduced = self.reduced_integrator(model, times, counter)
        else:
            atol = None
            if self.scale is not None and min(self.scale) > 0:
                n = model.system.n
                atol = np.concatenate([np.full(n, self.atol_relative * self.scale[0]),
                                       np.full(n, self.atol_relative * self.scale[1])])
            reduced = integrate(model.system, times, self.rtol, self.atol_relative, atol=atol, counter=counter,
                                category="solve", integration=self.integration)
        peaks = (float(np.max(np.abs(reduced.u))), float(np.max(np.abs(reduced.v))))
        self.scale = peaks if self.scale is None else (max(self.scale[0], peaks[0]), max(self.scale[1], peaks[1]))
        yield reduced


class Stepwise:
    """One piece per step of :func:`~reducedbasis.integrators.march` (DOP853 or exact propagation).

    Parameters
    ----------
    rtol, atol_relative : float
        DOP853's error control.
    atol_until : float
        The absolute tolerance is sized by
        :func:`~reducedbasis.integrators.relative_atol` up to this time (s):
        once, and again whenever the basis size changes.
    batch : int
        Samples per piece of exact propagation.
    """

    def __init__(self, rtol: float, atol_relative: float, atol_until: float, batch: int = 1) -> None:
        self.rtol, self.atol_relative, self.atol_until, self.batch = rtol, atol_relative, atol_until, batch
        self.atol: np.ndarray | None = None

    #: The window comes step by step.
    whole = False

    def pieces(self, model: ReducedModel, times: np.ndarray, counter: FlopCounter) -> Iterator[Trajectory]:
        """The reduced solution at ``times`` (s), step by step, charged to ``counter``."""
        system = model.system
        exact = system.time_invariant and system.load_free
        if not exact and (self.atol is None or self.atol.size != 2 * system.n):
            self.atol = relative_atol(system, self.atol_until, self.atol_relative, counter, "solve")
        return march(system, times, self.rtol, self.atol, counter, "solve", batch=self.batch)


class FullStates:
    """A window's reconstructed states ``u``, ``v`` (n, k): every sample in full."""

    def __init__(self, u: np.ndarray, v: np.ndarray) -> None:
        self.u, self.v = u, v

    def state(self, column: int) -> tuple[np.ndarray, np.ndarray]:
        """``u``, ``v`` (m, m/s) at the window's sample ``column``."""
        # A view, not a copy: BLAS rounds strided and contiguous vectors differently,
        # and the data files were computed with this layout.
        return self.u[:, column], self.v[:, column]

    def outputs(self, columns: slice) -> tuple[np.ndarray, np.ndarray]:
        """``u``, ``v`` at the window's samples ``columns``."""
        return self.u[:, columns], self.v[:, columns]


class ReducedStates:
    """A window's reduced solution, reconstructed only where asked.

    Full states ``Q c`` at single samples (the states carried to the next
    window and recorded at updates), and the outputs ``C Q c`` at every
    sample, with ``C Q`` formed once: no ``n x n_t`` array.

    Parameters
    ----------
    basis : ndarray, shape (n, m)
    output_basis : ndarray, shape (k, m)
        ``C Q``.
    c, c_dot : ndarray, shape (m, n_w)
        Reduced coordinates and their rates at the window's samples.
    """

    def __init__(self, basis: np.ndarray, output_basis: np.ndarray, c: np.ndarray, c_dot: np.ndarray) -> None:
        self.basis, self.output_basis, self.c, self.c_dot = basis, output_basis, c, c_dot

    def state(self, column: int) -> tuple[np.ndarray, np.ndarray]:
        """``Q c`` and ``Q c'`` (m, m/s) at the window's sample ``column``."""
        return self.basis @ self.c[:, column], self.basis @ self.c_dot[:, column]

    def outputs(self, columns: slice) -> tuple[np.ndarray, np.ndarray]:
        """``C Q c`` and ``C Q c'`` at the window's samples ``columns``."""
        return self.output_basis @ self.c[:, columns], self.output_basis @ self.c_dot[:, columns]


class _WindowStore:
    """The kept samples of a window, as they come: reconstructed, or (``output``) coordinates.

    ``whole``: the integrator yields the whole window in one piece, which is
    reconstructed at once; otherwise each piece is written into the window's
    columns as it comes (the layout the data files were computed with).
    """

    def __init__(self, model: ReducedModel, begin: int, horizon: int, counter: FlopCounter, whole: bool,
                 output: np.ndarray | None) -> None:
        self.model, self.begin, self.counter, self.whole, self.output = model, begin, counter, whole, output
        self.width = horizon + 1 - begin
        self.parts: list[tuple[np.ndarray, np.ndarray]] = []
        self.u = self.v = None

    def keep(self, span: np.ndarray, c: np.ndarray, c_dot: np.ndarray) -> None:
        """Keep the samples ``span`` with coordinates ``c``, ``c'``."""
        n, m = self.model.basis.shape
        if self.output is not None:
            self.parts.append((c, c_dot))
            return
        if self.whole:
            self.u, self.v = self.model.reconstruct(c), self.model.reconstruct(c_dot)
        else:
            if self.u is None:
                self.u = np.full((n, self.width), np.nan)
                self.v = np.full_like(self.u, np.nan)
            self.u[:, span - self.begin] = self.model.reconstruct(c)
            self.v[:, span - self.begin] = self.model.reconstruct(c_dot)
        self.counter.add("solve", 2 * flops.dense_matmat(n, m, span.size))

    def states(self, end: int) -> FullStates | ReducedStates:
        """The window's states at samples ``begin ... end``."""
        if self.output is None:
            stop = end - self.begin + 1
            return FullStates(self.u[:, :stop], self.v[:, :stop])
        n, m = self.model.basis.shape
        k = self.output.shape[0]
        c = np.hstack([part[0] for part in self.parts]) if len(self.parts) > 1 else self.parts[0][0]
        c_dot = np.hstack([part[1] for part in self.parts]) if len(self.parts) > 1 else self.parts[0][1]
        # C Q once, C Q c at every sample, Q c at the (at most three) samples the windows use
        self.counter.add("solve", flops.dense_matmat(k, n, m) + 2 * flops.dense_matmat(k, m, c.shape[1])
                         + 6 * flops.dense_matvec(n, m))
        return ReducedStates(self.model.basis, self.output @ self.model.basis, c, c_dot)


def march_window(grid: TimeGrid, index: int, first: int, begin: int, model: ReducedModel, counter: FlopCounter,
                 integrator, trigger: Trigger, output: np.ndarray | None = None) -> tuple[int, object]:
    """March window ``index`` from sample ``begin`` until ``trigger`` cuts it (module docstring).

    Parameters
    ----------
    grid : TimeGrid
    index, first, begin : int
        The window's number, its first owned sample, and the sample its
        reduced solution starts at (``first`` less the backtrack).
    model : ReducedModel
        The window's projected system, its initial state at ``grid.times[begin]``.
    counter : FlopCounter
        Charged under ``"solve"`` for the integration and the reconstruction.
    integrator : WholeWindow or Stepwise
    trigger : Trigger
    output : ndarray, shape (k, n), optional
        Keep the coordinates and reconstruct only the outputs ``C Q c`` (:class:`ReducedStates`).

    Returns
    -------
    end : int
        The sample the next window starts at (``grid.samples`` for the last window).
    states : FullStates or ReducedStates
        The window's states at samples ``begin ... end``.
    """
    horizon = trigger.horizon(first)
    pieces = integrator.pieces(model, grid.times[begin:horizon + 1], counter)
    trigger.open(index, first, begin, model, counter)
    store = _WindowStore(model, begin, horizon, counter, integrator.whole, output)
    for piece in pieces:
        samples = grid.sample_indices(piece.t, begin)
        cut = trigger.inspect(piece, samples)
        span = samples[cut.keep]
        store.keep(span, piece.u[:, cut.keep], piece.v[:, cut.keep])
        end = cut.end
        if end is None and span.size and span[-1] == horizon:
            end = horizon
        if end is not None:
            pieces.close()
            states = store.states(end)
            trigger.close(end, states)
            return end, states
    raise RuntimeError("the reduced integration stopped before the end of the window")
