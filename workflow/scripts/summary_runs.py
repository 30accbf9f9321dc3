"""Errors, operation counts and wall times of one study's runs (summary table).

Thin command-line wrapper over ``reducedbasis_studies.summary.measure_runs``.
The ``summary_runs`` rule runs the fixed-schedule rows alone on the machine
(OMP_NUM_THREADS=1), so that their wall times are not disturbed by other
jobs; the ``summary_twins`` rule runs the error-controlled twins on one core
beside other jobs (no finding reads their wall times).

Usage: python summary_runs.py STUDY SETTINGS_JSON OUT_CSV [ROWS]
  SETTINGS_JSON: {"grid": {...}, "study": {...}, "summary": {...}, "error_control": {"t_min": s, "rule": ...}},
  or for a model from files (models.<STUDY>) "model": {...} in place of "study".
  ROWS: all (default), fixed or controlled (measure_runs's rows).
"""

import json
import sys

from reducedbasis.io import write_csv
from reducedbasis_studies.runs import RunSpec
from reducedbasis_studies.settings import (
    PAPER_METHODS,
    READINGS,
    GridSettings,
    SummarySettings,
)
from reducedbasis_studies.setups import STUDY_SETTINGS, study_setup
from reducedbasis_studies.summary import Control, measure_runs
from reducedbasis_studies.user_models import model_grid, model_settings, model_setup, refused_methods

study, settings_json, out_csv = sys.argv[1:4]
rows = sys.argv[4] if len(sys.argv) > 4 else "all"
sections = json.loads(settings_json)
summary = SummarySettings.from_config(sections["summary"], "summary")
if "model" in sections:
    settings = model_settings(study, sections["model"])
    setup, grid = model_setup(study, settings), model_grid(settings, sections["grid"])
    # Every other reading of the paper's two methods (the data file holds all four).
    readings = READINGS[1:]
    refused = refused_methods(settings)  # (a model that is not symmetric: no modal basis)
else:
    settings = STUDY_SETTINGS[study].from_config(sections["study"], study)
    setup, grid = study_setup(settings), GridSettings.from_config(sections["grid"], "grid").grid
    # The paper's reading (each window from the unreduced solution).
    readings = (("unreduced", "reference"),)
    refused = {}
specs = [
    RunSpec(method, int(m), T=settings.T, dt=settings.dt, form=form)
    for method in summary.methods
    for form in summary.forms
    for m in settings.m
]
# The readings of the paper's methods besides (reduced, restart); a-posteriori rows where they read
# the unreduced run.
specs += [
    RunSpec(method, int(m), T=settings.T, dt=settings.dt, form=form, source=source, start=start)
    for method in summary.methods if method in PAPER_METHODS
    for start, source in readings
    for form in summary.forms
    for m in settings.m
]
# The error-controlled twins: the summary's targets, the controller's t_min and rule (of error_control,
# defaults filled in by the workflow; not imported from the held-out study, which would make its code
# an input of this job).
controller = sections["error_control"]
# The twins' wall times are read by no finding: timed once (the fixed runs: the summary's repeats).
repeats = {"repeats": 1, "min_repeats": 1} if rows == "controlled" else {
    "repeats": summary.repeats, "min_repeats": summary.min_repeats}
table = measure_runs(setup, grid, specs, **repeats,
                     control=Control(summary.targets, float(controller["t_min"]), str(controller["rule"])),
                     spread=summary.spread, rows=rows, refused=refused)
write_csv(table, out_csv)
