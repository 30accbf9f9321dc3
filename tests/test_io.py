"""Tests of reducedbasis.io: contract CSV format and atomic writes."""

from __future__ import annotations

import csv
import math
import os
import struct

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reducedbasis import atomic_files
from reducedbasis import io as rio

finite_or_infinite = st.floats(allow_nan=False, width=64)


def bits(value: float) -> bytes:
    return struct.pack("<d", value)


def read_rows(path):
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.reader(handle))


def temp_leftovers(directory):
    return [name for name in os.listdir(directory) if name.endswith(".tmp")]


@settings(max_examples=50, deadline=None)
@given(values=st.lists(finite_or_infinite, min_size=1, max_size=30))
def test_floats_round_trip_exactly(tmp_path_factory, values):
    path = tmp_path_factory.mktemp("csv") / "values.csv"
    rio.write_csv(pd.DataFrame({"x": np.array(values, dtype=np.float64)}), path)
    rows = read_rows(path)
    assert rows[0] == ["x"]
    parsed = [float(row[0]) for row in rows[1:]]
    expected = [v + 0.0 for v in values]  # -0.0 is written as 0.0
    assert [bits(v) for v in parsed] == [bits(v) for v in expected]
    frame = pd.read_csv(path)  # pandas 3 parses floats exactly by default
    assert [bits(v) for v in frame["x"]] == [bits(v) for v in expected]


@given(value=finite_or_infinite)
def test_format_float_is_shortest_repr(value):
    text = rio.format_float(value)
    assert float(text) == value
    assert text == repr(float(value) + 0.0)


def test_hand_written_values(tmp_path):
    frame = pd.DataFrame(
        {
            "method": ["full", "snapshots", "snapshots"],
            "m": np.array([7, 2, 3], dtype=np.int64),
            "t": [0.0, 0.005, 0.1 + 0.2],
            "norm_u": [-0.0, 1e-300, 1 / 3],
        },
        index=[10, 20, 30],
    )
    path = rio.write_csv(frame, tmp_path / "out.csv")
    assert path.read_bytes() == (
        b"method,m,t,norm_u\n"
        b"full,7,0.0,0.0\n"
        b"snapshots,2,0.005,1e-300\n"
        b"snapshots,3,0.30000000000000004,0.3333333333333333\n"
    )


def test_negative_zero_never_written(tmp_path):
    path = rio.write_csv(pd.DataFrame({"a": [-0.0, 0.0, -1.5]}), tmp_path / "z.csv")
    assert path.read_text() == "a\n0.0\n0.0\n-1.5\n"
    assert "-0.0" not in path.read_text()


def test_integer_and_missing_columns(tmp_path):
    frame = pd.DataFrame(
        {
            "m": np.array([2, 3], dtype=np.int64),
            "big": np.array([2**53 + 1, -(2**62)], dtype=np.int64),
            "maybe": pd.array([1, None], dtype="Int64"),
            "x": [math.nan, 2.0],
            "float_m": [4.0, 5.0],
        }
    )
    text = rio.write_csv(frame, tmp_path / "i.csv").read_text()
    assert text == (
        "m,big,maybe,x,float_m\n"
        f"2,{2**53 + 1},1,,4.0\n"
        f"3,{-(2**62)},,2.0,5.0\n"
    )


def test_object_columns_holding_floats(tmp_path):
    frame = pd.DataFrame(
        {"i": range(5), "v": pd.Series([-0.0, "x", 0.1, None, 3], dtype=object)}
    )
    text = rio.write_csv(frame, tmp_path / "o.csv").read_text()
    assert text == "i,v\n0,0.0\n1,x\n2,0.1\n3,\n4,3\n"


def test_float32_columns_written_as_their_double_value(tmp_path):
    frame = pd.DataFrame({"x": np.array([0.1], dtype=np.float32)})
    text = rio.write_csv(frame, tmp_path / "f.csv").read_text()
    assert float(text.splitlines()[1]) == float(np.float32(0.1))


def test_creates_parent_directories_and_sets_normal_permissions(tmp_path):
    path = tmp_path / "a" / "b" / "c.csv"
    rio.write_csv(pd.DataFrame({"m": [1]}), path)
    assert path.read_text() == "m\n1\n"
    mask = os.umask(0)
    os.umask(mask)
    assert (path.stat().st_mode & 0o777) == (0o666 & ~mask)
    assert temp_leftovers(path.parent) == []


def test_failure_mid_write_keeps_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "table.csv"
    rio.write_csv(pd.DataFrame({"m": [1, 2]}), path)
    before = path.read_bytes()

    def broken_fsync(fd):
        # The temporary file already holds the new content at this point.
        raise OSError("disk full")

    monkeypatch.setattr(atomic_files.os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="disk full"):
        rio.write_csv(pd.DataFrame({"m": list(range(1000))}), path)
    assert path.read_bytes() == before
    assert temp_leftovers(tmp_path) == []


def test_failure_mid_write_leaves_no_file(tmp_path):
    path = tmp_path / "new.csv"
    with pytest.raises(RuntimeError, match="interrupted"):
        with atomic_files.atomic_open(path, "w") as handle:
            handle.write("m,k\n3,")
            raise RuntimeError("interrupted")
    assert not path.exists()
    assert os.listdir(tmp_path) == []


def test_failure_in_rename_keeps_the_old_file(tmp_path, monkeypatch):
    path = rio.write_text("old\n", tmp_path / "notes.md")

    def broken_replace(src, dst):
        raise OSError("rename failed")

    monkeypatch.setattr(atomic_files.os, "replace", broken_replace)
    with pytest.raises(OSError, match="rename failed"):
        rio.write_text("new\n", path)
    assert path.read_text() == "old\n"
    assert temp_leftovers(tmp_path) == []


def test_rewrite_is_byte_identical(tmp_path):
    frame = pd.DataFrame({"m": [3, 3], "percent": [62.5, 1 / 7]})
    first = rio.write_csv(frame, tmp_path / "a.csv").read_bytes()
    second = rio.write_csv(frame, tmp_path / "a.csv").read_bytes()
    assert first == second


def test_write_csv_validates(tmp_path):
    with pytest.raises(ValueError, match="frame"):
        rio.write_csv({"m": [1]}, tmp_path / "x.csv")
    duplicated = pd.DataFrame([[1, 2]], columns=["m", "m"])
    with pytest.raises(ValueError, match="frame columns"):
        rio.write_csv(duplicated, tmp_path / "x.csv")
    with pytest.raises(ValueError, match="mode"):
        with atomic_files.atomic_open(tmp_path / "x.csv", "a"):
            pass
    assert not (tmp_path / "x.csv").exists()


def test_save_figure_png_and_pdf(tmp_path):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    try:
        written = rio.save_figure(fig, tmp_path / "figs" / "f.png")
        assert written == [tmp_path / "figs" / "f.png", tmp_path / "figs" / "f.pdf"]
        assert written[0].read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
        assert written[1].read_bytes().startswith(b"%PDF")
        again = rio.save_figure(fig, tmp_path / "figs" / "g.png")
        assert again[0].read_bytes() == written[0].read_bytes()
        assert again[1].read_bytes() == written[1].read_bytes()
        assert temp_leftovers(tmp_path / "figs") == []
        only_png = rio.save_figure(fig, tmp_path / "h.png", pdf=False)
        assert only_png == [tmp_path / "h.png"] and not (tmp_path / "h.pdf").exists()
        with pytest.raises(ValueError, match="path"):
            rio.save_figure(fig, tmp_path / "f.jpg")
        with pytest.raises(ValueError, match="dpi"):
            rio.save_figure(fig, tmp_path / "f.png", dpi=0)
    finally:
        plt.close(fig)
