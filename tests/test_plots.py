"""Figures: built on matplotlib.figure.Figure, written as deterministic small PNGs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from numpy.testing import assert_allclose, assert_array_equal

from fem_tether.plots._figure import DPI, MARGINS, fixed_layout, new_figure, png_bytes, save_figure


def _draw():
    fig, ax = new_figure(figsize=(6.0, 4.0))
    x = np.linspace(0.0, 10.0, 500)
    ax.plot(x, np.sin(x), label="sin")
    ax.plot(x, np.cos(3 * x), "--", label="cos 3x")
    ax.set_title("a figure")
    ax.legend()
    return fig


def test_the_same_figure_written_twice_is_byte_identical(tmp_path):
    a = save_figure(_draw(), tmp_path / "a.png")
    b = save_figure(_draw(), tmp_path / "b.png")
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_png_has_no_varying_metadata_and_a_fixed_size(tmp_path):
    from PIL import Image

    data = png_bytes(_draw())
    for chunk in (b"tEXt", b"iTXt", b"zTXt", b"tIME"):  # version strings, dates
        assert chunk not in data
    path = tmp_path / "f.png"
    path.write_bytes(data)
    with Image.open(path) as image:
        assert image.size == (6 * DPI, 4 * DPI)
        assert image.mode == "P"  # palette: a fraction of RGBA's bytes
        pixels = np.asarray(image.convert("RGB"))
    assert_array_equal(pixels[0, 0], [255, 255, 255])  # white background kept
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 10  # lines, not a blank


def test_drawing_does_not_touch_pyplot_or_the_backend():
    code = (
        "import sys, matplotlib\nmatplotlib.use('svg')\n"
        "from fem_tether.plots._figure import new_figure, png_bytes\n"
        "fig, ax = new_figure(figsize=(3, 2)); ax.plot([0, 1]); png_bytes(fig)\n"
        "print(matplotlib.get_backend(), 'matplotlib.pyplot' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["svg", "False"]


def _decoded(data: bytes) -> np.ndarray:
    import io

    from PIL import Image

    with Image.open(io.BytesIO(data)) as image:
        return np.asarray(image.convert("RGB"))


def _border(pixels: np.ndarray) -> np.ndarray:
    return np.concatenate((pixels[0], pixels[-1], pixels[:, 0], pixels[:, -1]))


def _other():
    fig, axes = new_figure(2, 1, figsize=(5.0, 5.0), sharex=True)
    axes[0].semilogy([1, 2, 3], [1e-3, 1e2, 5.0], "o-")
    axes[1].plot([1, 2, 3], [-1e6, 0.5, 2e6])
    axes[1].set_xlabel("x [m]")
    axes[0].set_title("another figure, another layout")
    return fig


def test_a_figure_gives_the_same_bytes_after_any_other_figure_and_in_a_new_process():
    # no state carried from one figure to the next (layout, palette, fonts): the bytes
    # of a case's figure do not depend on which figures a worker drew before
    first = png_bytes(_draw())
    png_bytes(_other())
    assert png_bytes(_draw()) == first
    here = str(Path(__file__).resolve().parent)
    code = (
        f"import sys\nsys.path.insert(0, {here!r})\nimport test_plots\n"
        "sys.stdout.buffer.write(test_plots.png_bytes(test_plots._draw()))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=120)
    assert done.returncode == 0, done.stderr.decode()
    assert done.stdout == first


def test_fixed_layout_keeps_every_label_inside_the_figure():
    pixels = _decoded(png_bytes(_draw()))
    assert_array_equal(np.unique(_border(pixels), axis=0), [[255, 255, 255]])
    # the axes frame is inside the margins: the left margin holds tick labels and label
    fig = _draw()
    assert fixed_layout(fig)
    left, bottom = fig.subplotpars.left * 6.0, fig.subplotpars.bottom * 4.0  # [in]
    assert left >= MARGINS.y_tick_labels and bottom >= MARGINS.tick_labels


def test_a_label_too_wide_for_the_fixed_margin_falls_back_to_tight_layout():
    fig, ax = new_figure(figsize=(4.0, 3.0))
    ax.plot([0, 1], [0, 1])
    ax.set_yticks([0.0, 1.0], labels=["0", "a tick label far wider than the margin"])
    ax.set_ylabel("y [m]")
    pixels = _decoded(png_bytes(fig))  # fixed margins would cut it: laid out again
    assert_array_equal(np.unique(_border(pixels), axis=0), [[255, 255, 255]])
    assert fig.subplotpars.left * 4.0 > 2.0 * MARGINS.y_tick_labels  # tight_layout made room


def test_axes_placed_by_hand_are_not_a_grid():
    fig = new_figure(figsize=(4.0, 3.0))[0]
    inset = fig.add_axes((0.2, 0.2, 0.6, 0.6))
    inset.plot([0, 1])
    assert not fixed_layout(fig)
    png_bytes(fig)
    assert_allclose(inset.get_position().bounds, (0.2, 0.2, 0.6, 0.6), rtol=1e-12)
