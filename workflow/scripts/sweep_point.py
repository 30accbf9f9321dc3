"""One (T, dt) point of the snapshot sweep of one study.

Thin command-line wrapper over ``reducedbasis.summary.sweep_point``.

Usage: python sweep_point.py STUDY SETTINGS_JSON M T DT OUT_CSV
  SETTINGS_JSON: {"grid": {...}, "study": {...}}
"""

import json
import sys

from reducedbasis.io import write_csv
from reducedbasis_studies.setups import study_setup
from reducedbasis_studies.summary import sweep_point
from reducedbasis.grid import TimeGrid

study, settings_json, m, period, spacing, out_csv = sys.argv[1:7]
settings = json.loads(settings_json)
grid = TimeGrid(settings["grid"]["step"], settings["grid"]["samples"])
row = sweep_point(study_setup(study, settings["study"]), grid, "snapshots", int(m),
                  T=float(period), dt=float(spacing))
write_csv(row, out_csv)
