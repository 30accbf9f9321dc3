"""How a controlled run forms its error bound's terms: one choice for the run and its companion.

:class:`BoundTerms` holds the run's estimator (:data:`~reducedbasis.choices.ESTIMATORS`)
and what it forms once per run: the carrier of the bound
(:class:`~reducedbasis.error_estimate.BoundCarrier`, with the growth rate on
the active DOF where it applies, :mod:`reducedbasis.active_growth`) and,
for each window, the evaluator of its residual samples: projected
(:mod:`reducedbasis.projected_residual`) or direct
(:class:`~reducedbasis.residual.WindowResidual`). The controlled run
(:class:`~reducedbasis.bound_trigger.BoundTrigger`) and its companion
(:class:`~reducedbasis.companion.CompanionTrack`) both take their terms from it.
"""

from __future__ import annotations

from .active_growth import ActiveGrowthRate
from .error_estimate import BoundCarrier
from .flops import FlopCounter
from .projected_residual import ProjectedResidual, ResidualDirections
from .projection import ReducedModel
from .residual import WindowResidual
from .systems import SecondOrderSystem

__all__ = ["BoundTerms"]


class BoundTerms:
    """The estimator of a controlled run and what it forms once (module docstring).

    Parameters
    ----------
    system : SecondOrderSystem
    estimator : {"projected", "integral", "direct"}
    form : {"standard", "mass_normalized"}
        The windows' Galerkin form.

    Attributes
    ----------
    solver : RefactorisingSolver or None
        ``K(t)^-1`` (``system.effective_solver(0, 1)``) of the direct terms, made by :meth:`set_up`.
    """

    def __init__(self, system: SecondOrderSystem, estimator: str, form: str) -> None:
        self.system, self.estimator, self.form = system, estimator, form
        self.solver = None
        self.growth_rate = None
        self.directions = None
        self.ready = False

    def set_up(self, counter: FlopCounter) -> None:
        """Form what the run's terms need once, charged to ``counter`` (again: nothing)."""
        if self.ready:
            return
        self.ready = True
        system = self.system
        if self.estimator == "direct":
            self.solver = system.effective_solver(0.0, 1.0)
            counter.add("solve", self.solver.factor_flops)
            return
        if ActiveGrowthRate.applies(system):
            self.growth_rate = ActiveGrowthRate(system)
            counter.add("solve", self.growth_rate.setup_flops)
        self.directions = ResidualDirections(system, counter, self.estimator == "projected", self.growth_rate)

    def carrier(self, counter: FlopCounter) -> BoundCarrier:
        """A carrier of the bound, its work charged to ``counter`` (after :meth:`set_up`)."""
        return BoundCarrier(self.system, counter, self.growth_rate)

    def window(self, model: ReducedModel, counter: FlopCounter) -> ProjectedResidual | WindowResidual:
        """The evaluator of ``model``'s residual samples, its set-up charged to ``counter`` (after :meth:`set_up`)."""
        if self.directions is not None:
            return self.directions.window(model, counter)
        return WindowResidual(self.system, model.basis, self.form, counter, self.solver)
