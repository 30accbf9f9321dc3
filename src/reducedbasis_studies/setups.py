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
from .settings import CraneSettings, SpringMassSettings

__all__ = ["STUDY_SETTINGS", "StudySetup", "study_setup"]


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
    """

    study: str
    system: SecondOrderSystem
    quantity: Callable[[np.ndarray], np.ndarray]
    options: Mapping[str, float] = field(default_factory=dict)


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
        return StudySetup("spring_mass", system, norm_over_time)
    if isinstance(settings, CraneSettings):
        crane = Crane(crane_parameters(settings.n_sections))
        return StudySetup("crane", crane.system(), crane.tip_displacement,
                          crane_run_options(settings.rtol))
    raise ValueError(f"settings must be SpringMassSettings or CraneSettings, got {type(settings).__name__}")


#: The settings class of each study the summary, the sweeps and notebook 06 know.
STUDY_SETTINGS = {"spring_mass": SpringMassSettings, "crane": CraneSettings}
