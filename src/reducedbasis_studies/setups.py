"""The studies the summary and the sweeps know: their system, quantity and tolerances."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from reducedbasis.metrics import norm_over_time
from reducedbasis.models.crane import Crane
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.systems import SecondOrderSystem

from .crane import REDUCED_RTOL, crane_parameters, crane_run_options

__all__ = ["StudySetup", "study_setup"]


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
        (:func:`~reducedbasis.crane_study.crane_run_options`).
    """

    study: str
    system: SecondOrderSystem
    quantity: Callable[[np.ndarray], np.ndarray]
    options: Mapping[str, float] = field(default_factory=dict)


def study_setup(study: str, settings: Mapping) -> StudySetup:
    """The system and plotted quantity of ``study`` from its config section.

    Parameters
    ----------
    study : {"spring_mass", "crane"}
    settings : mapping
        The study's config section (``n``, ``mass``, ``spring`` for the
        chain; ``n_sections`` (2 if absent) and the reduced-integration
        ``rtol`` for the crane).
    """
    if study == "spring_mass":
        system = spring_mass_system(settings["n"], settings["mass"], settings["spring"])
        return StudySetup(study, system, norm_over_time)
    if study == "crane":
        crane = Crane(crane_parameters(int(settings.get("n_sections", 2))))
        return StudySetup(study, crane.system(), crane.tip_displacement,
                          crane_run_options(float(settings.get("rtol", REDUCED_RTOL))))
    raise ValueError(f"study must be 'spring_mass' or 'crane', got {study!r}")


