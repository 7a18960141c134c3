"""Figures of the ``modal`` analysis: equilibrium tension profile and mode shapes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fem_tether.analysis import AnalysisOutput
from fem_tether.model import Case
from fem_tether.plots._figure import new_figure, save_figure

#: Mode shapes drawn per plane.
SHAPES_SHOWN = 4


def _mark_profile(ax, case: Case) -> None:
    """Section ends (dotted) and point masses (dashed, labelled) of a non-uniform tether."""
    tether = case.tether
    if tether.uniform:
        return
    ends = np.cumsum([sec.length for sec in tether.sections])[:-1] if tether.sections else []
    for k, s in enumerate(ends):
        ax.axvline(
            s, color="0.4", linestyle=":", linewidth=1.0, label="section end" if k == 0 else None
        )
    for k, pm in enumerate(tether.point_masses):
        ax.axvline(
            pm.position,
            color="C3",
            linestyle="--",
            linewidth=1.0,
            label=f"point mass {pm.mass:g} kg" if k == 0 else f"{pm.mass:g} kg",
        )


def tension_profile(case: Case, output: AnalysisOutput, directory: Path) -> Path:
    """Equilibrium tension T(s) of the FEM statics: ``tension.png``."""
    eq = output.data.equilibrium
    fig, ax = new_figure(figsize=(6.0, 4.0))
    ax.plot(eq.s, eq.tension, "-", color="C0", label="FEM statics")
    ax.set_xlabel("material coordinate s [m]")
    ax.set_ylabel("tension T [N]")
    ax.set_title(f"{case.name}: stretched equilibrium")
    ax.set_xlim(eq.s[0], eq.s[-1])
    ax.set_ylim(bottom=0.0)
    _mark_profile(ax, case)
    ax.grid(True, alpha=0.3)
    ax.legend()
    return save_figure(fig, Path(directory) / "tension.png")


def mode_shapes(case: Case, output: AnalysisOutput, directory: Path, plane: str) -> Path:
    """First mode shapes of one plane: ``modes_<plane>.png``."""
    modes = getattr(output.data, plane)
    fig, ax = new_figure(figsize=(6.0, 4.0))
    for k in range(min(SHAPES_SHOWN, modes.omega.size)):
        ax.plot(modes.s, modes.shapes[k], label=f"mode {k + 1}: omega = {modes.omega[k]:.6g} rad/s")
    ax.axhline(0.0, color="0.6", linewidth=0.8)
    _mark_profile(ax, case)
    ax.set_xlabel("material coordinate s [m]")
    ax.set_ylabel("normalised deflection w / max|w| [-]")
    ax.set_title(f"{case.name}: {plane.replace('_', '-')} modes (FEM)")
    ax.set_xlim(modes.s[0], modes.s[-1])
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper right", framealpha=0.8)
    return save_figure(fig, Path(directory) / f"modes_{plane}.png")


def write_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    """All figures of the modal analysis into ``directory``."""
    return [
        tension_profile(case, output, directory),
        mode_shapes(case, output, directory, "in_plane"),
        mode_shapes(case, output, directory, "out_of_plane"),
    ]
