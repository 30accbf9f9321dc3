"""What the Snakefile imports at every start: the line scan of import statements, and no scipy.

The scan agrees with Python's own parser on every source of the repository.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

from reducedbasis_studies.import_scan import ImportStatement, import_statements

REPO = Path(__file__).resolve().parents[1]
#: The sources whose imports the Snakefile follows (notebooks, scripts, the packages), and the rest of the
#: Python but this file (whose strings read as imports on purpose).
SOURCES = sorted(path for folder in ("src", "notebooks", "workflow", "benchmarks", "tests", "config")
                 for path in (REPO / folder).rglob("*.py") if path != Path(__file__).resolve())


def parsed_statements(source: str) -> list[ImportStatement]:
    """The import statements :mod:`ast` finds in ``source``, in source order."""
    nodes = sorted((node for node in ast.walk(ast.parse(source)) if isinstance(node, (ast.Import, ast.ImportFrom))),
                   key=lambda node: (node.lineno, node.col_offset))
    return [ImportStatement("import", 0, None, tuple(alias.name for alias in node.names))
            if isinstance(node, ast.Import)
            else ImportStatement("from", node.level, node.module, tuple(alias.name for alias in node.names))
            for node in nodes]


def test_the_repository_has_sources_with_every_form_of_import():
    statements = [s for path in SOURCES for s in parsed_statements(path.read_text(encoding="utf-8"))]
    assert len(SOURCES) > 100
    assert any(s.kind == "from" and s.level > 0 and s.module is None for s in statements)  # from . import x
    assert any(s.kind == "from" and s.level > 0 and s.module for s in statements)  # from .a import x
    assert any(s.kind == "import" and "." in s.names[0] for s in statements)  # import a.b


def test_the_scan_finds_what_the_parser_finds_in_every_source():
    texts = {path.relative_to(REPO).as_posix(): path.read_text(encoding="utf-8") for path in SOURCES}
    differ = [name for name, text in texts.items() if import_statements(text) != parsed_statements(text)]
    assert not differ, differ


def test_the_scan_reads_every_form_of_the_statement():
    source = '''
import a.b as c, d  # a comment
from ..e import (  # the list spans lines
    f as g,
    h,  # another
)
def k():
    from . import m
    try:
        import n
    except ImportError:
        pass
important = "from_config"
'''
    assert import_statements(source) == parsed_statements(source) == [
        ("import", 0, None, ("a.b", "d")), ("from", 2, "e", ("f", "h")), ("from", 1, None, ("m",)),
        ("import", 0, None, ("n",))]


def test_the_snakefiles_imports_load_neither_scipy_nor_pandas_nor_matplotlib():
    # Every Snakemake start (each dry run, each --report) pays for these imports: 0.3 s more with scipy.
    workflow_files = [REPO / "Snakefile", *sorted((REPO / "workflow/rules").glob("*.smk"))]
    modules = sorted({statement.module for path in workflow_files for statement in import_statements(path.read_text())
                      if statement.kind == "from" and (statement.module or "").startswith("reducedbasis")})
    assert "reducedbasis_studies.config" in modules and "reducedbasis_studies.import_scan" in modules
    probe = "import importlib, sys\n" + "".join(f"importlib.import_module({name!r})\n" for name in modules) + (
        "print(sorted({'scipy', 'pandas', 'matplotlib'} & set(sys.modules)))")
    loaded = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert loaded.strip() == "[]", loaded
