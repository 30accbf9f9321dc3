"""The studies the summary and the sweeps know: their system, quantity and tolerances."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from reducedbasis.metrics import norm_over_time
from reducedbasis.models.crane import Crane
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.systems import SecondOrderSystem

from .crane import crane_parameters, crane_run_options
from .crane_cost import EvaluationMeter
from .settings import CraneSettings, SpringMassSettings

__all__ = ["STUDY_SETTINGS", "StudySetup", "study_setup", "Evaluations"]


@dataclass(frozen=True)
class StudySetup:
    """What a study's runs need: the unreduced system and the plotted quantity.

    Attributes
    ----------
    study : str
    system : SecondOrderSystem
    quantity : callable
        ``(n, n_t)`` deflections -> ``(n_t,)`` plotted quantity (``||u||``
        for the spring-mass chain, the tip displacement for the crane).
    options : mapping
        Tolerances passed to every reduced run (``simulate_reduced``,
        ``simulate_adaptive``); the crane's are those of its data file
        (:func:`~reducedbasis_studies.crane.crane_run_options`).
    meter : EvaluationMeter or None
        For a system whose ``K(t)``, ``p(t)`` cost work to evaluate (the
        crane): ``system`` is ``meter.system()``, and the meter counts those
        evaluations by phase (:mod:`reducedbasis_studies.crane_cost`).
        ``None`` for constant ``K`` and ``p`` (the chain: nothing to evaluate).
    output_rows : ndarray, shape (k, n), optional
        Rows ``Y`` that bound the quantity's error by the deflection error's:
        ``|quantity(u) - quantity(w)| <= ||Y (u - w)||`` at every sample (the
        quantity is ``||Y u||``, or ``Y u`` for one row). The error-controlled
        runs turn a target on the quantity into one on the energy norm with
        them (:func:`~reducedbasis.controlled.energy_target`). ``None``: no
        controlled runs.
    """

    study: str
    system: SecondOrderSystem
    quantity: Callable[[np.ndarray], np.ndarray]
    options: Mapping[str, float] = field(default_factory=dict)
    meter: EvaluationMeter | None = None
    output_rows: np.ndarray | None = None


class Evaluations:
    """The model's evaluation flops of one run by phase, through a meter (0 without one).

    Parameters
    ----------
    meter : EvaluationMeter or None
        A study setup's ``meter`` (:mod:`reducedbasis_studies.crane_cost`).
    """

    def __init__(self, meter: EvaluationMeter | None) -> None:
        self.meter = meter

    def start(self, phase: str | None) -> None:
        """Count afresh; evaluations through the system itself go under ``phase`` (None: not counted)."""
        if self.meter is not None:
            self.meter.reset()
            self.meter.phase = phase

    def flops(self, phase: str) -> float:
        """Flops of the evaluations counted under ``phase`` (``full``, ``basis``, ``solve``) since :meth:`start`."""
        return 0.0 if self.meter is None else float(self.meter.counts[phase].flops(self.meter.crane))

    def run_flops(self) -> float:
        """Basis plus solve evaluation flops since :meth:`start`."""
        return self.flops("basis") + self.flops("solve")


def study_setup(settings: SpringMassSettings | CraneSettings) -> StudySetup:
    """The system, plotted quantity and run tolerances of a study, from its settings.

    Parameters
    ----------
    settings : SpringMassSettings or CraneSettings
        The chain (``n``, ``mass``, ``spring``), or the crane (``n_sections``
        and the reduced integration's ``rtol``, see
        :func:`~reducedbasis_studies.crane.crane_run_options`).

    Examples
    --------
    >>> study_setup(SpringMassSettings()).system.n
    7
    """
    if isinstance(settings, SpringMassSettings):
        system = spring_mass_system(settings.n, settings.mass, settings.spring)
        return StudySetup("spring_mass", system, norm_over_time, output_rows=np.eye(system.n))
    if isinstance(settings, CraneSettings):
        crane = Crane(crane_parameters(settings.n_sections))
        meter = EvaluationMeter(crane)
        return StudySetup("crane", meter.system(), crane.tip_displacement,
                          crane_run_options(settings.rtol, settings.integration), meter, output_rows=crane.tip_rows())
    raise ValueError(f"settings must be SpringMassSettings or CraneSettings, got {type(settings).__name__}")


#: The settings class of each study the summary, the sweeps and notebook 06 know.
STUDY_SETTINGS = {"spring_mass": SpringMassSettings, "crane": CraneSettings}
