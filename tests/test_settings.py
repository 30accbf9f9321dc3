"""The settings objects: the only home of the studies' defaults."""

from pathlib import Path

import pytest
import yaml

from reducedbasis_studies.settings import (
    READINGS,
    AdaptiveSettings,
    CraneSettings,
    CraneToleranceSettings,
    ErrorControlSettings,
    GridSettings,
    ScalingSettings,
    SpaceCraneSettings,
    SpringMassSettings,
    SummarySettings,
    SweepSettings,
    TaylorSettings,
    reading_setting,
)
from reducedbasis_studies.settings.beyond import DEFAULT_SIZES, DEFAULT_SLOPE_RANGE, settings_from_config

REPO = Path(__file__).resolve().parents[1]
SECTIONS = {
    "grid": GridSettings, "taylor": TaylorSettings, "spring_mass": SpringMassSettings,
    "crane": CraneSettings, "summary": SummarySettings, "sweep": SweepSettings,
    "adaptive": AdaptiveSettings, "error_control": ErrorControlSettings, "space_crane": SpaceCraneSettings,
}


@pytest.fixture(scope="module")
def config():
    return yaml.safe_load((REPO / "config/config.yaml").read_text())


@pytest.mark.parametrize("name", sorted(SECTIONS))
def test_config_yaml_spells_out_the_defaults(config, name):
    """config/config.yaml holds the paper's settings: exactly the settings' defaults."""
    assert SECTIONS[name].from_config(config[name], name) == SECTIONS[name]()


def test_scaling_section_spells_out_the_defaults(config):
    sizes, settings, slope_range = settings_from_config({"grid": config["grid"], "scaling": config["scaling"]})
    assert settings == ScalingSettings()
    assert tuple(sizes) == DEFAULT_SIZES and slope_range == DEFAULT_SLOPE_RANGE
    assert settings_from_config({"grid": config["grid"]})[1] == ScalingSettings()


@pytest.mark.parametrize("name", sorted(SECTIONS))
def test_round_trip_through_a_config_section(name):
    settings = SECTIONS[name]()
    assert SECTIONS[name].from_config(settings.to_config(), name) == settings


def test_a_section_overrides_only_what_it_names():
    settings = CraneSettings.from_config({"m": [4, 6], "tolerance": {"m": [6]}, "T": 1}, "crane")
    assert settings.m == (4, 6) and settings.T == 1.0 and isinstance(settings.T, float)
    assert settings.tolerance == CraneToleranceSettings(m=(6,))
    assert settings.dt == CraneSettings().dt and settings.backtracks == (0.0, 0.01, 0.02)
    assert SpringMassSettings.from_config(None) == SpringMassSettings.from_config({}) == SpringMassSettings()


@pytest.mark.parametrize(("section", "message"), [
    ({"mass_kg": 2.0}, r"spring_mass: unknown key\(s\) \['mass_kg'\]"),
    ({"m": 3}, r"spring_mass.m = 3: must be a list"),
    ([1, 2], r"spring_mass = \[1, 2\]: must be a mapping"),
])
def test_bad_sections_are_named(section, message):
    with pytest.raises(ValueError, match=message):
        SpringMassSettings.from_config(section, "spring_mass")


def test_nested_sections_are_named():
    with pytest.raises(ValueError, match=r"crane.tolerance: unknown key\(s\) \['atol'\]"):
        CraneSettings.from_config({"tolerance": {"atol": [1e-8]}}, "crane")


def test_a_reading_setting_is_paper_or_one_of_the_four():
    assert SpringMassSettings.from_config({"reading": ["unreduced", "reference"]}).reading == READINGS[2]
    assert CraneSettings().reading == "paper"
    assert SpringMassSettings(reading=READINGS[1]).to_config()["reading"] == list(READINGS[1])
    for bad in (["reduced", "restrat"], "Paper", ["reduced"], None, {"start": "reduced"}):
        with pytest.raises(ValueError, match="reading"):
            reading_setting(bad, "spring_mass.reading")
    with pytest.raises(ValueError, match="crane.reading = 'auto'"):
        CraneSettings(reading="auto")


def test_the_benchmarks_section_spells_out_the_full_evaluation(config):
    from reducedbasis_studies.settings.error_control import FULL_EVALUATION

    section = config["benchmarks"]["error_control"]
    assert {key: tuple(value) for key, value in section.items()} == FULL_EVALUATION
