"""The settings of every study: one frozen dataclass per config section.

These classes are the only home of the studies' defaults (the paper's
settings): the machinery and the method and reading names in
:mod:`~reducedbasis_studies.settings.core`, the paper's studies in
:mod:`~reducedbasis_studies.settings.paper`, the studies beyond it in
:mod:`~reducedbasis_studies.settings.beyond`, the error-control evaluation
in :mod:`~reducedbasis_studies.settings.error_control`, the space crane in
:mod:`~reducedbasis_studies.settings.space_crane` and the models from
files in :mod:`~reducedbasis_studies.settings.models`; all are importable
from here. ``config/config.yaml`` spells the same values out for the user to
edit, and a test checks that it agrees with the defaults here. Field names are
the config keys, so a value has one name from the config through the rule and
the notebook to the function that uses it: a rule passes its whole section, the
notebook builds the settings with :meth:`Settings.from_config`, the study
function takes the settings object.

The large-crane benchmark's :class:`ScalingSettings` is built from the
``grid`` and ``scaling`` sections by
:func:`reducedbasis_studies.settings.beyond.settings_from_config` (two keys of that
section, ``sizes`` and ``slope_range``, are not settings of one run).
"""

from __future__ import annotations

from .beyond import AdaptiveSettings, ScalingSettings, SummarySettings, SweepSettings
from .core import (
    BASIS_METHOD_NAMES,
    PAPER_METHODS,
    PAPER_READING,
    READINGS,
    Settings,
    check_relative_targets,
    method_readings,
    reading_setting,
)
from .error_control import ErrorControlSettings
from .models import RESERVED_NAMES, ModelSettings, check_model_name
from .paper import CraneSettings, CraneToleranceSettings, GridSettings, SpringMassSettings, TaylorSettings
from .space_crane import SpaceCraneSettings

__all__ = [
    "Settings",
    "GridSettings",
    "TaylorSettings",
    "SpringMassSettings",
    "CraneToleranceSettings",
    "CraneSettings",
    "SummarySettings",
    "SweepSettings",
    "AdaptiveSettings",
    "ScalingSettings",
    "ErrorControlSettings",
    "ModelSettings",
    "SpaceCraneSettings",
    "BASIS_METHOD_NAMES",
    "PAPER_METHODS",
    "READINGS",
    "PAPER_READING",
    "RESERVED_NAMES",
    "reading_setting",
    "method_readings",
    "check_relative_targets",
    "check_model_name",
]
