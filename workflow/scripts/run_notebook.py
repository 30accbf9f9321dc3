"""Run one notebook source and render it: jupytext, papermill and nbconvert in one process.

The three command-line tools would each pay a Python start-up and the same
imports (nbformat, jsonschema, traitlets: seconds per notebook); here they are
paid once. The papermill options are papermill's own command line, parsed by
papermill itself, so every option means what ``papermill --help`` says.

Usage: python run_notebook.py SOURCE OUTPUT_IPYNB [papermill options...]
  SOURCE: a jupytext percent-format script (notebooks/*.py)
  OUTPUT_IPYNB: the executed notebook; its HTML rendering is written beside it
  (same name, ``.html``), its formulas as MathML (reducedbasis_studies.mathml:
  typeset by the browser, with no network).
"""

import io
import os
import sys
from pathlib import Path

from reducedbasis.io import atomic_open
from reducedbasis_studies.jsonschema_import import without_iri_format
from reducedbasis_studies.mathml import notebook_with_mathml


def run_notebook(source: str, output: str, options: list[str]) -> None:
    """Execute ``source`` with papermill ``options`` into ``output``, then write its HTML."""
    without_iri_format()  # before nbformat imports jsonschema
    import jupytext
    import nbformat
    from nbconvert import HTMLExporter
    from papermill.cli import papermill

    # The kernel inherits this. A notebook shows each figure as the PNG it writes
    # (reducedbasis_studies.shown_figures): the inline backend would draw it again
    # for the page, and again at each change while the figure is built.
    os.environ["MPLBACKEND"] = "agg"
    notebook = jupytext.read(source)
    # papermill reads the input notebook "-" from standard input, as in the
    # pipeline `jupytext ... | papermill - out.ipynb`: the executed notebook's
    # metadata records the same input path whichever way it is run.
    sys.stdin = io.StringIO(nbformat.writes(notebook))
    papermill.main(["-", output, *options], standalone_mode=False)
    resources = {"metadata": {"name": Path(output).stem, "path": str(Path(output).parent)}}  # the page's title
    html, _ = HTMLExporter().from_notebook_node(notebook_with_mathml(nbformat.read(output, as_version=4)),
                                                resources=resources)
    with atomic_open(Path(output).with_suffix(".html"), "w", encoding="utf-8") as handle:
        handle.write(html)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    run_notebook(sys.argv[1], sys.argv[2], sys.argv[3:])
