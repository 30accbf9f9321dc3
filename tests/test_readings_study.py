"""The readings study: measured per run, judged per reading, one reading selected by the rule."""

import numpy as np
import pandas as pd
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import norm_over_time
from reducedbasis_studies.readings import (
    PRINTED_AXES,
    READINGS,
    READINGS_COLUMNS,
    figure_reading,
    mark_paper_reading,
    reading_frame,
    reading_study,
    reading_verdicts,
    readings_table,
    select_paper_reading,
)


def verdict(study, start, source, *, within=None, falls=(True, True), jumps=True, backtracking=0, better=0):
    return {"study": study, "start": start, "source": source, "falls_path_derivatives": falls[0],
            "falls_snapshots": falls[1], "suggested_better": better, "sizes": 5, "within_axes": within,
            "jump_relative": 0.1 if jumps else 0.0, "jumps_appear": jumps, "backtracking_reduces": backtracking,
            "backtracked_sizes": 8}


def test_the_printed_axes_decide_first():
    rows = [verdict("spring_mass", *reading, within=reading == ("reduced", "reference")) for reading in READINGS]
    rows += [verdict("crane", *reading, backtracking=8) for reading in READINGS]
    assert select_paper_reading(pd.DataFrame(rows)) == ("reduced", "reference")


def test_then_convergence_then_jumps_then_backtracking():
    falls = {("reduced", "restart"): (False, True), ("reduced", "reference"): (True, True),
             ("unreduced", "reference"): (True, True), ("unreduced", "restart"): (True, True)}
    rows = [verdict("spring_mass", *r, within=True, falls=falls[r]) for r in READINGS]
    crane = {("reduced", "restart"): dict(jumps=True, backtracking=8), ("reduced", "reference"): dict(jumps=False),
             ("unreduced", "reference"): dict(jumps=True, backtracking=2),
             ("unreduced", "restart"): dict(jumps=True, backtracking=3)}
    rows += [verdict("crane", *r, **crane[r]) for r in READINGS]
    assert select_paper_reading(pd.DataFrame(rows)) == ("unreduced", "restart")


def test_ties_go_to_the_earlier_reading_and_nothing_to_judge_is_an_error():
    rows = [verdict("spring_mass", *reading, within=True) for reading in READINGS]
    assert select_paper_reading(pd.DataFrame(rows)) == READINGS[0]
    with pytest.raises(ValueError, match="no reading"):
        select_paper_reading(pd.DataFrame())


def test_the_figures_take_the_selected_reading_or_the_configured_one():
    rows = [verdict("spring_mass", *reading, within=reading == READINGS[3]) for reading in READINGS]
    assert figure_reading("paper", pd.DataFrame(rows)) == READINGS[3]
    assert figure_reading(("reduced", "reference"), None) == ("reduced", "reference")
    with pytest.raises(ValueError, match="verdicts are needed"):
        figure_reading("paper", None)


def test_the_notebooks_sentence_names_the_drawn_reading(tmp_path):
    from reducedbasis_studies.readings import drawn_reading

    path = tmp_path / "verdicts.csv"
    pd.DataFrame([verdict("spring_mass", *reading, within=reading == READINGS[2]) for reading in READINGS]).to_csv(
        path, index=False)
    reading, sentence = drawn_reading("paper", path, "spring_mass.reading", "Figs. 4–8")
    assert reading == READINGS[2] and "drawn under the reading **(unreduced, reference)**, selected" in sentence
    reading, sentence = drawn_reading(READINGS[1], tmp_path / "absent.csv", "crane.reading", "Figs. 11–14")
    assert reading == READINGS[1] and sentence.endswith("set by crane.reading.")  # no file read
    # without the paper's two methods "paper" is the others' only reading (no file read either)
    reading, sentence = drawn_reading("paper", tmp_path / "absent.csv", "crane.reading", "Figs. 11–14", ["ritz"])
    assert reading == READINGS[0] and "crane.methods = ['ritz'] holds neither" in sentence


def test_reading_frame_keeps_the_unreduced_run_and_one_reading():
    frame = pd.DataFrame({"method": ["full", "snapshots", "snapshots", "snapshots"], "m": [7, 2, 2, 3],
                          "start": ["none", "reduced", "unreduced", "unreduced"],
                          "source": ["none", "restart", "reference", "reference"]})
    picked = reading_frame(frame, ("unreduced", "reference"), m=2)
    assert list(zip(picked.method, picked.m, picked.start)) == [("full", 7, "none"), ("snapshots", 2, "unreduced")]
    assert len(reading_frame(frame, ("unreduced", "reference"))) == 3


def table_row(**values):
    row = dict(study="spring_mass", method="snapshots", m=2, start="reduced", source="restart", b=0.0,
               err_max=0.5, err_rms=0.1, reduced_min=0.1, reduced_max=1.0, jump_max=0.0,
               jump_max_relative=0.0, within_axes=True, paper_reading=False)
    return row | values


def test_verdicts_count_what_the_statements_say():
    rows = []
    for m, (paths, snaps) in zip((2, 3, 4), [(0.5, 0.4), (0.3, 0.45), (0.2, 0.1)]):
        rows.append(table_row(method="path_derivatives", m=m, err_max=paths, jump_max=0.01))
        rows.append(table_row(method="snapshots", m=m, err_max=snaps, jump_max=0.02,
                              jump_max_relative=1e-3, within_axes=m != 3))
        rows.append(table_row(method="snapshots", m=m, b=0.01, err_max=snaps, jump_max=0.015 if m < 4 else 0.03))
    verdicts = reading_verdicts(pd.DataFrame(rows))
    row = verdicts.iloc[0]
    assert bool(row.falls_path_derivatives) and not bool(row.falls_snapshots)  # 0.4, 0.45, 0.1
    assert row.suggested_better == 2 and row.sizes == 3
    assert not row.within_axes  # snapshots at m = 3 leave the axes
    assert bool(row.jumps_appear) and row.jump_relative == pytest.approx(1e-3)
    assert row.backtracking_reduces == 2 and row.backtracked_sizes == 3


def test_mark_paper_reading_marks_exactly_one_reading():
    table = pd.DataFrame([table_row(start=s, source=r) for s, r in READINGS])
    marked = mark_paper_reading(table, ("unreduced", "reference"))
    assert marked.paper_reading.tolist() == [False, False, True, False]


@pytest.fixture(scope="module")
def chain_readings():
    from reducedbasis.models.spring_mass import spring_mass_system

    result = reading_study("spring_mass", spring_mass_system(), TimeGrid(0.005, 160), [2, 4], 0.4, 0.005)
    return result, readings_table(result, norm_over_time, PRINTED_AXES)


def test_the_table_measures_each_run(chain_readings):
    result, table = chain_readings
    assert list(table.columns) == READINGS_COLUMNS and len(table) == 2 * 4 * 2
    full = norm_over_time(result.full.u)
    for (spec, run), row in zip(result.runs, table.itertuples()):
        reduced = norm_over_time(run.u)
        assert row.err_max == np.max(np.abs(reduced - full))
        assert (row.reduced_min, row.reduced_max) == (reduced.min(), reduced.max())
        assert (row.start, row.source, row.method, row.m) == (spec.start, spec.source, spec.method, spec.m)
        low, high = PRINTED_AXES[spec.m]
        assert row.within_axes == bool(min(reduced.min(), full.min()) >= low - 1e-9
                                       and max(reduced.max(), full.max()) <= high + 1e-9)
    restart = table[(table.start == "reduced") & (table.source == "restart") & (table.method == "snapshots")]
    assert (restart.jump_max_relative < 1e-12).all()  # restart snapshots hold the state: continuous
