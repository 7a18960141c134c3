"""Figure output shared by the plot modules: ``matplotlib.figure.Figure``, small PNGs.

Figures are built on :class:`matplotlib.figure.Figure` with their own Agg canvas, never
through ``pyplot``: drawing or writing a figure changes neither matplotlib's backend
nor its list of open figures, so a notebook user keeps the backend they chose.

Layout: fixed margins in inches (:data:`MARGINS`), sized from what each axes shows (a
title, tick labels, an axis label, a colour bar), set with ``subplots_adjust`` before
the one draw. ``tight_layout`` measures every tick label and title first, a second
layout pass that cost about as much as drawing; it is kept as the fallback for a figure
whose fixed layout would cut something off (ink in the outermost pixel ring of the
drawn image: a label wider than its margin); axes placed by hand (not one grid of
subplots) are left where they are. Both decisions depend on the figure alone, so the
same figure gives the same bytes in any process and after any other figure.

PNGs are deterministic and small: a fixed dpi (:data:`DPI`), no varying metadata (no
"Software" version string, no time), and an adaptive palette of
:data:`PALETTE_COLOURS` colours (a line chart has a handful of colours plus their
anti-aliased edges, a contour map its levels; the palette is derived from the pixels
alone, by median cut without dithering, so the same figure gives the same bytes),
compressed at zlib level :data:`COMPRESS_LEVEL`. An unchanged figure is byte-identical
from one run to the next, so a regenerated report that did not change stores nothing
new in git.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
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
#: zlib level of the PNG data. Level 9 (PIL's ``optimize``) took ~9x the CPU time of
#: level 6 for ~7 % smaller files (a 6 x 4 in line chart: 36 ms vs 4 ms, 15.6 vs 16.7 kB).
COMPRESS_LEVEL = 6


@dataclass(frozen=True)
class Margins:
    """Room around each axes of the fixed layout [in], by what the axes shows.

    Sized for the default 10-point font at any dpi (text scales with it): a title line
    (12 pt) and its pad, a row of tick labels (10 pt) with the tick length and pad, an
    axis label line, a y tick label of up to about six characters; ``edge`` is the
    blank strip kept at the figure border.
    """

    edge: float = 0.08
    title: float = 0.30
    tick_labels: float = 0.22
    axis_label: float = 0.22
    y_tick_labels: float = 0.60
    right_overhang: float = 0.17
    colour_bar: float = 0.62
    suptitle: float = 0.30


#: The fixed layout's margins (:class:`Margins`).
MARGINS = Margins()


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


def _axes_needs(ax, margins: Margins) -> tuple[float, float, float, float]:
    """Room (left, right, bottom, top) [in] the decorations of ``ax`` take outside it."""
    ticks_x = ax.xaxis.get_tick_params(which="major")
    ticks_y = ax.yaxis.get_tick_params(which="major")
    tick = 0.06  # the tick marks and their pad
    has_xlabel = bool(ax.get_xlabel()) and ax.xaxis.label.get_visible()
    has_ylabel = bool(ax.get_ylabel()) and ax.yaxis.label.get_visible()
    left = tick + (margins.y_tick_labels if ticks_y.get("labelleft", True) else 0.0)
    left += margins.axis_label if has_ylabel else 0.0
    bottom = tick + (margins.tick_labels if ticks_x.get("labelbottom", True) else 0.0)
    bottom += margins.axis_label if has_xlabel else 0.0
    top = margins.title if any(ax.get_title(loc) for loc in ("left", "center", "right")) else 0.1
    return left, margins.right_overhang, bottom, top


def fixed_layout(fig: Figure, margins: Margins = MARGINS) -> bool:
    """Place the axes of ``fig`` with ``subplots_adjust`` from fixed margins [in].

    Each grid row and column gets the room its axes' decorations take (:class:`Margins`),
    a colour bar (``fig.colorbar(..., ax=ax)``, inside the axes' grid cell) its tick
    labels and label at the right. Nothing is measured: no text is laid out.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    margins : Margins

    Returns
    -------
    bool
        False (and ``fig`` unchanged) when the figure is not one grid of subplots (an
        axes placed by hand, or none).
    """
    cells = []
    colour_bar = False
    grid = None
    for ax in fig.axes:
        spec = ax.get_subplotspec()
        if spec is None:
            return False
        if ax.get_label() == "<colorbar>":  # a colour bar's axes (matplotlib's label)
            colour_bar = True
            continue
        top_spec = spec.get_topmost_subplotspec()
        if grid is None:
            grid = top_spec.get_gridspec()
        elif top_spec.get_gridspec() is not grid:
            return False
        cells.append((top_spec.rowspan, top_spec.colspan, _axes_needs(ax, margins)))
    if grid is None:
        return False
    nrows, ncols = grid.get_geometry()
    left = [0.0] * ncols
    right = [0.0] * ncols
    bottom = [0.0] * nrows
    top = [0.0] * nrows
    for rows, cols, (need_l, need_r, need_b, need_t) in cells:
        left[cols.start] = max(left[cols.start], need_l)
        right[cols.stop - 1] = max(right[cols.stop - 1], need_r)
        top[rows.start] = max(top[rows.start], need_t)
        bottom[rows.stop - 1] = max(bottom[rows.stop - 1], need_b)
    if colour_bar:
        right[-1] += margins.colour_bar
    width, height = fig.get_size_inches()
    edge = margins.edge
    suptitle = margins.suptitle if fig.get_suptitle() else 0.0
    m_left, m_right = edge + left[0], edge + right[-1]
    m_bottom, m_top = edge + bottom[-1], edge + top[0] + suptitle
    w_gap = max((right[c] + left[c + 1] for c in range(ncols - 1)), default=0.0)
    h_gap = max((bottom[r] + top[r + 1] for r in range(nrows - 1)), default=0.0)
    axes_w = (width - m_left - m_right - (ncols - 1) * w_gap) / ncols
    axes_h = (height - m_bottom - m_top - (nrows - 1) * h_gap) / nrows
    if axes_w <= 0.0 or axes_h <= 0.0:
        return False
    fig.subplots_adjust(
        left=m_left / width,
        right=1.0 - m_right / width,
        bottom=m_bottom / height,
        top=1.0 - m_top / height,
        wspace=w_gap / axes_w,
        hspace=h_gap / axes_h,
    )
    return True


def _drawn_rgb(fig: Figure) -> np.ndarray:
    """Draw ``fig`` and return its pixels, (height, width, 3) uint8."""
    fig.canvas.draw()
    return np.ascontiguousarray(np.asarray(fig.canvas.buffer_rgba())[..., :3])


def _ink_at_border(rgb: np.ndarray, fig: Figure) -> bool:
    """True when a pixel of the outermost ring differs from the figure's face colour
    (something drawn reaches the border: cut off)."""
    from matplotlib.colors import to_rgb

    face = np.round(255.0 * np.asarray(to_rgb(fig.get_facecolor()))).astype(np.uint8)
    ring = np.concatenate((rgb[0], rgb[-1], rgb[:, 0], rgb[:, -1]))
    return bool(np.any(ring != face))


def png_bytes(fig: Figure, dpi: int = DPI, layout: bool = True) -> bytes:
    """The PNG of ``fig``: ``dpi``, palette colours, no metadata (deterministic).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    dpi : int [1/in]
    layout : bool
        Lay the axes out first: :func:`fixed_layout`, then ``tight_layout`` (drawn
        again) when the fixed layout cut something off. False for figures that place a
        shared colour bar themselves; axes placed by hand (not one grid) stay as placed.
    """
    from PIL import Image  # matplotlib's own dependency

    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    fixed = layout and fixed_layout(fig)
    rgb = _drawn_rgb(fig)
    if fixed and _ink_at_border(rgb, fig):
        fig.tight_layout()
        rgb = _drawn_rgb(fig)
    image = Image.fromarray(rgb, mode="RGB").quantize(
        colors=PALETTE_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", compress_level=COMPRESS_LEVEL)
    return buffer.getvalue()


def save_figure(fig: Figure, path, dpi: int = DPI, layout: bool = True) -> Path:
    """Write ``fig`` to ``path`` as a deterministic PNG (:func:`png_bytes`) and return the path.

    The figure is not registered with ``pyplot``: nothing is left to close.
    """
    path = Path(path)
    path.write_bytes(png_bytes(fig, dpi, layout))
    return path
