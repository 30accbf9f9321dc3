"""Notebook 02's findings: verdict rules on hand-built tables, and on a small real study."""

import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import norm_over_time
from reducedbasis_studies.findings import falls_monotonically, to_markdown
from reducedbasis_studies.readings import figure_methods
from reducedbasis_studies.readings_findings import compare_methods
from reducedbasis_studies.runs import error_summary, tidy_frame
from reducedbasis_studies.settings import READINGS, SpringMassSettings
from reducedbasis_studies.spring_mass import spring_mass_study
from reducedbasis_studies.spring_mass_findings import (
    best_method_per_m,
    figure_rows,
    peak_norms,
    spring_mass_findings,
    update_times,
)

PD, SN = "path_derivatives", "snapshots"
PRACTICAL, FIGURES = READINGS[0], READINGS[2]  # (reduced, restart); (unreduced, reference)
# the default: the figures drawn under the practical reading
PRACTICAL_TOPIC = "reading (reduced, restart) -- the figures' reading and the one a user can run"
OTHERS = "other methods, reading (reduced, restart)"
BEST = "most accurate method by err_max, reading (reduced, restart)"
SOURCE_READING = {"restart": PRACTICAL, "reference": READINGS[1]}


def error_table(rows):
    """Error table from ``(method, source, m, err_max, err_rms)`` tuples, start ``reduced``."""
    table = pd.DataFrame(rows, columns=["method", "source", "m", "err_max", "err_rms"])
    return table.assign(start="reduced")


def data_frame(peaks, full_peak=1.0):
    """Tidy frame: ``full`` and one run per ``(method, m[, source]) -> peak``, three samples each."""
    blocks = [("full", 7, "none", "none", [full_peak, 0.5, 0.2])]
    blocks += [(key[0], key[1], "reduced", key[2] if len(key) > 2 else "restart", [0.3, peak, 0.1])
               for key, peak in peaks.items()]
    return pd.concat([pd.DataFrame({"method": method, "m": m, "start": start, "source": source,
                                    "t": [0.0, 0.1, 0.2], "norm_u": values})
                      for method, m, start, source, values in blocks], ignore_index=True)


def by_topic(findings, topic):
    return [finding for finding in findings if finding.topic == topic]


def convergence(findings, topic=PRACTICAL_TOPIC):
    return [finding for finding in by_topic(findings, topic) if "method" in finding.values]


def comparison(findings, topic=PRACTICAL_TOPIC):
    return [finding for finding in by_topic(findings, topic) if "method" not in finding.values]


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
    findings = convergence(spring_mass_findings(*tables))
    assert [f.values["method"] for f in findings] == [PD, SN]
    pd_finding, sn_finding = findings
    assert pd_finding.holds is True and sn_finding.holds is False
    assert pd_finding.values["err_max"] == [0.50, 0.30, 0.10]
    assert sn_finding.values["err_max"] == [0.40, 0.60, 0.05]
    assert pd_finding.values["m"] == [2, 3, 4]
    assert "0.5, 0.3, 0.1" in pd_finding.text and "max ‖u‖ 0.800, 1.500, 0.950" in sn_finding.text


def test_single_m_makes_no_convergence_claim():
    errors = error_table([(PD, "restart", 3, 0.3, 0.1), (SN, "restart", 3, 0.2, 0.05)])
    findings = spring_mass_findings(data_frame({(PD, 3): 0.9, (SN, 3): 0.9}), errors,
                                    SpringMassSettings(methods=(PD, SN), m=(3,)))
    assert [f.holds for f in convergence(findings)] == [None, None]


def test_comparison_at_some_m_only(tables):
    table = compare_methods(tables[1][tables[1].source == "restart"], PD, SN, [2, 3, 4])
    assert table.verdict.tolist() == ["better", "worse", "mixed"]
    assert table.ratio.tolist() == pytest.approx([0.8, 2.0, 0.5])
    findings = comparison(spring_mass_findings(*tables, figures=PRACTICAL))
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
    summary = comparison(findings)[-1]
    assert summary.holds is True and summary.values["better"] == [2, 3]


def test_equal_errors_are_not_better():
    errors = error_table([(PD, "restart", 2, 0.5, 0.2), (SN, "restart", 2, 0.5, 0.2)])
    assert compare_methods(errors, PD, SN).verdict.tolist() == ["worse"]


def test_no_comparison_without_both_paper_methods():
    errors = error_table([("modal", "restart", 2, 0.5, 0.2), ("modal", "restart", 3, 0.6, 0.1)])
    findings = spring_mass_findings(data_frame({("modal", 2): 0.5, ("modal", 3): 0.6}), errors,
                                    SpringMassSettings(methods=("modal",), m=(2, 3)))
    assert {f.topic for f in findings} == {"actual", OTHERS, BEST, "peaks"}
    assert by_topic(findings, OTHERS)[0].holds is False


def test_best_method_per_m_ignores_reference_runs_and_breaks_ties_by_order(tables):
    best = best_method_per_m(tables[1])
    assert best.m.tolist() == [2, 3, 4] and best.method.tolist() == [SN, PD, SN]
    assert best.err_max.tolist() == [0.40, 0.30, 0.05]  # reference m = 3 (0.35) is not a candidate
    tied = error_table([(PD, "restart", 2, 0.3, 0.1), (SN, "restart", 2, 0.3, 0.1)])
    assert best_method_per_m(tied).method.tolist() == [PD]
    findings = by_topic(spring_mass_findings(*tables), BEST)
    assert [(f.values["m"], f.values["method"]) for f in findings] == [(2, SN), (3, PD), (4, SN)]


def test_each_reading_is_judged_and_the_figures_reading_comes_first(tables):
    frame, errors, settings = tables
    findings = spring_mass_findings(frame, errors, settings, figures=SOURCE_READING["reference"])
    topics = list(dict.fromkeys(f.topic for f in findings))
    assert topics[1] == "reading (reduced, reference) -- the figures' reading"
    assert "reading (reduced, restart) -- the one a user can run" in topics
    trend = convergence(findings, topics[1])
    assert [f.values["method"] for f in trend] == [SN]  # no path-derivative row under this reading
    assert trend[0].holds is False and trend[0].values["err_max"] == [0.70, 0.35, 0.45]
    assert not comparison(findings, topics[1])  # nothing to compare with


def test_practical_reading_against_the_figures():
    rows = [(SN, "restart", 2, 0.40, 0.1), (SN, "restart", 3, 0.30, 0.1),
            (SN, "reference", 2, 0.20, 0.1), (SN, "reference", 3, 0.10, 0.1)]
    frame = data_frame({(SN, 2): 0.9, (SN, 3): 0.9, (SN, 2, "reference"): 0.9, (SN, 3, "reference"): 0.9})
    findings = spring_mass_findings(frame, error_table(rows), SpringMassSettings(methods=(SN,), m=(2, 3)),
                                    figures=SOURCE_READING["reference"])
    (distance,) = [f for f in findings if f.topic.startswith("the reading a user can run")]
    assert distance.values["m"] == [2, 3] and distance.values["ratio"] == pytest.approx([2.0, 3.0])
    same = spring_mass_findings(frame, error_table(rows), SpringMassSettings(methods=(SN,), m=(2, 3)))
    assert not [f for f in same if f.topic.startswith("the reading a user can run")]


def test_peaks_above_the_actual_one(tables):
    frame = tables[0]
    assert peak_norms(frame, SN, [2, 3]) == [0.8, 1.5]
    peaks = by_topic(spring_mass_findings(*tables), "peaks")[0]
    # 1 + 1e-13 is the initial state to round-off, not an excess; the reference
    # rows have no curve in this frame (nan peaks are not excesses)
    assert peaks.values["exceeding"] == [(PD, 4, "reduced", "restart", 1.2), (SN, 3, "reduced", "restart", 1.5)]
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
    assert set(figure_rows(frame, 3, SOURCE_READING["reference"]).method) == {"full"}


@pytest.fixture(scope="module")
def small_study():
    settings = SpringMassSettings(methods=(PD, SN, "modal"), m=(2, 3), T=0.1)  # 0 ... 0.4 s: three updates
    result = spring_mass_study(settings, TimeGrid(0.005, 80))
    frame = tidy_frame(result, {"norm_u": norm_over_time})
    return result, frame, error_summary(result, norm_over_time), settings


def test_real_study_holds_every_reading_of_the_paper_methods(small_study):
    result, frame, errors, settings = small_study
    keys = set(zip(errors.method, errors.start, errors.source))
    assert keys == {(method, *reading) for method in (PD, SN) for reading in READINGS} | {("modal", *PRACTICAL)}
    assert list(frame.columns) == ["method", "m", "start", "source", "t", "norm_u"]
    assert len(frame) == (1 + (2 * 4 + 1) * 2) * 81
    assert (frame[frame.method == "full"][["start", "source"]] == "none").all().all()


def test_real_study_findings_agree_with_the_error_table(small_study):
    result, frame, errors, settings = small_study
    findings = spring_mass_findings(frame, errors, settings, FIGURES)
    judged = 0
    for reading in READINGS:
        rows = errors[(errors.start == reading[0]) & (errors.source == reading[1])]
        for finding in [f for f in findings if f.values.get("start") == reading[0]
                        and f.values.get("source") == reading[1] and "method" in f.values]:
            method_rows = rows[rows.method == finding.values["method"]].sort_values("m")
            assert finding.values["err_max"] == method_rows.err_max.tolist()
            assert finding.holds is falls_monotonically(method_rows.err_max)
            judged += 1
    assert judged == 2 * 4 + 1  # the paper's two methods under each reading, modal under the practical one
    drawn = errors[(errors.start == FIGURES[0]) & (errors.source == FIGURES[1])]
    details = [f for f in findings if "verdict" in f.values]
    assert len(details) == 2  # per-m verdicts for the figures' reading only
    for finding in details:
        a = drawn[(drawn.method == PD) & (drawn.m == finding.values["m"])].iloc[0]
        b = drawn[(drawn.method == SN) & (drawn.m == finding.values["m"])].iloc[0]
        assert finding.values["err_max_path_derivatives"] == a.err_max
        assert finding.values["err_max_snapshots"] == b.err_max
        expected = {(True, True): "better", (False, False): "worse"}.get(
            (b.err_max < a.err_max, b.err_rms < a.err_rms), "mixed")
        assert finding.values["verdict"] == expected
    practical = errors[(errors.start == "reduced") & (errors.source == "restart")]
    for finding in by_topic(findings, BEST):
        assert finding.values["err_max"] == practical[practical.m == finding.values["m"]].err_max.min()
    assert by_topic(findings, "actual")[0].values["peak_norm_u"] == np.max(norm_over_time(result.full.u))
    assert update_times(result) == pytest.approx([0.1, 0.2, 0.3])
