"""Figure output shared by the plot modules: ``matplotlib.figure.Figure``, small PNGs.

Figures are built on :class:`matplotlib.figure.Figure` with their own Agg canvas, never
through ``pyplot``: drawing or writing a figure changes neither matplotlib's backend
nor its list of open figures, so a notebook user keeps the backend they chose.

PNGs are deterministic and small: a fixed dpi (:data:`DPI`), no varying metadata (no
"Software" version string, no time), and an adaptive palette of
:data:`PALETTE_COLOURS` colours (a line chart has a handful of colours plus their
anti-aliased edges, a contour map its levels; the palette is derived from the pixels
alone, by median cut without dithering, so the same figure gives the same bytes). An
unchanged figure is byte-identical from one run to the next, so a regenerated report
that did not change stores nothing new in git.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

#: Resolution of every figure written [dots per inch]. A 6.5 x 4.5 in figure is then
#: 520 x 360 px: legible on screen and in the Markdown report (a 7-point legend is 8 px
#: high); the report's 194 figures take about 2.6 MB (3.1 MB at 90 dpi, 13 MB for 155
#: figures as RGBA at 110-120 dpi before).
DPI = 80
#: Colours of the PNG palette (adaptive, per figure). 64 keeps the 25 levels of a
#: stability chart and the anti-aliasing of lines visibly intact; measured on the 149
#: figures of the report at 90 dpi: 3.04 MB with 256 colours, 2.42 MB with 64.
PALETTE_COLOURS = 64


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], **subplots_kw):
    """A figure with its own Agg canvas and a grid of axes (``Figure.subplots``).

    Parameters
    ----------
    nrows, ncols : int
    figsize : (float, float) [in]
    **subplots_kw
        Passed to :meth:`matplotlib.figure.Figure.subplots` (``sharex``, ``squeeze``, ...).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : Axes or array of Axes
    """
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, **subplots_kw)


def png_bytes(fig: Figure, dpi: int = DPI, tight: bool = True) -> bytes:
    """The PNG of ``fig``: ``dpi``, palette colours, no metadata (deterministic).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    dpi : int [1/in]
    tight : bool
        Lay the axes out with ``tight_layout`` first (False for figures that place a
        shared colour bar themselves).
    """
    from PIL import Image  # matplotlib's own dependency

    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    if tight:
        fig.tight_layout()
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]), mode="RGB")
    image = image.quantize(
        colors=PALETTE_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()


def save_figure(fig: Figure, path, dpi: int = DPI, tight: bool = True) -> Path:
    """Write ``fig`` to ``path`` as a deterministic PNG (:func:`png_bytes`) and return the path.

    The figure is not registered with ``pyplot``: nothing is left to close.
    """
    path = Path(path)
    path.write_bytes(png_bytes(fig, dpi, tight))
    return path
