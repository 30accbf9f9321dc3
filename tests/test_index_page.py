"""The front page of a run (reducedbasis_studies.index_page)."""

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output

from reducedbasis_studies.display import findings_table
from reducedbasis_studies.findings import Finding, to_markdown
from reducedbasis_studies.index_page import index_html, notebook_entry


def _notebook(path, intro, findings, render=findings_table):
    cell = new_code_cell("Markdown(...)", outputs=[
        new_output("display_data", data={"text/markdown": "- a list before the findings, no verdict\n"}),
        new_output("display_data", data={"text/markdown": render(findings)})])
    nbformat.write(new_notebook(cells=[new_markdown_cell(intro), cell]), str(path))
    return path


@pytest.mark.parametrize("render", [findings_table, to_markdown])
def test_an_entry_is_read_from_the_notebook_and_its_headline_is_the_first_verdict(tmp_path, render):
    # The notebooks print findings_table; to_markdown's bullets are read too. A finding with a
    # pipe shows that the table's escaping is undone.
    notebook = _notebook(tmp_path / "02_x.ipynb",
                         "# Study 1: the chain\n\nDoes $u_0 = e_1$ hold?\n\nMore text.",
                         [Finding("setup", "n = 7."), Finding("convergence", "err_max | falls.", holds=False),
                          Finding("convergence", "later.", holds=True)], render)
    entry = notebook_entry(notebook, [tmp_path / "a.png", tmp_path / "a.pdf", tmp_path / "t.csv",
                                      tmp_path / "02_x.html"])
    assert entry.title == "Study 1: the chain" and entry.question == "Does $u_0 = e_1$ hold?"
    assert entry.headline == "**convergence** — err_max | falls. (**does not hold**)"
    assert entry.page.endswith("02_x.html")
    assert [name.rsplit("/", 1)[-1] for name in entry.files] == ["a.png", "t.csv"]  # no PDF copy, no page


def test_a_notebook_without_findings_says_so_and_the_page_needs_no_network(tmp_path):
    (tmp_path / "notebooks").mkdir()
    notebook = _notebook(tmp_path / "notebooks" / "01_y.ipynb", "# Fig. 2\n\nWhat a basis keeps of $k!$.", [],
                         to_markdown)
    entry = notebook_entry(notebook, [tmp_path / "figures" / "fig.png"])
    assert entry.headline == "a list before the findings, no verdict"  # no verdict anywhere: the first statement
    nbformat.write(new_notebook(cells=[new_markdown_cell("# Fig. 2\n\nWhat a basis keeps of $k!$.")]),
                   str(notebook))
    entry = notebook_entry(notebook, [tmp_path / "figures" / "fig.png"])
    assert entry.headline == ""
    page = index_html([entry], tmp_path, "results")
    assert 'href="notebooks/01_y.html"' in page and 'href="figures/fig.png"' in page  # relative to the page
    assert "no statement printed" in page and "<math" in page and "$" not in page
    assert "http" not in page.replace('xmlns="http://www.w3.org/1998/Math/MathML"', "")  # nothing to fetch
