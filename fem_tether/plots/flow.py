"""Figures of the flow analyses: Figs. 5-6 style midspan histories and the stability chart.

``write_figures(case, output, directory)`` handles both the ``transient`` and the
``stability`` outputs (``output.name``). The figure functions take plain data (the
results.json fragments), so the report can redraw them from results alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fem_tether.analysis import AnalysisOutput
from fem_tether.model import Case
from fem_tether.plots._figure import new_figure, save_figure
from fem_tether.signals import envelope

#: Largest sum r + s and divisor k of the resonance lines lambda = (omega_r + omega_s)/k drawn.
TONGUE_ORDER = 4


def midspan_history(
    name: str, galerkin: dict, length: float, path: Path, title: str | None = None
) -> Path:
    """Dimensionless midspan deflection v/l against omega_1 t (eq. (29)) with envelope.

    Parameters
    ----------
    name : str
        Case name (title).
    galerkin : dict
        ``results["transient"]["galerkin"]``: ``t`` [s], ``midspan`` [m],
        ``midspan_out`` [m], ``omega1`` [rad/s], optional ``growth_rate`` [1/s] and
        ``growth_window`` [s].
    length : float [m]
    path : Path
        PNG to write.
    """
    t = np.asarray(galerkin["t"])
    omega1 = float(galerkin["omega1"])
    tb = omega1 * t
    v = np.asarray(galerkin["midspan"]) / length
    w = np.asarray(galerkin["midspan_out"]) / length
    fig, ax = new_figure(figsize=(7.0, 4.2))
    ax.plot(tb, v, "-", color="C0", linewidth=0.8, label="in plane v(l/2)/l")
    if np.any(w != 0.0):
        ax.plot(tb, w, "-", color="C1", linewidth=0.8, alpha=0.8, label="out of plane w(l/2)/l")
    te, ve = envelope(t, v)
    if te.size:
        ax.plot(omega1 * te, ve, "--", color="k", linewidth=0.9, label="envelope |v|/l")
        ax.plot(omega1 * te, -ve, "--", color="k", linewidth=0.9)
    if "growth_rate" in galerkin and "growth_window" in galerkin:
        rate = float(galerkin["growth_rate"])
        t0, t1 = galerkin["growth_window"]
        sel = (te >= t0) & (te <= t1)
        if sel.sum() >= 2:
            ts = np.linspace(t0, t1, 50)
            amp = np.exp(np.polyval(np.polyfit(te[sel], np.log(ve[sel]), 1), ts))
            ax.plot(
                omega1 * ts,
                amp,
                "-",
                color="C3",
                linewidth=1.6,
                label=f"fit exp(sigma t), sigma = {rate:.4g} 1/s, "
                f"omega_1 t in [{omega1 * t0:.0f}, {omega1 * t1:.0f}]",
            )
    ax.set_xlabel("dimensionless time omega_1 t [-] (eq. 29, omega_1 of eq. 30)")
    ax.set_ylabel("midspan deflection v/l [-]")
    ax.set_title(title or f"{name}: midspan response (Galerkin, corrected eq. 27)")
    ax.set_xlim(tb[0], tb[-1])
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return save_figure(fig, path)


def stability_map(name: str, chart: dict, path: Path, points=(), title: str | None = None) -> Path:
    """Largest Floquet multiplier over (lambda/omega_1, mu), with the tongue lines.

    Parameters
    ----------
    name : str
    chart : dict
        ``results["stability"]["chart"]``: ``frequency_ratio``, ``amplitude``,
        ``max_multiplier`` (rows per amplitude; None where divergent), ``omega1``,
        ``velocity``, ``damping_ratio``.
    path : Path
    points : sequence of (ratio, mu, label)
        Cases to mark.
    """
    x = np.asarray(chart["frequency_ratio"], dtype=float)
    y = np.asarray(chart["amplitude"], dtype=float)
    z = np.array(
        [[np.nan if v is None else v for v in row] for row in chart["max_multiplier"]], dtype=float
    )
    fig, ax = new_figure(figsize=(7.0, 4.6))
    levels = np.linspace(min(0.9, np.nanmin(z)), max(1.3, np.nanmax(z)), 25)
    cs = ax.contourf(x, y, np.clip(z, levels[0], levels[-1]), levels=levels, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="largest |Floquet multiplier| [-]")
    if np.nanmax(z) > 1.0 > np.nanmin(z):
        ax.contour(x, y, z, levels=[1.0], colors="w", linewidths=1.5)
    for k in (1, 2):
        for total in range(2, 2 * TONGUE_ORDER + 1):
            ratio = total / k
            if x[0] <= ratio <= x[-1]:
                ax.axvline(ratio, color="w", linestyle=":", linewidth=0.7, alpha=0.7)
                ax.text(
                    ratio,
                    y[-1],
                    f"{total}/{k}" if k > 1 else f"{total}",
                    color="w",
                    fontsize=6,
                    ha="center",
                    va="bottom",
                )
    for ratio, mu, label in points:
        ax.plot([ratio], [mu], marker="*", markersize=13, color="r", markeredgecolor="k")
        ax.annotate(
            label, (ratio, mu), textcoords="offset points", xytext=(6, 6), color="r", fontsize=8
        )
    ax.set_xlabel("pulsation frequency lambda / omega_1 [-] (omega_1 exact at c_0)")
    ax.set_ylabel("pulsation amplitude mu [-]")
    ax.set_title(
        title
        or f"{name}: stability chart at c_0 = {chart['velocity']:g} m/s, "
        f"zeta = {chart['damping_ratio']:g} (white: |multiplier| = 1)",
        fontsize=9,
    )
    return save_figure(fig, path)


def write_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    """``midspan.png`` (transient) or ``stability_chart.png`` (stability, when it has a chart)."""
    directory = Path(directory)
    if output.name == "transient":
        galerkin = output.results["transient"]["galerkin"]
        return [midspan_history(case.name, galerkin, case.tether.length, directory / "midspan.png")]
    if output.name == "stability":
        st = output.results["stability"]
        if "chart" not in st:  # the chart could not be computed (a note says why)
            return []
        points = []
        if not st.get("steady_flow") and case.fluid is not None:
            points.append(
                (
                    st["frequency_ratio"],
                    case.fluid.pulsation_amplitude,
                    f"{case.name}: |multiplier| = {st['max_floquet_multiplier']:.3f}",
                )
            )
        return [stability_map(case.name, st["chart"], directory / "stability_chart.png", points)]
    return []
