"""Write the front page of a pipeline run (``results/index.html``).

Thin command-line wrapper over ``reducedbasis_studies.index_page``.

Usage: python index_page.py OUT_HTML ENTRIES_JSON
  ENTRIES_JSON: [[executed notebook (.ipynb), [its rule's other outputs]], ...] in the page's order.
"""

import json
import sys
from pathlib import Path

from reducedbasis.atomic_files import atomic_open
from reducedbasis_studies.index_page import index_html, notebook_entry

out_html, entries_json = sys.argv[1:3]
entries = [notebook_entry(notebook, files) for notebook, files in json.loads(entries_json)]
page = index_html(entries, Path(out_html).parent, "reducedbasis: what each notebook of this run found")
with atomic_open(out_html, "w", encoding="utf-8") as handle:
    handle.write(page)
