import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import norm_over_time
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import simulate_full
from reducedbasis_studies.runs import RunSpec, error_summary, run_controlled, run_study, timed
from reducedbasis_studies.settings import SpringMassSettings, SummarySettings
from reducedbasis_studies.setups import StudySetup, study_setup
from reducedbasis_studies.summary import (
    CONTROLLED_SUFFIX,
    EVALUATION_COLUMNS,
    SUMMARY_COLUMNS,
    Control,
    best_methods,
    measure_runs,
    needs_unreduced,
    summary_markdown,
    sweep_point,
    total_flops,
)
from reducedbasis_studies.summary_findings import read_summary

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
    assert list(table.columns) == SUMMARY_COLUMNS + ["row"] and len(table) == len(specs)
    assert list(table.row) == list(range(len(specs)))
    reference = error_summary(run_study("spring_mass", setup.system, GRID, specs), norm_over_time)
    for column in ("err_max", "err_rms", "traj_err_rel", "basis_flops", "solve_flops", "full_flops"):
        np.testing.assert_array_equal(table[column], reference[column])
    assert (table.wall_s > 0).all() and (table.wall_s_full > 0).all()
    assert (table[EVALUATION_COLUMNS] == 0.0).all().all()  # the chain's K and p are constant


def test_the_crane_rows_charge_the_models_evaluations_as_the_crane_study_does():
    from reducedbasis_studies.crane import crane_study
    from reducedbasis_studies.settings import CraneSettings

    grid = TimeGrid(0.005, 80)  # two windows of 0.2 s
    settings = CraneSettings(m=(4,), T=0.2, compared=(), backtracks=(0.0,))
    setup = study_setup(settings)
    specs = [RunSpec(method, 4, T=0.2, dt=0.01) for method in ("path_derivatives", "snapshots")]
    table = measure_runs(setup, grid, specs, repeats=2)
    errors = crane_study(settings, grid, forms=["standard"], sources=()).errors()
    errors = errors[(errors.start == "reduced") & (errors.source == "restart")].set_index("method")
    for row in table.itertuples():  # two counts of the same evaluations, by two code paths
        assert row.basis_eval_flops == errors.loc[row.method, "basis_eval_flops"] > 0
        assert row.solve_eval_flops == errors.loc[row.method, "solve_eval_flops"] > 0
        assert row.full_eval_flops == errors.loc[row.method, "full_eval_flops"] > 0
    assert (total_flops(table) == table.basis_flops + table.solve_flops + table.basis_eval_flops
            + table.solve_eval_flops).all()
    # The path-derivative basis is charged its K and p derivatives (Taylor series), not only K(t0) and p(t0).
    from reducedbasis_studies.crane_cost import evaluation_costs

    costs = evaluation_costs(setup.meter.crane)
    path = table[table.method == "path_derivatives"].iloc[0]
    assert path.basis_eval_flops > 2 * (costs["stiffness"] + costs["load"])  # two windows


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
    table = measure_runs(setup, GRID, specs, repeats=1, control=Control((0.1,), t_min=0.05))
    assert list(table.method) == ["snapshots", "snapshots_controlled", "snapshots"]  # no controlled twin
    assert list(table.start) == ["reduced", "reduced", "unreduced"]
    assert list(table.a_posteriori) == [False, False, True] and not table.unreduced_charged.any()
    assert table.err_max.iloc[2] < table.err_max.iloc[0]  # each window from the unreduced state
    best = best_methods(table)
    assert best.best_err_max.iloc[0] == table[table.start == "reduced"].err_max.min()
    assert needs_unreduced(RunSpec("pod", 2, T=0.4)) and not needs_unreduced(RunSpec("modal", 2, T=0.4))


def test_controlled_twins_bound_their_error_and_follow_the_runs_a_user_can_make():
    setup = study_setup(SETTINGS)
    specs = [RunSpec("snapshots", 5, T=0.2, dt=0.005), RunSpec("modal", 3, T=0.2),
             RunSpec("path_derivatives", 4, T=0.2, form="mass_normalized")]
    table = measure_runs(setup, GRID, specs, repeats=1, control=Control((0.1, 0.01), t_min=0.05))
    assert list(table.method) == ["snapshots", "snapshots_controlled", "snapshots_controlled", "modal",
                                  "path_derivatives", "path_derivatives_controlled",
                                  "path_derivatives_controlled"]  # modal's basis does not follow the state
    twins = table[table.method.str.endswith(CONTROLLED_SUFFIX)]
    peak = np.max(norm_over_time(simulate_full(setup.system, GRID).u))
    np.testing.assert_allclose(twins.target, twins.target_rel * peak, rtol=1e-14)
    assert (twins["T"] == 0.05).all() and (twins.status == "ok").all() and (twins.form.iloc[2:] != "standard").all()
    # The bound holds on the plotted quantity, a run whose bound stays within the target meets it,
    # and the bound's work is part of the solve.
    assert (twins.err_max <= twins.err_bound).all()
    kept = twins[twins.err_bound <= twins.target]
    assert len(kept) >= 2 and (kept.err_max <= kept.target).all()
    assert ((0 < twins.bound_flops) & (twins.bound_flops < twins.solve_flops)).all()
    fixed = table[~table.method.str.endswith(CONTROLLED_SUFFIX)]
    assert fixed[["target_rel", "target", "err_bound", "bound_flops"]].isna().all().all()
    assert table.tolerance.isna().all()
    # A tighter target at the same size updates at least as often.
    for method in ("snapshots", "path_derivatives"):
        pair = twins[twins.method == method + CONTROLLED_SUFFIX]
        assert pair.updates.iloc[1] >= pair.updates.iloc[0]


def test_the_fixed_runs_and_the_twins_of_two_jobs_merge_into_the_table_of_one(tmp_path):
    # summary_runs and summary_twins split measure_runs's rows; read_summary puts them back in order.
    setup = study_setup(SETTINGS)
    specs = [RunSpec("snapshots", 3, T=0.2, dt=0.005), RunSpec("modal", 2, T=0.2),
             RunSpec("path_derivatives", 3, T=0.2, form="mass_normalized")]
    control = Control((0.1, 0.01), t_min=0.05)
    paths = {}
    for rows in ("all", "fixed", "controlled"):
        paths[rows] = tmp_path / f"{rows}.csv"
        measure_runs(setup, GRID, specs, repeats=1, control=control, rows=rows).to_csv(paths[rows], index=False)
    fixed, twins = pd.read_csv(paths["fixed"]), pd.read_csv(paths["controlled"])
    assert not fixed.method.str.endswith(CONTROLLED_SUFFIX).any() and len(fixed) == len(specs)
    assert twins.method.str.endswith(CONTROLLED_SUFFIX).all() and len(twins) == 4
    whole = read_summary([paths["all"]])
    for order in ([paths["fixed"], paths["controlled"]], [paths["controlled"], paths["fixed"]]):
        merged = read_summary(order)
        timed = ["wall_s", "wall_s_full", "wall_spread"]
        pd.testing.assert_frame_equal(merged.drop(columns=timed), whole.drop(columns=timed))
    with pytest.raises(ValueError, match="rows must be one of"):
        measure_runs(setup, GRID, specs, repeats=1, rows="twins")
    # Two studies, as the workflow lists them (every fixed table, then every twins table): each study
    # stays where it first appears, its rows in their place; the same row twice is refused.
    other = fixed.assign(study="another")
    other.to_csv(tmp_path / "other_fixed.csv", index=False)
    twins.assign(study="another").to_csv(tmp_path / "other_twins.csv", index=False)
    both = read_summary([paths["fixed"], tmp_path / "other_fixed.csv", paths["controlled"],
                         tmp_path / "other_twins.csv"])
    assert list(both.study) == len(whole) * ["spring_mass"] + len(whole) * ["another"]
    assert list(both.method) == 2 * list(whole.method)
    with pytest.raises(ValueError, match="a study's row appears twice"):
        read_summary([paths["all"], paths["fixed"]])
    with pytest.raises(ValueError, match="no summary table"):
        read_summary([])


def test_a_system_outside_the_bounds_assumptions_gets_failed_twins_and_its_other_rows():
    # A rigid-body mode: K is singular, the energy norm is no norm and the bound does not apply.
    stiffness = np.array([[1.0, -1.0], [-1.0, 1.0]])
    free = StudySetup("free", SecondOrderSystem(np.eye(2), stiffness, u0=[1.0, 0.0]), norm_over_time,
                      output_rows=np.eye(2))
    table = measure_runs(free, GRID, [RunSpec("snapshots", 1, T=0.2, dt=0.005)], repeats=1,
                         control=Control((0.1,), t_min=0.05))
    assert list(table.status) == ["ok", "failed"]
    assert table.detail.iloc[1].startswith("no error bound for this system") and np.isnan(table.err_max.iloc[1])
    assert table.target.iloc[1] > 0
    unbounded = StudySetup("chain", study_setup(SETTINGS).system, norm_over_time)
    with pytest.raises(ValueError, match="output_rows"):
        measure_runs(unbounded, GRID, [RunSpec("snapshots", 2, T=0.2, dt=0.005)], repeats=1,
                     control=Control((0.1,), t_min=0.05))
    with pytest.raises(ValueError, match=r"summary.targets: 1.5"):
        SummarySettings(targets=(1.5,))
    with pytest.raises(ValueError, match=r"spec.backtrack = 0.01"):
        run_controlled(free.system, GRID, RunSpec("snapshots", 1, T=0.2, dt=0.005, backtrack=0.01), 1.0, 0.05,
                       "extrapolate")
    # An output that never moves has no target relative to its peak.
    still = StudySetup("still", SecondOrderSystem(np.eye(2), np.diag([1.0, 4.0]), u0=[1.0, 0.0]),
                       lambda u: np.asarray(u)[1] * 0.0, output_rows=np.eye(2)[1:])
    table = measure_runs(still, GRID, [RunSpec("snapshots", 1, T=0.2, dt=0.005)], repeats=1,
                         control=Control((0.1,), t_min=0.05))
    assert list(table.status) == ["ok", "failed"] and "zero throughout" in table.detail.iloc[1]


def test_the_studies_output_rows_bound_their_plotted_quantity():
    from reducedbasis_studies.settings import CraneSettings

    rng = np.random.default_rng(3)
    for setup in (study_setup(SETTINGS), study_setup(CraneSettings())):
        u, w = rng.normal(size=(2, setup.system.n, 20))
        assert (np.abs(setup.quantity(u) - setup.quantity(w))
                <= np.linalg.norm(setup.output_rows @ (u - w), axis=0) * (1 + 1e-12)).all()
        np.testing.assert_allclose(setup.quantity(u), np.linalg.norm(setup.output_rows @ u, axis=0), rtol=1e-14)


def test_sweep_points_and_adaptive_tables_count_the_same_evaluations_as_the_summary():
    from reducedbasis_studies.adaptive import compare_schedules
    from reducedbasis_studies.settings import CraneSettings

    grid = TimeGrid(0.005, 80)
    setup = study_setup(CraneSettings())
    (summary_row,) = measure_runs(setup, grid, [RunSpec("snapshots", 5, T=0.2, dt=0.01)], repeats=1).itertuples()
    point = sweep_point(setup, grid, "snapshots", 5, 0.2, 0.01).iloc[0]
    assert point.total_flops == total_flops(pd.DataFrame([summary_row._asdict()])).iloc[0]
    table, _ = compare_schedules(setup.system, setup.quantity, grid, "snapshots", 5, tolerance=0.7, t_min=0.1,
                                 t_check=0.05, tolerances=[], periods=[0.2], dt=0.01, options=setup.options,
                                 meter=setup.meter)
    fixed = table[table.schedule == "fixed"].iloc[0]
    assert fixed.total_flops == point.total_flops
    bare, _ = compare_schedules(setup.system, setup.quantity, grid, "snapshots", 5, tolerance=0.7, t_min=0.1,
                                t_check=0.05, tolerances=[], periods=[0.2], dt=0.01, options=setup.options)
    assert bare[bare.schedule == "fixed"].total_flops.iloc[0] == summary_row.basis_flops + summary_row.solve_flops


def test_timing_stops_at_the_fewest_repeats_that_pin_the_median(monkeypatch):
    import reducedbasis_studies.runs as runs_module

    def clock(walls):
        ticks = iter(np.cumsum([0.0] + [x for wall in walls for x in (wall, 0.0)]))
        return lambda: float(next(ticks))

    monkeypatch.setattr(runs_module.time, "perf_counter", clock([1.0, 1.02, 1.05, 9.0, 9.0]))
    _, median, walls = timed(lambda: None, 5, min_repeats=3, spread=0.10)
    assert walls == pytest.approx([1.0, 1.02, 1.05]) and median == pytest.approx(1.02)
    monkeypatch.setattr(runs_module.time, "perf_counter", clock([1.0, 1.5, 1.0, 1.01, 3.0]))
    _, _, walls = timed(lambda: None, 5, min_repeats=3, spread=0.10)
    assert len(walls) == 5  # the range never fell within 10 % of the median
    monkeypatch.setattr(runs_module.time, "perf_counter", clock([1.0, 1.0, 1.0]))
    _, _, walls = timed(lambda: None, 3)
    assert len(walls) == 3  # without a spread: every repeat
    for kwargs in ({"min_repeats": 6}, {"min_repeats": 0}, {"spread": 0.0}, {"spread": float("nan")}):
        with pytest.raises(ValueError, match="min_repeats|spread"):
            timed(lambda: None, 5, **kwargs)


def test_on_a_coarser_grid_the_twins_take_t_min_in_whole_steps():
    # A model's own grid of 0.02 s does not divide the controller's default t_min = 0.05 s: the twins
    # rebuild at most every 0.06 s there (issue 32), and say so; on the paper's grid t_min is kept.
    from reducedbasis_studies.settings.beyond import twin_t_min
    from reducedbasis_studies.summary_findings import twin_interval_statement

    assert twin_t_min(0.05, 0.005) == 0.05 and twin_t_min(0.05, 0.02) == 0.06 and twin_t_min(0.06, 0.02) == 0.06
    setup = study_setup(SETTINGS)
    coarse = TimeGrid(0.02, 30)
    table = measure_runs(setup, coarse, [RunSpec("snapshots", 4, T=0.2, dt=0.02)], repeats=1,
                         control=Control((0.1,), t_min=0.05))
    twins = table[table.method.str.endswith(CONTROLLED_SUFFIX)]
    assert len(twins) == 1 and (twins["T"] == 0.06).all() and (table.status == "ok").all()
    statement = twin_interval_statement(table, coarse.step)
    assert "at most every 0.06 s" in statement and "0.02 s" in statement
    assert "no error-controlled twins" in twin_interval_statement(table[~table.index.isin(twins.index)], 0.02).lower()


def test_the_error_versus_cost_figure_shows_only_the_runs_that_stayed_bounded():
    # An unstable run's err_max (1e272 on a coarse grid's mass-normalised run) broke the log axis's
    # tick labels; the figure leaves such rows to the table.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from reducedbasis_studies.figures import plot_error_vs_cost

    rows = pd.DataFrame({"study": "s", "method": ["snapshots", "modal", "ritz"], "form": "standard", "m": [2, 3, 4],
                         "err_max": [1e-3, 6.6e272, 2e-4], "basis_flops": 1e4, "solve_flops": 1e5,
                         "start": "reduced", "status": ["ok", "unstable", "ok"]})
    fig, ax = plt.subplots()
    plot_error_vs_cost(rows, ax, "s")
    plotted = np.concatenate([line.get_ydata() for line in ax.get_lines()])
    assert sorted(plotted) == [2e-4, 1e-3]
    fig.canvas.draw()  # the tick labels format
    plt.close(fig)
