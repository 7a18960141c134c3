"""Verification of the cable FEM against exact solutions, with measured convergence orders.

Two problems with closed-form frequencies are solved at a few mesh refinements and
element orders p:

- the taut string between fixed supports (stretched, exact for any EA);
- the rotating tether with a free tip and no end mass, whose modes are Legendre
  polynomials in the inextensible limit (EA large enough that the stretch effect,
  ~ rho Omega^2 L^2 / (2 EA), is far below the discretisation errors measured).

The eigenvalue error of Lagrange elements of order p falls as h^(2p), i.e. as
DOFs^(-2p) at fixed p; the observed order is the slope of a least-squares line through
log(error) against log(DOFs) through the three finest meshes (points at the round-off
floor left out).

``run()`` returns a :class:`VerificationStudy`; no plotting (``fem_tether.plots.
verification`` draws it, ``fem_tether.report.sections.verification`` renders it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fem_tether import exact
from fem_tether.checks import Check, make_check
from fem_tether.model import Case, RotatingTension, Solver, Tether, UniformTension

__all__ = [
    "ERROR_FLOOR",
    "FIT_POINTS",
    "ORDER_TOLERANCE",
    "FINEST_TOLERANCE",
    "Problem",
    "ConvergenceSeries",
    "ProblemStudy",
    "VerificationStudy",
    "taut_string_problem",
    "rotating_free_tip_problem",
    "observed_order",
    "converge",
    "problem_checks",
    "study_problem",
    "run",
]

#: Errors below this are at the round-off floor of the eigen solver and left out of fits.
ERROR_FLOOR = 1e-11
#: Number of finest meshes the observed order is fitted through.
FIT_POINTS = 3
#: Relative tolerance on the observed order (2p expected).
ORDER_TOLERANCE = 0.1
#: Relative tolerance of each compared frequency on the finest mesh of the highest order.
FINEST_TOLERANCE = 5e-8


@dataclass(frozen=True)
class Problem:
    """One verification problem: a case, the plane compared and its exact frequencies.

    Parameters
    ----------
    key : str
        Short name used in check names.
    title : str
    case : Case
    plane : {"in_plane", "out_of_plane"}
    modes : tuple of int
        Indices (0-based) of the reported frequencies compared.
    exact_omega : ndarray [rad/s]
        Exact frequencies of those modes.
    meshes : dict of int to tuple of int
        Element order p -> element counts.
    """

    key: str
    title: str
    case: Case
    plane: str
    modes: tuple[int, ...]
    exact_omega: np.ndarray
    meshes: dict[int, tuple[int, ...]]


@dataclass(frozen=True)
class ConvergenceSeries:
    """Errors of one problem at one element order p over the refinements.

    Parameters
    ----------
    order : int
    elements : ndarray of int
    dofs : ndarray of int
        Degrees of freedom of the plane's eigenproblem.
    errors : ndarray [-]
        Max relative error over the compared modes.
    omega_finest : ndarray [rad/s]
        Frequencies of the compared modes on the finest mesh.
    observed_order : float
        -slope of log(error) vs log(DOFs) (nan when fewer than 2 points above the floor).
    """

    order: int
    elements: np.ndarray
    dofs: np.ndarray
    errors: np.ndarray
    omega_finest: np.ndarray
    observed_order: float


@dataclass(frozen=True)
class ProblemStudy:
    """One problem's convergence study: its series per element order and its checks."""

    problem: Problem
    series: tuple[ConvergenceSeries, ...]
    checks: tuple[Check, ...]


@dataclass(frozen=True)
class VerificationStudy:
    """The FEM verification study: one :class:`ProblemStudy` per problem.

    Attributes
    ----------
    problems : tuple of ProblemStudy
    checks : tuple of Check
        Every problem's checks, in order (``verification`` kind).
    """

    problems: tuple[ProblemStudy, ...]

    @property
    def checks(self) -> tuple[Check, ...]:
        return tuple(c for p in self.problems for c in p.checks)


def taut_string_problem() -> Problem:
    """Taut string L = 100 m, rho = 0.5 kg/m, T = 100 N, EA = 1e6 N; modes 1-3."""
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
    case = Case(
        name="verification-taut-string",
        tether=tether,
        tension=UniformTension(value=100.0),
        solver=Solver(modes=3),
    )
    n = np.arange(1, 4)
    return Problem(
        "taut_string",
        "Taut string, fixed ends",
        case,
        "in_plane",
        (0, 1, 2),
        exact.taut_string_omega(n, 100.0, 100.0, 0.5, 1.0e6),
        {1: (16, 32, 64, 128), 2: (8, 16, 32, 64), 3: (4, 8, 16, 32)},
    )


def rotating_free_tip_problem() -> Problem:
    """Rotating tether, free tip, no end mass (Legendre modes), out of plane, k = 3, 5, 7.

    Out of plane omega^2 = Omega^2 k (k+1) / 2 with k odd; k = 1 is the rigid mode
    omega = Omega (reported first), so the compared modes are reported numbers 2-4.
    EA = 1e12 N: the stretch effect ~ rho Omega^2 L^2/(2 EA) = 1e-10.
    """
    spin = 0.2
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e12)
    case = Case(
        name="verification-rotating-free-tip",
        tether=tether,
        tension=RotatingTension(spin_rate=spin, end_mass=0.0, boundary="free"),
        solver=Solver(modes=4),
    )
    omega = exact.rotating_free_tip_omega(4, spin, "out_of_plane")  # k = 1, 3, 5, 7
    return Problem(
        "rotating_free_tip",
        "Rotating tether, free tip (Legendre modes)",
        case,
        "out_of_plane",
        (1, 2, 3),
        omega[1:],
        {1: (16, 32, 64, 128), 2: (8, 16, 32, 64), 3: (4, 8, 16, 32)},
    )


def observed_order(
    dofs: np.ndarray, errors: np.ndarray, floor: float = ERROR_FLOOR, points: int = FIT_POINTS
) -> float:
    """-slope of the least-squares line of log(error) against log(DOFs).

    Fitted through the ``points`` finest meshes whose error is above ``floor`` (the
    asymptotic range; coarser meshes are pre-asymptotic). nan with fewer than 2 points.
    """
    dofs, errors = np.asarray(dofs, dtype=float), np.asarray(errors, dtype=float)
    keep = errors > floor
    d, e = dofs[keep][-points:], errors[keep][-points:]
    if d.size < 2:
        return float("nan")
    slope = np.polyfit(np.log(d), np.log(e), 1)[0]
    return float(-slope)


def converge(problem: Problem) -> list[ConvergenceSeries]:
    """Solve ``problem`` at each order and refinement; one series per order."""
    from fem_tether.fem import solve_modal

    series = []
    for order, element_counts in problem.meshes.items():
        dofs, errors, omega = [], [], None
        for elements in element_counts:
            sol = solve_modal(problem.case, elements=elements, order=order, coriolis=False)
            om = np.asarray(getattr(sol, problem.plane).omega, dtype=float)
            omega = om[list(problem.modes)]
            dofs.append(int(sol.dofs))
            errors.append(float(np.max(np.abs(omega - problem.exact_omega) / problem.exact_omega)))
        d, e = np.array(dofs), np.array(errors)
        series.append(
            ConvergenceSeries(order, np.array(element_counts), d, e, omega, observed_order(d, e))
        )
    return series


def problem_checks(problem: Problem, series: Sequence[ConvergenceSeries]) -> list[Check]:
    """The observed order of each series and the finest mesh of the highest order."""
    out = []
    for s in series:
        base = f"verification.{problem.key}.p{s.order}"
        out.append(
            make_check(
                f"{base}.observed_order",
                "verification",
                s.observed_order,
                2.0 * s.order,
                ORDER_TOLERANCE,
                ceiling=ORDER_TOLERANCE,
                error_model="least-squares slope of log error vs log DOFs over "
                "the mesh sequence (pre-asymptotic and round-off points left "
                "out); an element one order lower shifts 2p by 2, >= 12 %",
            )
        )
    finest = max(series, key=lambda s: s.order)
    for i, (om, ref) in enumerate(zip(finest.omega_finest, problem.exact_omega, strict=True)):
        out.append(
            make_check(
                f"verification.{problem.key}.p{finest.order}.finest.omega_{problem.modes[i] + 1}",
                "verification",
                om,
                ref,
                FINEST_TOLERANCE,
                error_model="discretisation target of the finest mesh of the "
                f"highest order ({FINEST_TOLERANCE:g}; its error "
                "falls as DOFs^-2p, the observed-order checks "
                "above) plus the eigen round-off (< 1e-12 here)",
            )
        )
    return out


def study_problem(problem: Problem) -> ProblemStudy:
    """Converge one problem and check it."""
    series = tuple(converge(problem))
    return ProblemStudy(problem, series, tuple(problem_checks(problem, series)))


def run(problems: Sequence[Problem] | None = None) -> VerificationStudy:
    """The verification study (default: the taut string and the rotating free tip).

    Parameters
    ----------
    problems : sequence of Problem, optional

    Returns
    -------
    VerificationStudy
    """
    if problems is None:
        problems = (taut_string_problem(), rotating_free_tip_problem())
    return VerificationStudy(tuple(study_problem(p) for p in problems))
