"""The import statements of a Python source, found by scanning its lines.

At every start, the Snakefile lists as a rule's inputs the package modules
that its notebook or script imports, directly or not (``workflow/rules/common.smk``),
so that an edit reruns only the rules that read the edited module. Parsing
the package's modules with :mod:`ast` for this took 0.6 s of a 2.5-s
``snakemake -n``; this scan takes milliseconds. A source that writes an
import in a form the scan does not read (a backslash continuation, a
semicolon, a statement after a colon, a keyword without its space) is parsed
with :mod:`ast` instead. On every source of the repository the scan finds
exactly what :mod:`ast` finds (tests/test_import_scan.py); a line inside a
string that reads as an import would add a statement, so an input too many
(a rerun too many), never one too few.
"""

from __future__ import annotations

import ast
import re
from typing import NamedTuple

__all__ = ["ImportStatement", "import_statements", "parsed_import_statements"]

_COMMENT = re.compile(r"#[^\n]*")
# The start of an import statement at the beginning of a line; a parenthesised name list may span lines.
_STATEMENT = re.compile(
    r"^[ \t]*(?:from[ \t]+(?P<base>\.*[\w.]*)[ \t]+import[ \t]+(?P<names>\([^)]*\)|[^\n]*)"
    r"|import[ \t]+(?P<modules>[^\n]*))",
    re.MULTILINE,
)
# Forms the scan does not read: an import line continued by a backslash; a semicolon before or after an
# import; an import after a compound statement's colon (``if x: import y``); ``from.a``, ``.import``, ``import(``.
_UNREAD = re.compile(
    r"^[ \t]*(?:from|import)[ \t][^\n]*\\\n"
    r"|^[ \t]*(?:from[ \t]+\.*[\w.]*[ \t]+import|import)[ \t][^\n]*;|;[ \t]*(?:from|import)[ \t]"
    r"|^[ \t]*(?:if|elif|else|try|except|finally|with|for|while|def|class)\b[^\n]*:[ \t]*(?:from|import)[ \t]"
    r"|\bfrom\.|\.import\b|\bimport\(",
    re.MULTILINE,
)


class ImportStatement(NamedTuple):
    """One import statement.

    ``import a.b as c, d`` is ``("import", 0, None, ("a.b", "d"))``; ``from ..a import b as c, d``
    is ``("from", 2, "a", ("b", "d"))``; ``from . import b`` is ``("from", 1, None, ("b",))``.

    Attributes
    ----------
    kind : {"import", "from"}
        The statement's keyword.
    level : int
        Leading dots of a ``from`` statement (0: absolute).
    module : str or None
        The module after ``from`` (None for ``import`` and for ``from . import``).
    names : tuple of str
        The modules of ``import``, the names of ``from`` (without their ``as`` aliases).
    """

    kind: str
    level: int
    module: str | None
    names: tuple[str, ...]


def _names(text: str) -> tuple[str, ...]:
    """The imported names of a name list (parentheses and ``as`` aliases removed)."""
    words = text.replace("(", " ").replace(")", " ")
    return tuple(part.split()[0] for part in words.split(",") if part.strip())


def parsed_import_statements(source: str) -> list[ImportStatement]:
    """The import statements :mod:`ast` finds in ``source``, in source order (the scan's reference)."""
    nodes = sorted((node for node in ast.walk(ast.parse(source)) if isinstance(node, (ast.Import, ast.ImportFrom))),
                   key=lambda node: (node.lineno, node.col_offset))
    return [ImportStatement("import", 0, None, tuple(alias.name for alias in node.names))
            if isinstance(node, ast.Import)
            else ImportStatement("from", node.level, node.module, tuple(alias.name for alias in node.names))
            for node in nodes]


def import_statements(source: str) -> list[ImportStatement]:
    """Every import statement of the Python ``source``, at any depth, in the order they appear."""
    text = _COMMENT.sub("", source)  # (a "#" inside a string cuts only that string's line, never an import)
    if _UNREAD.search(text):
        return parsed_import_statements(source)
    statements = []
    for match in _STATEMENT.finditer(text):
        if match.group("modules") is not None:
            statements.append(ImportStatement("import", 0, None, _names(match.group("modules"))))
        else:
            base = match.group("base")
            dotted = base.lstrip(".")
            statements.append(ImportStatement("from", len(base) - len(dotted), dotted or None,
                                              _names(match.group("names"))))
    return statements
