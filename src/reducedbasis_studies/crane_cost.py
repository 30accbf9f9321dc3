"""The crane's own evaluation costs: ``K(q(t))``, ``p(t)`` and their derivatives.

The package's counters (``basis_flops``, ``solve_flops``) charge the linear
algebra: products with ``K(t)`` and ``M``, solves, Gram-Schmidt, projections.
They do not charge *building* ``K(q(t))``, ``p(t)`` or their time
derivatives, which is where path derivatives and snapshots differ most for a
time-varying system. Every run of this module therefore goes through a
metered copy of the crane that counts each evaluation and the phase it
belongs to -- ``basis`` (snapshot segments, ``K(t0)``, ``p(t0)`` and every
derivative a basis asks for), ``solve`` (the reduced system's projected
``K(t)``, ``p(t)``) or ``full`` (the unreduced run) -- and charges it by the
model below, counting each real addition, multiplication, division, square
root, sine or cosine as one flop (a complex product 6, a complex sum 2):

=========================================  ===================================
evaluation                                 flops
=========================================  ===================================
``K(q(t))`` (rigid nodes, bar directions,  ``15 N + 11 n_bars + 2 s``
``g g^T``, scatter into CSR)               (``s`` = entries scattered,
                                           ``sum_b (free DOF of bar b)^2``)
``p(t) = -M x_r''(t)``                     ``30 N + 2 nnz(M) + n``
Taylor series of the rigid nodes to        ``(J+1)(1 + 9 N) + 5 N J (J+1)``
order J (complex ``exp`` of ``i theta``)
Taylor series of ``K`` to order J          ``n_bars (4 J (J+1) + 13 (J+1))
(bar vectors, ``d / conj(d)``, scatter)    + 2 s (J+1)``
one ``K^(i)`` from the series              ``nnz(K)``
one ``p^(j)`` from the series              ``2 nnz(M) + 2 n``
=========================================  ===================================

The series are computed once per expansion time, to the highest order asked
there (nodes: the load's order + 2 and the stiffness's order), and shared by
all the derivatives taken at that time; that is what an implementation needs,
whatever order the model's cache computes ahead. Evaluations that ``ritz``,
``modal`` and ``guyan`` make of ``K(t0)`` (one per window) are counted as
``solve``, since they go through the system itself; every other attribution
is exact.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from reducedbasis.models.crane import Crane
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
        Evaluations of ``K(q(t))`` and ``p(t)``.
    stiffness_derivatives, load_derivatives : int
        Derivatives ``K^(i)`` (i >= 1) and ``p^(j)`` (j >= 1) taken.
    series : dict
        Per expansion time: ``[highest node order, highest stiffness order]``
        of the Taylor series needed there.
    """

    stiffness: int = 0
    load: int = 0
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
                 + self.stiffness_derivatives * costs["stiffness_derivative"]
                 + self.load_derivatives * costs["load_derivative"])
        for nodes_order, stiffness_order in self.series.values():
            total += _node_series_flops(crane, max(nodes_order, stiffness_order))
            if stiffness_order > 0:
                total += _stiffness_series_flops(crane, stiffness_order)
        return float(total)


def _scattered_entries(crane: Crane) -> int:
    """``sum_b (free DOF of bar b)^2``: entries of ``k_b g g^T`` blocks on free DOF."""
    per_bar = np.diff(crane.incidence.tocsc().indptr).reshape(-1, 2).sum(axis=1)
    return int(np.sum(per_bar**2))


def evaluation_costs(crane: Crane) -> dict[str, float]:
    """Flops of one ``K(t)``, one ``p(t)``, and one derivative taken from a series."""
    n_sections, n_bars, n = crane.n_sections, crane.n_bars, crane.n
    scattered = _scattered_entries(crane)
    stiffness_nnz = crane.stiffness(0.0).nnz
    mass_nnz = crane.mass.nnz
    return {
        "stiffness": 15.0 * n_sections + 11.0 * n_bars + 2.0 * scattered,
        "load": 30.0 * n_sections + 2.0 * mass_nnz + n,
        "stiffness_derivative": float(stiffness_nnz),
        "load_derivative": 2.0 * mass_nnz + 2.0 * n,
    }


def _node_series_flops(crane: Crane, order: int) -> float:
    terms = order + 1
    return terms * (1.0 + 9.0 * crane.n_sections) + 5.0 * crane.n_sections * order * terms


def _stiffness_series_flops(crane: Crane, order: int) -> float:
    terms = order + 1
    return crane.n_bars * (4.0 * order * terms + 13.0 * terms) + 2.0 * _scattered_entries(crane) * terms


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
        self.reset()

    def reset(self) -> None:
        """Start counting afresh."""
        self.counts = {phase: ModelEvaluations() for phase in PHASES}

    def _current(self, phase: str | None) -> ModelEvaluations | None:
        return None if phase is None else self.counts[phase]

    def stiffness(self, t, phase: str | None = "current"):
        """``K(q(t))``, counted under ``phase`` (the meter's current one by default)."""
        counts = self._current(self.phase if phase == "current" else phase)
        if counts is not None:
            counts.stiffness += 1
        return self.crane.stiffness(t)

    def load(self, t, phase: str | None = "current"):
        """``p(t)``, counted under ``phase`` (the meter's current one by default)."""
        counts = self._current(self.phase if phase == "current" else phase)
        if counts is not None:
            counts.load += 1
        return self.crane.load(t)

    def _need(self, counts: ModelEvaluations, t: float, nodes: int, stiffness: int) -> None:
        orders = counts.series.setdefault(float(t), [0, 0])
        orders[0] = max(orders[0], nodes)
        orders[1] = max(orders[1], stiffness)

    def stiffness_derivative(self, t, order: int):
        """``K^(order)(t)``, counted under ``"basis"`` (with the series it needs)."""
        if order == 0:
            return self.stiffness(t, "basis")
        counts = self.counts["basis"]
        counts.stiffness_derivatives += 1
        self._need(counts, t, 0, int(order))
        return self.crane.stiffness_derivative(t, order)

    def load_derivative(self, t, order: int):
        """``p^(order)(t)``, counted under ``"basis"`` (with the series it needs)."""
        if order == 0:
            return self.load(t, "basis")
        counts = self.counts["basis"]
        counts.load_derivatives += 1
        self._need(counts, t, int(order) + 2, 0)
        return self.crane.load_derivative(t, order)

    def system(self) -> "MeteredSystem":
        """The crane's lower-partition system, evaluated through this meter."""
        return MeteredSystem(self)


class MeteredSystem(SecondOrderSystem):
    """``crane.system()`` whose evaluations an :class:`EvaluationMeter` counts.

    Evaluations made through the system (``stiffness_at``, ``load_at``,
    ``acceleration``) go to the meter's current phase; derivatives
    (``stiffness_derivative_at``, ``load_derivative_at``, order 0 included)
    and every evaluation of a copy made by :meth:`with_state` (the restarted
    snapshot segments) go to ``"basis"``.
    """

    def __init__(self, meter: EvaluationMeter) -> None:
        self.meter = meter
        crane = meter.crane
        super().__init__(
            crane.mass, meter.stiffness, meter.load, u0=np.zeros(crane.n), v0=np.zeros(crane.n),
            t0=0.0, load_derivative=meter.load_derivative,
            stiffness_derivative=meter.stiffness_derivative,
        )

    def stiffness_derivative_at(self, t: float, order: int):
        """``d^order K / dt^order`` at ``t`` (s) in N/(m s^order), counted under ``"basis"``."""
        return self.meter.stiffness_derivative(t, order)

    def load_derivative_at(self, t: float, order: int) -> np.ndarray:
        """``d^order p / dt^order`` at ``t`` (s) in N/s^order, counted under ``"basis"``."""
        return np.asarray(self.meter.load_derivative(t, order), dtype=float)

    def with_state(self, u0, v0, t0: float | None = None) -> SecondOrderSystem:
        """The same equations from ``u0`` (m), ``v0`` (m/s) at ``t0`` (s; default: this system's).

        Every evaluation of the copy is counted under ``"basis"``.
        """
        meter = self.meter
        return SecondOrderSystem(
            self.mass,
            lambda t: meter.stiffness(t, "basis"),
            lambda t: meter.load(t, "basis"),
            u0=u0, v0=v0, t0=self.t0 if t0 is None else t0,
            load_derivative=meter.load_derivative,
            stiffness_derivative=meter.stiffness_derivative,
            _mass_factor=self.mass_factor,
        )
