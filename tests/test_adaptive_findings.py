"""Notebook 06's findings: verdict rules on hand-built tables, and on a small real comparison."""

import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import norm_over_time
from reducedbasis_studies.adaptive import compare_schedules
from reducedbasis_studies.adaptive_findings import (
    adaptive_findings,
    beats,
    checked_samples,
    chosen_run,
    dominated_tolerances,
    fixed_run,
    indicator_error_correlation,
    schedule_groups,
    study_findings,
)
from reducedbasis_studies.findings import to_markdown
from reducedbasis_studies.settings import AdaptiveSettings, CraneSettings, SpringMassSettings

COLUMNS = ["schedule", "T", "tolerance", "updates", "err_max", "total_flops"]


def comparison(chosen, adaptive=(0.3, 4, 0.5, 150.0)):
    """Fixed T = 0.1 and 0.4 s, a scanned and the chosen run, each ``(tolerance, updates, err, flops)``."""
    rows = [("fixed", 0.1, np.nan, 19, 0.2, 200.0), ("fixed", 0.4, np.nan, 4, 0.6, 120.0),
            ("adaptive", 0.1, *adaptive), ("chosen", 0.1, *chosen)]
    return pd.DataFrame(rows, columns=COLUMNS)


def traces(error, indicator):
    """Traces on five samples, the indicator checked at every other one (NaN elsewhere)."""
    t = np.arange(len(error)) * 0.05
    updated = np.zeros(len(t), dtype=np.int64)
    return pd.DataFrame({"t": t, "error": error, "indicator": indicator, "updated": updated})


WINNING = comparison((0.7, 0, 0.3, 100.0))                 # beats T = 0.4 s in both; no update
LOSING = comparison((0.7, 3, 0.7, 110.0))                  # cheaper than T = 0.4 s but less accurate
TRACES = traces([0.0, 1e-3, 2e-3, 4e-3, 8e-3], [1e-4, np.nan, 2e-2, np.nan, 8e-2])


def test_selection():
    assert fixed_run(WINNING, 0.4 + 1e-12).err_max == 0.6
    assert chosen_run(WINNING).tolerance == 0.7
    with pytest.raises(KeyError, match="T = 0.8"):
        fixed_run(WINNING, 0.8)
    with pytest.raises(KeyError, match="chosen"):
        chosen_run(WINNING[WINNING.schedule != "chosen"])
    fixed, scan, chosen = schedule_groups(WINNING)
    assert fixed["T"].tolist() == [0.1, 0.4] and scan.tolerance.tolist() == [0.3, 0.7]
    assert chosen.tolerance.tolist() == [0.7]


def test_win_needs_lower_error_and_fewer_flops():
    fixed = fixed_run(WINNING, 0.4)
    assert beats(chosen_run(WINNING), fixed)
    assert not beats(chosen_run(LOSING), fixed)
    assert not beats(pd.Series({"err_max": 0.1, "total_flops": 120.0}), fixed)  # equal flops: no win


def test_dominated_tolerances():
    # tolerance 0.3 (0.5 at 150 flops): T = 0.1 s is more accurate but dearer, T = 0.4 s cheaper but worse
    assert dominated_tolerances(WINNING) == []
    tied = comparison((0.7, 0, 0.3, 100.0), adaptive=(0.3, 4, 0.6, 120.0))  # ties T = 0.4 s exactly
    assert dominated_tolerances(tied) == [0.3]
    worse_and_dearer = comparison((0.7, 5, 0.65, 130.0))  # T = 0.4 s: 0.6 at 120 flops
    assert dominated_tolerances(worse_and_dearer) == [0.7]
    assert dominated_tolerances(LOSING) == []  # less accurate than T = 0.4 s, but cheaper


def test_correlation_uses_the_checked_samples_only():
    checked = checked_samples(TRACES)
    assert checked.t.tolist() == pytest.approx([0.0, 0.1, 0.2])
    proportional = traces([1e-3, 5.0, 2e-3, 7.0, 4e-3], [1e-2, np.nan, 2e-2, np.nan, 4e-2])
    assert indicator_error_correlation(proportional) == pytest.approx(1.0)
    reversed_ = traces([4e-3, 0.0, 2e-3, 0.0, 1e-3], [1e-2, np.nan, 2e-2, np.nan, 4e-2])
    assert indicator_error_correlation(reversed_) == pytest.approx(-1.0)
    assert np.isnan(indicator_error_correlation(traces([1e-3], [1e-2])))


def test_study_findings_of_a_winning_run_without_updates():
    findings = study_findings("chain", WINNING, TRACES, 0.4)
    assert all(finding.topic == "chain" for finding in findings)
    goal, correlation, single, dominated = findings
    assert goal.holds is True
    assert goal.values == {"err_max_adaptive": 0.3, "updates_adaptive": 0, "flops_adaptive": 100.0,
                           "err_max_fixed": 0.6, "updates_fixed": 4, "flops_fixed": 120.0, "T": 0.4}
    assert correlation.values["samples"] == 3 and correlation.values["zeros"] == 1
    assert "log(1e-300)" in correlation.text
    assert correlation.values["correlation"] == pytest.approx(indicator_error_correlation(TRACES))
    assert single.values == {"updates_adaptive": 0} and "single window" in single.text
    assert dominated.values == {"dominated": [], "best_fixed_err_max": 0.2}
    assert "tolerances none" in dominated.text


def test_study_findings_of_a_losing_run_with_updates():
    findings = study_findings("chain", LOSING, TRACES.assign(error=TRACES.error + 1e-6), 0.4)
    goal, correlation, dominated = findings  # no single-window statement: the run made updates
    assert goal.holds is False and goal.values["updates_adaptive"] == 3
    assert correlation.values["zeros"] == 0 and "log(" not in correlation.text
    assert dominated.values["dominated"] == []


def test_adaptive_findings_order_and_markdown():
    results = {"spring_mass": (WINNING, TRACES), "crane": (LOSING, TRACES)}
    settings = {"spring_mass": SpringMassSettings(), "crane": CraneSettings()}
    findings = adaptive_findings(results, AdaptiveSettings(), settings)
    assert [f.topic for f in findings][:2] == ["settings", "spring_mass"]
    assert findings[0].values["m"] == {"spring_mass": 4, "crane": 5}
    assert [f.holds for f in findings if f.holds is not None] == [True, False]
    text = to_markdown(findings)
    assert "**crane**" in text and "(**does not hold**)" in text and "(holds)" in text


def test_real_comparison_findings_agree_with_the_table(chain):
    grid = TimeGrid(0.005, 120)
    table, trace = compare_schedules(chain, norm_over_time, grid, "snapshots", 3, tolerance=0.3, t_min=0.1,
                                     t_check=0.05, tolerances=[0.1, 10.0], periods=[0.1, 0.3], dt=0.005)
    goal, correlation, *rest = study_findings("spring_mass", table, trace, 0.3)
    fixed = table[(table.schedule == "fixed") & (table["T"] == 0.3)].iloc[0]
    chosen = table[table.schedule == "chosen"].iloc[0]
    assert (goal.values["err_max_fixed"], goal.values["err_max_adaptive"]) == (fixed.err_max, chosen.err_max)
    assert goal.values["updates_adaptive"] == int(trace.updated.sum()) == chosen.updates
    assert goal.holds is bool(chosen.err_max < fixed.err_max and chosen.total_flops < fixed.total_flops)
    assert correlation.values["samples"] == int(trace.indicator.notna().sum()) == 13  # 0, 0.05, ..., 0.6 s
    assert -1 <= correlation.values["correlation"] <= 1
    assert rest[-1].values["best_fixed_err_max"] == table[table.schedule == "fixed"].err_max.min()
