"""jsonschema without the one optional format checker that costs seconds to import.

jsonschema imports ``rfc3987_syntax``, when it is installed (the Jupyter
stack installs it), for its ``"iri"`` format check; that import compiles 38
lark grammars, 1.5 s of every process that validates anything: each Snakemake
run (the configuration schema) and each notebook run (nbformat validates the
notebook). No schema of this project, nor a notebook's, uses the ``"iri"``
format, so it is left out.
"""

from __future__ import annotations

import sys

__all__ = ["without_iri_format"]


def without_iri_format() -> None:
    """Make jsonschema, when imported after this call, skip its ``"iri"`` format checker.

    A ``None`` entry in ``sys.modules`` makes ``import rfc3987_syntax`` raise
    ``ImportError``, which jsonschema takes as the checker's library being
    absent. Without effect if jsonschema or rfc3987_syntax is already imported.
    """
    sys.modules.setdefault("rfc3987_syntax", None)
