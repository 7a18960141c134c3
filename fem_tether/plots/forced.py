"""Figures of the ``forced`` analysis: Bode plots per plane and the participation chart.

Drawn on :class:`matplotlib.figure.Figure` objects (no pyplot, no backend change).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from fem_tether.analysis import AnalysisOutput
from fem_tether.model import Case
from fem_tether.plots._figure import save_figure

_STYLE = {"direct": "-", "modal": "--", "direct_no_coriolis": ":"}


def _save(fig: Figure, path: Path) -> Path:
    return save_figure(fig, path)


def bode(case: Case, output: AnalysisOutput, directory: Path, plane: str) -> Path:
    """Magnitude and phase of every response, both methods: ``forced_<plane>.png``.

    The superposed modes' frequencies are marked by vertical lines.
    """
    data = output.data
    result = data.planes[plane]
    positions = data.settings.response_positions
    fig = Figure(figsize=(7.0, 6.0))
    magnitude, phase = fig.subplots(2, 1, sharex=True)
    for method, values in result.responses.items():
        for i, s in enumerate(positions):
            color = f"C{i % 10}"
            label = f"{method}, s = {s:g} m"
            magnitude.semilogy(
                result.omega,
                np.abs(values[i]),
                _STYLE.get(method, "-"),
                color=color,
                label=label,
                linewidth=1.0,
            )
            phase.plot(
                result.omega,
                np.degrees(np.angle(values[i])),
                _STYLE.get(method, "-"),
                color=color,
                linewidth=1.0,
            )
    for w in result.modal_omega:
        if result.omega[0] <= w <= result.omega[-1]:
            for ax in (magnitude, phase):
                ax.axvline(w, color="0.7", linewidth=0.6, zorder=0)
    if data.settings.spacing == "log":
        magnitude.set_xscale("log")
    magnitude.set_ylabel(f"|H| [{data.unit}]")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("excitation frequency omega [rad/s]")
    phase.set_ylim(-185.0, 185.0)
    what = (
        f"point force at s = {data.settings.force_position:g} m"
        if data.settings.excitation == "point_force"
        else "support motion at s = 0"
    )
    magnitude.set_title(
        f"{case.name}: {plane.replace('_', '-')} response to a {what}", fontsize=10
    )  # a long title: 10 pt fits 7 in
    for ax in (magnitude, phase):
        ax.grid(True, alpha=0.3)
    magnitude.legend(fontsize=7, loc="best", framealpha=0.8)
    return _save(fig, Path(directory) / f"forced_{plane}.png")


def participation(case: Case, output: AnalysisOutput, directory: Path) -> Path:
    """Effective mass per superposed mode, both planes: ``forced_participation.png``."""
    data = output.data
    fig = Figure(figsize=(7.0, 4.0))
    ax = fig.subplots()
    width = 0.4
    for k, (plane, result) in enumerate(data.planes.items()):
        mass = np.where(np.isfinite(result.effective_mass), result.effective_mass, np.nan)
        modes = np.arange(1, mass.size + 1)
        ax.bar(modes + (k - 0.5) * width, mass, width, label=plane.replace("_", "-"))
    ax.set_xlabel("mode n")
    ax.set_ylabel(
        "effective mass [kg]" if data.unit == "m/m" else "modal mass at the force point [kg]"
    )
    ax.set_yscale("log")
    ax.set_title(f"{case.name}: participation")
    ax.grid(True, alpha=0.3, axis="y")
    ax.legend()
    return _save(fig, Path(directory) / "forced_participation.png")


def write_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    """All figures of the forced analysis into ``directory``."""
    return [
        bode(case, output, directory, "in_plane"),
        bode(case, output, directory, "out_of_plane"),
        participation(case, output, directory),
    ]
