"""The front page of a pipeline run (``results/index.html``): every notebook, its question and first finding.

Everything on the page is read from the executed notebooks and the rules'
outputs: a notebook's title and question are its first markdown cell (the
heading and the paragraph after it), its headline is the first statement its
findings print (a row of :func:`~.display.findings_table`, or a bullet of
:func:`~.findings.to_markdown`; the first with a verdict if any has one), and
its files are the figures and tables of its rule. The page is self-contained: no script, no style sheet or font from
the network, formulas as MathML (:mod:`.mathml`).
"""

from __future__ import annotations

import html
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import nbformat
from nbconvert.filters import markdown2html

from .display import FINDINGS_HEADER
from .mathml import tex_to_mathml

__all__ = ["NotebookEntry", "notebook_entry", "index_html", "LINKED_SUFFIXES"]

#: The files of a rule the page links (the PDF copies and the executed notebooks are left out).
LINKED_SUFFIXES = (".png", ".csv", ".md", ".gif", ".mp4")
#: A findings bullet that carries a verdict (:func:`~.findings.to_markdown`).
VERDICT = re.compile(r"\((holds|\*\*does not hold\*\*)\)\s*$")


@dataclass(frozen=True)
class NotebookEntry:
    """One notebook on the front page.

    Attributes
    ----------
    page : str
        Its rendered HTML (a path).
    title, question : str
        Markdown: the heading of its first cell and the paragraph after it.
    headline : str
        Markdown: its first finding, with the finding's topic; empty if it prints none.
    files : tuple of str
        The figures and tables its rule writes (paths).
    """

    page: str
    title: str
    question: str
    headline: str
    files: tuple[str, ...]


def notebook_entry(notebook: str | os.PathLike, files: Sequence[str | os.PathLike]) -> NotebookEntry:
    """The entry of the executed ``notebook`` (``.ipynb``; its page the ``.html`` beside it) and its ``files``."""
    cells = nbformat.read(str(notebook), as_version=4).cells
    intro = next((cell.source for cell in cells if cell.cell_type == "markdown"), "")
    paragraphs = [part.strip() for part in re.split(r"\n\s*\n", intro) if part.strip()]
    title = paragraphs[0].lstrip("#").strip() if paragraphs else Path(notebook).stem
    question = paragraphs[1] if len(paragraphs) > 1 else ""
    linked = tuple(str(path) for path in files if str(path).endswith(LINKED_SUFFIXES))
    return NotebookEntry(str(Path(notebook).with_suffix(".html")), title, question, _headline(cells), linked)


def _headline(cells) -> str:
    """The notebook's first statement (one with a verdict first), with its topic, from its markdown outputs."""
    statements = []  # (topic, statement, has a verdict)
    for cell in cells:
        for output in cell.get("outputs", []):
            statements += _statements(output.get("data", {}).get("text/markdown", ""))
    if not statements:
        return ""
    topic, text, _ = next((entry for entry in statements if entry[2]), statements[0])
    return f"{topic} — {text}" if topic else text


def _statements(markdown: str) -> list[tuple[str, str, bool]]:
    """The statements of a findings table (:func:`~.display.findings_table`) or of findings bullets."""
    found, topic, table = [], "", False
    for line in markdown.splitlines():
        if line.startswith("|"):
            cells = [cell.strip().replace("\\|", "|") for cell in re.split(r"(?<!\\)\|", line)[1:-1]]
            if tuple(cells) == FINDINGS_HEADER:
                table, topic = True, ""
            elif table and len(cells) == 3 and not set(cells[0] + cells[1]) <= {"-"}:
                topic = f"**{cells[0]}**" if cells[0] else topic
                verdict = cells[2]
                found.append((topic, cells[1] + (f" ({verdict})" if verdict else ""), bool(verdict)))
            continue
        table = False
        if re.fullmatch(r"\*\*.+\*\*", line.strip()):
            topic = line.strip()
        elif line.startswith("- "):
            found.append((topic, line[2:], bool(VERDICT.search(line))))
    return found


def index_html(entries: Sequence[NotebookEntry], root: str | os.PathLike, title: str,
               notes: Mapping[str, str] | None = None) -> str:
    """The front page: one section per entry, links relative to ``root`` (the page's directory).

    ``notes`` are extra lines by label (e.g. the configuration the run used).
    """
    def link(path: str) -> str:
        target = os.path.relpath(path, root)
        return f'<a href="{html.escape(target)}">{html.escape(Path(path).name)}</a>'

    def inline(markdown: str) -> str:
        rendered = markdown2html(tex_to_mathml(markdown)).strip()
        return re.sub(r"^<p>(.*)</p>$", r"\1", rendered, flags=re.S)

    sections = []
    for entry in entries:
        files = ", ".join(link(path) for path in entry.files) or "none"
        headline = inline(entry.headline) if entry.headline else "<em>no statement printed</em>"
        sections.append(
            f'<section>\n<h2>{link(entry.page)}: {inline(entry.title)}</h2>\n'
            f"<p>{inline(entry.question)}</p>\n<p><b>First finding:</b> {headline}</p>\n"
            f'<p class="files">Figures and tables: {files}</p>\n</section>')
    extra = "".join(f"<p><b>{html.escape(label)}:</b> {html.escape(text)}</p>\n"
                    for label, text in (notes or {}).items())
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>{html.escape(title)}'
            f"</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n<h1>{html.escape(title)}</h1>\n{extra}"
            + "\n".join(sections) + "\n</body>\n</html>\n")


_STYLE = ("body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;line-height:1.45}"
          "section{border-top:1px solid #ccc;padding-top:.5em}h2{font-size:1.15em}.files{font-size:.9em}")
