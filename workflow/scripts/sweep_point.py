"""One (T, dt) point of the snapshot sweep of one study.

Thin command-line wrapper over ``reducedbasis_studies.summary.sweep_point``.

Usage: python sweep_point.py STUDY SETTINGS_JSON M T DT OUT_CSV
  SETTINGS_JSON: {"grid": {...}, "study": {...}}
"""

import json
import sys

from reducedbasis.io import write_csv
from reducedbasis_studies.settings import GridSettings
from reducedbasis_studies.setups import STUDY_SETTINGS, study_setup
from reducedbasis_studies.summary import sweep_point

study, settings_json, m, period, spacing, out_csv = sys.argv[1:7]
sections = json.loads(settings_json)
grid = GridSettings.from_config(sections["grid"], "grid").grid
settings = STUDY_SETTINGS[study].from_config(sections["study"], study)
row = sweep_point(study_setup(settings), grid, "snapshots", int(m), T=float(period), dt=float(spacing))
write_csv(row, out_csv)
