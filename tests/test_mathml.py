"""The rendered notebooks' formulas as MathML (reducedbasis_studies.mathml), so that they read offline."""

import re
from pathlib import Path

import nbformat
import pytest

from reducedbasis_studies.mathml import MATH, notebook_with_mathml, tex_to_mathml

REPO = Path(__file__).resolve().parents[1]


def notebook_formulas(source: Path) -> list[str]:
    """Every formula of a jupytext notebook source's markdown cells (comment lines)."""
    markdown = "\n".join(line[2:] for line in source.read_text().splitlines() if line.startswith("# "))
    return [match.group(0) for match in MATH.finditer(markdown) if match.group("code") is None]


def test_every_formula_of_every_notebook_converts():
    # A formula latex2mathml cannot read would stop the notebook's HTML: found here first.
    formulas = {path.name: notebook_formulas(path) for path in sorted((REPO / "notebooks").glob("*.py"))}
    assert sum(map(len, formulas.values())) >= 40, formulas
    for name, found in formulas.items():
        for formula in found:
            converted = tex_to_mathml(formula)
            assert converted.startswith("<math") and "$" not in converted, (name, formula)


def test_display_and_inline_formulas_and_what_is_not_one():
    text = tex_to_mathml("in $a_1$ and\n$$\\frac{x}{2}$$\nfor 5 $ and \\$3, \\$4")
    assert text.count('display="inline"') == 1 and text.count('display="block"') == 1
    assert text.endswith("for 5 $ and \\$3, \\$4")  # a lone dollar and escaped dollars stay
    assert "<mfrac>" in text and "<msub>" in text
    assert tex_to_mathml("code `$a$` and ``$b$``, then $c$").startswith("code `$a$` and ``$b$``, then <math")
    assert tex_to_mathml("\\$$ not display \\$$") == "\\$$ not display \\$$"
    with pytest.raises(ValueError, match=r"formula '\\\\frac\{': latex2mathml cannot convert it"):
        tex_to_mathml("$\\frac{$")


def test_markdown_cells_and_markdown_outputs_are_converted_code_and_the_original_are_not():
    notebook = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("The system $M\\ddot u = p$."),
        nbformat.v4.new_code_cell("x = '$a$'", outputs=[
            nbformat.v4.new_output("display_data", data={"text/markdown": "found $k \\le 3$",
                                                         "text/plain": "$k$"})]),
    ])
    converted = notebook_with_mathml(notebook)
    assert "<math" in converted.cells[0].source and "$" not in converted.cells[0].source
    output = converted.cells[1].outputs[0].data
    assert "<math" in output["text/markdown"] and output["text/plain"] == "$k$"
    assert converted.cells[1].source == "x = '$a$'"
    assert notebook.cells[0].source == "The system $M\\ddot u = p$."  # the executed notebook keeps its TeX


def test_the_html_of_a_notebook_shows_no_tex_source():
    # What a reader offline sees: the page holds MathML where the notebook holds TeX.
    from nbconvert import HTMLExporter

    source = REPO / "notebooks/01_taylor_coefficients.py"
    import jupytext

    notebook = jupytext.read(source)
    html, _ = HTMLExporter().from_notebook_node(notebook_with_mathml(notebook))
    for formula in notebook_formulas(source):
        assert re.sub(r"\s+", " ", formula) not in re.sub(r"\s+", " ", html), formula
    assert html.count("<math") >= len(notebook_formulas(source))
