"""Figures of the ``exudyn`` analysis: eigenvalue errors and transient overlays."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fem_tether.analysis import AnalysisOutput
from fem_tether.model import Case
from fem_tether.plots._figure import new_figure, save_figure


def eigen_errors(case: Case, output: AnalysisOutput, directory: Path) -> Path:
    """|omega_Exudyn / omega_exact - 1| per mode and plane: ``exudyn_eigen.png``."""
    data = output.data
    fig, ax = new_figure(figsize=(6.0, 4.0))
    for plane, modes in data.modes.items():
        if plane not in data.exact_omega:
            continue
        ref = data.exact_omega[plane][: modes.omega.size]
        flexible = ref > 0
        n = np.arange(1, ref.size + 1)[flexible]
        err = np.abs(modes.omega[flexible] / ref[flexible] - 1.0)
        (line,) = ax.semilogy(
            n,
            np.maximum(err, 1e-16),
            "o-",
            label=f"{plane.replace('_', '-')}, {modes.elements} elements",
        )
        tolerance = data.eigen_tolerance.get(plane)
        if tolerance is not None:
            ax.semilogy(
                n,
                np.asarray(tolerance)[: ref.size][flexible],
                "--",
                color=line.get_color(),
                label=f"{plane.replace('_', '-')} tolerance (error model)",
            )
    ax.set_xlabel("mode number n [-]")
    ax.set_ylabel("relative error |omega / omega_exact - 1| [-]")
    ax.set_title(f"{case.name}: Exudyn eigenvalues vs exact")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, Path(directory) / "exudyn_eigen.png")


def transient_overlay(case: Case, output: AnalysisOutput, directory: Path) -> Path:
    """Midspan histories of Exudyn and of the reference: ``exudyn_transient.png``."""
    data = output.data
    tr = data.transient
    fig, (top, bottom) = new_figure(2, 1, figsize=(7.0, 5.5), sharex=True)
    top.plot(
        tr.t,
        tr.midspan,
        "-",
        color="C0",
        linewidth=1.0,
        label=f"Exudyn ({tr.elements} elements, h = {tr.step_size:.3g} s)",
    )
    if data.galerkin is not None:
        top.plot(
            data.galerkin.t,
            data.galerkin.midspan,
            "--",
            color="C1",
            linewidth=1.0,
            label=f"Galerkin ({data.galerkin_modes} modes)",
        )
        bottom.plot(tr.t, tr.midspan - data.galerkin.midspan, color="C2", linewidth=0.8)
        bottom.set_ylabel("Exudyn - Galerkin [m]")
    else:
        bottom.plot(tr.t, tr.midspan, color="C2", linewidth=0.8)
        bottom.set_ylabel("midspan [m]")
    top.set_ylabel("midspan deflection [m]")
    top.set_title(f"{case.name}: Exudyn transient")
    top.legend(fontsize=8)
    bottom.set_xlabel("time t [s]")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    return save_figure(fig, Path(directory) / "exudyn_transient.png")


def rotating_history(case: Case, output: AnalysisOutput, directory: Path) -> Path:
    """Rotating-frame displacements of the inertial-frame run: ``exudyn_rotating.png``."""
    run = output.data.rotating
    fig, ax = new_figure(figsize=(7.0, 4.0))
    ax.plot(run.t, run.in_plane, linewidth=0.8, label="in plane (rotating frame)")
    ax.plot(run.t, run.out_of_plane, linewidth=0.8, label="out of plane")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(f"transverse displacement at s = {run.station:.4g} m [m]")
    ax.set_title(
        f"{case.name}: Exudyn, hub turning (h = {run.step_size:g} s, {run.elements} elements)"
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, Path(directory) / "exudyn_rotating.png")


def write_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    """All figures of the Exudyn analysis into ``directory``."""
    if output.data.rotating is not None:
        return [rotating_history(case, output, directory)]
    if output.data.rotating_frame is not None:
        return []
    paths = [eigen_errors(case, output, directory)] if output.data.exact_omega else []
    if output.data.transient is not None:
        paths.append(transient_overlay(case, output, directory))
    return paths


def eigen_convergence_figure(elements, errors, path: Path) -> Path:
    """Exudyn's taut-cable eigenvalue errors against the element count, one line per mode.

    Parameters
    ----------
    elements : array of int
    errors : ndarray [-], shape (len(elements), modes)
    path : Path
    """
    fig, ax = new_figure(figsize=(6.0, 4.0))
    for k in range(errors.shape[1]):
        ax.loglog(elements, np.maximum(errors[:, k], 1e-16), "o-", label=f"mode {k + 1}")
    ax.set_xlabel("ANCF cable elements N [-]")
    ax.set_ylabel("relative error |omega / omega_exact - 1| [-]")
    ax.set_title("Exudyn taut cable: eigenvalue convergence")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)
