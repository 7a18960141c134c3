"""Sweep figures: tracked branches against the swept parameter, Campbell diagram, heat maps.

Built on ``matplotlib.figure.Figure`` (no pyplot, the backend is never changed), PNG,
written through a temporary file and a rename. Which figures a sweep gets:

- one parameter varied (a list or a range): ``branches.png``, a line per tracked branch
  of each plane (``<plane>.branch_<k>.omega``) against the parameter;
- that parameter ``tension.spin_rate``: also ``campbell.png``, the Campbell diagram:
  the branches against the spin rate Omega in the rotating frame (as solved) and as
  seen from the inertial frame (omega +- Omega: a rotating-frame vibration at omega,
  carried round at Omega), with the excitation-order lines 1x and 2x Omega and the
  crossings of the rotating-frame branches with them marked (linear interpolation
  between neighbouring points);
- two parameters on a product grid: ``heatmap_<plane>.png``, the first branch of each
  plane over the grid;
- random samples: no figure (the table holds them);
- study figures, from the columns a sweep collects:

  - a sweep of ``tension.end_mass`` of a rotating tether collecting
    ``perturbation_terms`` and ``continuum`` (``cases/sweeps/perturbation-*.toml``):
    ``perturbation_fig1.png`` (the paper's Fig. 1: in-plane percent change
    100 (omega_n/omega_n* - 1) of modes 1-3 against M_T/M_E, exact = continuum, first
    order, the printed eq. 15; with 3 modes or more) and
    ``perturbation_accuracy_<plane>.png`` (|omega_perturbation/omega_exact - 1| of
    first and second order over M_T/M_E and mode);
  - a stability chart (lambda x mu collecting ``stability.floquet_exponent`` and
    ``stability.omega1``, ``cases/sweeps/stability-chart-*.toml``):
    ``stability_chart.png``, the largest Floquet multiplier over (lambda/omega_1, mu).

  The same functions draw the report's figures (:mod:`fem_tether.plots`).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from fem_tether.sweep.expand import SweepPlan
from fem_tether.vocabulary import PLANES

#: Excitation orders drawn in the Campbell diagram (multiples of the spin rate).
ORDERS = (1, 2)
_LABELS = {"in_plane": "in plane", "out_of_plane": "out of plane"}
_UNITS = {
    "tension.spin_rate": "rad/s",
    "tension.end_mass": "kg",
    "tension.value": "N",
    "tether.length": "m",
    "tether.mass_per_length": "kg/m",
    "tether.axial_stiffness": "N",
    "tether.bending_stiffness": "N m^2",
    "fluid.velocity": "m/s",
    "fluid.mass_per_length": "kg/m",
    "fluid.pulsation_frequency": "rad/s",
    "tension.lower_mass": "kg",
    "tension.upper_mass": "kg",
    "tension.lower_radius": "m",
}


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120, format="png")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _axis_label(key: str) -> str:
    unit = _UNITS.get(key)
    return f"{key} [{unit}]" if unit else key


def branch_series(
    rows: Sequence[Mapping], parameter: str, plane: str
) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """The parameter and each branch's omega over the rows, sorted by the parameter."""
    x = np.array([float(r[parameter]) for r in rows])
    order = np.argsort(x, kind="stable")
    names = sorted(
        {
            int(k.split(".")[1].removeprefix("branch_"))
            for r in rows
            for k in r
            if k.startswith(f"{plane}.branch_") and k.endswith(".omega")
        }
    )
    series = {
        k: np.array([float(rows[i].get(f"{plane}.branch_{k}.omega", np.nan)) for i in order])
        for k in names
    }
    return x[order], series


def crossings(x: np.ndarray, omega: np.ndarray, order: float) -> list[tuple[float, float]]:
    """Where a branch omega(Omega) crosses the line order x Omega (linear interpolation).

    Parameters
    ----------
    x : ndarray [rad/s]
        Spin rates, ascending.
    omega : ndarray [rad/s]
        The branch at those rates (NaN: no value).
    order : float
        Excitation order.

    Returns
    -------
    list of (Omega, omega) [rad/s]
    """
    d = omega - order * x
    out = []
    for i in range(x.size - 1):
        if not (np.isfinite(d[i]) and np.isfinite(d[i + 1])):
            continue
        if d[i] == 0.0:
            out.append((float(x[i]), float(omega[i])))
        elif d[i] * d[i + 1] < 0.0:
            t = d[i] / (d[i] - d[i + 1])
            xc = float(x[i] + t * (x[i + 1] - x[i]))
            out.append((xc, order * xc))
    if x.size and np.isfinite(d[-1]) and d[-1] == 0.0:
        out.append((float(x[-1]), float(omega[-1])))
    return out


def branches_figure(rows: Sequence[Mapping], parameter: str, path: Path) -> Path:
    """A line per tracked branch of each plane against the swept parameter."""
    fig = Figure(figsize=(9.0, 4.0))
    axes = fig.subplots(1, 2, sharex=True)
    for ax, plane in zip(axes, PLANES, strict=True):
        x, series = branch_series(rows, parameter, plane)
        for k, omega in series.items():
            ax.plot(x, omega, ".-", label=f"branch {k}")
        ax.set_xlabel(_axis_label(parameter))
        ax.set_ylabel("omega [rad/s]")
        ax.set_title(f"tracked branches, {_LABELS[plane]}")
        if series:
            ax.legend(fontsize="small")
    return _save(fig, path)


def campbell_figure(rows: Sequence[Mapping], path: Path) -> Path:
    """The Campbell diagram of a spin-rate sweep (module docstring)."""
    parameter = "tension.spin_rate"
    fig = Figure(figsize=(10.0, 4.5))
    rotating, inertial = fig.subplots(1, 2, sharex=True)
    x = np.array([])
    marked = False
    for plane, style in zip(PLANES, ("-", "--"), strict=True):
        x, series = branch_series(rows, parameter, plane)
        for k, omega in series.items():
            (line,) = rotating.plot(x, omega, style, label=f"{_LABELS[plane]} {k}")
            inertial.plot(x, omega + x, style, color=line.get_color())
            inertial.plot(x, np.abs(omega - x), style, color=line.get_color(), alpha=0.5)
            for order in ORDERS:
                points = crossings(x, omega, order)
                if points:
                    cx, cy = zip(*points, strict=True)
                    rotating.plot(
                        cx,
                        cy,
                        "o",
                        mfc="none",
                        color="k",
                        label=None if marked else "crossing with k Omega",
                    )
                    marked = True
    for ax in (rotating, inertial):
        for order in ORDERS:
            ax.plot(x, order * x, ":", color="0.4", lw=1.0)
            if x.size:
                ax.annotate(
                    f"{order}x Omega",
                    (x[-1], order * x[-1]),
                    fontsize="small",
                    color="0.3",
                    ha="right",
                    va="bottom",
                )
        ax.set_xlabel("spin rate Omega [rad/s]")
        ax.set_ylabel("omega [rad/s]")
    rotating.set_title("rotating frame (as solved)")
    inertial.set_title("inertial frame: omega + Omega, |omega - Omega| (faint)")
    rotating.legend(fontsize="x-small", ncol=2)
    return _save(fig, path)


def heatmap_figure(plan: SweepPlan, rows: Sequence[Mapping], plane: str, path: Path) -> Path:
    """The first branch of a plane over a 2-D product grid."""
    a, b = plan.parameters
    xa = sorted({float(r[a]) for r in rows})
    xb = sorted({float(r[b]) for r in rows})
    grid = np.full((len(xb), len(xa)), np.nan)
    for r in rows:
        value = r.get(f"{plane}.branch_1.omega")
        if value is not None:
            grid[xb.index(float(r[b])), xa.index(float(r[a]))] = float(value)
    fig = Figure(figsize=(6.0, 4.5))
    ax = fig.subplots()
    mesh = ax.pcolormesh(xa, xb, grid, shading="nearest")
    fig.colorbar(mesh, ax=ax, label="omega [rad/s]")
    ax.set_xlabel(_axis_label(a))
    ax.set_ylabel(_axis_label(b))
    ax.set_title(f"branch 1, {_LABELS[plane]}")
    return _save(fig, path)


def _numeric(rows: Sequence[Mapping], key: str) -> bool:
    return all(
        isinstance(r.get(key), (int, float)) and not isinstance(r.get(key), bool) for r in rows
    )


def _perturbation_study(plan: SweepPlan, rows: Sequence[Mapping]) -> tuple[list, int]:
    """The rows of a rotating mass-ratio sweep with the theory and the continuum, and
    the number of modes they hold (0: not such a sweep)."""
    outputs = set(plan.outputs)
    if (
        plan.random
        or plan.parameters != ("tension.end_mass",)
        or not {"perturbation_terms", "continuum"} <= outputs
        or plan.points[0].tables.get("tension", {}).get("model") != "rotating"
    ):
        return [], 0
    n_modes = int(plan.points[0].tables.get("solver", {}).get("modes", 6))
    needed = [
        f"{plane}.{group}_{n_modes}"
        for plane in PLANES
        for group in ("perturbation_terms.b3", "continuum.omega_squared")
    ]
    return [r for r in rows if all(r.get(k) is not None for k in needed)], n_modes


def study_figures(plan: SweepPlan, rows: Sequence[Mapping], folder: Path) -> list[Path]:
    """The study figures of a sweep (module docstring) into ``folder``."""
    from fem_tether.sweep.batch_stability import chart_from_rows, is_chart

    folder = Path(folder)
    out: list[Path] = []
    solved, n_modes = _perturbation_study(plan, rows)
    if len(solved) >= 2 and n_modes >= 2:
        from fem_tether.plots import perturbation as plots
        from fem_tether.studies import perturbation as study

        if n_modes >= 3:
            sweep = study.sweep_from_rows(solved, "in_plane", 3)
            fig1 = study.Fig1Study(sweep, ())
            out.append(plots.fig1_figure(fig1, folder / "perturbation_fig1.png"))
        for plane in PLANES:
            sweep = study.sweep_from_rows(solved, plane, n_modes)
            amap = study.accuracy_from_sweep(plane, sweep, np.arange(1, n_modes + 1))
            out.append(
                plots.accuracy_study_figure(amap, folder / f"perturbation_accuracy_{plane}.png")
            )
    if is_chart(plan):
        finished = [r for r in rows if "stability.omega1" in r or r.get("exit_code") == 3]
        lams = {r["fluid.pulsation_frequency"] for r in finished}
        mus = {r["fluid.pulsation_amplitude"] for r in finished}
        if len(lams) >= 2 and len(mus) >= 2 and any("stability.omega1" in r for r in finished):
            from fem_tether.analyses.stability import chart_to_json
            from fem_tether.plots.flow import stability_map

            chart = chart_from_rows(plan, finished)
            out.append(
                stability_map(plan.name, chart_to_json(chart), folder / "stability_chart.png")
            )
    return out


def write_figures(plan: SweepPlan, rows: Sequence[Mapping], folder: Path) -> list[Path]:
    """The sweep's figures (module docstring) into ``folder``; the paths written."""
    folder = Path(folder)
    out: list[Path] = study_figures(plan, rows, folder)
    solved = [r for r in rows if any(k.endswith(".omega") and ".branch_" in k for k in r)]
    if plan.random or len(solved) < 2:
        return out
    if len(plan.parameters) == 1 and _numeric(solved, plan.parameters[0]):
        out.append(branches_figure(solved, plan.parameters[0], folder / "branches.png"))
        if plan.parameters[0] == "tension.spin_rate":
            out.append(campbell_figure(solved, folder / "campbell.png"))
    elif (
        len(plan.parameters) == 2
        and plan.grid == "product"
        and all(_numeric(solved, k) for k in plan.parameters)
    ):
        for plane in PLANES:
            out.append(heatmap_figure(plan, solved, plane, folder / f"heatmap_{plane}.png"))
    return out
