"""The error bound's effectivity on a study's runs (reducedbasis_studies.error_bounds)."""

import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis_studies.error_bounds import (
    COLUMNS,
    ESTIMATES,
    SUMMARY_COLUMNS,
    bounded_runs,
    companion_runner,
    coverage_statement,
    effectivity_figures,
    effectivity_frame,
    effectivity_summary,
    uncovered_settings,
)
from reducedbasis_studies.runs import RunSpec, run_study
from reducedbasis_studies.settings import SpringMassSettings
from reducedbasis_studies.spring_mass import spring_mass_study


def test_the_effectivity_of_the_chain_runs_the_bound_covers():
    system = spring_mass_system()
    grid = TimeGrid(0.005, 200)
    specs = [RunSpec("modal", 3, T=0.4), RunSpec("snapshots", 3, T=0.4, dt=0.005),
             RunSpec("snapshots", 3, T=0.4, dt=0.005, start="unreduced")]
    result = run_study("spring_mass", system, grid, specs)
    pairs = bounded_runs(result.runs)
    assert [spec.start for spec, _ in pairs] == ["reduced", "reduced"]  # the unreduced start is not covered
    frame = effectivity_frame(system, result.full, pairs, companion_runner(system, grid, result.full, result.runs))
    assert len(frame) == 2 * 2 * grid.times.size  # two runs, two estimates
    summary = effectivity_summary(frame).set_index(["estimate", "method"])
    for estimate in ("residual", "hierarchical"):
        # exact: the error is the out-of-basis modes (the companion's too, so the sum is not tighter)
        assert abs(summary.loc[(estimate, "modal"), "median"] - 1.0) < 1e-6
        assert summary.loc[(estimate, "snapshots"), "min"] >= 1.0 - 1e-6
        assert summary.loc[(estimate, "snapshots"), "within_1_10"] == 1.0
    assert np.all(frame.bound >= frame.true - 1e-12)
    residual, hierarchical = (frame[frame.estimate == estimate].bound.to_numpy() for estimate in ESTIMATES)
    assert np.all(hierarchical <= residual * (1 + 1e-12))
    assert summary.loc[("hierarchical", "snapshots"), "median"] < summary.loc[("residual", "snapshots"), "median"]


def test_the_companion_runner_reuses_the_studys_runs_and_runs_the_others_once():
    system = spring_mass_system()
    grid = TimeGrid(0.005, 100)
    specs = [RunSpec("snapshots", 3, T=0.2, dt=0.005), RunSpec("snapshots", 5, T=0.2, dt=0.005)]
    result = run_study("spring_mass", system, grid, specs)
    companion = companion_runner(system, grid, result.full, result.runs)
    assert companion(specs[0]) is result.runs[1][1]  # m = 3 + 2: the study's own run
    made = companion(specs[1])
    assert made.m == 7 and companion(specs[1]) is made


@pytest.mark.parametrize("override", [{"backtrack": 0.01}, {"form": "mass_normalized"}])
def test_the_bound_section_runs_when_the_settings_leave_no_run_to_bound(override):
    # notebook 02's error-bound cell, on settings the bound does not cover (it crashed at b456be7)
    settings = SpringMassSettings(methods=("path_derivatives", "snapshots"), m=(2, 4), **override)
    grid = TimeGrid(0.005, 80)
    result = spring_mass_study(settings, grid)
    assert bounded_runs(result.runs) == []
    statement = coverage_statement(result.runs)
    assert statement.startswith(f"The bounds cover none of the {len(result.runs)} runs")
    assert next(iter(override)) in statement
    frame = effectivity_frame(result.system, result.full, bounded_runs(result.runs),
                              companion_runner(result.system, grid, result.full, result.runs))
    assert frame.empty and tuple(frame.columns) == COLUMNS
    summary = effectivity_summary(frame)
    assert summary.empty and tuple(summary.columns) == SUMMARY_COLUMNS
    assert effectivity_figures(frame, "chain") == []


def test_the_coverage_statement_counts_the_covered_runs():
    specs = [RunSpec("snapshots", 3, T=0.4), RunSpec("snapshots", 3, T=0.4, start="unreduced"),
             RunSpec("snapshots", 3, T=0.4, backtrack=0.01, form="mass_normalized")]
    pairs = [(spec, None) for spec in specs]
    assert coverage_statement(pairs) == "The bounds cover 1 of the 3 runs."
    assert uncovered_settings(specs[1]) == ["reading (unreduced, restart)"]
    assert uncovered_settings(specs[2]) == ["form = mass_normalized", "backtrack = 0.01 s"]
    figures = effectivity_figures(pd.DataFrame({"estimate": list(ESTIMATES), "method": "snapshots", "m": 3,
                                                "t": 0.0, "bound": 1.0, "true": 1.0, "effectivity": 1.0}),
                                  "chain", methods=["snapshots"])
    assert [fig.axes[0].get_title() for fig in figures] == [f"chain: {e} bound / true error" for e in ESTIMATES]
