"""Report section: the Exudyn multibody cross-checks.

Renders :mod:`fem_tether.studies.exudyn` (the eigenvalue convergence of Exudyn's ANCF
cable with the element count, its checks, and the end-mass series from heavy to light
end masses, where the Galerkin model's pinned ends break down). From the cases run:
every ``exudyn`` check, with the explanation of each residual difference. The
transient step-size and element studies are too long to run in a report; they are
recorded by ``benchmarks/bench_exudyn.py``
(``benchmarks/results/exudyn.txt``) and summarised in the text.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

from fem_tether.plots.exudyn import eigen_convergence_figure
from fem_tether.report import format as fmt
from fem_tether.report.blocks import Figure, Paragraph, Section, Table
from fem_tether.report.sections._study import Prefetched, study_result
from fem_tether.studies import exudyn as study

TITLE = "Exudyn cross-checks"

EXPLANATIONS = (
    (
        "modal.*.exudyn.omega_n.vs_exact",
        "Discretisation only: the element map of the contract convention is exact (a "
        "reparametrisation of T = EA(|dr/ds| - 1)), so the error is the cubic-Hermite "
        "error, 0.016 (n/N)^6 (order 6; bending 0.07 b_n (n/N)^4; slower near divergence "
        "by 1 + 15 x/(1 - x), x = rho_F c^2/T), and round-off 4 eps [(omega_max/omega_n)^2 "
        "+ (EA/T) N/48]; each tolerance is twice that estimate, per mode.",
    ),
    (
        "modal.*.exudyn*.omega_n.vs_fem (rotating, gravity gradient)",
        "Discretisation of both codes: Exudyn's cubic ANCF cable with at least 8 elements "
        "per mode (0.08 (n/N)^6, tension varying along the tether), the FEM's default mesh "
        "(1e-8). Gravity gradient: consistency, because the orbit frame's body-force "
        "expansion is project code, as the FEM's.",
    ),
    (
        "modal.in_plane.exudyn.axial_omega_j.vs_exact (rotating)",
        "The axial modes (the tip mass bouncing on the tether: sqrt(EA/(L M_E) - Omega^2) "
        "for a heavy tip) are classified by their kinetic energy and listed apart from the "
        "transverse ones (the FEM lists transverse modes only), the uncoupled ones verified "
        "against kL tan(kL) = rho L/M_E.",
    ),
    (
        "transient.exudyn.omega.vs_galerkin, growth_rate.vs_galerkin (fluid line)",
        "The methods' own resolution studies: the Galerkin truncation 2 |q_N - q_N/2| (32 "
        "modes near divergence), Exudyn's elements by Roache's GCI over N_e, N_e/2, N_e/4, "
        "Exudyn's step h vs 2h (or h/2); "
        "the fit's bias is common to both histories.",
    ),
    (
        "transient.exudyn.midspan.rms_vs_galerkin (fluid line)",
        "The same studies as running RMS: a phase error grows with time, so the check "
        "covers the window from 0 in which the error model stays below 1 % "
        "(results.json transient.exudyn.rms_window), or is not verified when that window is "
        "shorter than two periods (the unstable pulsating case: 32 and 64 Galerkin modes "
        "differ by more from the start).",
    ),
    (
        "transient.exudyn.omega.vs_exact (release without fluid)",
        "The integrator's period error removed exactly; the reference carries the "
        "stretching shift s = 3 EA pi^2 a^2/(32 T L^2) to second order (s - 7 s^2/12, "
        "Lindstedt), bounded by s with end masses; the fit's bias from the symmetric modes "
        "it leaves out, with their exact shares of the release.",
    ),
    (
        "modal.*.exudyn_transient.omega_n.vs_* (rotating, inertial frame)",
        "Step and record from the case's frequencies: 20 periods of the lowest mode (longer "
        "if the fit's bias bound needs it), the in-plane period error of the reported "
        "modes below 1e-4. Generalized-alpha (rho = 0.9, index 3): its period error is "
        "removed exactly out of plane and bounded in plane (the inertial frame sees "
        "omega +/- Omega); plus the fit's bias 24 r/(Delta omega T^2) with the share r the "
        "fit left unexplained, the ANCF discretisation and the release's stretching.",
    ),
)


def _case_table(results: Sequence) -> Table | None:
    """Exudyn checks of the cases run, the per-mode checks collapsed into one row."""
    groups: dict = {}
    for res in results:
        for check in res.results.get("checks", []) if res.results else []:
            if ".exudyn" not in check["name"]:
                continue
            family = re.sub(r"omega_\d+", "omega_n", check["name"])
            groups.setdefault((res.case.name, family), []).append(check)
    if not groups:
        return None
    rows = []
    for (case_name, family), checks in groups.items():
        worst = max(checks, key=lambda c: c["rel_error"] / max(c["tolerance"], 1e-300))
        verification = [c for c in checks if c["kind"] == "verification"]
        if verification:
            status = "PASS" if all(c["passed"] for c in verification) else "FAIL"
        else:
            status = fmt.status(worst)
        value = fmt.number(worst["value"]) if len(checks) == 1 else f"{len(checks)} modes"
        rows.append(
            (
                case_name,
                family,
                worst["kind"],
                value,
                fmt.check_error(worst),
                fmt.error(worst["tolerance"]),
                status,
            )
        )
    return Table(
        ("case", "check", "kind", "value", "largest error", "tolerance", "status"),
        tuple(rows),
        "Exudyn checks of the cases run (per-mode checks collapsed: the "
        "largest error relative to its tolerance).",
    )


def study_inputs(cases: Sequence) -> tuple:
    """What this section's study depends on, given the cases run: nothing (``()``)."""
    del cases
    return ()


def run_study(inputs: tuple = ()):
    """The study of this section (:func:`fem_tether.studies.exudyn.run`)."""
    del inputs
    return study.run()


def build(results: Sequence, figure_dir: Path, prefetched: Prefetched | None = None) -> Section:
    """The Exudyn section (see the module docstring)."""
    figure_dir = Path(figure_dir)
    result = study_result(prefetched, (), run_study)
    conv = result.convergence
    rate = conv.observed_order
    path = eigen_convergence_figure(
        conv.elements, conv.errors, figure_dir / "exudyn-eigen-convergence.png"
    )
    blocks = [
        Paragraph(
            "Exudyn 1.13.6 (ANCF cable elements, not our code) models each case: "
            "`ObjectANCFCable2D` in plane, `ObjectANCFCable` out of plane, "
            "`ObjectALEANCFCable2D` for a line conveying fluid, end masses as mass points, "
            "dead loads as force vectors. The contract's stretched line is represented "
            "exactly by a reparametrised element (reference length L(1 + T/EA), mass "
            "rho/(1 + T/EA) per reference length, axial stiffness EA(1 + T/EA), reference "
            "strain -e/(1 + e)), so the reference configuration is the equilibrium and no "
            "static solve is needed; the transients against the Galerkin model use the "
            "Galerkin model's own line (length L, tension T at that length, no stretch). "
            "Eigenvalues come from Exudyn's linearised system (M, K and the velocity "
            "matrix D with the gyroscopic terms of the flow) at the equilibrium, in a "
            "state-space solve when D is not zero."
        ),
        Paragraph(
            f"Eigenvalue convergence with the element count: observed order {rate:.2f} "
            f"(mode 2, N = {', '.join(map(str, study.ELEMENTS))}), the cubic Hermite order 6; "
            "the eigen cross-checks use at least 6 elements per reported mode (8 for a "
            "fluid line, 16 with bending). Consistency checks (Exudyn's own convergence: "
            "they do not decide the exit code). Time integration of a line: the "
            "trapezoidal rule (generalized-alpha, spectral radius 1), at least 400 steps "
            "per period of the line at rest by default; Newton converges on its "
            "coordinate increments (1e-8 of the release), because the force residual of a "
            "stiff tether cannot fall below the round-off eps EA sqrt(n) of its axial "
            "forces (the old force test failed every step of a 64 m hose with "
            "EA/T = 1.8e7)."
        ),
        Figure(
            path, "Exudyn eigenvalue errors of the taut cable against the exact stretched string."
        ),
        Table(
            (
                "M_E / M_T",
                "exact omega [rad/s]",
                "Exudyn omega [rad/s]",
                "pinned ends omega_1 [rad/s]",
                "pinned-end error",
            ),
            tuple(
                (
                    fmt.number(p.mass_ratio, 4),
                    fmt.number(p.exact_omega, 9),
                    fmt.number(p.exudyn_omega, 9),
                    fmt.number(p.pinned_omega, 9),
                    f"{p.pinned_error:+.3%}",
                )
                for p in result.end_mass
            ),
            "Tether between two end masses held by the tension: the first symmetric "
            "flexible mode (the one a release from sin(pi s/L) excites), Exudyn with 32 "
            "elements against the exact transcendental equation. The Galerkin model's "
            "pinned ends are right within 0.2 % for M_E/M_T = 100 (about 0.2 M_T/M_E), "
            "2 % at 10, 17 % at 1; for light end masses the mode tends to 2 omega_1 "
            "(free ends): the idealisation breaks down.",
        ),
        Table(("check", "residual difference explained"), EXPLANATIONS),
        Paragraph(
            "Rotating tethers, twice. (1) Eigenvalues in the rotating frame: Exudyn has "
            "no rotating frame for cables, but the centrifugal and Coriolis forces of a "
            "spin are linear, so their consistent generalised forces are added exactly "
            "by one `ObjectGenericODE2` (stiffness -Omega^2 M, force Omega^2 M q_ref, "
            "skew velocity matrix), the end mass at the tip node; cable mass, tension "
            "stiffness and statics are Exudyn's. Per plane vs the FEM's `fem`, and with "
            "Coriolis vs `fem_coriolis`, the Coriolis-coupled modes classified by their "
            "kinetic energy so that axial modes (the tip mass bouncing on the tether) are "
            "listed apart, never compared with a transverse mode. (2) A transient in the "
            "inertial frame with Exudyn's own inertia forces: the hub turns, the tip is "
            "held on the rotating radial line by a user-function constraint, the initial "
            "state is the exact stretched equilibrium spinning rigidly plus a linear "
            "perturbation at rest in the rotating frame (a/L = 1e-4, smaller for a stiff "
            "tether: stretching shift <= 1e-6). Generalized-alpha with spectral radius 0.9 "
            "and index-3 constraints: the trapezoidal rule let a stiff spinning cable "
            "(EA/T >= 3e6) pump energy into its axial modes until Newton failed. Step and "
            "record follow from the case's frequencies; the frequencies are fitted by "
            "least squares (5 transverse sines per plane, and the axial modes in range, "
            "at once; 3 reported) and validated (positive, distinct, ascending, a fit that "
            "explains the history) before they are checked."
        ),
        Paragraph(
            "Gravity gradient: Exudyn's cable loads cannot depend on position, so the "
            "point-mass gravity and centrifugal field enters through the same "
            "`ObjectGenericODE2` as its first-order expansion about the stretched "
            "equilibrium (consistent force and stiffness by Gauss quadrature of "
            "db/dR = diag(2GM/r^3 + Omega^2, Omega^2 - GM/r^3, -GM/r^3)), which is exact "
            "for the eigenproblem; Exudyn's static solve from the continuum equilibrium "
            "moves the nodes by ~1e-9 m. Eigenvalues only: no gravity-gradient "
            "transient is claimed (the expansion is not the field for large motions)."
        ),
    ]
    table = _case_table(results)
    if table is not None:
        blocks.append(table)
    return Section(TITLE, tuple(blocks), result.checks)
