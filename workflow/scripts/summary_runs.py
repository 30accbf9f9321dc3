"""Errors, operation counts and wall times of one study's runs (summary table).

Thin command-line wrapper over ``reducedbasis_studies.summary.measure_runs``,
run by the ``summary_runs`` rule alone on the machine (OMP_NUM_THREADS=1), so
that wall times are not disturbed by other jobs.

Usage: python summary_runs.py STUDY SETTINGS_JSON OUT_CSV
  SETTINGS_JSON: {"grid": {...}, "study": {...}, "summary": {...}, "adaptive": {...}}
"""

import json
import sys

from reducedbasis.io import write_csv
from reducedbasis_studies.runs import RunSpec
from reducedbasis_studies.settings import PAPER_METHODS, AdaptiveSettings, GridSettings, SummarySettings
from reducedbasis_studies.setups import STUDY_SETTINGS, study_setup
from reducedbasis_studies.summary import measure_runs

study, settings_json, out_csv = sys.argv[1:4]
sections = json.loads(settings_json)
grid = GridSettings.from_config(sections["grid"], "grid").grid
settings = STUDY_SETTINGS[study].from_config(sections["study"], study)
summary = SummarySettings.from_config(sections["summary"], "summary")
specs = [
    RunSpec(method, int(m), T=settings.T, dt=settings.dt, form=form)
    for method in summary.methods
    for form in summary.forms
    for m in settings.m
]
# The paper's reading (each window from the unreduced solution), a-posteriori rows.
specs += [
    RunSpec(method, int(m), T=settings.T, dt=settings.dt, form=form, source="reference", start="unreduced")
    for method in summary.methods if method in PAPER_METHODS
    for form in summary.forms
    for m in settings.m
]
table = measure_runs(study_setup(settings), grid, specs, repeats=summary.repeats,
                     adaptive=AdaptiveSettings.from_config(sections["adaptive"], "adaptive"),
                     min_repeats=summary.min_repeats, spread=summary.spread)
write_csv(table, out_csv)
