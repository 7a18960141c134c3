"""Figures: built on matplotlib.figure.Figure, written as deterministic small PNGs."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
from numpy.testing import assert_array_equal

from fem_tether.plots._figure import DPI, new_figure, png_bytes, save_figure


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
