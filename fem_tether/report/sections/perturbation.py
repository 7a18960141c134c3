"""Report section: Section II of the paper (tension gradients, perturbation theory).

Renders :mod:`fem_tether.studies.perturbation`: Fig. 1 (percent frequency change vs
mass ratio), Figs. 2-4 (mode shapes with added mass) and Table 1 (gravity gradient)
three ways -- the paper's numbers, the perturbation theory (corrected), and an exact
solution (the continuum solver or the FEM) -- plus the accuracy map of first- and
second-order theory, the errata of the section and the effect of the transverse
gravity stiffness that eq. (1) leaves out; the per-case results add a table of the
bundled cases. The study's module docstring states the assumptions.
"""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from fem_tether.plots import perturbation as plots
from fem_tether.report import format as fmt
from fem_tether.report.blocks import Figure, Paragraph, Section, Table
from fem_tether.report.sections._study import Prefetched, study_result
from fem_tether.resources import validation_file
from fem_tether.studies import perturbation as study
from fem_tether.studies.perturbation import AccuracyMap, Fig1Study, ModeShape, Table1Study

TITLE = "Section II of the paper: tension gradients (perturbation theory)"


def _sweep_points(sweep, what: str) -> str:
    """One sentence on the verification of a study sweep's points."""
    if sweep.failed_points:
        return (
            f" **Warning**: {what} points {list(sweep.failed_points)} failed a verification "
            "check of their own (the closed forms against quadrature)."
        )
    return (
        " Every point of the sweep passed its own verification checks (the closed forms "
        "of eqs. (14)-(15) against quadrature)."
    )


def _fig1(result: Fig1Study, figure_dir: Path) -> list:
    path = plots.fig1_figure(result, figure_dir / "perturbation_fig1.png")
    exact, first, second = result.exact_percent, result.first_percent, result.second_percent
    printed = result.printed_percent
    mus = result.sweep.mass_ratio
    rows = []
    for mu in study.FIG1_TABLE_MASS_RATIOS:
        i = result.index(mu)
        for n in (1, 2, 3):
            k = n - 1
            rows.append(
                (
                    fmt.number(mus[i], 3),
                    str(n),
                    f"{printed[i, k]:.3f}",
                    f"{first[i, k]:.3f}",
                    f"{second[i, k]:.3f}",
                    f"{exact[i, k]:.3f}",
                )
            )
    blocks = [
        Paragraph(
            "Rotating tether with end mass (eq. 13), tip held transversely, in plane. The "
            "frequency change is 100 (omega_n / omega_n* - 1) with omega_n* of eq. (7). "
            "*Assumed* (the transcript has no figure data): l = 100 m, rho_0 = 0.5 kg/m, "
            "Omega = 0.2 rad/s, M_T/M_E from 0.025 to 1, inextensible. The exact curve is the "
            "continuum solver (Legendre-Galerkin, independent of the perturbation code). "
            "The printed eq. (15) is the change of omega^2 + Omega^2, so used as the b of "
            "eq. (5) it under-predicts the in-plane change by the factor 1 - M_T/(M_E n^2 pi^2). "
            f"The figure's data is the sweep `cases/sweeps/{study.FIG1_SWEEP}.toml` "
            f"({mus.size} points of M_T/M_E, each the perturbation analysis of `fem-tether run` "
            "with the continuum solver's frequencies; `fem-tether sweep "
            f"{study.FIG1_SWEEP} --out DIR` writes its table and this figure)."
            + _sweep_points(result.sweep, "Fig. 1 sweep")
        ),
        Figure(path, "Fig. 1 regenerated: percent frequency change vs M_T/M_E, modes 1-3."),
        Table(
            (
                "M_T/M_E",
                "n",
                "eq. (15) printed [%]",
                "first order [%]",
                "second order [%]",
                "exact [%]",
            ),
            tuple(rows),
            caption="Fig. 1 at three mass ratios (in plane).",
        ),
        Paragraph(
            f"Over this range the first-order error in omega reaches "
            f"{result.max_first_error:.2e} and the second-order error "
            f"{result.max_second_error:.2e} "
            f"(at M_T/M_E = 1)."
        ),
    ]
    return blocks


def _figs234(shapes: Sequence[ModeShape], figure_dir: Path) -> list:
    mu = study.SHAPE_MASS_RATIO
    blocks = [
        Paragraph(
            f"Mode shapes of modes 1-3 at M_T/M_E = {mu:g} (*assumed*; the paper gives no "
            "value), in plane. The tension falls from root to tip, and nodes and peaks move "
            "towards the tip, i.e. towards lower tension, as the paper states; first order "
            "captures the direction and overestimates the node shift by O(M_T/M_E) "
            "(tests: `tests/test_perturbation_fem.py::test_node_and_peak_shift_towards_lower_"
            "tension`, `::test_first_order_node_shift_error_is_order_mu`)."
        )
    ]
    rows = []
    for shape in shapes:
        n = shape.n
        path = plots.mode_shape_figure(shape, mu, figure_dir / f"perturbation_fig{n + 1}.png")
        blocks.append(Figure(path, f"Fig. {n + 1} regenerated: mode {n}."))
        rows.append(
            (
                str(n),
                "peak of lobe 1",
                fmt.number(shape.peak_sine, 5),
                fmt.number(shape.peak_first, 5),
                fmt.number(shape.peak_exact, 5),
            )
        )
        for j, node in enumerate(shape.nodes_sine):
            rows.append(
                (
                    str(n),
                    f"node {j + 1}",
                    fmt.number(node, 5),
                    fmt.number(shape.nodes_first[j], 5),
                    fmt.number(shape.nodes_exact[j], 5),
                )
            )
    blocks.append(
        Table(
            ("mode", "feature", "unperturbed x [m]", "first order x [m]", "exact x [m]"),
            tuple(rows),
            caption="Node and peak positions (root x = 0, tip x = 100 m).",
        )
    )
    return blocks


def _table1(result: Table1Study, figure_dir: Path) -> list:
    data, printed, best = result.data, result.printed, result.best
    residual, m2_best, points = result.residual, result.m2_best, result.points
    reading_rows = tuple(
        (label, f"{np.max(np.abs(v - printed)):.4f}") for label, v in result.readings.items()
    )
    rows = []
    for r, row in enumerate(data["row"]):
        n = row["n"]
        true_l = study.ROW_SWAP.get(row["length_ratio"], row["length_ratio"])
        for j, mu in enumerate(data["mass_ratios"]):
            gp = points[(true_l, mu)]
            k = n - 1
            rows.append(
                (
                    str(n),
                    f"{row['length_ratio']:.3f} ({true_l:.3f})",
                    f"{mu:g}",
                    f"{printed[r, j]:.3f}",
                    f"{best[r, j]:.4f}",
                    f"{best[r, j] - printed[r, j]:+.4f}",
                    f"{gp.rate_parameter:.4f}",
                    f"{gp.first['in_plane'][k]:.3f}",
                    f"{gp.second['in_plane'][k]:.3f}",
                    f"{gp.fem['in_plane'][k]:.3f}",
                    f"{gp.fem['out_of_plane'][k]:.3f}",
                    f"{gp.gravity_effect('in_plane')[k]:+.3f}",
                    f"{gp.gravity_effect('out_of_plane')[k]:+.3f}",
                )
            )
    worst_fem, worst_first = result.worst_second_vs_fem, result.worst_first_vs_fem
    effect, c_values = result.gravity_effects, result.rate_parameters
    fig = plots.table1_study_figure(result, figure_dir / "perturbation_table1.png")
    blocks = [
        Paragraph(
            "Table 1 of the paper (percent change of the natural frequencies of the "
            "gravity-gradient tether), transcribed with its printed precision in "
            "`validation/paper/table1.toml`, is reproduced to every printed digit "
            f"(max residual {residual:.4f} percentage points, half a unit of the last digit "
            "is 0.0005) by exactly one reading: **eq. (21) as printed** (i.e. "
            "Omega^2 r_1^3/GM taken as 0, so no Omega, M_2 or r_1 enters; with Omega from the "
            "equilibrium eq. (16), which depends on r_1 only through l/r_1, no M_2 from "
            f"1e-3 to 1e6 M_1 comes within {m2_best:.1f} percentage points with eq. (20) "
            "printed or corrected), the percent "
            "change computed as **100 (b/2 - b^2/8 + b^3/16)** (the binomial series of "
            "100 (sqrt(1+b) - 1) cut after three terms), and **the rows labelled "
            "l/r_1 = 0.010 and 0.015 swapped** (the n = 5 minus n = 1 differences, "
            "proportional to l/r_1, grow 1 : 2 : 3 only in that order). The printed versus "
            "corrected (l/r_1)^2 coefficient of eq. (21) is below the printed precision "
            "almost everywhere. Other readings and their worst residuals:"
        ),
        Table(
            ("reading", "max |residual| [% points]"),
            reading_rows,
            caption="Which reading of the paper reproduces Table 1.",
        ),
        Paragraph(
            "The reading is not physical: an orbiting tether in equilibrium (eq. 16) has "
            f"c = Omega^2 r_1^3/GM between {min(c_values):.4f} and {max(c_values):.4f} on "
            "this grid (1 - c = 1.5 l/r_1 to first order), not c << 1, so the tension at M_1 "
            "is only the gravity-gradient force F_1 = M_1 (GM/r_1^2)(1 - c); the tension then "
            "rises and falls along the tether instead of growing steadily, and the "
            "frequencies change by only 35-40 % of the tabulated values, with a clear "
            "dependence on n. "
            "Below, per printed row (true l/r_1 in parentheses): the paper, our reading of "
            "it, the corrected perturbation theory with Omega from eq. (16) and the "
            "gravity stiffness included (first and second order, in plane), the FEM "
            "(stretched equilibrium, EA = 1e7 N, in and out of plane), and the gravity "
            "stiffness effect (GM/r^3 in the transverse stiffness, which eq. (1) leaves "
            "out), in percentage points. *Assumed*: M_2 = M_1 = 1000 kg, r_1 = 6778 km."
        ),
        Table(
            (
                "n",
                "l/r_1 printed (true)",
                "M_T/M_1",
                "paper [%]",
                "reading [%]",
                "residual",
                "c",
                "1st order [%]",
                "2nd order [%]",
                "FEM in plane [%]",
                "FEM out of plane [%]",
                "GM/r^3 effect in [pts]",
                "GM/r^3 effect out [pts]",
            ),
            tuple(rows),
            caption="Table 1 three ways: paper, perturbation theory, FEM (percent change "
            "100 (omega_n/omega_n* - 1), omega_n* of eq. (7) with T_0 = F_1).",
        ),
        Figure(
            fig, "Table 1, l/r_1 = 0.010: the paper's numbers vs the FEM of the equilibrium orbit."
        ),
        Paragraph(
            f"Second-order theory agrees with the FEM within {worst_fem:.3f} percentage "
            f"points over the grid (first order: {worst_first:.3f}; the rest is the stretch "
            f"of the FEM, EA = 1e7 N). The gravity stiffness GM/r^3 alone changes the "
            f"frequencies by {min(effect):+.3f} to {max(effect):+.3f} percentage points "
            "(modes 1 and 5, both planes): it is largest for mode 1, where GM/r^3 ~ Omega^2 "
            "is comparable to the small string stiffness F_1 (pi/l)^2/rho_0."
        ),
    ]
    return blocks


def _accuracy_map(maps: Sequence[AccuracyMap], figure_dir: Path) -> list:
    blocks = [
        Paragraph(
            "Accuracy of the perturbation theory: |omega_perturbation/omega_exact - 1| for the "
            "rotating tether (inextensible; exact = continuum solver) over M_T/M_E = 0.01..10 "
            "and modes 1-10. Solid contour: 1 %; dashed: 0.1 %. In plane, omega_n*^2 of eq. "
            "(7) vanishes at M_T/M_E = n^2 pi^2 (reference string unstable), so mode 1 first "
            "fails there; out of plane nothing special happens. The maps are the sweep "
            f"`cases/sweeps/{study.MAP_SWEEP}.toml` (25 mass ratios, both planes at each "
            "point; `fem-tether sweep "
            f"{study.MAP_SWEEP} --out DIR` writes its table and these figures)."
            + _sweep_points(maps[0], "accuracy-map sweep")
        )
    ]
    rows = []
    for amap in maps:
        plane = amap.plane
        path = plots.accuracy_study_figure(amap, figure_dir / f"perturbation_accuracy_{plane}.png")
        blocks.append(Figure(path, f"Accuracy map, {plane.replace('_', '-')}."))
        for k, n in enumerate(amap.modes):
            if n in (1, 2, 5, 10):
                rows.append(
                    (
                        plane.replace("_", "-"),
                        str(n),
                        fmt.number(amap.first_within_1pc[k], 3),
                        fmt.number(amap.second_within_1pc[k], 3),
                    )
                )
        rows.append(
            (
                plane.replace("_", "-"),
                "slope, mode 1",
                f"{amap.first_slope:.3f} (first)",
                f"{amap.second_slope:.3f} (second)",
            )
        )
    blocks.append(
        Table(
            (
                "plane",
                "mode",
                "first order within 1 % up to M_T/M_E",
                "second order within 1 % up to M_T/M_E",
            ),
            tuple(rows),
            caption="Largest mass ratio of the grid with error <= 1 % (contiguous "
            "from 0.01), and the fitted error slopes at small M_T/M_E "
            "(expected 2 and 3).",
        )
    )
    return blocks


def _errata() -> list:
    data = tomllib.loads(validation_file("errata/perturbation.toml").read_text(encoding="utf-8"))
    rows = tuple(
        (e["equation"], f"`{e['printed']}`", f"`{e['corrected']}`", f"`{e['test']}`")
        for e in data["erratum"]
    )
    return [
        Paragraph(
            "Every formula of Section II was derived again and checked against an independent "
            "computation (quadrature of the defining integrals, finite differences of exact "
            "Chebyshev eigenpairs, the continuum solver, the FEM). Machine-readable in "
            "`validation/errata/perturbation.toml`."
        ),
        Table(
            ("equation", "printed", "corrected", "evidence (test)"),
            rows,
            caption="Errata of Section II.",
        ),
    ]


def _cases(results: Sequence) -> list:
    rows = []
    for result in results:
        outputs = getattr(result, "outputs", {}) or {}
        out = outputs.get("perturbation")
        if out is None or out.data is None:
            continue
        data = out.data
        for plane, p in data.planes.items():
            if p.fem_omega is None:
                continue
            k = min(len(p.fem_omega), len(p.consistent.modes))
            e1 = np.abs(p.consistent.omega_first[:k] / p.fem_omega[:k] - 1.0)
            e2 = np.abs(p.consistent.omega_second[:k] / p.fem_omega[:k] - 1.0)
            rows.append(
                (
                    result.case.name,
                    plane.replace("_", "-"),
                    fmt.number(data.mass_ratio, 3),
                    fmt.error(np.max(e1)),
                    fmt.error(np.max(e2)),
                    fmt.error(data.stretch),
                )
            )
    if not rows:
        return [Paragraph("No case of this run has a perturbation analysis.")]
    return [
        Table(
            ("case", "plane", "mass ratio", "max |1st/FEM - 1|", "max |2nd/FEM - 1|", "max T/EA"),
            tuple(rows),
            caption="Bundled cases: perturbation theory (inextensible) vs the FEM "
            "(stretched), worst mode. max T/EA bounds the stretch effect the "
            "theory leaves out (for the rotating tether it largely cancels: "
            "the stretched tip raises the tension). At M_T/M_E = 5 the expansion "
            "is out of its range: second order is worse than first.",
        )
    ]


def study_inputs(cases: Sequence) -> tuple:
    """What this section's study depends on, given the cases run: nothing (``()``)."""
    del cases
    return ()


def run_study(inputs: tuple = ()):
    """The study of this section (:func:`fem_tether.studies.perturbation.run`)."""
    del inputs
    return study.run()


def build(results: Sequence, figure_dir: Path, prefetched: Prefetched | None = None) -> Section:
    """The Section II report section (see the module docstring)."""
    figure_dir = Path(figure_dir)
    figure_dir.mkdir(parents=True, exist_ok=True)
    result = study_result(prefetched, (), run_study)
    intro = Paragraph(
        "The paper expands the string equation (1), (T v')' = rho (v_tt - Omega^2 v), about "
        "a uniform string T_0 with modes sin(n pi x/l) (eqs. 2-12). We derived it again: "
        "b_n of eq. (5) is relative to omega_n*^2, while the printed eqs. (10b), (15), (20) "
        "and (21) give beta_n, the change of omega_n^2 + Omega^2 (a Rayleigh quotient); "
        "both give the same first-order omega_n^2. The second-order term (not in the paper) "
        "follows from the first-order a_m. Closed forms are checked against quadrature "
        "(1e-10, verification checks of each case), the theory against the FEM and an "
        "independent continuum solver. Out of plane eq. (1) has no Omega^2 term (q = 0 for "
        "the rotating tether); for the orbiting tether the consistent transverse stiffness "
        "is GM/r^3 - Omega^2 in plane and GM/r^3 out of plane."
    )
    blocks = (
        intro,
        Section(
            "Fig. 1: frequency change of the rotating tether", tuple(_fig1(result.fig1, figure_dir))
        ),
        Section(
            "Figs. 2-4: mode shapes with added mass", tuple(_figs234(result.shapes, figure_dir))
        ),
        Section(
            "Table 1: gravity-gradient tether, three ways",
            tuple(_table1(result.table1, figure_dir)),
        ),
        Section(
            "Accuracy map of first- and second-order theory",
            tuple(_accuracy_map(result.accuracy, figure_dir)),
        ),
        Section("Bundled cases: perturbation vs FEM", tuple(_cases(results))),
        Section("Errata of Section II", tuple(_errata())),
    )
    return Section(TITLE, blocks, checks=result.checks)
