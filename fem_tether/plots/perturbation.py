"""Figures of the ``perturbation`` analysis and of the report's Section II.

Per case (``write_figures``): mode shapes 1-3 of each plane, unperturbed sin(n pi x/l)
vs the first-order perturbed shape (eq. 4) vs the FEM, with nodes and peaks marked
(the paper's Figs. 2-4); and the relative difference of first- and second-order
frequencies from the FEM per mode. The report reuses the drawing functions.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import LogNorm

from fem_tether import perturbation as pt
from fem_tether.analysis import AnalysisOutput
from fem_tether.model import Case
from fem_tether.plots._figure import new_figure, save_figure

#: Modes drawn in the shape comparison (the paper's Figs. 2-4).
SHAPES_SHOWN = 3


def draw_shape_comparison(
    ax,
    n: int,
    x,
    sine,
    first,
    exact_s=None,
    exact=None,
    exact_label: str = "FEM",
    ends: str = "spin centre x = 0, tip x = l",
) -> None:
    """One mode: unperturbed sine, first-order shape and an exact shape, nodes marked."""
    length = x[-1]
    ax.plot(x / length, sine, ":", color="0.4", label="unperturbed sin(n pi x/l)")
    ax.plot(x / length, first, "-", color="C0", label="first-order perturbation (eq. 4)")
    if exact is not None:
        ax.plot(exact_s / length, exact, "--", color="C3", label=exact_label)
        for node in pt.node_positions(exact_s, exact):
            ax.axvline(node / length, color="C3", linewidth=0.8, alpha=0.6)
    for node in np.arange(1, n) / n:
        ax.axvline(node, color="0.4", linewidth=0.8, linestyle=":")
    ax.axhline(0.0, color="0.7", linewidth=0.6)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel(f"x / l [-]  ({ends})")
    ax.set_ylabel(f"mode {n}: w / max|w| [-]")
    ax.grid(True, alpha=0.3)


def shape_comparison(case: Case, output: AnalysisOutput, directory: Path, plane: str) -> Path:
    """``perturbation_shapes_<plane>.png``: modes 1-3 (the paper's Figs. 2-4)."""
    data = output.data.planes[plane]
    count = min(SHAPES_SHOWN, len(data.consistent.modes))
    ends = (
        "M_1 at x = 0, M_2 at x = l"
        if case.tension.model == "gravity_gradient"
        else "spin centre x = 0, tip x = l"
    )
    fig, axes = new_figure(count, 1, figsize=(6.5, 2.6 * count), squeeze=False)
    for i in range(count):
        n = i + 1
        sine = pt.normalise_shape(data.s, np.sin(n * np.pi * data.s / data.s[-1]))
        fem = None if data.fem_shapes is None else data.fem_shapes[i]
        draw_shape_comparison(
            axes[i, 0], n, data.s, sine, data.shapes[i], data.fem_s, fem, ends=ends
        )
    axes[0, 0].set_title(
        f"{case.name}: {plane.replace('_', '-')} mode shapes, "
        f"mass ratio {output.data.mass_ratio:.3g}",
        fontsize=10,  # a long title: 10 pt fits 6.5 in
    )
    axes[0, 0].legend(fontsize=7, loc="lower left")
    return save_figure(fig, Path(directory) / f"perturbation_shapes_{plane}.png")


def frequency_differences(case: Case, output: AnalysisOutput, directory: Path) -> Path | None:
    """``perturbation_vs_fem.png``: |omega_pert / omega_FEM - 1| per mode, both orders."""
    planes = output.data.planes
    if all(p.fem_omega is None for p in planes.values()):
        return None
    fig, ax = new_figure(figsize=(6.5, 4.0))
    for j, (plane, data) in enumerate(planes.items()):
        if data.fem_omega is None:
            continue
        k = min(len(data.fem_omega), len(data.consistent.modes))
        n = data.consistent.modes[:k]
        fem = data.fem_omega[:k]
        marker = "o" if j == 0 else "s"
        label = plane.replace("_", "-")
        ax.semilogy(
            n,
            np.abs(data.consistent.omega_first[:k] / fem - 1.0),
            marker + "-",
            color="C0",
            alpha=1.0 - 0.4 * j,
            label=f"first order, {label}",
        )
        ax.semilogy(
            n,
            np.abs(data.consistent.omega_second[:k] / fem - 1.0),
            marker + "--",
            color="C1",
            alpha=1.0 - 0.4 * j,
            label=f"second order, {label}",
        )
    ax.axhline(
        output.data.stretch,
        color="0.5",
        linestyle=":",
        label="max T/EA (stretch, not in the theory)",
    )
    ax.set_xlabel("mode number n [-]")
    ax.set_ylabel("|omega_perturbation / omega_FEM - 1| [-]")
    ax.set_title(f"{case.name}: perturbation theory vs FEM")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return save_figure(fig, Path(directory) / "perturbation_vs_fem.png")


def write_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    """All figures of the perturbation analysis into ``directory`` (none if it was left out)."""
    if output.data is None:
        return []
    paths = [shape_comparison(case, output, directory, plane) for plane in output.data.planes]
    extra = frequency_differences(case, output, directory)
    return paths + ([extra] if extra is not None else [])


# --------------------------------------------------------------------------- report figures
def percent_change_figure(path: Path, mass_ratio, curves: dict, title: str) -> Path:
    """Fig. 1: percent frequency change vs M_T/M_E; ``curves[label] = (n, values, style)``."""
    fig, ax = new_figure(figsize=(6.5, 4.5))
    colours = {1: "C0", 2: "C1", 3: "C2"}
    for label, (n, values, style) in curves.items():
        ax.plot(mass_ratio, values, style, color=colours.get(n, "k"), label=label)
    ax.set_xlabel("mass ratio M_T / M_E [-]")
    ax.set_ylabel("frequency change 100 (omega_n / omega_n* - 1) [%]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_xlim(mass_ratio[0], mass_ratio[-1])
    return save_figure(fig, path)


def report_shapes_figure(path: Path, n: int, x, sine, first, exact_s, exact, title: str) -> Path:
    """Figs. 2-4: one mode, unperturbed vs first order vs exact (continuum)."""
    fig, ax = new_figure(figsize=(6.5, 3.6))
    draw_shape_comparison(
        ax, n, x, sine, first, exact_s, exact, exact_label="exact (continuum solver)"
    )
    ax.set_title(title)
    ax.legend(fontsize=7, loc="lower left")
    return save_figure(fig, path)


def accuracy_map_figure(path: Path, mass_ratio, modes, errors: dict, title: str) -> Path:
    """Heat maps of |omega_pert/omega_exact - 1| over (mass ratio, mode), 1 % contour.

    ``errors[label]`` is an array of shape (len(modes), len(mass_ratio)).
    """
    count = len(errors)
    fig, axes = new_figure(1, count, figsize=(4.6 * count, 4.2), squeeze=False, sharey=True)
    floor = 1e-12
    finite = [np.nanmax(e) for e in errors.values()]
    vmax = max(max(finite), 1e-1)
    norm = LogNorm(vmin=1e-10, vmax=vmax)
    for ax, (label, err) in zip(axes[0], errors.items(), strict=True):
        err = np.where(np.isfinite(err), np.maximum(err, floor), vmax)
        mesh = ax.pcolormesh(mass_ratio, modes, err, norm=norm, cmap="viridis", shading="nearest")
        ax.contour(mass_ratio, modes, err, levels=[0.01], colors="w", linewidths=1.5)
        ax.contour(
            mass_ratio, modes, err, levels=[0.001], colors="w", linewidths=0.8, linestyles="--"
        )
        ax.set_xscale("log")
        ax.set_xlabel("mass ratio M_T / M_E [-]")
        ax.set_title(label, fontsize=9)
    axes[0, 0].set_ylabel("mode number n [-]")
    axes[0, 0].set_yticks(list(modes))
    cbar = fig.colorbar(mesh, ax=axes[0].tolist(), shrink=0.9)
    cbar.set_label("|omega_pert / omega_exact - 1| [-]")
    fig.suptitle(title + "  (white: 1 % solid, 0.1 % dashed)", fontsize=10)
    return save_figure(fig, path, layout=False)


def table1_figure(path: Path, mass_ratios, series: dict, title: str) -> Path:
    """Table 1 as a chart: percent change vs M_T/M_1; ``series[label] = (values, style)``."""
    fig, ax = new_figure(figsize=(6.5, 4.2))
    for label, (values, style) in series.items():
        ax.plot(mass_ratios, values, style, label=label)
    ax.set_xlabel("mass ratio M_T / M_1 [-]")
    ax.set_ylabel("frequency change [%]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return save_figure(fig, path)


# --------------------------------------------------------------------------- study figures
def fig1_figure(study, path: Path) -> Path:
    """Fig. 1 of a :class:`fem_tether.studies.perturbation.Fig1Study`: modes 1-3, exact,
    first order and the printed eq. (15)."""
    curves = {}
    exact, first, printed = study.exact_percent, study.first_percent, study.printed_percent
    for n in (1, 2, 3):
        k = n - 1
        curves[f"n = {n}: exact (continuum)"] = (n, exact[:, k], "-")
        curves[f"n = {n}: first order (corrected)"] = (n, first[:, k], "--")
        curves[f"n = {n}: eq. (15) printed, 100(sqrt(1+b)-1)"] = (n, printed[:, k], ":")
    return percent_change_figure(
        path,
        study.sweep.mass_ratio,
        curves,
        "Fig. 1: rotating tether, in-plane frequency change from the tether mass",
    )


def mode_shape_figure(shape, mass_ratio: float, path: Path) -> Path:
    """Figs. 2-4: one :class:`fem_tether.studies.perturbation.ModeShape`."""
    return report_shapes_figure(
        path,
        shape.n,
        shape.x,
        shape.sine,
        shape.first,
        shape.exact_s,
        shape.exact,
        f"Fig. {shape.n + 1}: mode {shape.n} of the rotating tether with added mass "
        f"(M_T/M_E = {mass_ratio:g})",
    )


def table1_study_figure(study, path: Path, big_l: float = 0.010) -> Path:
    """Table 1 at true l/r_1 = ``big_l`` (printed as 0.015): paper vs the FEM, n = 1, 5."""
    from fem_tether.studies.perturbation import ROW_SWAP

    data, printed = study.data, study.printed
    mus = np.array(data["mass_ratios"])
    series = {}
    style = "o-"
    for n, k in ((1, 0), (5, 4)):
        paper_row = next(
            i
            for i, row in enumerate(data["row"])
            if row["n"] == n and row["length_ratio"] == ROW_SWAP[big_l]
        )
        series[f"paper Table 1, n = {n} (row printed as {ROW_SWAP[big_l]:.3f})"] = (
            printed[paper_row],
            "k" + style[0] + ":",
        )
        series[f"FEM in plane, n = {n}"] = (
            np.array([study.points[(big_l, mu)].fem["in_plane"][k] for mu in mus]),
            style,
        )
        series[f"FEM out of plane, n = {n}"] = (
            np.array([study.points[(big_l, mu)].fem["out_of_plane"][k] for mu in mus]),
            style[0] + "--",
        )
    return table1_figure(
        path,
        data["mass_ratios"],
        series,
        f"Table 1 (l/r_1 = {big_l:.3f}): paper vs consistent orbit",
    )


def accuracy_study_figure(amap, path: Path) -> Path:
    """The accuracy map of one plane (:class:`fem_tether.studies.perturbation.AccuracyMap`)."""
    return accuracy_map_figure(
        path,
        amap.mass_ratio,
        amap.modes,
        {"first order": amap.first, "second order": amap.second},
        f"Rotating tether, {amap.plane.replace('_', '-')}: perturbation error vs exact",
    )
