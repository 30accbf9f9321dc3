"""Tests of reducedbasis.taylor (paper Eq. 27, Fig. 2)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reducedbasis_studies.taylor import (
    lagrange_weights,
    taylor_coefficient_percent,
    taylor_coefficient_table,
)


def vandermonde_percent(m: int, k: Fraction, j: int) -> Fraction:
    """Independent reference: solve the Vandermonde system in exact arithmetic.

    Multipliers e with sum_i e_i (i dt)^r / r! = (k dt)^r / r! for r < m, i.e.
    sum_i e_i i^r = k^r, found by Gauss-Jordan elimination over the rationals.
    """
    rows = [[Fraction(i) ** r for i in range(m)] + [Fraction(k) ** r] for r in range(m)]
    for col in range(m):
        pivot = next(r for r in range(col, m) if rows[r][col] != 0)
        rows[col], rows[pivot] = rows[pivot], rows[col]
        lead = rows[col][col]
        rows[col] = [value / lead for value in rows[col]]
        for r in range(m):
            if r != col and rows[r][col] != 0:
                factor = rows[r][col]
                rows[r] = [a - factor * b for a, b in zip(rows[r], rows[col], strict=True)]
    multipliers = [rows[i][m] for i in range(m)]
    return 100 * sum(e * Fraction(i) ** j for i, e in enumerate(multipliers)) / Fraction(k) ** j


@pytest.mark.parametrize("k", [4, 5, 6, 8, 10, 20, 3.5, 100])
def test_m3_third_derivative_matches_paper_formula(k):
    expected = 100 * (Fraction(3) / Fraction(k) - Fraction(2) / Fraction(k) ** 2)
    (value,) = taylor_coefficient_percent(3, k, [3])
    assert value == float(expected)


def test_m3_k4_hand_values():
    # l(4) = (3, -8, 6): percent_j = 100 (-8 + 6 * 2^j) / 4^j
    values = taylor_coefficient_percent(3, 4, range(9))
    expected = [100.0, 100.0, 100.0] + [100 * (-8 + 6 * 2**j) / 4**j for j in range(3, 9)]
    assert values.tolist() == expected
    assert values[3] == 62.5


def test_lagrange_weights_hand_case_and_partition_of_unity():
    assert lagrange_weights(3, 4) == [3, -8, 6]
    for m in range(1, 9):
        assert sum(lagrange_weights(m, Fraction(37, 3))) == 1


@settings(max_examples=60, deadline=None)
@given(m=st.integers(1, 9), k=st.fractions(min_value=Fraction(1, 10), max_value=50))
def test_exactly_100_below_m(m, k):
    values = taylor_coefficient_percent(m, k, range(m))
    assert np.all(values == 100.0)


@settings(max_examples=60, deadline=None)
@given(
    m=st.integers(1, 7),
    k=st.one_of(st.integers(1, 40), st.fractions(min_value=Fraction(1, 7), max_value=40)),
    j=st.integers(0, 12),
)
def test_agrees_with_vandermonde_solution(m, k, j):
    (value,) = taylor_coefficient_percent(m, k, [j])
    assert value == float(vandermonde_percent(m, Fraction(k), j))


@settings(max_examples=40, deadline=None)
@given(m=st.integers(2, 7), data=st.data())
def test_decays_with_k_above_m(m, data):
    j = data.draw(st.integers(m, 12))
    k = data.draw(st.integers(m, 50))
    (here,) = taylor_coefficient_percent(m, k, [j])
    (further,) = taylor_coefficient_percent(m, k + 1, [j])
    assert 0.0 < further < here < 100.0


def test_single_snapshot_keeps_only_the_state():
    assert taylor_coefficient_percent(1, 5, [0, 1, 2]).tolist() == [100.0, 0.0, 0.0]


def test_scalar_derivative_and_float_k():
    assert taylor_coefficient_percent(3, 4.0, 3).tolist() == [62.5]
    assert taylor_coefficient_percent(3, np.int64(4), [np.int64(3)]).tolist() == [62.5]


def test_result_dtype_and_order():
    values = taylor_coefficient_percent(3, 5, [8, 0, 3])
    assert values.dtype == np.float64
    assert values[1] == 100.0 and values[0] < values[2]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"m": 0, "k": 4, "derivatives": [0]}, "m"),
        ({"m": 2.0, "k": 4, "derivatives": [0]}, "m"),
        ({"m": True, "k": 4, "derivatives": [0]}, "m"),
        ({"m": 3, "k": 0, "derivatives": [0]}, "k"),
        ({"m": 3, "k": -1, "derivatives": [0]}, "k"),
        ({"m": 3, "k": float("nan"), "derivatives": [0]}, "k"),
        ({"m": 3, "k": float("inf"), "derivatives": [0]}, "k"),
        ({"m": 3, "k": "4", "derivatives": [0]}, "k"),
        ({"m": 3, "k": 4, "derivatives": [-1]}, "derivatives"),
        ({"m": 3, "k": 4, "derivatives": [1.5]}, "derivatives"),
        ({"m": 3, "k": 4, "derivatives": "3"}, "derivatives"),
    ],
)
def test_invalid_arguments_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} "):
        taylor_coefficient_percent(**kwargs)


def test_table_columns_dtypes_and_order():
    table = taylor_coefficient_table(3, [4, 5, 6, 8, 10, 20], 8)
    assert isinstance(table, pd.DataFrame)
    assert list(table.columns) == ["m", "k", "derivative", "percent"]
    assert len(table) == 6 * 9
    assert table["m"].dtype == np.int64
    assert table["k"].dtype == np.int64
    assert table["derivative"].dtype == np.int64
    assert table["percent"].dtype == np.float64
    assert table["k"].tolist() == [k for k in [4, 5, 6, 8, 10, 20] for _ in range(9)]
    assert table["derivative"].tolist() == list(range(9)) * 6
    row = table[(table.k == 4) & (table.derivative == 3)]
    assert row["percent"].item() == 62.5


def test_table_with_fractional_k_has_float_column():
    table = taylor_coefficient_table(3, [4, 4.5], 3)
    assert table["k"].dtype == np.float64
    assert table["k"].tolist() == [4.0] * 4 + [4.5] * 4


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((0, [4], 8), "m"),
        ((3, [], 8), "ks"),
        ((3, [4, 0], 8), "ks"),
        ((3, "4", 8), "ks"),
        ((3, [4], -1), "max_derivative"),
        ((3, [4], 2.0), "max_derivative"),
    ],
)
def test_table_validation(args, name):
    with pytest.raises(ValueError, match=rf"^{name} "):
        taylor_coefficient_table(*args)


def test_the_findings_hold_on_eq_27_and_fail_on_a_broken_table():
    from reducedbasis_studies.taylor import taylor_coefficient_table
    from reducedbasis_studies.taylor_findings import taylor_findings

    table = taylor_coefficient_table(3, (4, 5, 6, 8, 10, 20), 8)
    assert [finding.holds for finding in taylor_findings(table, 3)] == [True, True]
    broken = table.copy()
    broken.loc[(broken.derivative == 1) & (broken.k == 5), "percent"] = 99.0   # a derivative below m lost
    broken.loc[(broken.derivative == 4) & (broken.k == 20), "percent"] = 50.0  # a share that grows with k
    below, above = taylor_findings(broken, 3)
    assert not below.holds and below.values["deviation"] == 1.0
    assert not above.holds and above.values["falling"] == 5
