"""A notebook's figure is shown as the PNG file it writes, drawn once, and closed."""

from __future__ import annotations

import io

import IPython.display
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import PIL.Image  # noqa: E402
import pytest  # noqa: E402

from reducedbasis.io import save_figure  # noqa: E402
from reducedbasis.plotting import new_figure  # noqa: E402
from reducedbasis_studies.shown_figures import SHOWN_DPI, show_figure  # noqa: E402


@pytest.fixture
def shown(monkeypatch) -> list:
    """What ``show_figure`` hands to IPython's display."""
    objects: list = []
    monkeypatch.setattr(IPython.display, "display", lambda *items: objects.extend(items))
    return objects


def _figure():
    fig, ax = new_figure()
    ax.plot([0.0, 1.0], [0.0, 1.0])
    return fig


def _draws(fig) -> list:
    """The draw events of ``fig`` from now on."""
    events: list = []
    fig.canvas.mpl_connect("draw_event", events.append)
    return events


def test_the_page_shows_the_bytes_of_the_file_at_the_figures_own_size(tmp_path, shown):
    twin = _figure()
    saved = _draws(twin)
    save_figure(twin, tmp_path / "twin.png")
    fig = _figure()
    draws = _draws(fig)
    show_figure(fig, tmp_path / "line.png")
    (image,) = shown
    assert image.data == (tmp_path / "line.png").read_bytes() == (tmp_path / "twin.png").read_bytes()
    assert (tmp_path / "line.pdf").is_file()
    assert len(draws) == len(saved) > 0  # the file's draws only: nothing draws it again for the page
    with PIL.Image.open(io.BytesIO(image.data)) as png:
        assert image.width == round(png.width * 100 / SHOWN_DPI) == 640  # 6.4 in at the paper style's 100 dpi
    assert not plt.fignum_exists(fig.number)


def test_without_a_path_the_figure_is_shown_and_nothing_is_written(tmp_path, shown, monkeypatch):
    monkeypatch.chdir(tmp_path)
    fig = _figure()
    show_figure(fig)
    (image,) = shown
    assert image.data.startswith(b"\x89PNG") and list(tmp_path.iterdir()) == []
    assert not plt.fignum_exists(fig.number)


def test_a_bad_path_is_refused_by_name_and_the_figure_is_closed(tmp_path, shown):
    fig = _figure()
    with pytest.raises(ValueError, match="path must end in .png"):
        show_figure(fig, tmp_path / "line.jpg")
    assert shown == [] and not plt.fignum_exists(fig.number)
