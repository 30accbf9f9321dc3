"""The findings table and the long-table preview of the rendered notebooks (reducedbasis_studies.display)."""

import numpy as np
import pandas as pd
import pytest

from reducedbasis_studies.display import findings_table, markdown_table, table_preview
from reducedbasis_studies.findings import Finding


def test_a_preview_shows_at_most_its_rows_to_three_digits_with_units_and_links_the_whole_table():
    frame = pd.DataFrame({"method": [f"m{k}" for k in range(25)], "err_max": np.linspace(0.0123456, 1.0, 25),
                          "flops": np.full(25, np.nan)})
    text = table_preview(frame, "results/tables/errors.csv", units={"err_max": "m"})
    lines = text.splitlines()
    assert lines[0] == "| method | err_max (m) | flops |"
    assert len([line for line in lines if line.startswith("| m")]) == 1 + 20  # header and 20 rows, no more
    assert "| m0 | 0.0123 |  |" in lines  # three significant digits, NaN empty
    assert text.rstrip().endswith("the first 20 of 25 rows; the whole table: [errors.csv](../tables/errors.csv)")
    counts = table_preview(pd.DataFrame({"updates": pd.array([3, None], dtype="Int64")}), None)
    assert "| 3 |" in counts and "|  |" in counts and "NA" not in counts  # a nullable column's NA is empty too
    short = table_preview(frame.head(3), None)
    assert short.rstrip().endswith("all 3 rows") and "](" not in short
    with pytest.raises(ValueError, match="rows must be a whole number >= 1, got 0"):
        table_preview(frame, None, rows=0)


def test_tables_escape_pipes_and_an_empty_findings_list_says_so():
    assert "a \\| b" in markdown_table(pd.DataFrame({"x": ["a | b"]}))
    assert "no statement" in findings_table([])
    rows = findings_table([Finding("t", "one.", holds=True), Finding("t", "two.", holds=None)]).splitlines()
    assert rows[2:] == ["| t | one. | holds |", "|  | two. |  |"]
