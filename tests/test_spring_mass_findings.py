"""Notebook 02's findings: verdict rules on hand-built tables, and on a small real study."""

import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import norm_over_time
from reducedbasis_studies.findings import falls_monotonically, to_markdown
from reducedbasis_studies.runs import error_summary, tidy_frame
from reducedbasis_studies.settings import SpringMassSettings
from reducedbasis_studies.spring_mass import spring_mass_study
from reducedbasis_studies.spring_mass_findings import (
    best_method_per_m,
    compare_methods,
    figure_methods,
    figure_rows,
    peak_norms,
    spring_mass_findings,
    update_times,
)

PD, SN = "path_derivatives", "snapshots"
COMPARISON = "suggested method (snapshots) against path derivatives, same m"
REFERENCE = "snapshots from the unreduced trajectory (`reference`)"


def error_table(rows):
    """Error table from ``(method, source, m, err_max, err_rms)`` tuples."""
    return pd.DataFrame(rows, columns=["method", "source", "m", "err_max", "err_rms"])


def data_frame(peaks, full_peak=1.0):
    """Tidy frame: ``full`` and one run per ``(method, m) -> peak``, three samples each."""
    blocks = [("full", 7, [full_peak, 0.5, 0.2])]
    blocks += [(method, m, [0.3, peak, 0.1]) for (method, m), peak in peaks.items()]
    return pd.concat([pd.DataFrame({"method": method, "m": m, "t": [0.0, 0.1, 0.2], "norm_u": values})
                      for method, m, values in blocks], ignore_index=True)


def by_topic(findings, topic):
    return [finding for finding in findings if finding.topic == topic]


@pytest.fixture
def tables():
    """Path derivatives converge; snapshots do not: better at m = 2, worse at 3, mixed at 4."""
    errors = error_table([
        (PD, "restart", 2, 0.50, 0.20), (PD, "restart", 3, 0.30, 0.10), (PD, "restart", 4, 0.10, 0.05),
        (SN, "restart", 2, 0.40, 0.15), (SN, "restart", 3, 0.60, 0.30), (SN, "restart", 4, 0.05, 0.08),
        (SN, "reference", 2, 0.70, 0.30), (SN, "reference", 3, 0.35, 0.10), (SN, "reference", 4, 0.45, 0.12),
    ])
    frame = data_frame({(PD, 2): 0.9, (PD, 3): 1.0 + 1e-13, (PD, 4): 1.2,
                        (SN, 2): 0.8, (SN, 3): 1.5, (SN, 4): 0.95})
    return frame, errors, SpringMassSettings(methods=(PD, SN), m=(2, 3, 4))


def test_convergence_verdicts_and_values(tables):
    findings = by_topic(spring_mass_findings(*tables), "convergence in m")
    assert [f.values["method"] for f in findings] == [PD, SN]
    pd_finding, sn_finding = findings
    assert pd_finding.holds is True and sn_finding.holds is False
    assert pd_finding.values["err_max"] == [0.50, 0.30, 0.10]
    assert sn_finding.values["err_max"] == [0.40, 0.60, 0.05]
    assert pd_finding.values["m"] == [2, 3, 4]
    assert sn_finding.values["peak_norm_u"] == [0.8, 1.5, 0.95]
    assert "0.500, 0.300, 0.100" in pd_finding.text and "1.500" in sn_finding.text


def test_single_m_makes_no_convergence_claim():
    errors = error_table([(PD, "restart", 3, 0.3, 0.1), (SN, "restart", 3, 0.2, 0.05)])
    findings = spring_mass_findings(data_frame({(PD, 3): 0.9, (SN, 3): 0.9}), errors,
                                    SpringMassSettings(methods=(PD, SN), m=(3,)))
    assert [f.holds for f in by_topic(findings, "convergence in m")] == [None, None]


def test_comparison_at_some_m_only(tables):
    table = compare_methods(tables[1][tables[1].source == "restart"], PD, SN, [2, 3, 4])
    assert table.verdict.tolist() == ["better", "worse", "mixed"]
    assert table.ratio.tolist() == pytest.approx([0.8, 2.0, 0.5])
    findings = by_topic(spring_mass_findings(*tables), COMPARISON)
    assert [f.values.get("verdict") for f in findings[:3]] == ["better", "worse", "mixed"]
    assert "**mixed (better by one measure only)**" in findings[2].text
    summary = findings[-1]
    assert summary.holds is False  # better at 1 of 3 sizes: not "in most cases"
    assert (summary.values["better"], summary.values["worse"], summary.values["mixed"]) == ([2], [3], [4])


def test_comparison_holds_when_better_at_most_sizes():
    snapshots = [(SN, "restart", 2, 0.4, 0.1), (SN, "restart", 3, 0.45, 0.15), (SN, "restart", 4, 0.6, 0.3)]
    errors = error_table([(PD, "restart", m, 0.5, 0.2) for m in (2, 3, 4)] + snapshots)
    frame = data_frame({(method, m): 0.9 for method in (PD, SN) for m in (2, 3, 4)})
    findings = spring_mass_findings(frame, errors, SpringMassSettings(methods=(PD, SN), m=(2, 3, 4)))
    summary = by_topic(findings, COMPARISON)[-1]
    assert summary.holds is True and summary.values["better"] == [2, 3]


def test_equal_errors_are_not_better():
    errors = error_table([(PD, "restart", 2, 0.5, 0.2), (SN, "restart", 2, 0.5, 0.2)])
    assert compare_methods(errors, PD, SN).verdict.tolist() == ["worse"]


def test_no_comparison_without_both_paper_methods():
    errors = error_table([("modal", "restart", 2, 0.5, 0.2), ("modal", "restart", 3, 0.6, 0.1)])
    findings = spring_mass_findings(data_frame({("modal", 2): 0.5, ("modal", 3): 0.6}), errors,
                                    SpringMassSettings(methods=("modal",), m=(2, 3)))
    topics = {"actual", "convergence in m", "most accurate method by err_max", "peaks"}
    assert {f.topic for f in findings} == topics
    assert by_topic(findings, "convergence in m")[0].holds is False


def test_best_method_per_m_ignores_reference_runs_and_breaks_ties_by_order(tables):
    best = best_method_per_m(tables[1])
    assert best.m.tolist() == [2, 3, 4] and best.method.tolist() == [SN, PD, SN]
    assert best.err_max.tolist() == [0.40, 0.30, 0.05]  # reference m = 3 (0.35) is not a candidate
    tied = error_table([(PD, "restart", 2, 0.3, 0.1), (SN, "restart", 2, 0.3, 0.1)])
    assert best_method_per_m(tied).method.tolist() == [PD]
    findings = by_topic(spring_mass_findings(*tables), "most accurate method by err_max")
    assert [(f.values["m"], f.values["method"]) for f in findings] == [(2, SN), (3, PD), (4, SN)]


def test_reference_snapshots(tables):
    findings = by_topic(spring_mass_findings(*tables), REFERENCE)
    trend, against = findings
    assert trend.holds is False and trend.values["err_max"] == [0.70, 0.35, 0.45]
    assert against.values == {"lower": [3], "not_lower": [2, 4]}


def test_reference_equal_to_restart_is_not_below():
    errors = error_table([(SN, "restart", 2, 0.40, 0.1), (SN, "restart", 3, 0.30, 0.1),
                          (SN, "reference", 2, 0.40, 0.1), (SN, "reference", 3, 0.29, 0.1)])
    findings = spring_mass_findings(data_frame({(SN, 2): 0.9, (SN, 3): 0.9}), errors,
                                    SpringMassSettings(methods=(SN,), m=(2, 3)))
    trend, against = by_topic(findings, REFERENCE)
    assert trend.holds is True and against.values == {"lower": [3], "not_lower": [2]}


def test_peaks_above_the_actual_one(tables):
    frame = tables[0]
    assert peak_norms(frame, SN, [2, 3]) == [0.8, 1.5]
    peaks = by_topic(spring_mass_findings(*tables), "peaks")[0]
    # 1 + 1e-13 is the initial state to round-off, not an excess
    assert peaks.values["exceeding"] == [(PD, 4, 1.2), (SN, 3, 1.5)]
    assert by_topic(spring_mass_findings(*tables), "actual")[0].values["peak_norm_u"] == 1.0


def test_markdown_marks_the_verdicts(tables):
    text = to_markdown(spring_mass_findings(*tables))
    assert "(**does not hold**)" in text and "(holds)" in text and "**peaks**" in text


def test_figure_helpers(tables):
    frame, _, settings = tables
    assert figure_methods(settings) == [PD, SN]
    assert figure_methods(SpringMassSettings(methods=("ritz", SN))) == [SN]
    rows = figure_rows(frame, 3)
    assert set(zip(rows.method, rows.m)) == {("full", 7), (PD, 3), (SN, 3)}


@pytest.fixture(scope="module")
def small_study():
    settings = SpringMassSettings(methods=(PD, SN), m=(2, 3), T=0.1)  # 0 ... 0.4 s: three updates
    result = spring_mass_study(settings, TimeGrid(0.005, 80), sources=["restart", "reference"])
    frame = tidy_frame(result, {"norm_u": norm_over_time})
    return result, frame, error_summary(result, norm_over_time), settings


def test_real_study_findings_agree_with_the_error_table(small_study):
    result, frame, errors, settings = small_study
    findings = spring_mass_findings(frame, errors, settings)
    restart = errors[errors.source == "restart"]
    for finding in by_topic(findings, "convergence in m"):
        rows = restart[restart.method == finding.values["method"]].sort_values("m")
        assert finding.values["err_max"] == rows.err_max.tolist()
        assert finding.holds is falls_monotonically(rows.err_max)
        runs = frame[frame.method == finding.values["method"]]
        assert finding.values["peak_norm_u"] == [runs[runs.m == m].norm_u.max() for m in (2, 3)]
    for finding in by_topic(findings, COMPARISON)[:-1]:
        a = restart[(restart.method == PD) & (restart.m == finding.values["m"])].iloc[0]
        b = restart[(restart.method == SN) & (restart.m == finding.values["m"])].iloc[0]
        assert finding.values["err_max_path_derivatives"] == a.err_max
        assert finding.values["err_max_snapshots"] == b.err_max
        expected = {(True, True): "better", (False, False): "worse"}.get(
            (b.err_max < a.err_max, b.err_rms < a.err_rms), "mixed")
        assert finding.values["verdict"] == expected
    best = by_topic(findings, "most accurate method by err_max")
    for finding in best:
        assert finding.values["err_max"] == restart[restart.m == finding.values["m"]].err_max.min()
    reference = errors[errors.source == "reference"].sort_values("m")
    trend = by_topic(findings, REFERENCE)[0]
    assert trend.values["err_max"] == reference.err_max.tolist()
    assert by_topic(findings, "actual")[0].values["peak_norm_u"] == np.max(norm_over_time(result.full.u))
    assert update_times(result) == pytest.approx([0.1, 0.2, 0.3])
