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

from reducedbasis.atomic_files import atomic_open
from reducedbasis_studies.jsonschema_import import without_iri_format
from reducedbasis_studies.mathml import notebook_with_mathml

#: Kernels started for a notebook before giving up. Two kernels starting at once (the jobs of
#: ``snakemake -c2``) can be handed the same TCP port: jupyter_client picks free ports and closes
#: them, and the kernel binds them a moment later; the one that loses dies before it replies
#: ("Address already in use"; papermill issue 511). No cell has run then, so starting another is safe.
KERNEL_STARTS = 3
KERNEL_START_FAILURE = "Kernel died before replying to kernel_info"


def execute_with_kernel_retries(execute, text: str) -> None:
    """Run ``execute()`` with ``text`` as standard input; again if its kernel dies at start (:data:`KERNEL_STARTS`)."""
    for start in range(1, KERNEL_STARTS + 1):
        sys.stdin = io.StringIO(text)
        try:
            execute()
            return
        except RuntimeError as error:
            if KERNEL_START_FAILURE not in str(error) or start == KERNEL_STARTS:
                raise
            print(f"run_notebook.py: the kernel died at start ({error}); starting another", file=sys.stderr)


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
    execute_with_kernel_retries(lambda: papermill.main(["-", output, *options], standalone_mode=False),
                                nbformat.writes(notebook))
    resources = {"metadata": {"name": Path(output).stem, "path": str(Path(output).parent)}}  # the page's title
    html, _ = HTMLExporter().from_notebook_node(notebook_with_mathml(nbformat.read(output, as_version=4)),
                                                resources=resources)
    with atomic_open(Path(output).with_suffix(".html"), "w", encoding="utf-8") as handle:
        handle.write(html)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    run_notebook(sys.argv[1], sys.argv[2], sys.argv[3:])
