"""Errors, operation counts and wall times of one study's runs (summary table).

Thin command-line wrapper over ``reducedbasis.summary.measure_runs``, run by
the ``summary_runs`` rule alone on the machine (OMP_NUM_THREADS=1), so that
wall times are not disturbed by other jobs.

Usage: python summary_runs.py STUDY SETTINGS_JSON OUT_CSV
  SETTINGS_JSON: {"grid": {...}, "study": {...}, "summary": {...}, "adaptive": {...}}
"""

import json
import sys

from reducedbasis.io import write_csv
from reducedbasis_studies.runs import RunSpec
from reducedbasis_studies.setups import study_setup
from reducedbasis_studies.summary import measure_runs
from reducedbasis.grid import TimeGrid

study, settings_json, out_csv = sys.argv[1:4]
settings = json.loads(settings_json)
section, summary = settings["study"], settings["summary"]
grid = TimeGrid(settings["grid"]["step"], settings["grid"]["samples"])
specs = [
    RunSpec(method, int(m), T=section["T"], dt=section["dt"], form=form)
    for method in summary["methods"]
    for form in summary["forms"]
    for m in section["m"]
]
table = measure_runs(study_setup(study, section), grid, specs, repeats=summary["repeats"],
                     adaptive=settings["adaptive"])
write_csv(table, out_csv)
