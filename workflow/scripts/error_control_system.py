"""The error-control evaluation of one held-out system (rule error_control_system).

Thin command-line wrapper over ``reducedbasis_studies.error_control.evaluate``.

Usage: python error_control_system.py SYSTEM SETTINGS_JSON OUT_CSV
  SETTINGS_JSON: {"grid": {...}, "error_control": {...}}
"""

import json
import sys
from dataclasses import replace

from reducedbasis.io import write_csv
from reducedbasis_studies.error_control import ErrorControlSettings, evaluate
from reducedbasis_studies.settings import GridSettings

system, settings_json, out_csv = sys.argv[1:4]
sections = json.loads(settings_json)
grid = GridSettings.from_config(sections["grid"], "grid").grid
settings = ErrorControlSettings.from_config(sections["error_control"], "error_control")
write_csv(evaluate(replace(settings, systems=(system,)), grid, print), out_csv)
