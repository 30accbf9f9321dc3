"""The reader's view in headless Chromium with no network (tests/browser.py), and the pages it is used on.

The workflow test opens every rendered page of its run this way when Chromium
is installed (``apt install chromium``); these tests show that the probe sees
what a reader would, so that its silence there means something. Without
Chromium they are skipped, and say so.
"""

from __future__ import annotations

import base64
import io

import nbformat
import pytest
from nbconvert import HTMLExporter
from PIL import Image

from browser import chromium, raw_tex, reader_report, unset_math
from reducedbasis_studies.mathml import notebook_with_mathml

pytestmark = pytest.mark.skipif(chromium() is None, reason="no Chromium on PATH (apt install chromium): the rendered "
                                "pages were checked as HTML only, not opened in a browser")


def png_data_uri() -> str:
    """A 7 x 3 px PNG as a data URI."""
    buffer = io.BytesIO()
    Image.new("RGB", (7, 3), "white").save(buffer, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode()


def test_the_probe_sees_raw_tex_hidden_formulas_and_images_that_do_not_load(tmp_path):
    page = tmp_path / "page.html"
    page.write_text(
        "<html><body><div class='jp-RenderedMarkdown'><p>Start from $u_0 = e_1$ at rest.</p>"
        "<p><math><mi>x</mi><mo>=</mo><mn>1</mn></math></p>"
        "<p style='display:none'><math><mi>y</mi></math></p><p>Not math: from $5 to $6.</p></div>"
        "<div><p>Outside the markdown: $not read$</p></div>"
        f"<img src='{png_data_uri()}'><img src='missing.png'><img src='https://example.com/a.png'>"
        "</body></html>", encoding="utf-8")
    report = reader_report(page, tmp_path, chromium())
    assert raw_tex(report) == ["$u_0 = e_1$"]
    assert [entry["mathml"] for entry in report["math"]] == [True, True]
    assert len(unset_math(report)) == 1  # the hidden one: not laid out
    assert report["images"] == [7, 0, 0]  # the file that is not there and the host that cannot be reached
    assert not list(tmp_path.glob(".probed-*"))  # the probed copy is removed


def test_a_rendered_notebook_shows_its_formulas_typeset_offline(tmp_path):
    notebook = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell(r"From $u_0 = e_1$, $\dot u_0 = e_3$:" "\n\n"
                                      r"$$M \ddot u + K u = p(t), \qquad \sum_{k=0}^{m} \frac{t^k}{k!}$$"),
        nbformat.v4.new_code_cell("1 + 1"),
    ])
    plain, _ = HTMLExporter().from_notebook_node(notebook)
    typeset, _ = HTMLExporter().from_notebook_node(notebook_with_mathml(notebook))
    (tmp_path / "plain.html").write_text(plain, encoding="utf-8")
    (tmp_path / "typeset.html").write_text(typeset, encoding="utf-8")
    before = reader_report(tmp_path / "plain.html", tmp_path, chromium())
    after = reader_report(tmp_path / "typeset.html", tmp_path, chromium())
    assert len(raw_tex(before)) == 3  # the template's MathJax is on a CDN: offline, TeX stays TeX
    assert raw_tex(after) == [] and len(after["math"]) == 3 and unset_math(after) == []
