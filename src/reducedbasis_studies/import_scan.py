"""The import statements of a Python source, found by scanning its lines.

At every start, the Snakefile lists as a rule's inputs the package modules
that its notebook or script imports, directly or not (``workflow/rules/common.smk``),
so that an edit reruns only the rules that read the edited module. Parsing
the package's modules with :mod:`ast` for this took 0.6 s of a 2.5-s
``snakemake -n``. This scan takes milliseconds. On every source of the
repository it finds the same statements as :mod:`ast` does (tests/test_import_scan.py).
A line inside a string that reads as an import would add an input: one
rerun too many, never one too few.
"""

from __future__ import annotations

import re
from typing import NamedTuple

# The start of an import statement at the beginning of a line; a parenthesised name list may span lines.
_STATEMENT = re.compile(
    r"^[ \t]*(?:from[ \t]+(?P<base>\.*[\w.]*)[ \t]+import[ \t]+(?P<names>\([^)]*\)|[^\n]*)"
    r"|import[ \t]+(?P<modules>[^\n]*))",
    re.MULTILINE,
)
_COMMENT = re.compile(r"#[^\n]*")


class ImportStatement(NamedTuple):
    """One import statement.

    ``import a.b as c, d`` is ``("import", 0, None, ("a.b", "d"))``; ``from ..a import b as c, d``
    is ``("from", 2, "a", ("b", "d"))``; ``from . import b`` is ``("from", 1, None, ("b",))``.
    """

    kind: str
    level: int
    module: str | None
    names: tuple[str, ...]


def _names(text: str) -> tuple[str, ...]:
    """The imported names of a name list (comments, parentheses and ``as`` aliases removed)."""
    words = _COMMENT.sub("", text).replace("(", " ").replace(")", " ")
    return tuple(part.split()[0] for part in words.split(",") if part.strip())


def import_statements(source: str) -> list[ImportStatement]:
    """Every import statement of the Python ``source``, at any depth, in the order they appear."""
    statements = []
    for match in _STATEMENT.finditer(source):
        if match.group("modules") is not None:
            statements.append(ImportStatement("import", 0, None, _names(match.group("modules"))))
        else:
            base = match.group("base")
            dotted = base.lstrip(".")
            statements.append(ImportStatement("from", len(base) - len(dotted), dotted or None,
                                              _names(match.group("names"))))
    return statements
