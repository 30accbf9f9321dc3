"""The error bound's effectivity on a study's runs (reducedbasis_studies.error_bounds)."""

import numpy as np

from reducedbasis.grid import TimeGrid
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis_studies.error_bounds import (
    ESTIMATES,
    bounded_runs,
    companion_runner,
    effectivity_frame,
    effectivity_summary,
)
from reducedbasis_studies.runs import RunSpec, run_study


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
