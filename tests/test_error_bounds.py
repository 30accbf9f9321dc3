"""The error bound's effectivity on a study's runs (reducedbasis_studies.error_bounds)."""

import numpy as np

from reducedbasis.grid import TimeGrid
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis_studies.error_bounds import bounded_runs, effectivity_frame, effectivity_summary
from reducedbasis_studies.runs import RunSpec, run_study


def test_the_effectivity_of_the_chain_runs_the_bound_covers():
    system = spring_mass_system()
    grid = TimeGrid(0.005, 200)
    specs = [RunSpec("modal", 3, T=0.4), RunSpec("snapshots", 3, T=0.4, dt=0.005),
             RunSpec("snapshots", 3, T=0.4, dt=0.005, start="unreduced")]
    result = run_study("spring_mass", system, grid, specs)
    pairs = bounded_runs(result.runs)
    assert [spec.start for spec, _ in pairs] == ["reduced", "reduced"]  # the unreduced start is not covered
    frame = effectivity_frame(system, result.full, pairs)
    assert len(frame) == 2 * grid.times.size
    summary = effectivity_summary(frame).set_index("method")
    assert abs(summary.loc["modal", "median"] - 1.0) < 1e-9  # exact: the error is the out-of-basis modes
    assert summary.loc["snapshots", "min"] >= 1.0 and summary.loc["snapshots", "within_1_10"] == 1.0
    assert np.all(frame.bound >= frame.true - 1e-12)
