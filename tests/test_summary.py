import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import norm_over_time
from reducedbasis.systems import SecondOrderSystem
from reducedbasis_studies.runs import RunSpec, error_summary, run_study, timed
from reducedbasis_studies.settings import AdaptiveSettings, SpringMassSettings
from reducedbasis_studies.setups import StudySetup, study_setup
from reducedbasis_studies.summary import (
    SUMMARY_COLUMNS,
    best_methods,
    measure_runs,
    needs_unreduced,
    summary_markdown,
    sweep_point,
)

GRID = TimeGrid(0.005, 120)
SETTINGS = SpringMassSettings()


@pytest.fixture(scope="module")
def measured():
    setup = study_setup(SETTINGS)
    specs = [RunSpec(method, m, T=0.2, dt=0.005, form=form)
             for method in ("path_derivatives", "snapshots", "modal") for form in ("standard", "mass_normalized")
             for m in (2, 4)]
    return setup, specs, measure_runs(setup, GRID, specs, repeats=2)


def test_measured_runs_match_an_independent_study_run(measured):
    setup, specs, table = measured
    assert list(table.columns) == SUMMARY_COLUMNS and len(table) == len(specs)
    reference = error_summary(run_study("spring_mass", setup.system, GRID, specs), norm_over_time)
    for column in ("err_max", "err_rms", "traj_err_rel", "basis_flops", "solve_flops", "full_flops"):
        np.testing.assert_array_equal(table[column], reference[column])
    assert (table.wall_s > 0).all() and (table.wall_s_full > 0).all()


def test_best_and_cheapest_methods():
    summary = pd.DataFrame({
        "study": ["s"] * 3, "method": ["a", "b", "c"], "form": ["standard"] * 3, "m": [2] * 3,
        "err_max": [1.0, 1.05, 2.0], "basis_flops": [10.0, 1.0, 0.1], "solve_flops": [0.0] * 3,
    })
    best = best_methods(summary).iloc[0]
    assert best.best_method == "a" and best.cheapest_method == "b" and best.cheapest_flops == 1.0


def test_markdown_names_best_methods_and_holds_every_row(measured):
    _, specs, table = measured
    text = summary_markdown(table)
    assert text.startswith("# Error versus cost") and "## spring_mass" in text
    assert "- m = 2: best **" in text
    assert text.count("\n| spring_mass |") == len(specs)


def test_sweep_point_reports_failures_instead_of_dropping_them():
    setup = study_setup(SETTINGS)
    ok = sweep_point(setup, GRID, "snapshots", 3, T=0.2, dt=0.005)
    assert ok.status.iloc[0] == "ok" and ok.err_max.iloc[0] > 0 and ok.total_flops.iloc[0] > 0
    single_mode = StudySetup("one_mode", SecondOrderSystem(np.eye(3), np.eye(3), u0=[1.0, 0, 0]), norm_over_time)
    failed = sweep_point(single_mode, GRID, "snapshots", 2, T=0.2, dt=0.005)
    assert failed.status.iloc[0] == "rank_deficient" and np.isnan(failed.err_max.iloc[0])
    assert "window 0" in failed.detail.iloc[0]


def test_bad_arguments():
    with pytest.raises(ValueError, match="settings"):
        study_setup({"n": 7})
    with pytest.raises(ValueError, match="repeats"):
        timed(lambda: None, 0)


def test_the_papers_reading_rows_are_a_posteriori_and_do_not_compete(measured):
    setup, _, _ = measured
    specs = [RunSpec("snapshots", 3, T=0.2, dt=0.005),
             RunSpec("snapshots", 3, T=0.2, dt=0.005, source="reference", start="unreduced")]
    table = measure_runs(setup, GRID, specs, repeats=1, adaptive=AdaptiveSettings())
    assert list(table.method) == ["snapshots", "snapshots_adaptive", "snapshots"]  # no adaptive twin
    assert list(table.start) == ["reduced", "reduced", "unreduced"]
    assert list(table.a_posteriori) == [False, False, True] and not table.unreduced_charged.any()
    assert table.err_max.iloc[2] < table.err_max.iloc[0]  # each window from the unreduced state
    best = best_methods(table)
    assert best.best_err_max.iloc[0] == table[table.start == "reduced"].err_max.min()
    assert needs_unreduced(RunSpec("pod", 2, T=0.4)) and not needs_unreduced(RunSpec("modal", 2, T=0.4))
