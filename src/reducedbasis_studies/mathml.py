"""The formulas of a notebook as MathML, so that its HTML shows them typeset with no network.

nbconvert's HTML leaves ``$...$`` for MathJax, which it loads from a CDN: a
reader offline sees the TeX source. :func:`notebook_with_mathml` replaces the
formulas of the markdown cells and of the markdown outputs by MathML
(latex2mathml, made for converting LaTeX to MathML), which browsers draw
themselves (MathML Core: Chromium 109+, Firefox, Safari). The executed
notebook keeps its TeX; only the copy rendered to HTML is converted.
"""

from __future__ import annotations

import copy
import re

from latex2mathml.converter import convert

__all__ = ["tex_to_mathml", "notebook_with_mathml"]

#: A code span (left as it is), ``$$...$$`` (display, may span lines) or ``$...$`` (inline, on one
#: line), neither after a backslash; inline by Pandoc's rule: the opening ``$`` is followed by a
#: non-space, the closing one follows a non-space (not a backslash) and is not followed by a digit
#: ("5 $ and \\$3" holds none).
MATH = re.compile(r"(?P<code>(`+)[^`]*?\2)|(?<!\\)\$\$(?P<display>.+?)\$\$"
                  r"|(?<![\\$])\$(?![\s$])(?P<inline>[^$\n]*?[^\s\\$])\$(?!\d)", re.S)


def tex_to_mathml(text: str) -> str:
    r"""``text`` with every ``$$...$$`` and ``$...$`` formula replaced by its MathML.

    Raises
    ------
    ValueError
        Naming the formula, if latex2mathml cannot convert it.

    Examples
    --------
    >>> tex_to_mathml("obeys $M\\ddot u = p$.").count("<math")
    1
    >>> tex_to_mathml("no formula, 5 $ only")
    'no formula, 5 $ only'
    """
    def replace(match: re.Match) -> str:
        if match.group("code") is not None:
            return match.group("code")
        display = match.group("display") is not None
        tex = match.group("display") if display else match.group("inline")
        try:
            return convert(tex.strip(), display="block" if display else "inline")
        except Exception as error:  # latex2mathml raises its own errors for TeX it cannot read
            raise ValueError(f"formula {tex!r}: latex2mathml cannot convert it ({error})") from error

    return MATH.sub(replace, text)


def notebook_with_mathml(notebook):
    """A copy of the nbformat ``notebook`` whose markdown cells and markdown outputs hold MathML for their TeX."""
    notebook = copy.deepcopy(notebook)
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            cell.source = tex_to_mathml(cell.source)
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if "text/markdown" in data:
                data["text/markdown"] = tex_to_mathml(data["text/markdown"])
    return notebook
