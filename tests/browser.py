"""Open a rendered page in headless Chromium with no network and report what a reader sees.

A copy of the page gets a script that runs once the page has loaded and writes
a JSON report into the document; Chromium's ``--dump-dom`` prints the document,
and the report is read back from it. Requests to any host go to a closed port
and host names resolve nowhere, as on a machine with no network: a page that
needs a CDN (MathJax, say) shows what it shows without one.
"""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from pathlib import Path

from reducedbasis_studies.mathml import MATH

#: Chromium's executables, in the order looked for (Debian's package installs ``chromium``).
EXECUTABLES = ("chromium", "chromium-browser", "google-chrome")
#: Headless, offline, and quiet: the background services' connections would each be refused.
OFFLINE_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--proxy-server=127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND",
)

# What the reader sees: the text of the rendered markdown (cells and markdown outputs; a page
# that has none, the front page, its body), each formula element as the browser parsed and laid
# it out, and each image as loaded.
PROBE = """<script>
window.addEventListener("load", () => {
  const blocks = [...document.querySelectorAll(".jp-RenderedMarkdown")];
  const report = {
    text: (blocks.length ? blocks : [document.body]).map((block) => block.innerText),
    math: [...document.querySelectorAll("math")].map((element) => {
      const box = element.getBoundingClientRect();
      return {mathml: element instanceof MathMLElement, width: box.width, height: box.height};
    }),
    images: [...document.images].map((image) => image.naturalWidth),
  };
  const out = document.createElement("pre");
  out.id = "reader-report";
  out.textContent = JSON.stringify(report);
  document.body.appendChild(out);
});
</script>
"""
REPORT = re.compile(r'<pre id="reader-report">(.*?)</pre>', re.S)


def chromium() -> str | None:
    """The path of a Chromium executable on PATH, or None."""
    return next((found for name in EXECUTABLES if (found := shutil.which(name))), None)


def reader_report(page: Path, scratch: Path, executable: str, *, timeout: float = 60) -> dict:
    """What a reader of ``page`` sees in headless Chromium with no network.

    Parameters
    ----------
    page : pathlib.Path
        An HTML file; the files it links are found beside it as they are.
    scratch : pathlib.Path
        A directory for the probed copy and the browser profile.
    executable : str
        Chromium's path (:func:`chromium`).
    timeout : float
        Seconds the browser may take.

    Returns
    -------
    dict
        ``text``: the visible text of each rendered markdown block (list of str);
        ``math``: per ``<math>`` element, whether the browser parsed it as MathML and its
        laid-out ``width`` and ``height`` (CSS px); ``images``: each image's natural width
        (px; 0 where it did not load).
    """
    source = page.read_text(encoding="utf-8")
    end = source.rindex("</body>")
    probed = page.with_name(f".probed-{page.name}")  # beside the page: its relative links still resolve
    probed.write_text(source[:end] + PROBE + source[end:], encoding="utf-8")
    try:
        done = subprocess.run(
            [executable, *OFFLINE_FLAGS, f"--user-data-dir={scratch / ('profile-' + page.stem)}",
             "--virtual-time-budget=10000", "--dump-dom", probed.resolve().as_uri()],
            capture_output=True, text=True, timeout=timeout, check=False,
        )
    finally:
        probed.unlink()
    found = REPORT.search(done.stdout)
    if found is None:
        raise RuntimeError(f"{page.name}: no report from {executable} (exit {done.returncode}): {done.stderr[-2000:]}")
    return json.loads(html.unescape(found.group(1)))


def raw_tex(report: dict) -> list[str]:
    """The ``$…$`` and ``$$…$$`` spans left in a report's visible text (formulas the browser shows as TeX).

    Found by the rule that converts them (:data:`reducedbasis_studies.mathml.MATH`, Pandoc's).
    """
    return [found.group(0) for text in report["text"] for found in MATH.finditer(text) if found.group("code") is None]


def unset_math(report: dict) -> list[dict]:
    """The formula elements of a report that the browser did not parse as MathML or lay out."""
    return [entry for entry in report["math"] if not (entry["mathml"] and entry["width"] > 0 and entry["height"] > 0)]
