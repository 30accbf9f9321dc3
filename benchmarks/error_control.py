"""Benchmark: error-controlled basis updates, the tuning set and the held-out set (issue 15).

The evaluation itself is :mod:`reducedbasis_studies.error_control` (the
pipeline's notebook 09 writes ``results/tables/error_control.csv`` from
it). This script runs it outside the pipeline:

- ``tune``: every trigger rule on the tuning set (the paper's two studies),
  the only systems a setting may be chosen on; prints the scores per rule
  (docs/results.md, "Error control": the numbers);
- ``tune-grow``: the default rule on the tuning set at ``t_grow`` = 1, 2, 3
  and 4 ``t_min`` (where a growing basis switches to ``m_max``); prints the
  scores of the grown cases per ``t_grow``;
- ``tune-estimator``: every estimator of the bound on the tuning set; prints
  the scores and the bound's share of the controlled runs' flops per estimator;
- ``tune-size`` and ``size``: the tuning set and the held-out set with the
  size chosen by the controller (``grow_limit = "n"``: doubling up to n);
- otherwise: the held-out set with the chosen settings, its table and
  scores.

Usage: python benchmarks/error_control.py [output.csv]
       python benchmarks/error_control.py tune [output.csv]
       python benchmarks/error_control.py tune-grow [output.csv]
       python benchmarks/error_control.py tune-estimator [output.csv]
       python benchmarks/error_control.py tune-size [output.csv]
       python benchmarks/error_control.py size [output.csv]
"""

from __future__ import annotations

import sys
from dataclasses import replace

import pandas as pd

from reducedbasis.controlled import ESTIMATORS, RULES
from reducedbasis.io import write_csv
from reducedbasis_studies.error_control import HELD_OUT, TUNING, ErrorControlSettings, evaluate, score_table
from reducedbasis_studies.settings import GridSettings
from reducedbasis_studies.settings.error_control import FULL_EVALUATION


def tune(output: str) -> pd.DataFrame:
    """Every rule on the tuning set; writes the cases and prints the scores per rule."""
    grid = GridSettings().grid
    table = pd.concat([evaluate(ErrorControlSettings(**{**FULL_EVALUATION, "systems": tuple(TUNING)}, rule=rule),
                                grid, print)
                       for rule in RULES], ignore_index=True)
    write_csv(table, output)
    for rule, part in table.groupby("rule"):
        print(rule)
        print(score_table(part).to_string(index=False))
    return table


def tune_grow(output: str, factors=(1, 2, 3, 4), systems=tuple(TUNING)) -> pd.DataFrame:
    """The grown cases of the tuning set at ``t_grow = factor * t_min``; writes them, prints their scores."""
    grid = GridSettings().grid
    settings = ErrorControlSettings(**{**FULL_EVALUATION, "systems": tuple(systems)})
    parts = []
    for factor in factors:
        t_grow = round(factor * settings.t_min, 12)
        cases = evaluate(replace(settings, t_grow=t_grow), grid, print)
        parts.append(cases[cases.m_max > cases.m])
    table = pd.concat(parts, ignore_index=True)
    write_csv(table, output)
    for t_grow, part in table.groupby("t_grow"):
        print(f"t_grow = {t_grow} s")
        print(score_table(part).to_string(index=False))
    return table


def tune_estimator(output: str) -> pd.DataFrame:
    """Every estimator on the tuning set; writes the cases and prints the scores and bound shares per estimator."""
    grid = GridSettings().grid
    table = pd.concat([evaluate(ErrorControlSettings(**{**FULL_EVALUATION, "systems": tuple(TUNING)},
                                                     estimator=estimator), grid, print)
                       for estimator in ESTIMATORS], ignore_index=True)
    write_csv(table, output)
    for estimator, part in table.groupby("estimator", sort=False):
        share = part.estimate_flops / part.flops
        print(f"{estimator}: the bound's share of a controlled run's flops, median {share.median():.2f} "
              f"({', '.join(f'{kind} {value:.2f}' for kind, value in share.groupby(part.kind).median().items())})")
        print(score_table(part).to_string(index=False))
    return table


def main(output: str, systems=tuple(HELD_OUT), grow_limit: str = "double") -> pd.DataFrame:
    """The full grid on ``systems`` (the held-out set) with the chosen settings; writes the table, prints its scores."""
    settings = ErrorControlSettings(**{**FULL_EVALUATION, "systems": tuple(systems)}, grow_limit=grow_limit)
    table = evaluate(settings, GridSettings().grid, print)
    write_csv(table, output)
    print(score_table(table).to_string(index=False))
    return table


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "tune":
        tune(sys.argv[2] if len(sys.argv) > 2 else "results/benchmarks/error_control_tuning.csv")
    elif len(sys.argv) > 1 and sys.argv[1] == "tune-estimator":
        tune_estimator(sys.argv[2] if len(sys.argv) > 2 else "results/benchmarks/error_control_tuning_estimator.csv")
    elif len(sys.argv) > 1 and sys.argv[1] in ("tune-size", "size"):
        tuning = sys.argv[1] == "tune-size"
        main(sys.argv[2] if len(sys.argv) > 2 else f"results/benchmarks/error_control_{sys.argv[1]}.csv",
             TUNING if tuning else HELD_OUT, "n")
    elif len(sys.argv) > 1 and sys.argv[1] == "tune-grow":
        tune_grow(sys.argv[2] if len(sys.argv) > 2 else "results/benchmarks/error_control_tuning_grow.csv")
    else:
        main(sys.argv[1] if len(sys.argv) > 1 else "results/benchmarks/error_control.csv")
