"""The crane's own evaluation costs: ``K(q(t))``, ``p(t)`` and their derivatives.

The crane system evaluates ``K(q(t))`` and ``p(t)`` through their affine
decomposition (:func:`~reducedbasis.models.crane_affine.crane_affine_terms`):
``K(t) = K_c + sum_b k_b (R_b g_b(t))(R_b g_b(t))^T``, ``p(t) = P phi(t)``.
The package's counters (``basis_flops``, ``solve_flops``) charge the linear
algebra -- products with the affine pieces, solves, Gram-Schmidt,
projections. They do not charge evaluating the model's scalar functions
``g(t)``, ``phi(t)``, assembling ``K(t)`` as a matrix, or the Taylor series
behind ``K^(i)(t0)`` and ``p^(j)(t0)``, which is where path derivatives and
snapshots differ most for a time-varying system. Every run of this module
therefore goes through a metered copy of the crane that counts each of those
and the phase it belongs to -- ``basis`` (snapshot segments, ``K(t0)``,
``p(t0)`` and every derivative a basis asks for), ``solve`` (the reduced
system's ``g(t)``, ``phi(t)``) or ``full`` (the unreduced run) -- and charges
it by the model below, counting each real addition, multiplication,
division, square root, sine or cosine as one flop (a complex product 6, a
complex sum 2). ``J`` changing bars on ``|A|`` active DOF, ``G`` distinct
non-zero amplitudes, ``L = 2G`` load weights:

=========================================  ===================================
evaluation                                 flops
=========================================  ===================================
``g(t)``: ``e^{i theta_g}``, the changing  ``20 J + 10 (G + 1)``
bars' unit directions
``phi(t)``: ``(e^{i theta_g})''``          ``20 G``
``K(t)`` assembled as a matrix (beyond     ``nnz(K_c) + 2 |A| J (2 + |A|)``
``g``): copy ``K_c``, add the active block
``p(t)`` formed as a vector (beyond phi)   ``2 n L``
Taylor series of ``e^{i theta_g}`` to      ``(J'+1) + (G+1)((J'+1) + 4 J'(J'+1))``
order ``J'``
Taylor series of ``g g^T`` to order J'     ``8 (J'+1) J (G+1) + J (4 J'(J'+1) + 13 (J'+1))``
(``w = d / conj(d)``)
Taylor series of ``phi`` to order J'       ``4 (J'+1) G``
one ``K^(i)`` from the series              ``J (8 |A| + 4 |A|^2)``
one ``p^(j)`` from the series              ``2 n L``
=========================================  ===================================

The series are computed once per expansion time, to the highest order asked
there (the exponentials to ``max(load order + 2, stiffness order)``), and
shared by all the derivatives taken at that time; that is what an
implementation needs, whatever order the model's cache computes ahead.
Assemblies of ``K(t0)`` that ``ritz``, ``modal`` and ``guyan`` make (one per
window) are counted as ``solve``, since they go through the system itself;
every other attribution is exact.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np

from reducedbasis import flops
from reducedbasis.affine_terms import AffineLoad, AffineStiffness
from reducedbasis.models.crane import Crane
from reducedbasis.models.crane_affine import crane_affine_terms
from reducedbasis.systems import SecondOrderSystem

__all__ = ["PHASES", "ModelEvaluations", "evaluation_costs", "EvaluationMeter", "MeteredSystem"]

#: Phases an evaluation is charged to.
PHASES = ("full", "basis", "solve")


@dataclass
class ModelEvaluations:
    """Evaluations of the crane's ``K``, ``p`` and their derivatives in one phase.

    Attributes
    ----------
    stiffness, load : int
        Evaluations of ``K``'s scalar functions ``g(t)`` and of ``p``'s
        ``phi(t)`` (one per time).
    assemblies, load_vectors : int
        ``K(t)`` assembled as a matrix, ``p(t)`` formed as a vector (bases).
    stiffness_derivatives, load_derivatives : int
        Derivatives ``K^(i)`` (i >= 1) and ``p^(j)`` (j >= 1) taken.
    series : dict
        Per expansion time: ``[highest exponential order, highest stiffness order]``
        of the Taylor series needed there.
    """

    stiffness: int = 0
    load: int = 0
    assemblies: int = 0
    load_vectors: int = 0
    stiffness_derivatives: int = 0
    load_derivatives: int = 0
    series: dict[float, list[int]] = field(default_factory=dict)

    @property
    def max_order(self) -> int:
        """Highest derivative order of ``K`` or ``p`` asked for (0 if none)."""
        orders = [max(nodes - 2, stiffness) for nodes, stiffness in self.series.values()]
        return max(orders, default=0)

    def flops(self, crane: Crane) -> float:
        """Operations of these evaluations by the model of the module docstring."""
        costs = evaluation_costs(crane)
        total = (self.stiffness * costs["stiffness"] + self.load * costs["load"]
                 + self.assemblies * costs["assembly"] + self.load_vectors * costs["load_vector"]
                 + self.stiffness_derivatives * costs["stiffness_derivative"]
                 + self.load_derivatives * costs["load_derivative"])
        for exponential_order, stiffness_order in self.series.values():
            total += _series_flops(crane, exponential_order, stiffness_order)
        return float(total)


def _shape(crane: Crane) -> tuple[int, int, int, int]:
    """``(J, |A|, G, L)`` of the crane's affine terms."""
    stiffness, load = _terms(crane)
    groups = load.vectors.shape[1] // 2
    return stiffness.n_terms, stiffness.active.size, groups, load.vectors.shape[1]


@lru_cache(maxsize=8)
def _terms(crane: Crane) -> tuple[AffineStiffness, AffineLoad]:
    """The crane's affine terms, built once per crane (uncounted functions)."""
    return crane_affine_terms(crane)


def evaluation_costs(crane: Crane) -> dict[str, float]:
    """Flops of one evaluation of each kind (module docstring), from the crane's affine terms."""
    stiffness, load = _terms(crane)
    j, active, _, weights = _shape(crane)
    return {
        "stiffness": stiffness.directions_flops,
        "load": load.weights_flops,
        "assembly": float(stiffness.constant.nnz) + 2.0 * active * j * (2 + active),
        "load_vector": flops.dense_matvec(crane.n, weights),
        "stiffness_derivative": j * (8.0 * active + 4.0 * active**2),
        "load_derivative": flops.dense_matvec(crane.n, weights),
    }


def series_exp_flops(terms: int, count: int) -> float:
    """Flops of ``count`` complex Taylor series ``e^{i theta}`` with ``terms`` coefficients.

    The ``cos(pi t)`` series (``terms``) and, per series, the exponential
    recurrence: coefficient ``j`` costs ``j`` complex products and sums (8 flops).
    """
    return float(terms + count * (terms + 8.0 * terms * (terms - 1) / 2))


def _series_flops(crane: Crane, exponential_order: int, stiffness_order: int) -> float:
    """Flops of the Taylor series needed at one expansion time."""
    j, _, groups, _ = _shape(crane)
    order = max(exponential_order, stiffness_order)
    total = series_exp_flops(order + 1, groups + 1)
    if stiffness_order > 0:
        terms = stiffness_order + 1
        total += 8.0 * terms * j * (groups + 1) + j * (4.0 * stiffness_order * terms + 13.0 * terms)
    if exponential_order > 2:
        total += 4.0 * (exponential_order - 1) * groups
    return total


class EvaluationMeter:
    """Counts the crane's evaluations by phase (see the module docstring).

    Parameters
    ----------
    crane : Crane

    Attributes
    ----------
    phase : str
        Phase charged for evaluations made through the system itself
        (``"full"`` during the unreduced run, ``"solve"`` during reduced
        runs, ``None`` to not count).
    """

    def __init__(self, crane: Crane) -> None:
        self.crane = crane
        self.phase: str | None = None
        self._handed: weakref.WeakSet = weakref.WeakSet()  # terms given out, whose caches reset() clears
        self.reset()
        stiffness, load = _terms(crane)
        self._stiffness, self._load = stiffness, load

    def reset(self) -> None:
        """Start counting afresh; the terms forget their last ``g(t)``, ``phi(t)`` (evaluated and counted again)."""
        self.counts = {phase: ModelEvaluations() for phase in PHASES}
        for terms in self._handed:
            terms.clear_cache()

    def _current(self, phase: str | None) -> ModelEvaluations | None:
        return None if phase is None else self.counts[phase]

    def _need(self, counts: ModelEvaluations, t: float, exponentials: int, stiffness: int) -> None:
        orders = counts.series.setdefault(float(t), [0, 0])
        orders[0] = max(orders[0], exponentials)
        orders[1] = max(orders[1], stiffness)

    def terms(self, phase: str | None = "current") -> tuple[AffineStiffness, AffineLoad]:
        """The crane's affine terms, their scalar functions counted under ``phase``.

        ``"current"`` (the default) follows the meter's :attr:`phase` at each
        evaluation; derivatives are always counted under ``"basis"``.
        """
        def counts() -> ModelEvaluations | None:
            return self._current(self.phase if phase == "current" else phase)

        directions, weights = self._stiffness.directions, self._load.weights
        directions_many, weights_many = self._stiffness.directions_many, self._load.weights_many
        outer_series, weight_series = self._stiffness.outer_series, self._load.weight_series

        def counted_directions(t):
            if (c := counts()) is not None:
                c.stiffness += 1
            return directions(t)

        def counted_weights(t):
            if (c := counts()) is not None:
                c.load += 1
            return weights(t)

        def counted_directions_many(times):  # one evaluation per time, as time by time
            if (c := counts()) is not None:
                c.stiffness += len(times)
            return directions_many(times)

        def counted_weights_many(times):
            if (c := counts()) is not None:
                c.load += len(times)
            return weights_many(times)

        def counted_outer(t, order):
            basis = self.counts["basis"]
            basis.stiffness_derivatives += 1
            self._need(basis, t, 0, int(order))
            return outer_series(t, order)

        def counted_weight_series(t, order):
            basis = self.counts["basis"]
            basis.load_derivatives += 1
            self._need(basis, t, int(order) + 2, 0)
            return weight_series(t, order)

        stiffness = self._stiffness.with_functions(counted_directions, counted_outer, counted_directions_many
                                                   if directions_many is not None else None)
        load = self._load.with_functions(counted_weights, counted_weight_series, counted_weights_many
                                         if weights_many is not None else None)
        self._handed.update((stiffness, load))
        return stiffness, load

    def count_assembly(self, phase: str | None, stiffness: bool) -> None:
        """Count one ``K(t)`` matrix (``stiffness``) or ``p(t)`` vector formed under ``phase``."""
        counts = self._current(self.phase if phase == "current" else phase)
        if counts is not None:
            if stiffness:
                counts.assemblies += 1
            else:
                counts.load_vectors += 1

    def system(self) -> "MeteredSystem":
        """The crane's lower-partition system, evaluated through this meter."""
        return MeteredSystem(self)


class MeteredSystem(SecondOrderSystem):
    """``crane.system()`` whose evaluations an :class:`EvaluationMeter` counts.

    Evaluations made through the system (the scalar functions in every
    right-hand side, ``stiffness_at``, ``load_at``) go to the meter's current
    phase; derivatives (``stiffness_derivative_at``, ``load_derivative_at``,
    order 0 included) and every evaluation of a copy made by
    :meth:`with_state` (the restarted snapshot segments) go to ``"basis"``.
    """

    def __init__(self, meter: EvaluationMeter, phase: str | None = "current", t0: float = 0.0,
                 u0=None, v0=None, _mass_factor=None) -> None:
        self.meter = meter
        self._phase = phase
        crane = meter.crane
        stiffness, load = meter.terms(phase)
        super().__init__(crane.mass, stiffness, load, u0=np.zeros(crane.n) if u0 is None else u0,
                         v0=np.zeros(crane.n) if v0 is None else v0, t0=t0, _mass_factor=_mass_factor)

    def stiffness_at(self, t: float):
        """``K(q(t))`` (N/m) as a matrix, counted as one assembly."""
        self.meter.count_assembly(self._phase, stiffness=True)
        return super().stiffness_at(t)

    def load_at(self, t: float) -> np.ndarray:
        """``p(t)`` (N) as a vector, counted as one formed load."""
        self.meter.count_assembly(self._phase, stiffness=False)
        return super().load_at(t)

    def stiffness_derivative_at(self, t: float, order: int):
        """``d^order K / dt^order`` at ``t`` (s) in N/(m s^order), counted under ``"basis"``."""
        if order == 0:
            self.meter.count_assembly("basis", stiffness=True)
            return self._basis_terms[0](t)
        return super().stiffness_derivative_at(t, order)

    def load_derivative_at(self, t: float, order: int) -> np.ndarray:
        """``d^order p / dt^order`` at ``t`` (s) in N/s^order, counted under ``"basis"``."""
        if order == 0:
            self.meter.count_assembly("basis", stiffness=False)
            return self._basis_terms[1](t)
        return super().load_derivative_at(t, order)

    @cached_property
    def _basis_terms(self) -> tuple[AffineStiffness, AffineLoad]:
        """The terms with every evaluation counted under ``"basis"`` (for ``K(t0)``, ``p(t0)``)."""
        return self.meter.terms("basis")

    def with_state(self, u0, v0, t0: float | None = None) -> SecondOrderSystem:
        """The same equations from ``u0`` (m), ``v0`` (m/s) at ``t0`` (s; default: this system's).

        Every evaluation of the copy is counted under ``"basis"``.
        """
        return MeteredSystem(self.meter, "basis", self.t0 if t0 is None else t0, u0=u0, v0=v0,
                             _mass_factor=self.mass_factor)

    def fresh(self) -> "MeteredSystem":
        """A copy counted like this one, sharing no cached work."""
        return MeteredSystem(self.meter, self._phase, self.t0, u0=self.u0, v0=self.v0)
