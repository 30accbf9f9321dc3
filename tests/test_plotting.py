"""Tests of reducedbasis.plotting: the paper's labels and markers."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from reducedbasis.plotting import method_label, method_style, paper_style, plot_methods
from reducedbasis_studies.figures import plot_taylor_coefficients
from reducedbasis_studies.taylor import taylor_coefficient_table


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def test_labels_follow_the_paper():
    assert method_label("full") == "actual"
    assert method_label("path_derivatives") == "path derivatives"
    assert method_label("snapshots") == "suggested method"
    assert method_label("some_new_method") == "some new method"
    assert method_style("path_derivatives")["marker"] == "+"
    assert method_style("snapshots")["marker"] == "o"
    assert method_style("full")["linestyle"] == "-"


def test_plot_methods_draws_paper_styles():
    t = np.linspace(0.0, 2.0, 401)
    frame = pd.concat(
        [
            pd.DataFrame({"method": name, "m": m, "t": t, "norm_u": np.cos(t) + shift})
            for name, m, shift in [("snapshots", 3, 0.1), ("full", 7, 0.0), ("path_derivatives", 3, 0.2)]
        ]
    )
    ax = plot_methods(frame)
    lines = ax.get_lines()
    assert [line.get_label() for line in lines] == ["actual", "suggested method", "path derivatives"]
    assert lines[0].get_linestyle() == "-" and lines[0].get_marker() in (None, "None", "")
    assert lines[1].get_marker() == "o" and lines[2].get_marker() == "+"
    with pytest.raises(ValueError, match="methods"):
        plot_methods(frame, methods=["ritz"])
    with pytest.raises(ValueError, match="frame lacks"):
        plot_methods(frame, y="tip")
    with pytest.raises(ValueError, match="markevery"):
        plot_methods(frame, markevery=0)


def test_plot_taylor_coefficients_axes():
    ax = plot_taylor_coefficients(taylor_coefficient_table(3, [4, 5, 20], 8))
    assert ax.get_xlabel() == "derivative #"
    assert ax.get_ylabel() == "% of coefficients (w.r.t. Taylor series)"
    assert [line.get_label() for line in ax.get_lines()] == ["k = 4", "k = 5", "k = 20"]
    assert ax.get_ylim() == (0.0, 105.0)


def test_paper_style_keeps_interactive_mode_turned_on_inside():
    # In Jupyter a notebook's first figure, made in the paper style, loads the inline backend, which
    # turns interactive mode on; were it undone with the style, no later figure would be shown.
    before = matplotlib.is_interactive()
    try:
        matplotlib.interactive(False)
        with paper_style():
            matplotlib.interactive(True)
        assert matplotlib.is_interactive()
        with paper_style():
            matplotlib.interactive(False)
        assert not matplotlib.is_interactive()
    finally:
        matplotlib.interactive(before)
