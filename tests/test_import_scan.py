"""What the Snakefile imports at every start: the line scan of import statements, and no scipy.

The scan agrees with Python's own parser on every source of the repository and on every form of
the statement, those it reads and those it leaves to the parser.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from reducedbasis_studies.import_scan import ImportStatement, import_statements, parsed_import_statements

REPO = Path(__file__).resolve().parents[1]
#: The sources whose imports the Snakefile follows (notebooks, scripts, the packages), and the rest of the
#: Python but this file (whose strings read as imports on purpose).
SOURCES = sorted(path for folder in ("src", "notebooks", "workflow", "benchmarks", "tests", "config")
                 for path in (REPO / folder).rglob("*.py") if path != Path(__file__).resolve())


def test_the_repository_has_sources_with_every_form_the_scan_reads():
    statements = [s for path in SOURCES for s in parsed_import_statements(path.read_text(encoding="utf-8"))]
    assert len(SOURCES) > 100
    assert any(s.kind == "from" and s.level > 0 and s.module is None for s in statements)  # from . import x
    assert any(s.kind == "from" and s.level > 0 and s.module for s in statements)  # from .a import x
    assert any(s.kind == "import" and "." in s.names[0] for s in statements)  # import a.b


def test_the_scan_finds_what_the_parser_finds_in_every_source():
    texts = {path.relative_to(REPO).as_posix(): path.read_text(encoding="utf-8") for path in SOURCES}
    differ = {name: (import_statements(text), parsed_import_statements(text)) for name, text in texts.items()
              if import_statements(text) != parsed_import_statements(text)}
    assert not differ, differ


def test_the_scan_reads_every_form_of_the_statement():
    source = '''
import a.b as c, d  # a comment
from ..e import (  # the list spans lines, with a (parenthesised) comment
    f as g,
    h,  # another (one)
)
def k():
    from . import m
    try:
        import n
    except ImportError:
        pass
important = "from_config"
'''
    assert import_statements(source) == parsed_import_statements(source) == [
        ("import", 0, None, ("a.b", "d")), ("from", 2, "e", ("f", "h")), ("from", 1, None, ("m",)),
        ("import", 0, None, ("n",))]


@pytest.mark.parametrize("source", [
    "import a.b; x = 1\n", "import os; import a.b\n", "x = 1; import y\n", "from a import b, \\\n    c\n",
    "from a \\\n    import b\n", "if TYPE_CHECKING: from a.x import Y\n", "try: import a\nexcept ImportError: pass\n",
    "from.io import x\n", "from .import x\n", "from a import(b, c)\n"])
def test_forms_the_scan_does_not_read_are_parsed(source):
    assert import_statements(source) == parsed_import_statements(source) != []


def test_a_string_that_reads_as_an_import_adds_a_statement_and_loses_none():
    source = 'import a\nTEXT = """\nfrom b import c\n"""\n'
    assert import_statements(source) == [ImportStatement("import", 0, None, ("a",)),
                                         ImportStatement("from", 0, "b", ("c",))]
    assert parsed_import_statements(source) == [ImportStatement("import", 0, None, ("a",))]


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
