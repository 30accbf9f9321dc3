"""Every (T, dt) point of the snapshot sweep of one study, in one process.

Thin command-line wrapper over ``reducedbasis_studies.summary.sweep_point``,
called once per point (each on a fresh setup of the study), so that the
points pay one Python start-up between them.

Usage: python sweep.py STUDY SETTINGS_JSON M POINTS_JSON
  SETTINGS_JSON: {"grid": {...}, "study": {...}}
  POINTS_JSON: [[T, dt, OUT_CSV], ...]
"""

import json
import sys

from reducedbasis.io import write_csv
from reducedbasis_studies.settings import GridSettings
from reducedbasis_studies.setups import STUDY_SETTINGS, study_setup
from reducedbasis_studies.summary import sweep_point

study, settings_json, m, points_json = sys.argv[1:5]
sections = json.loads(settings_json)
grid = GridSettings.from_config(sections["grid"], "grid").grid
settings = STUDY_SETTINGS[study].from_config(sections["study"], study)
for period, spacing, out_csv in json.loads(points_json):
    row = sweep_point(study_setup(settings), grid, "snapshots", int(m), T=float(period), dt=float(spacing))
    write_csv(row, out_csv)
