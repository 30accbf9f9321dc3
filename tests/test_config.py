"""Tests of the configuration checks: the JSON schema and validate_config."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import jsonschema
import pytest
import yaml

from reducedbasis_studies.config import (
    benchmark_config,
    check_benchmarks,
    check_schema,
    grid_multiple,
    validate_config,
)
from reducedbasis_studies.config import schema_errors as short_errors

REPO = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
PAPER = yaml.safe_load((REPO / "config/config.yaml").read_text())


def with_override(base, override):
    merged = copy.deepcopy(base)
    for section, values in override.items():
        if isinstance(values, dict) and isinstance(merged.get(section), dict):
            merged[section].update(values)
        else:
            merged[section] = values
    return merged


def schema_errors(config):
    validator = jsonschema.Draft202012Validator(SCHEMA)
    return list(validator.iter_errors(config))


def test_schema_is_valid_draft_2020_12():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    assert SCHEMA["$schema"] == "https://json-schema.org/draft/2020-12/schema"


def test_every_object_forbids_unknown_keys():
    def objects(node):
        if isinstance(node, dict):
            if node.get("type") == "object":
                yield node
            for value in node.values():
                yield from objects(value)

    found = list(objects(SCHEMA))
    assert len(found) >= 4
    # A map of user-chosen names (models: <name>: {...}) lists no properties; its values are checked.
    maps = [node for node in found if "properties" not in node and isinstance(node.get("additionalProperties"), dict)]
    assert [node["description"].split()[0] for node in maps] == ["Structures"]
    assert all(node.get("additionalProperties") is False for node in found if not any(node is m for m in maps))


@pytest.mark.parametrize("name", ["config.yaml", "test.yaml"])
def test_shipped_configs_are_valid(name):
    config = yaml.safe_load((REPO / "config" / name).read_text())
    assert schema_errors(config) == []
    validate_config(config)


def test_paper_settings():
    assert PAPER["grid"] == {"step": 0.005, "samples": 400}
    assert PAPER["taylor"] == {"m": 3, "k": [4, 5, 6, 8, 10, 20], "max_derivative": 8}
    spring = PAPER["spring_mass"]
    assert spring["n"] == 7 and spring["m"] == [2, 3, 4, 5, 6]
    assert (spring["T"], spring["dt"], spring["backtrack"]) == (0.4, 0.005, 0.0)
    assert spring["form"] == "standard"


@pytest.mark.parametrize(
    ("override", "path"),
    [
        ({"crane_typo": {}}, []),
        ({"grid": {"stepp": 0.005}}, ["grid"]),
        ({"taylor": {"kk": [4]}}, ["taylor"]),
        ({"spring_mass": {"masss": 1.0}}, ["spring_mass"]),
        ({"taylor": {"m": 0}}, ["taylor", "m"]),
        ({"taylor": {"m": 2.5}}, ["taylor", "m"]),
        ({"taylor": {"k": []}}, ["taylor", "k"]),
        ({"taylor": {"k": [4, 0]}}, ["taylor", "k", 1]),
        ({"taylor": {"k": [4, 4]}}, ["taylor", "k"]),
        ({"taylor": {"max_derivative": -1}}, ["taylor", "max_derivative"]),
        ({"grid": {"step": 0}}, ["grid", "step"]),
        ({"grid": {"samples": 0}}, ["grid", "samples"]),
        ({"spring_mass": {"m": [0, 2]}}, ["spring_mass", "m", 0]),
        ({"spring_mass": {"m": []}}, ["spring_mass", "m"]),
        ({"spring_mass": {"n": 0}}, ["spring_mass", "n"]),
        ({"spring_mass": {"T": 0}}, ["spring_mass", "T"]),
        ({"spring_mass": {"T": -0.4}}, ["spring_mass", "T"]),
        ({"spring_mass": {"dt": 0}}, ["spring_mass", "dt"]),
        ({"spring_mass": {"mass": 0}}, ["spring_mass", "mass"]),
        ({"spring_mass": {"spring": -1}}, ["spring_mass", "spring"]),
        ({"spring_mass": {"backtrack": -0.005}}, ["spring_mass", "backtrack"]),
        ({"spring_mass": {"methods": ["snapshot"]}}, ["spring_mass", "methods", 0]),
        ({"spring_mass": {"methods": []}}, ["spring_mass", "methods"]),
        ({"spring_mass": {"form": "modified"}}, ["spring_mass", "form"]),
        ({"spring_mass": {"T": "0.4"}}, ["spring_mass", "T"]),
        # found by the property test: the rules read sweep.m[study] and adaptive.m[study] for both studies
        ({"sweep": {"m": {"crane": 5}}}, ["sweep", "m"]),
        ({"adaptive": {"m": {"spring_mass": 4}}}, ["adaptive", "m"]),
    ],
)
def test_schema_rejects(override, path):
    errors = schema_errors(with_override(PAPER, override))
    assert errors, f"schema accepted {override}"
    assert any(list(error.absolute_path) == path for error in errors), [
        (list(e.absolute_path), e.message) for e in errors
    ]


def test_schema_requires_sections_and_keys():
    for section in ["grid", "taylor", "spring_mass"]:
        config = copy.deepcopy(PAPER)
        del config[section]
        assert schema_errors(config)
        for key in list(PAPER[section]):
            config = copy.deepcopy(PAPER)
            del config[section][key]
            assert schema_errors(config), f"{section}.{key} not required"


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"spring_mass": {"m": [2, 8]}}, "spring_mass.m = 8: exceeds spring_mass.n = 7"),
        ({"spring_mass": {"n": 3}}, "spring_mass.m = 4: exceeds spring_mass.n = 3"),
        ({"spring_mass": {"T": 0.4025}}, "spring_mass.T = 0.4025: must be a whole multiple"),
        ({"spring_mass": {"T": 0.001}}, "spring_mass.T = 0.001"),
        ({"spring_mass": {"backtrack": 0.0025}}, "spring_mass.backtrack = 0.0025"),
        ({"spring_mass": {"backtrack": 0.4}}, "spring_mass.backtrack = 0.4: must be smaller than spring_mass.T"),
        ({"adaptive": {"t_check": 0.03}}, "adaptive.t_check = 0.03"),
        ({"sweep": {"m": {"crane": 9}}}, "sweep.m.crane = 9"),
        ({"sweep": {"T": [0.1, 0.0042]}}, "sweep.T = 0.0042"),
        ({"spring_mass": {"backtrack": 0.5}}, "spring_mass.backtrack = 0.5: must be smaller than spring_mass.T"),
        ({"grid": {"step": 0.003}}, "spring_mass.T = 0.4: must be a whole multiple of grid.step"),
        ({"taylor": {"m": True}}, "taylor.m = True"),
        ({"spring_mass": {"m": [2.0]}}, "spring_mass.m = 2.0"),
        ({"spring_mass": {"dt": 0.0025}}, "spring_mass.dt = 0.0025: must be a whole multiple of grid.step"),
        ({"spring_mass": {"reading": ["reduced", "restrat"]}},
         "spring_mass.reading = ['reduced', 'restrat']: must be 'paper' or [start, source]"),
        ({"spring_mass": {"reading": "papers"}}, "spring_mass.reading = 'papers'"),
        ({"spring_mass": {"reading": ["unreduced"]}}, "spring_mass.reading = ['unreduced']"),
        ({"summary": {"min_repeats": 2}}, "summary.min_repeats = 2: exceeds summary.repeats = 1"),
        ({"scaling": {"min_repeats": 2}}, "scaling.min_repeats = 2: exceeds scaling.repeats = 1"),
        ({"spring_mass": {"dt": 0.2}}, "spring_mass.dt = 0.2: the last window (t0 = 1.6 s) reads 6 reference"),
        ({"grid": {"samples": 10}}, "adaptive.t_min = 0.1: exceeds the run"),
        ({"error_control": {"t_min": 0.0525}},
         "error_control.t_min = 0.0525: must be a whole multiple of grid.step"),
        ({"error_control": {"t_grow": 0.1525}},
         "error_control.t_grow = 0.1525: must be a whole multiple of grid.step"),
        ({"grid": {"samples": 8}, "adaptive": {"t_min": 0.02, "t_check": 0.01}, "error_control": {}},
         "error_control.t_min = 0.05: must not exceed the run of grid (the controlled twins"),
        ({"spring_mass": {"methods": ["modal", "pod"], "reading": ["unreduced", "reference"]}},
         "spring_mass.reading = ['unreduced', 'reference']: only ['path_derivatives', 'snapshots'] run under "
         "every reading"),
        # found by review: the scaling study's own checks ran only when its rule was parsed, without the key
        ({"scaling": {"steps": [0.005, 0.003]}}, "scaling.steps = 0.003: must divide the grid step 0.005"),
        ({"scaling": {"reference_step": 0.0007}}, "scaling.reference_step = 0.0007: must divide the grid step"),
        ({"space_crane": {"T": 16.1}}, "space_crane.T = 16.1: must be a whole multiple of output_step = 0.2"),
        ({"space_crane": {"m": [15, 60]}}, "space_crane.m = 60: exceeds n = 54 of the crane"),
        ({"space_crane": {"reduced_step": 0.15}}, "space_crane.output_step = 0.2: must be a whole multiple of "
                                                   "reduced_step = 0.15"),
        ({"space_crane": {"amplitudes": [0.1]}}, "space_crane.amplitudes must be 3 finite real numbers"),
        ({"space_crane": {"control_t_min": 4.1}},
         "space_crane.control_t_min = 4.1: must be a whole multiple of output_step = 0.2"),
        ({"space_crane": {"control_t_min": 60.0}}, "space_crane.control_t_min = 60.0: must not exceed duration"),
        # found by the property test: T / step overflowed to inf (an OverflowError)
        ({"grid": {"step": 5e-324}}, "spring_mass.T = 0.4: is too many steps of grid.step = 5e-324"),
    ],
)
def test_validate_config_names_key_and_value(override, message):
    with pytest.raises(ValueError, match=r"^config key ") as error:
        validate_config(with_override(PAPER, override))
    assert message in str(error.value)


def test_validate_config_accepts_grid_multiples_despite_rounding():
    # 3 * 0.4 != 1.2 and 0.4 / 0.005 != 80 in floating point.
    for period in [0.4, 1.2, 3 * 0.4, 0.1 + 0.2, 0.025, 2.0]:  # (0.005 s: the last window's snapshots outrun 2 s)
        validate_config(with_override(PAPER, {"spring_mass": {"T": period}}))
    assert grid_multiple(0.4, 0.005) == 80
    assert grid_multiple(3 * 0.4, 0.005) == 240
    assert grid_multiple(0.0, 0.005) == 0
    with pytest.raises(ValueError, match="x = 0.0051"):
        grid_multiple(0.0051, 0.005, "x")


def test_validate_config_rejects_non_mapping():
    with pytest.raises(ValueError, match="config must be a mapping"):
        validate_config([1, 2])
    with pytest.raises(ValueError, match="config key grid"):
        validate_config({"taylor": PAPER["taylor"]})


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"m": [4, 9]}, "crane.m = 9: exceeds 4 crane.n_sections = 8"),
        ({"n_sections": 3, "m": [13]}, "crane.m = 13: exceeds 4 crane.n_sections = 12"),
        ({"tolerance": {"dt": [0.01], "m": [6, 10], "atol_relative": [1e-8, 1e-14]}},
         "crane.tolerance.m = 10: exceeds 4 crane.n_sections = 8"),
        ({"T": 0.4025}, "crane.T = 0.4025: must be a whole multiple of grid.step"),
        ({"dt": 0.0075}, "crane.dt = 0.0075: must be a whole multiple of grid.step"),
        ({"backtracks": [0.0, 0.0025]}, "crane.backtracks = 0.0025: must be a whole multiple"),
        ({"backtracks": [0.0, 0.4]}, "crane.backtracks = 0.4: must be smaller than crane.T"),
        ({"reading": ["reference", "reduced"]}, "crane.reading = ['reference', 'reduced']"),
        ({"methods": ["ritz"], "reading": ["unreduced", "restart"]}, "crane.methods = ['ritz'] has neither"),
        ({"dt": 0.1}, "crane.dt = 0.1: the last window (t0 = 1.6 s) reads 7 reference snapshots up to 2.2 s"),
    ],
)
def test_validate_config_checks_the_crane_section(override, message):
    config = copy.deepcopy(PAPER)
    config["crane"].update(override)
    with pytest.raises(ValueError, match=r"^config key ") as error:
        validate_config(config)
    assert message in str(error.value)


@pytest.mark.parametrize(
    ("override", "path"),
    [
        ({"n_sections": 1}, ["crane", "n_sections"]),
        ({"methods": ["snapshot"]}, ["crane", "methods", 0]),
        ({"rtol": 1e-3}, ["crane", "rtol"]),
        ({"extra": 1}, ["crane"]),
        ({"tolerance": {"dt": [0.01], "m": [6], "atol_relative": [1e-8]}}, ["crane", "tolerance", "atol_relative"]),
        ({"reading": ["unreduced", "restrat"]}, ["crane", "reading"]),
        ({"compared": []}, ["crane", "compared"]),
        ({"reading": ["unreduced", "restart", "reference"]}, ["crane", "reading"]),
    ],
)
def test_schema_checks_the_crane_section(override, path):
    config = copy.deepcopy(PAPER)
    config["crane"].update(override)
    errors = schema_errors(config)
    assert any(list(error.absolute_path) == path for error in errors), [
        (list(e.absolute_path), e.message) for e in errors
    ]


def test_paper_crane_settings():
    crane = PAPER["crane"]
    assert crane["n_sections"] == 2 and crane["m"] == [4, 5, 6, 7]
    assert crane["methods"] == ["path_derivatives", "snapshots"]
    assert (crane["T"], crane["dt"]) == (0.4, 0.01)


@pytest.mark.parametrize("reading", ["paper", ["reduced", "restart"], ["unreduced", "reference"],
                                     ["reduced", "reference"], ["unreduced", "restart"]])
def test_every_reading_is_accepted_by_schema_and_checks(reading):
    config = with_override(PAPER, {"spring_mass": {"reading": reading}, "crane": {"reading": reading}})
    assert not schema_errors(config)
    validate_config(config)


def test_other_methods_alone_take_the_practical_reading_or_the_paper_one():
    config = with_override(PAPER, {"spring_mass": {"methods": ["modal"], "reading": ["reduced", "restart"]},
                                   "crane": {"methods": ["modal", "snapshots"]}})
    validate_config(config)
    # issue 32: the default reading leaves every documented method valid on its own
    validate_config(with_override(PAPER, {"spring_mass": {"methods": ["modal"]}, "crane": {"methods": ["pod"]}}))


@pytest.mark.parametrize(("override", "key"), [
    ({"spring_mass": {"dt": float("nan")}}, "spring_mass.dt = nan"),
    ({"spring_mass": {"mass": float("inf")}}, "spring_mass.mass = inf"),
    ({"spring_mass": {"spring": float("nan")}}, "spring_mass.spring = nan"),
    ({"crane": {"rtol": float("nan")}}, "crane.rtol = nan"),
    ({"crane": {"tolerance": {"dt": [0.01, float("nan")], "m": [6], "atol_relative": [1e-8, 1e-14]}}},
     "crane.tolerance.dt = nan"),
    ({"adaptive": {"tolerance": float("inf")}}, "adaptive.tolerance = inf"),
    ({"sweep": {"dt": [float("nan")]}}, "sweep.dt = nan"),
    ({"scaling": {"reference_step": float("nan")}}, "scaling.reference_step = nan"),
])
def test_non_finite_numbers_are_named_before_anything_else(override, key):
    assert not schema_errors(with_override(PAPER, override))  # NaN and inf pass the schema's ranges
    with pytest.raises(ValueError, match=r"^config key ") as error:
        validate_config(with_override(PAPER, override))
    assert f"{key}: must be a finite number" in str(error.value)


def test_the_backtrack_bound_is_the_one_documented():
    # Schema and config.yaml once said "<= T" while the check wanted "< T".
    texts = [SCHEMA["properties"]["spring_mass"]["properties"]["backtrack"]["description"],
             SCHEMA["properties"]["crane"]["properties"]["backtracks"]["description"],
             SCHEMA["properties"]["crane"]["description"],
             next(line for line in (REPO / "config/config.yaml").read_text().splitlines()
                  if line.strip().startswith("backtrack:"))]
    for text in texts:
        assert "< T" in text and "<= T" not in text and "≤" not in text, text
    validate_config(with_override(PAPER, {"spring_mass": {"backtrack": 0.395}}))  # < T: accepted
    validate_config(with_override(PAPER, {"crane": {"backtracks": [0.395]}}))
    with pytest.raises(ValueError, match="crane.backtracks = 0.4: must be smaller than crane.T"):
        validate_config(with_override(PAPER, {"crane": {"backtracks": [0.4]}}))


def test_one_window_reads_no_reference_snapshots():
    validate_config(with_override(PAPER, {"spring_mass": {"dt": 0.2, "T": 2.0}}))  # one window: restarted
    validate_config(with_override(PAPER, {"spring_mass": {"dt": 0.2, "T": 1.0}}))  # 1.0 + 5 x 0.2: the end
    with pytest.raises(ValueError, match="spring_mass.dt = 0.2: the last window .t0 = 1.2 s. reads 6"):
        validate_config(with_override(PAPER, {"spring_mass": {"dt": 0.2, "T": 1.2}}))


def test_schema_problems_are_one_short_line_each():
    # Three problems: three lines, each naming the key and the value, no schema or config dump.
    config = with_override(PAPER, {"spring_mass": {"T": -1.0, "bogus": 3}, "crane": {"rtol": "abc"}})
    path = str(REPO / "workflow/schemas/config.schema.yaml")
    lines = short_errors(config, path)
    assert len(lines) == 3
    assert lines[0].startswith("config key crane.rtol = 'abc': ")
    assert "'bogus' was unexpected" in lines[1] and lines[2].startswith("config key spring_mass.T = -1.0: ")
    with pytest.raises(ValueError) as raised:
        check_schema(config, path)
    assert str(raised.value).count("\n") == 3 and "properties" not in str(raised.value).split("\n")[0]
    check_schema(PAPER, path)  # the shipped configuration passes


# -- the benchmarks target's configuration -------------------------------------------


def test_benchmark_config_merges_its_sections_over_the_everyday_ones():
    merged = benchmark_config(PAPER)
    assert "benchmarks" not in merged
    for name, section in PAPER["benchmarks"].items():
        assert merged[name] == {**PAPER[name], **section}
        assert merged[name] != PAPER[name]  # every benchmark section changes something
    untouched = set(PAPER) - set(PAPER["benchmarks"]) - {"benchmarks"}
    assert all(merged[name] == PAPER[name] for name in untouched)
    # the full held-out grid and n up to 4000 (the scaling targets' size) are the benchmark's
    assert merged["scaling"]["sizes"][-1] * 4 == 4000
    assert set(merged["error_control"]["systems"]) > set(PAPER["error_control"]["systems"])
    without = {key: value for key, value in PAPER.items() if key != "benchmarks"}
    assert benchmark_config(without) == without


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"summary": {"min_repeats": 9}},
         "benchmarks: config key summary.min_repeats = 9: exceeds summary.repeats = 5"),
        ({"error_control": {"periods": [0.0051]}}, "benchmarks: config key error_control.periods = 0.0051"),
        ({"scaling": {"repeats": 0}}, "benchmarks: the configuration breaks its schema"),
    ],
)
def test_check_benchmarks_names_the_merged_key(override, message):
    config = copy.deepcopy(PAPER)
    for name, values in override.items():
        config["benchmarks"][name].update(values)
    validate_config(config)  # the everyday configuration is fine ...
    with pytest.raises(ValueError, match=re.escape(message)):
        check_benchmarks(config, str(REPO / "workflow/schemas/config.schema.yaml"))  # ... the merged one is not


@pytest.mark.parametrize("key", ["rho_inf", "steps"])
def test_benchmark_sections_take_only_the_timing_and_size_keys(key):
    config = copy.deepcopy(PAPER)
    config["benchmarks"]["scaling"][key] = PAPER["scaling"][key]
    assert any(list(error.absolute_path) == ["benchmarks", "scaling"] for error in schema_errors(config))


def test_benchmark_config_refuses_a_section_it_does_not_know():
    with pytest.raises(ValueError, match=r"config key benchmarks.crane = \{\}: must be one of"):
        benchmark_config({**PAPER, "benchmarks": {"crane": {}}})
