import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import norm_over_time
from reducedbasis_studies.findings import to_markdown
from reducedbasis_studies.runs import RunSpec, run_study, tidy_frame
from reducedbasis_studies.settings import SpringMassSettings
from reducedbasis_studies.setups import study_setup
from reducedbasis_studies.summary import SUMMARY_COLUMNS, SWEEP_COLUMNS, measure_runs
from reducedbasis_studies.summary_findings import (
    best_method_findings,
    controlled_findings,
    data_agreement,
    form_findings,
    read_summary,
    read_sweep,
    recomputation_differences,
    snapshots_vs_path_derivatives,
    sweep_findings,
    table_findings,
    wall_time_findings,
)


def summary_table(rows):
    """A summary table from (study, method, form, m, err_max, basis_flops, solve_flops) tuples."""
    columns = ["study", "method", "form", "m", "err_max", "basis_flops", "solve_flops"]
    frame = pd.DataFrame(rows, columns=columns)
    frame = frame.assign(T=0.4, dt=0.005, b=0.0, source="restart", err_rms=frame.err_max / 2,
                         traj_err_rel=0.1, full_flops=1e6, wall_s=0.1, wall_s_full=0.2, updates=4,
                         tolerance=np.nan, growing_windows=0, start="reduced", a_posteriori=False,
                         unreduced_charged=False, basis_eval_flops=0.0, solve_eval_flops=0.0,
                         full_eval_flops=0.0, wall_spread=0.01, wall_repeats=3, status="ok", detail="",
                         target_rel=np.nan, target=np.nan, err_bound=np.nan, bound_flops=np.nan)
    return frame[SUMMARY_COLUMNS]


# Hand-built: at m = 2 snapshots win; at m = 4 path derivatives win, but modal
# is cheaper and within 10 % of them. Mass-normalised path derivatives help at
# m = 2 (ratio 0.5) and hurt at m = 4 (ratio 2).
TABLE = summary_table([
    ("s", "path_derivatives", "standard", 2, 0.4, 10.0, 5.0),
    ("s", "snapshots", "standard", 2, 0.2, 30.0, 5.0),
    ("s", "path_derivatives", "mass_normalized", 2, 0.2 * 1.0, 10.0, 6.0),
    ("s", "path_derivatives", "standard", 4, 0.10, 20.0, 5.0),
    ("s", "snapshots", "standard", 4, 0.30, 60.0, 5.0),
    ("s", "modal", "standard", 4, 0.105, 1.0, 5.0),
    ("s", "path_derivatives", "mass_normalized", 4, 0.20, 20.0, 6.0),
])


def test_best_and_cheapest_method_per_m():
    best, cheapest = best_method_findings(TABLE, "s")
    # m = 2: the mass-normalised path derivatives tie snapshots at 0.2; idxmin keeps the first.
    assert best.values["best"][2] == ("snapshots", "standard", 0.2)
    assert best.values["best"][4] == ("path_derivatives", "standard", 0.10)
    assert cheapest.values["cheapest"][4][:2] == ("modal", "standard")  # 6 flops, err 0.105 <= 0.11
    assert cheapest.values["cheapest"][2][:2] == ("path_derivatives", "mass_normalized")  # 16 < 35 flops
    assert "m = 4: path_derivatives (standard, 0.1)" in best.text
    assert "within 10% of the best" in cheapest.text and best.holds is None
    assert best_method_findings(TABLE, "no such study") == []


def test_snapshots_beat_path_derivatives_at_some_m():
    (finding,) = snapshots_vs_path_derivatives(TABLE, "s")
    assert finding.values["better_m"] == [2] and finding.values["m"] == [2, 4]
    assert finding.values["basis_flops_ratio"] == pytest.approx(90.0 / 30.0)
    assert "at m = 2 (of m = 2, 4)" in finding.text and "3x the flops" in finding.text
    never = TABLE.assign(err_max=np.where(TABLE.method == "snapshots", 1.0, TABLE.err_max))
    assert "at no m" in snapshots_vs_path_derivatives(never, "s")[0].text
    assert snapshots_vs_path_derivatives(TABLE[TABLE.method != "snapshots"], "s") == []


def test_mass_normalised_ratio_per_m():
    findings = form_findings(TABLE, "s")
    assert len(findings) == 1  # the forms differ: no "coincide" statement
    assert findings[0].values == {"ratio": {2: 0.5, 4: 2.0}, "helped_m": [2]}
    assert "m = 2: 0.5, m = 4: 2" in findings[0].text and findings[0].text.endswith("at m = 2.")
    assert form_findings(TABLE[TABLE.form == "standard"], "s") == []


def test_runs_that_failed_compete_for_nothing_and_are_named():
    # A mass-normalised run that blew up at m = 6: no error, left out of best and cheapest,
    # named by the form finding; a reading with source = reference does not compete either.
    failed = summary_table([("s", "path_derivatives", "mass_normalized", 6, np.nan, np.nan, np.nan),
                            ("s", "path_derivatives", "standard", 6, 0.05, 20.0, 5.0),
                            ("s", "snapshots", "standard", 6, 0.001, 1.0, 1.0)])
    failed.loc[0, ["status", "detail"]] = ["failed", "propagate_exact: the run blew up"]
    failed.loc[2, "source"] = "reference"
    table = pd.concat([TABLE, failed], ignore_index=True)
    best, _ = best_method_findings(table, "s")
    assert best.values["best"][6] == ("path_derivatives", "standard", 0.05)
    ratio, broke = form_findings(table, "s")
    assert 6 not in ratio.values["ratio"]
    assert broke.values["failed"] == [("mass_normalized", 6, "failed")]
    assert "broke down (no error to compare) in the mass-normalized form at m = 6: propagate_exact" in broke.text


def test_forms_coincide_when_the_errors_agree_as_with_m_identity():
    same = TABLE.copy()
    normalised = (same.method == "path_derivatives") & (same.form == "mass_normalized")
    same.loc[normalised, "err_max"] = [0.4 * (1 + 1e-12), 0.10]
    ratio, coincide = form_findings(same, "s")
    assert ratio.values["helped_m"] == [] and ratio.text.endswith("at no m.")
    assert coincide.values["coincide"] and "M is the identity" in coincide.text
    # A ratio that rounds to 1 is not "coinciding" unless it agrees to rtol.
    close = same.copy()
    close.loc[normalised, "err_max"] = [0.4 * (1 + 1e-4), 0.10]
    assert len(form_findings(close, "s")) == 1


def sweep_table(rows):
    return pd.DataFrame([{"study": study, "method": "snapshots", "m": 4, "T": T, "dt": dt, "status": status,
                          "err_max": error, "total_flops": flops, "detail": ""}
                         for study, T, dt, status, error, flops in rows], columns=SWEEP_COLUMNS)


def test_sweep_with_a_failed_point():
    sweep = sweep_table([
        ("a", 0.2, 0.005, "ok", 0.3, 1e5), ("a", 0.2, 0.01, "ok", 0.1, 2e5),
        ("a", 0.4, 0.005, "ok", 0.5, 3e5), ("a", 0.4, 0.01, "rank_deficient", np.nan, np.nan),
        ("b", 0.2, 0.005, "ok", 0.01, 1e6),
    ])
    best_a, failed_a, best_b, failed_b = sweep_findings(sweep, ["a", "b", "c"])
    assert best_a.values["err_max"] == 0.1 and best_a.values["T"] == 0.2 and best_a.values["dt"] == 0.01
    assert best_a.values["median_by_T"] == {0.2: pytest.approx(0.2), 0.4: 0.5}
    assert "smallest err_max 0.1 at T = 0.2 s, Δt = 0.01 s (2e+05 flops)" in best_a.text
    assert failed_a.values["failed"] == [(0.4, 0.01, "rank_deficient")]
    assert failed_a.text.startswith("1 of 4 point(s) failed") and "rank_deficient" in failed_a.text
    assert failed_b.values["failed"] == [] and "No point" in failed_b.text
    assert best_b.topic == "b"
    # Every point failed: no best point, but the failures are still stated.
    (only,) = sweep_findings(sweep_table([("a", 0.2, 0.005, "failed", np.nan, np.nan)]), ["a"])
    assert only.values["failed"] == [(0.2, 0.005, "failed")]
    assert sweep_findings(read_sweep([]), ["a"]) == []


# ------------------------------------------------- a real small run (spring-mass chain)
GRID = TimeGrid(0.005, 120)


@pytest.fixture(scope="module")
def real_run():
    setup = study_setup(SpringMassSettings())
    specs = [RunSpec(method, m, T=0.2, dt=0.005, form=form)
             for method in ("path_derivatives", "snapshots") for form in ("standard", "mass_normalized")
             for m in (2, 4)]
    specs += [RunSpec("snapshots", m, T=0.2, dt=0.005, source="reference", start="unreduced") for m in (2, 4)]
    summary = measure_runs(setup, GRID, specs, repeats=1)
    standard = [spec for spec in specs if spec.form == "standard"]
    data = tidy_frame(run_study("spring_mass", setup.system, GRID, standard), {"norm_u": norm_over_time})
    return summary, {"spring_mass": data}


def test_real_run_agrees_with_its_data_and_forms_coincide(real_run, tmp_path):
    summary, data = real_run
    path = tmp_path / "runs.csv"
    summary.to_csv(path, index=False)
    assert list(read_summary([path]).columns) == SUMMARY_COLUMNS and len(read_summary([path])) == len(summary)
    (agreement,) = data_agreement(summary, data)
    assert agreement.holds and agreement.values["rows"] == 6  # both readings' rows matched to their own runs
    assert agreement.values["largest_difference"] <= 1e-12
    # Summary rows of another backtrack time than the data file's are not compared with it.
    assert recomputation_differences(summary, data, {"spring_mass": {"form": "standard", "b": 0.05}}) == []
    assert len(recomputation_differences(summary, data, {"spring_mass": {"form": "mass_normalized", "b": 0}})) == 4
    findings = table_findings(summary, ["spring_mass"])
    # The chain's M is the identity: the two forms give the same errors.
    assert any(f.values.get("coincide") for f in findings)
    assert set(snapshots_vs_path_derivatives(summary, "spring_mass")[0].values["m"]) == {2, 4}
    assert to_markdown(findings).startswith("**spring_mass**")


def test_recomputation_check_raises_on_a_perturbed_table(real_run):
    summary, data = real_run
    perturbed = summary.copy()
    perturbed.loc[0, "err_max"] += 1e-6
    assert max(recomputation_differences(perturbed, data)) == pytest.approx(1e-6, rel=1e-3)
    with pytest.raises(ValueError, match=r"summary and data files disagree: largest difference 1\.000e-06"):
        data_agreement(perturbed, data)
    other = summary.assign(study="crane")  # no row of the data files' study: the tables do not belong together
    with pytest.raises(ValueError, match="largest difference nan"):
        data_agreement(other, data)


def test_a_summary_sharing_no_run_with_the_data_says_so(real_run):
    # Found by the property test: summary.forms = [mass_normalized] against a standard-form data file
    # crashed the summary notebook; nothing can be recomputed, and the notebook says so.
    summary, data = real_run
    (finding,) = data_agreement(summary[summary.form == "mass_normalized"], data)
    assert finding.values["rows"] == 0 and finding.holds is None and "nothing to recompute" in finding.text


def test_reading_findings_compare_the_carried_runs_with_the_papers_reading():
    from reducedbasis_studies.summary_findings import reading_findings

    table = summary_table([("spring_mass", "snapshots", "standard", 2, 0.6, 1.0, 1.0),
                           ("spring_mass", "snapshots", "standard", 2, 0.2, 1.0, 1.0)])
    table.loc[1, ["start", "source", "a_posteriori"]] = ["unreduced", "reference", True]
    [finding] = reading_findings(table, "spring_mass")
    assert finding.values["ratios"] == {"snapshots": {2: pytest.approx(3.0)}}
    assert reading_findings(table.iloc[:1], "spring_mass") == []


def test_controlled_findings_count_the_targets_met_and_compare_with_the_fixed_schedule():
    table = summary_table([
        ("s", "snapshots", "standard", 4, 0.05, 10.0, 10.0),
        ("s", "snapshots_controlled", "standard", 4, 0.02, 10.0, 30.0),
        ("s", "snapshots_controlled", "standard", 4, 0.02, 10.0, 50.0),
        ("s", "snapshots", "standard", 6, 0.01, 20.0, 20.0),
        ("s", "snapshots_controlled", "standard", 6, 0.004, 20.0, 60.0),
        ("s", "snapshots_controlled", "standard", 6, 0.004, 20.0, 100.0),
    ])
    table["target_rel"] = [np.nan, 0.1, 0.01, np.nan, 0.1, 0.01]
    table["target"] = table.target_rel  # a unit peak
    table["err_bound"] = [np.nan, 0.08, 0.04, np.nan, 0.02, 0.008]
    table.loc[[2, 5], "updates"] = [9, 3]
    (finding,) = controlled_findings(table, "s")
    assert finding.values[0.1] == {"runs": 2, "met": 2, "bound_over_error": 4.5, "flops_over_fixed": 2.0}
    # At 0.01 only m = 6 meets it; its flops are 3x the fixed run's (m = 4: 3x as well).
    assert finding.values[0.01] == {"runs": 2, "met": 1, "bound_over_error": 2.0, "flops_over_fixed": 3.0}
    assert "met in 1 of 2 runs" in finding.text
    assert "miss their target updated a median 9 times, those that meet it 4 times" in finding.text
    assert controlled_findings(table[table.method == "snapshots"], "s") == []
    failed = table.copy()
    twins = failed.method.str.endswith("_controlled")
    failed.loc[twins, "status"], failed.loc[twins, "detail"] = "failed", "no error bound for this system: K"
    (finding,) = controlled_findings(failed, "s")
    assert finding.text == "Error-controlled runs: all 4 failed (no error bound for this system: K)."


def test_wall_time_findings_judge_every_run_faster_and_give_the_operation_ratios():
    # Operations over the unreduced run's 1e6 (+ 0 evaluations): 0.1, 0.2, 0.5, 0.9;
    # wall over its 0.2 s: 0.5, 0.75, 1.1, 1.5 -- two faster, the ranks agree.
    table = summary_table([
        ("s", "modal", "standard", 2, 0.1, 5e4, 5e4),
        ("s", "modal", "standard", 4, 0.1, 1e5, 1e5),
        ("s", "snapshots", "standard", 4, 0.1, 2.5e5, 2.5e5),
        ("s", "snapshots", "standard", 6, 0.1, 4.5e5, 4.5e5),
        ("s", "snapshots_controlled", "standard", 6, 0.1, 9e6, 9e6),  # not a fixed schedule
        ("c", "modal", "standard", 2, 0.1, 5e4, 5e4),                  # another study
    ])
    table["wall_s"] = [0.1, 0.15, 0.22, 0.3, 10.0, 0.5]
    (finding,) = wall_time_findings(table, "s")
    assert finding.holds is False
    values = finding.values
    assert (values["runs"], values["faster"]) == (4, 2)
    assert values["wall_ratio"] == pytest.approx((0.925, 0.5, 1.5))
    assert values["flops_ratio_slower"] == pytest.approx(0.7) and values["flops_ratio_faster"] == pytest.approx(0.15)
    assert values["spearman"] == pytest.approx(1.0)
    assert "2 of 4 are" in finding.text and "median of 3 timed runs" in finding.text
    (faster,) = wall_time_findings(table.iloc[:2], "s")
    assert faster.holds is True and np.isnan(faster.values["flops_ratio_slower"])
    assert wall_time_findings(table[table.study == "x"], "x") == []
