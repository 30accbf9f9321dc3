"""Tests of the crane notebook's findings (``reducedbasis_studies.crane_findings``).

Each verdict rule on a small hand-built table with a known answer, the table
helpers of the notebook, and one real short study whose reported numbers must
equal its tables'.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis_studies import crane_findings as cf
from reducedbasis_studies import crane_reference_findings as crf
from reducedbasis_studies.crane import crane_study
from reducedbasis_studies.crane_checks import exact_vs_linear, integration_check, snapshot_tolerance_table
from reducedbasis_studies.findings import Finding, growing_mode_findings, to_markdown
from reducedbasis_studies.settings import CraneSettings, CraneToleranceSettings

PAPER_GRID = TimeGrid(0.005, 400)


# ------------------------------------------------------------ hand-built tables
def make_frame(tip_peak=0.0868, t_peak=1.14, tau_peaks=(21.7, 7.5)):
    """An unreduced run on 0..2 s whose tip peaks at ``t_peak`` and whose |tau_k| peak at ``tau_peaks``."""
    t = np.round(np.arange(0, 401) * 0.005, 10)
    tip = tip_peak * np.exp(-((t - t_peak) / 0.3) ** 2)
    tip[0] = 0.0
    frame = pd.DataFrame({"method": "full", "m": 8, "t": t, "tip": tip})
    shape = np.sin(np.pi * t)
    for k, peak in enumerate(tau_peaks):
        frame[f"tau_{k + 1}"] = (-1) ** k * peak * shape + 0.0  # no -0.0 at t = 0
    return frame


def make_errors(err_max, method="snapshots", sizes=None, source="restart", b=0.0, form="standard",
                start="reduced"):
    sizes = sizes or [4 + i for i in range(len(err_max))]
    return pd.DataFrame({"method": method, "form": form, "start": start, "source": source, "b": b, "m": sizes,
                         "err_max": err_max, "tau_err_max": [10 * e for e in err_max],
                         "traj_err_rel": [5 * e for e in err_max]})


def make_jumps(values):
    """Jumps table: ``values[(source, b, m)] = (jump_tip, jump_norm_u, jump_norm_v)``, two updates each."""
    rows = []
    for (source, b, m), (tip, norm_u, norm_v) in values.items():
        for window, sign in ((1, 1.0), (2, -0.5)):
            rows.append({"method": "snapshots", "form": "standard", "start": "reduced", "source": source,
                         "b": b, "m": m,
                         "window": window, "t": 0.4 * window, "jump_tip": sign * tip,
                         "jump_norm_u": sign * norm_u, "jump_norm_v": sign * norm_v,
                         "jump_norm_a": sign * 2.0,
                         "jump_tau_1": sign * norm_u * 1e3, "jump_tau_2": 0.0,
                         "jump_tau_1_upper": sign * 3.0, "jump_tau_2_upper": -4.0})
    return pd.DataFrame(rows)


def make_costs(path_basis, snap_basis, solve=1e6, full=5e5, sizes=(4, 7)):
    rows = []
    for method, basis in (("path_derivatives", path_basis), ("snapshots", snap_basis)):
        for m, value in zip(sizes, basis):
            rows.append({"method": method, "m": m, "err_max": 0.01 if method == "snapshots" else 0.02,
                         "basis_total_flops": value, "basis_eval_flops": value / 2,
                         "solve_total_flops": solve, "total_flops": value + solve, "full_total_flops": full,
                         "basis_K_evals": 1000 if method == "snapshots" else 5,
                         "max_derivative_order": 0 if method == "snapshots" else 2 * m})
    return pd.DataFrame(rows)


def by_text(findings, start):
    matches = [f for f in findings if f.text.startswith(start)]
    assert len(matches) == 1, [f.text for f in findings]
    return matches[0]


# ----------------------------------------------------------------- verdict rules
def test_err_max_monotone_or_not():
    frame = make_frame()
    falling = cf.accuracy_findings(frame, make_errors([0.04, 0.02, 0.001]), ["snapshots"])
    rising = cf.accuracy_findings(frame, make_errors([0.04, 0.05, 0.001]), ["snapshots"])
    assert [f.holds for f in falling] == [None, True]
    assert [f.holds for f in rising] == [None, False]
    assert falling[0].values["m"] == [4, 5, 6]
    np.testing.assert_allclose(falling[0].values["err_max_percent"],
                               [100 * e / 0.0868 for e in (0.04, 0.02, 0.001)])
    assert "0.04, 0.02, 0.001 m" in falling[0].text and "46, 23, 1.2 %" in falling[0].text
    # one size: no trend, no verdict
    single = cf.accuracy_findings(frame, make_errors([0.04]), ["snapshots"])
    assert single[1].holds is None and "one basis size" in single[1].text


def test_backtracking_makes_the_jumps_smaller_or_bigger():
    base = {("restart", 0.0, 4): (1e-17, 2e-17, 3e-5), ("restart", 0.0, 7): (0.0, 1e-17, 7e-11),
            ("reference", 0.0, 4): (1.5e-3, 2e-3, 0.06), ("reference", 0.0, 7): (2e-4, 3e-4, 5e-4)}
    smaller = {("restart", 0.02, 4): (4e-4, 5e-4, 1e-5), ("restart", 0.02, 7): (4e-5, 5e-5, 1e-11),
               ("reference", 0.02, 4): (1e-3, 2e-3, 0.2), ("reference", 0.02, 7): (1e-4, 3e-4, 5e-3)}
    bigger = {("restart", 0.02, 4): (4e-4, 5e-4, 0.08), ("restart", 0.02, 7): (4e-5, 5e-5, 1e-11),
              ("reference", 0.02, 4): (2.1e-3, 2e-3, 0.2), ("reference", 0.02, 7): (1.2e-4, 3e-4, 5e-3)}
    errors = pd.concat([make_errors([0.04, 0.001], sizes=[4, 7], source=source, b=b)
                        for source in ("restart", "reference") for b in (0.0, 0.02)])
    frame = make_frame()
    for table, verdicts, counts in ((smaller, [True, True], [2, 2]), (bigger, [False, False], [1, 1])):
        findings = cf.jump_findings(frame, errors, make_jumps({**base, **table}), (0.0, 0.02))
        back = [f for f in findings if f.text.startswith("Backtracking") and f.holds is not None]
        assert [f.holds for f in back] == verdicts
        assert [f.values["smaller"] for f in back] == counts
        assert [f.values["quantity"] for f in back] == ["jump_norm_v", "jump_tip"]
        assert back[0].values["before"] == [3e-5, 7e-11]
        assert by_text(findings, "Backtracking by b = 0.02 s, restart").values["jump_tip_after"] == 4e-4
        measured = by_text(findings, "reference, b = 0.02 s")
        assert measured.holds is None and measured.values["jump_tip"] == [table[("reference", 0.02, 4)][0],
                                                                          table[("reference", 0.02, 7)][0]]
        assert measured.values["jump_tau_upper"] == 4.0  # largest |upper-partition force| over both LABs
    # restart continuity: round-off holds, a real jump does not
    continuity = "Restart snapshots, b = 0: the d"
    continuous = by_text(cf.jump_findings(frame, errors, make_jumps(base), (0.0,)), continuity)
    assert continuous.holds is True and continuous.values["jump_norm_u"] == 2e-17
    broken = {**base, ("restart", 0.0, 7): (1e-6, 1e-6, 7e-11)}
    assert by_text(cf.jump_findings(frame, errors, make_jumps(broken), (0.0,)), continuity).holds is False


def test_mass_normalised_form_better_for_k_of_n_sizes():
    forms = pd.DataFrame({"method": ["snapshots"] * 3 + ["path_derivatives"] * 3, "m": [4, 5, 6] * 2,
                          "err_max_standard": [0.04, 0.03, 0.001, 0.07, 0.05, 0.003],
                          "err_max_mass_normalized": [0.03, 0.035, 0.005, 0.02, 0.01, 0.002]})
    findings = cf.form_findings(forms, ["path_derivatives", "snapshots"])
    assert [f.values["method"] for f in findings] == ["path_derivatives", "snapshots"]
    assert [(f.values["better"], f.values["sizes"]) for f in findings] == [(3, 3), (1, 3)]
    assert "at 1 of 3 sizes" in findings[1].text and "m = 4: 0.04 → 0.03 m" in findings[1].text
    assert cf.form_findings(forms.drop(columns="err_max_mass_normalized"), ["snapshots"]) == []


def test_a_reference_value_within_or_outside_its_tolerance():
    inside = crf.compare_with_reference("r", crf.TIP_PEAK, 0.0870)
    outside = crf.compare_with_reference("r", crf.TIP_PEAK, 0.0874)
    assert inside.holds is True and outside.holds is False
    assert inside.values["difference"] == pytest.approx(0.0002)
    assert "0.087 m, within 0.0005 m of 0.0868 m (docs/models.md" in inside.text
    # the paper case: every reference number of docs/models.md
    exact = pd.DataFrame({"factor": [1.0, 0.5], "tip_diff_relative": [0.01498, 0.0036],
                          "vector_diff_relative": [0.0336, 0.016], "halving_ratio": [np.nan, 4.25]})
    frame = make_frame()
    empty = pd.DataFrame(columns=["dt", "m", "atol_relative", "atol_window0", "shift_max"])
    no_costs = make_costs([1, 2], [3, 4]).iloc[:0]
    errors, jumps = make_errors([0.0392, 0.001]), make_jumps({})
    settings = CraneSettings()
    findings = crf.reference_findings(frame, errors, jumps, no_costs, empty, exact, settings, PAPER_GRID)
    references = [f for f in findings if f.topic.startswith("Reference numbers")]
    assert [f.values["reference"] for f in references] == [0.0868, 1.14, 21.7, 7.5, 1.5, 5.0, 4.0,
                                                           0.039, 0.028]
    # everything agrees but the first specification's 5 % for the vector (3.36 % measured) and the
    # err_max of m = 5 (0.001 m here against 0.028 m)
    assert [f.holds for f in references] == [True, True, True, True, True, False, True, True, False]
    other = crf.reference_findings(frame, errors, jumps, no_costs, empty, exact, CraneSettings(T=0.2),
                                  PAPER_GRID)
    assert len([f for f in other if f.topic.startswith("Reference numbers")]) == 7  # other runs: no err_max
    assert references[5].values["measured"] == pytest.approx(3.36)
    off = crf.reference_findings(make_frame(tip_peak=0.09, tau_peaks=(21.9, 7.5)), errors, jumps, no_costs,
                                empty, exact, CraneSettings(), PAPER_GRID)
    assert [f.holds for f in off if f.topic.startswith("Reference")][:4] == [False, True, False, True]
    # not the paper case: nothing compared
    short = crf.reference_findings(frame, errors, jumps, make_costs([1, 2], [3, 4]), empty, exact,
                                  CraneSettings(), TimeGrid(0.005, 160))
    note = [f for f in short if f.topic.startswith("Reference")]
    assert len(note) == 1 and note[0].holds is None and "Not compared" in note[0].text


def test_path_derivative_basis_cheaper_or_dearer_than_snapshots():
    frame, errors = make_frame(), make_errors([0.04, 0.001], sizes=[4, 7])
    jumps = make_jumps({})
    cheaper = crf.paper_findings(frame, errors, jumps, make_costs([2e4, 6e4], [9e5, 1.4e6]), ["snapshots"])
    dearer = crf.paper_findings(frame, errors, jumps, make_costs([2e4, 2e6], [9e5, 1.4e6]), ["snapshots"])
    claim = by_text(cheaper, "The paper argues")
    assert claim.holds is False and claim.values["dearer"] == 0
    np.testing.assert_allclose(claim.values["basis_ratio_path_over_snapshots"], [2e4 / 9e5, 6e4 / 1.4e6])
    assert claim.values["basis_over_solve_max"] == pytest.approx(1.4)  # 1.4e6 flops basis over 1e6 solve
    assert by_text(dearer, "The paper argues").holds is True
    # the cost statements
    costs = cf.cost_findings(make_costs([2e4, 6e4], [9e5, 1.4e6]), 8)
    assert costs[0].values["basis_ratio"] == pytest.approx([45.0, 1.4e6 / 6e4])
    assert costs[1].values["solve_more"] == 3  # 1e6 flops solve against 1.4e6 flops basis: 3 of 4
    assert costs[2].values["dearer"] == 4 and "every reduced run (4 of 4)" in costs[2].text
    assert costs[3].values["snapshots_more_accurate"] == 2
    assert cf.cost_findings(make_costs([1, 2], [3, 4]).query("method == 'snapshots'"), 8) == []


def test_integration_share_below_or_above_the_budget():
    table = pd.DataFrame({"method": "snapshots", "m": [4, 4, 4, 7, 7, 7],
                          "integration": ["gauss", "dop853", "dop853"] * 2, "rtol": [np.nan, 1e-13, 1e-11] * 2,
                          "tip_change_max": [2e-11, 0.0, 3e-10, 1.6e-10, 0.0, 1.2e-9],
                          "study": [True, False, False] * 2})
    below = cf.integration_findings(table)
    assert below[1].holds is True and below[1].values["tip_change_max"] == 1.6e-10
    assert "collocation" in below[1].text
    assert below[0].values["tip_change_max"] == {"collocation (Gauss, 4 stages)": 1.6e-10,
                                                 "DOP853 rtol 1e-13": 0.0, "DOP853 rtol 1e-11": 1.2e-9}
    above = cf.integration_findings(table.assign(tip_change_max=table.tip_change_max * 1e3))
    assert above[1].holds is False
    assert cf.integration_findings(table.assign(study=False))[1].holds is None


def test_snapshot_tolerance_expectations():
    frame = make_frame()
    peak0 = 1.6e-3
    rows = [{"dt": dt, "m": m, "atol_relative": a, "atol_window0": a * peak0, "shift_max": shift,
             "min_kept_ratio": 1e-7}
            for dt, m, a, shift in [
                (0.01, 7, 1e-17, 0.0), (0.01, 7, 1e-11, 2e-9), (0.01, 7, 1e-8, 5.5e-5),
                (0.01, 6, 1e-17, 0.0), (0.01, 6, 1e-11, 3.7e-6), (0.01, 6, 1e-8, 1.6e-3),
                (0.005, 7, 1e-17, 0.0), (0.005, 7, 1e-11, 1.1e-3), (0.005, 7, 1e-8, 1.2e-3)]]
    findings = crf.snapshot_tolerance_expectations(frame, pd.DataFrame(rows), 0.01)
    at = {f.values["dt"]: f for f in findings if "expected" in f.values}
    # 1e-11 x 1.6e-3 m is nearest 1e-14 m: m = 6 moves by 3.7e-6 m > 1e-7 m at dt = 0.01
    assert at[0.01].holds is False and at[0.01].values["shift_max"] == [3.7e-6, 2e-9]
    assert at[0.005].holds is True and at[0.005].values["shift_max"] == [1.1e-3]
    ratio = by_text(findings, "At dt = 0.01 s and atol_relative 1e-08")
    assert ratio.values["tip_peak_over_window0_peak"] == pytest.approx(0.0868 / peak0, rel=1e-3)
    assert ratio.values["loosest_shift_max"] == 1.6e-3
    bound = by_text(findings, "The first specification's bound")
    assert bound.holds is False and bound.values["shift_max"] == 1.6e-3
    # when the tolerance nearest 1e-14 m is the tightest run itself, nothing is compared
    tight = pd.DataFrame(rows[:2]).assign(atol_relative=[1e-14, 1e-8],
                                          atol_window0=lambda t: t.atol_relative * peak0)
    degenerate = crf.snapshot_tolerance_expectations(frame, tight, 0.01)[0]
    assert degenerate.holds is None and degenerate.values["compared"] is False
    measured = cf.tolerance_findings(pd.DataFrame(rows))
    assert [f.values.get("m") for f in measured[1:]] == [7, 6, 7]  # by (dt, m), dt ascending
    assert measured[3].values["atol_relative"] == [1e-8, 1e-11, 1e-17]  # loosest first


# ----------------------------------------------------------------- helpers
def test_largest_jumps_and_figure_helpers():
    jumps = make_jumps({("restart", 0.0, 4): (1e-17, 2e-17, 3e-5), ("reference", 0.0, 4): (1e-3, 2e-3, 0.06)})
    largest = cf.largest_jumps(jumps)
    assert list(largest.source) == ["restart", "reference"]
    assert largest.jump_norm_v.tolist() == [3e-5, 0.06] and (largest.jump_tau_2_upper == 4.0).all()
    assert len(cf.largest_jumps(jumps, method="snapshots", form="mass_normalized")) == 0
    assert cf.deformed_frame_times(TimeGrid(0.005, 400)) == ([0.25 * k for k in range(1, 9)],
                                                            [50 * k for k in range(1, 9)])
    assert cf.tip_figure_paths([], (4, 7)) == ["../results/manual/fig11_crane_m4.png",
                                               "../results/manual/fig14_crane_m7.png"]
    with pytest.raises(ValueError, match="one figure per basis size"):
        cf.tip_figure_paths(["a.png"], (4, 7))


def test_findings_render():
    findings = cf.unreduced_findings(make_frame())
    assert findings[0].values["tip_peak"] == pytest.approx(0.0868) and findings[0].values["t_peak"] == 1.14
    assert findings[0].values["tau_peaks"] == pytest.approx({"tau_1": 21.7, "tau_2": 7.5})
    text = to_markdown(findings)
    assert ("Tip peak 0.0868 m at t = 1.140 s; max |tau_1| = 21.70 N, max |tau_2| = 7.50 N; "
            "τ(0) = 0, 0 N.") in text


# ----------------------------------------------------------------- a real study
@pytest.fixture(scope="module")
def tables():
    tolerance = CraneToleranceSettings(dt=(0.01,), m=(8,), atol_relative=(1e-8, 1e-14))
    settings = CraneSettings(m=(4, 8), backtracks=(0.0, 0.02), tolerance=tolerance)
    grid = TimeGrid(0.005, 160)
    study = crane_study(settings, grid, forms=["standard", "mass_normalized"])
    return {
        "frame": study.frame(), "errors": study.errors(), "jumps": study.jumps(), "forms": study.forms(),
        "costs": study.costs(),
        "tolerance": snapshot_tolerance_table(study, sizes=tolerance.m, spacings=tolerance.dt,
                                              atol_relatives=tolerance.atol_relative),
        "integration": integration_check(study, rtols=[10 * settings.rtol, settings.rtol / 10]),
        "exact": exact_vs_linear(settings.n_sections, factors=(1.0, 0.5), grid=TimeGrid(0.01, 40)),
        "settings": settings, "grid": grid, "study": study,
    }


def test_the_findings_of_a_real_study_report_its_tables(tables):
    frame, errors, jumps, forms, costs = (tables[k] for k in ("frame", "errors", "jumps", "forms", "costs"))
    tolerance, integration, exact, settings = (tables[k] for k in ("tolerance", "integration", "exact",
                                                                   "settings"))
    findings = cf.crane_findings(frame, errors, jumps, forms, costs, tolerance, integration, exact, settings)
    assert all(isinstance(f, Finding) for f in findings)
    full = frame[frame.method == "full"]
    unreduced = findings[0]
    assert unreduced.values["tip_peak"] == full.tip.max()
    assert unreduced.values["t_peak"] == full.t[full.tip.idxmax()]
    assert unreduced.values["tau_peaks"] == {"tau_1": full.tau_1.abs().max(), "tau_2": full.tau_2.abs().max()}
    assert unreduced.values["n"] == 8

    data = errors[(errors.method == "snapshots") & (errors.form == "standard") & (errors.start == "reduced")
                  & (errors.source == "restart") & (errors.b == 0)].sort_values("m")
    accuracy = [f for f in findings if f.topic.startswith("Accuracy") and f.values.get("method") == "snapshots"]
    assert accuracy[0].values["err_max"] == data.err_max.tolist()
    assert accuracy[0].values["tau_err_max"] == data.tau_err_max.tolist()
    assert accuracy[1].holds == bool(np.all(np.diff(data.err_max) < 0))
    assert accuracy[1].holds is True  # m = 8 = n reproduces the unreduced run

    snap = jumps[(jumps.method == "snapshots") & (jumps.form == "standard") & (jumps.start == "reduced")]
    for source in ("restart", "reference"):
        for b in (0.0, 0.02):
            rows = snap[(snap.source == source) & (snap.b == b)]
            reported = by_text(findings, f"{source}, b = {b:g} s:")
            assert reported.values["jump_tip"] == [rows[rows.m == m].jump_tip.abs().max() for m in (4, 8)]
            assert reported.values["jump_norm_v"] == [rows[rows.m == m].jump_norm_v.abs().max()
                                                      for m in (4, 8)]
    restart = by_text(findings, "Restart snapshots, b = 0: the d")
    assert restart.holds is True  # restart snapshots hold the current state: continuous by construction
    restart_rows = snap[(snap.source == "restart") & (snap.b == 0)]
    assert restart.values["jump_norm_u"] == restart_rows.jump_norm_u.abs().max()

    for finding in [f for f in findings if f.topic.startswith("Galerkin")]:
        rows = forms[forms.method == finding.values["method"]]
        assert finding.values["err_max_standard"] == rows.err_max_standard.tolist()
        assert finding.values["better"] == int((rows.err_max_mass_normalized < rows.err_max_standard).sum())

    cost = [f for f in findings if f.topic.startswith("Path derivatives")]
    path, snapc = (costs[costs.method == method] for method in ("path_derivatives", "snapshots"))
    assert cost[0].values["basis_total_flops_path"] == path.basis_total_flops.tolist()
    assert cost[0].values["basis_K_evals"] == snapc.basis_K_evals.tolist()
    assert cost[2].values["full_total_flops"] == costs.full_total_flops.iloc[0]

    shifts = by_text(findings, "dt = 0.01 s, m = 8")
    loosest_first = tolerance.sort_values("atol_relative", ascending=False)
    assert shifts.values["shift_max"] == loosest_first.shift_max.tolist()

    share = by_text(findings, "The study's own integration")
    worst = integration[integration.study].tip_change_max.max()
    assert share.values["tip_change_max"] == worst and share.holds == (worst < cf.TIP_SHARE_BUDGET)
    assert "collocation" in share.text and share.holds is True

    linear = [f for f in findings if f.topic.startswith("Linearisation")][0]
    assert linear.values["vector_percent"] == 100 * exact.vector_diff_relative.iloc[0]
    assert linear.values["halving_ratio"] == exact.halving_ratio.dropna().tolist()

    references = crf.reference_findings(frame, errors, jumps, costs, tolerance, exact, settings,
                                       tables["grid"])
    assert references[0].holds is None and "Not compared" in references[0].text  # 0 to 0.8 s
    paper = {f.text[:30]: f for f in references if f.topic == "Against the paper"}
    jumps_claim = next(f for key, f in paper.items() if key.startswith("The paper's Figs"))
    assert jumps_claim.holds is True
    text = to_markdown(findings + references)
    assert "crane-model" not in text and "nan" not in text


def test_backtracking_tips_are_the_runs_tips(tables):
    study, settings = tables["study"], tables["settings"]
    tips = cf.backtracking_tips(study, 4, settings.backtracks)
    assert list(tips) == ["reference, b = 0 s", "reference, b = 0.02 s", "restart, b = 0 s"]
    frame = tables["frame"]
    practical = frame[(frame.start == "reduced") & (frame.source == "restart")]
    np.testing.assert_array_equal(tips["restart, b = 0 s"],
                                  practical[(practical.method == "snapshots") & (practical.m == 4)].tip.to_numpy())
    assert cf.update_times(study, "snapshots", 4) == [0.4]


def test_the_figures_reading_is_judged_first_and_its_jumps_reported(tables):
    frame, errors, jumps, forms, costs = (tables[k] for k in ("frame", "errors", "jumps", "forms", "costs"))
    tolerance, integration, exact, settings = (tables[k] for k in ("tolerance", "integration", "exact",
                                                                   "settings"))
    figures = ("unreduced", "reference")
    findings = cf.crane_findings(frame, errors, jumps, forms, costs, tolerance, integration, exact, settings,
                                 figures)
    topics = list(dict.fromkeys(f.topic for f in findings if f.topic.startswith("reading (")))
    assert topics[0] == "reading (unreduced, reference) -- the figures' reading" and len(topics) == 4
    drawn = errors[(errors.start == "unreduced") & (errors.source == "reference") & (errors.b == 0)
                   & (errors.form == "standard")]
    for finding in [f for f in findings if f.topic == topics[0] and "method" in f.values]:
        assert finding.values["err_max"] == drawn[drawn.method == finding.values["method"]].sort_values("m") \
            .err_max.tolist()
    references = crf.reference_findings(frame, errors, jumps, costs, tolerance, exact, settings, tables["grid"],
                                       figures)
    (under,) = [f for f in references if f.text.startswith("Under the figures' reading")]
    rows = jumps[(jumps.start == "unreduced") & (jumps.source == "reference") & (jumps.b == 0)
                 & (jumps.form == "standard")]
    assert under.values["jump_tip"] == [rows[rows.method == m].jump_tip.abs().max()
                                        for m in ("path_derivatives", "snapshots")]
    assert under.holds is True  # the unreduced start makes the tip jump at every update


def test_growing_modes_are_stated_from_the_errors_table():
    errors = pd.DataFrame({"method": ["snapshots", "snapshots", "path_derivatives"],
                           "form": ["mass_normalized", "standard", "standard"], "m": [7, 7, 4],
                           "start": "reduced", "source": "restart", "b": [0.0, 0.02, 0.0],
                           "growing_windows": [1, 3, 0]})
    (finding,) = growing_mode_findings(errors)
    assert finding.values["growing"] == 2 and finding.values["runs"] == 3
    assert finding.values["windows"] == {"snapshots, mass_normalized, m = 7, (reduced, restart)": 1,
                                         "snapshots, standard, m = 7, (reduced, restart), b = 0.02 s": 3}
    assert finding.text.startswith("2 of 3 runs had windows whose projected system has a growing mode")
    assert "m = 7, (reduced, restart), b = 0.02 s: 3 windows" in finding.text
    (none,) = growing_mode_findings(errors.assign(growing_windows=0))
    assert none.values["growing"] == 0 and none.text == "No run's projected system had a growing mode (3 runs)."
    assert growing_mode_findings(errors.drop(columns="growing_windows")) == []
