"""The ``perturbation`` analysis: the paper's Section II theory for one case.

For a rotating (eq. 13) or gravity-gradient (eq. 17) case, per plane:

- ``perturbation``: first order (eqs. 4-12, corrected), the case's transverse
  body-force stiffness q of the contract included (for the rotating tether this is
  exactly the paper's eq. 1; for the gravity gradient it adds GM/r^3);
- ``perturbation_2nd``: with the second-order term (beyond the paper);
- ``perturbation_paper``: first order of the paper's eq. (1) as written (q = -Omega^2
  in plane, 0 out of plane), i.e. without the gravity stiffness (gravity gradient only).

All use the paper's inextensible tension (EA -> inf). Where the reference string of
eq. (7) is unstable (in plane, omega*_n^2 <= 0 when M_T/M_E >= n^2 pi^2) or an order
predicts omega^2 < 0, that plane is left out (the method does not apply), with no checks.
Outside its assumptions the theory is not run: a bending-dominated tether
(EI (pi/l)^2/T_min > ``perturbation.BENDING_LIMIT``) is refused at validation when
'perturbation' is asked for, and left out with a note when it came from the default list.

Checks (every reported number is compared, or listed as not verified with the reason):

- ``verification``: each closed form (eqs. 14, 15, 20, 22, corrected) against the
  quadrature of its defining integrals; tolerance from a round-off model of both sides
  (:func:`_closed_form_checks`);
- ``comparison``: the FEM (``previous["modal"]``) against first and second order, and the
  paper's eq. (1) model against its own Rayleigh-Ritz solution, the tolerance being the
  a-priori expected size of the difference: the theory's next orders from its own terms
  (b2, b3), the stretch 2 max T/EA and the bending the theory leaves out; where the series
  has stopped converging (|b3/b2| > 1/2) they are "outside the theory's range"
  (:func:`_fem_checks`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from fem_tether import perturbation as pt
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import Check, NotVerified, make_check
from fem_tether.errors import CaseError
from fem_tether.model import Case, GravityGradientTension, RotatingTension
from fem_tether.tension import inextensible_tension, lower_force

#: Closed form vs quadrature: tolerance in units of eps times the size of the terms that
#: cancel (round-off model; measured worst 7).
ROUND_OFF_UNITS = 64
_EPS = float(np.finfo(float).eps)
#: Safety factor on the estimated size of the neglected terms.
SAFETY = 3.0
#: Stations of the shape comparison [-] (fraction of the length).
_STATIONS = 201


@dataclass(frozen=True)
class PlanePerturbation:
    """Perturbation results of one plane.

    Attributes
    ----------
    plane : str
    consistent : PerturbationSolution
        With the contract's transverse stiffness (what the FEM solves).
    paper : PerturbationSolution
        The paper's eq. (1) (identical to ``consistent`` for the rotating tether).
    s : ndarray [m]
        Stations of ``shapes``.
    shapes : ndarray
        First-order mode shapes (eq. 4), normalised max |w| = 1, w'(0) > 0.
    fem_omega : ndarray or None [rad/s]
    fem_s : ndarray or None [m]
    fem_shapes : ndarray or None
    """

    plane: str
    consistent: pt.PerturbationSolution
    paper: pt.PerturbationSolution
    s: np.ndarray
    shapes: np.ndarray
    fem_omega: np.ndarray | None = None
    fem_s: np.ndarray | None = None
    fem_shapes: np.ndarray | None = None


@dataclass(frozen=True)
class PerturbationAnalysis:
    """``AnalysisOutput.data`` of the perturbation analysis.

    Attributes
    ----------
    planes : dict of str to PlanePerturbation
    mass_ratio : float [-]
        M_T/M_E (rotating) or M_T/M_1 (gravity gradient).
    rate : float [rad/s]
        Spin or orbit rate used by the (inextensible) theory.
    max_delta : float [-]
        max |delta(x)|, the size of the tension gradient.
    stretch : float [-]
        max T / EA, the size of the stretch effect left out.
    """

    planes: dict
    mass_ratio: float
    rate: float
    max_delta: float
    stretch: float


def _rate(case: Case) -> float:
    model = case.tension
    if isinstance(model, RotatingTension):
        return float(model.spin_rate)
    return float(pt._orbit_rate(case.tether, model))


def _normalised_worst(closed: np.ndarray, quadrature: np.ndarray, magnitude: np.ndarray) -> float:
    """max |closed - quadrature| / magnitude over the entries (the round-off unit)."""
    return float(np.max(np.abs(closed - quadrature) / magnitude))


def _amplitude_scale(
    m: np.ndarray, n: int, closed_magnitude: np.ndarray, delta_magnitude: float
) -> np.ndarray:
    """Round-off scale of a_m (mode n) from both sides [-].

    Closed form: the size of its terms (``closed_magnitude``). Quadrature: a_m =
    T_0 int delta V_m' V_n' / (rho_0 l/2 (lambda*_n - lambda*_m)), whose sum has terms of
    size max|delta| k_m k_n, so its round-off is a few eps times max|delta| m n/|n^2 - m^2|.
    """
    return np.maximum(np.abs(closed_magnitude), delta_magnitude * m * n / np.abs(n**2 - m**2))


def _closed_form_checks(
    case: Case,
    plane: str,
    sol: pt.PerturbationSolution,
    rate: float,
    paper: pt.PerturbationSolution,
) -> list[Check | NotVerified]:
    """Closed forms (eqs. 14, 15, 20, 22, corrected) against quadrature of their integrals.

    Kind: ``verification``. The two sides are not two evaluations of the same formula:
    the quadrature evaluates the defining integrals of eqs. (10a)/(10b) numerically
    (composite Gauss-Legendre of delta V_m' V_n'), the closed forms are those integrals
    done by hand (corrected where the print is wrong); agreement verifies the hand
    derivation for this case's parameters. (Eqs. 10a/10b themselves are verified by the
    tests against exact eigenpairs, ``tests/test_perturbation.py``.)

    Error model: round-off only, on both sides. Each closed form's error is a few eps
    times the size of its terms that cancel (``*_magnitude`` in ``fem_tether.perturbation``;
    for the gravity gradient they carry 1/(1 - c), c = Omega^2 r_1^3/GM, so a heavy lower
    body with 1 - c ~ 1e-7 loosens them by 1e7 without loosening the relative test);
    the quadrature's is a few eps times max|delta| times the integral of the sines; the
    in-plane b_n of the rotating tether is also conditioned by lambda*_n/omega*_n^2
    (omega*_n^2 = lambda*_n - Omega^2 cancels as M_T/M_E -> n^2 pi^2). Tolerance
    ``ROUND_OFF_UNITS`` eps of that scale (measured worst: 7 eps over 500 random
    parameter sets, mu 1e-5..1e3, l/r_1 1e-6..0.1, 1 - c 1e-9..1 of both signs).
    """
    tol = case.tolerances
    checks: list[Check | NotVerified] = []
    model, tether = case.tension, case.tether
    n = sol.modes
    unit = ROUND_OFF_UNITS * _EPS
    if isinstance(model, RotatingTension):
        mu = tether.mass / model.end_mass
        closed_b = pt.rotating_b(n, mu, plane)
        conditioning = 1.0 + sol.string_eigenvalue / np.abs(sol.omega_reference_squared)
        for i, k in enumerate(n):
            checks.append(
                make_check(
                    f"perturbation.{plane}.b_{k}.eq15_vs_quadrature",
                    "verification",
                    closed_b[i],
                    sol.b[i],
                    unit * conditioning[i],
                    tol,
                    error_model=f"round-off of both sides: {ROUND_OFF_UNITS} eps x the "
                    f"conditioning 1 + lambda*_n/|omega*_n^2| = "
                    f"{conditioning[i]:.3g} (omega*_n^2 = lambda*_n - q_0)",
                )
            )
        m = np.arange(1, sol.amplitude.shape[1] + 1)
        worst = 0.0
        for i, k in enumerate(n):
            other = m != k
            closed = pt.rotating_a(m[other], k, mu)
            scale = _amplitude_scale(m[other], k, closed, 0.5 * mu)  # max delta = mu/2
            worst = max(worst, _normalised_worst(closed, sol.amplitude[i, other], scale))
        checks.append(
            make_check(
                f"perturbation.{plane}.a_m.eq14_vs_quadrature",
                "verification",
                worst,
                0.0,
                unit,
                tol,
                scale=1.0,
                error_model=f"max over m, n of |closed - quadrature| / S_mn, S_mn = max(|a_m|, "
                f"max|delta| m n/|n^2 - m^2|) the size of the terms of both sides; "
                f"tolerance {ROUND_OFF_UNITS} eps",
            )
        )
        return checks
    # gravity gradient: eqs. (20) and (22) hold for eq. (17) expanded to O((l/r_1)^2)
    mu = tether.mass / model.lower_mass
    big_l = tether.length / model.lower_radius
    par = pt.gravity_gradient_rate(tether, model, rate)
    c, gap = par.c, par.one_minus_c
    names = [f"perturbation.beta_{k}.eq20_vs_quadrature" for k in n]
    names += ["perturbation.a_m.eq22_vs_quadrature", "perturbation.beta_1.eq20_vs_exact_tension"]
    if abs(gap) <= 4.0 * _EPS:
        reason = (
            f"c = Omega^2 r_1^3/GM = 1 (1 - c = {gap:.3g}, within the round-off of c): "
            "Omega is the circular-orbit rate of M_1 itself, so F_1 = M_1 (GM/r_1^2)"
            "(1 - c) of eq. (18) vanishes; eqs. (17)-(22) expand about T_0 = F_1 and "
            "beta_n, a_m ~ 1/(1 - c) have no finite value (the limit is infinite); "
            "the closed forms are not evaluated"
        )
        return [NotVerified(name, reason) for name in names]
    cubic = pt.solve_perturbation(
        pt.gravity_gradient_cubic_problem(mu, big_l, c, length=tether.length, one_minus_c=gap),
        len(n),
    )
    closed_beta = pt.gravity_gradient_beta(n, mu, big_l, c, gap)
    delta_size = pt.gravity_gradient_cubic_magnitude(mu, big_l, c, gap)
    beta_size = np.maximum(pt.gravity_gradient_beta_magnitude(n, mu, big_l, c, gap), delta_size)
    for i in range(len(n)):
        checks.append(
            make_check(
                names[i],
                "verification",
                closed_beta[i],
                cubic.beta[i],
                unit,
                tol,
                scale=float(beta_size[i]),
                error_model=f"round-off of both sides: {ROUND_OFF_UNITS} eps of the size of the "
                f"terms that cancel (scale), which carries 1/|1 - c| = "
                f"{1.0 / abs(gap):.3g}",
            )
        )
    f_1 = lower_force(model, rate)  # eq. (18)
    kw = dict(
        gm=model.gm,
        tether_mass=tether.mass,
        lower_force=f_1,
        length=tether.length,
        lower_radius=model.lower_radius,
        rate=rate,
    )
    m = np.arange(1, cubic.amplitude.shape[1] + 1)
    worst = 0.0
    # a_m depends on delta only (not on T_0, rho_0), so the dimensionless cubic problem's
    # a_m are compared with eq. (22) evaluated with the case's F_1 (eq. 18) and Omega
    for i, k in enumerate(n):
        other = m != k
        integral = pt.gravity_gradient_amplitude_integral(m[other], k, **kw)
        closed = pt.gravity_gradient_a(m[other], k, integral, tether.length)
        size = pt.gravity_gradient_a(
            m[other],
            k,
            pt.gravity_gradient_amplitude_integral_magnitude(m[other], k, **kw),
            tether.length,
        )
        scale = _amplitude_scale(m[other], k, size, delta_size)
        worst = max(worst, _normalised_worst(closed, cubic.amplitude[i, other], scale))
    checks.append(
        make_check(
            names[-2],
            "verification",
            worst,
            0.0,
            unit,
            tol,
            scale=1.0,
            error_model=f"max over m, n of |closed - quadrature| / S_mn, S_mn the size of the "
            f"terms of both sides (eq. 22's first group cancels to mu/l from terms "
            f"~ mu/(l |1 - c|), 1/|1 - c| = {1.0 / abs(gap):.3g}); tolerance "
            f"{ROUND_OFF_UNITS} eps",
        )
    )
    # truncation of eq. (17) behind eqs. (20)/(22): comparison with an a-priori bound.
    # beta_n is a weighted mean of delta (weights 2 cos^2(n pi xi) >= 0), so it moves by at
    # most max|delta change|: the dropped tail of 1/r_1 - 1/r, -mu/(1 - c) L^3 xi^4/(1 + L xi)
    # (at most mu L^3/|1 - c|), plus, at a rate other than eq. (16)'s, the holding force H on
    # M_1 (T_0 = T(r_1) = F_1 + H instead of F_1: delta changes by H/(F_1 + H) of itself).
    # Out of plane ``paper`` is the exact-tension problem with the paper's q = 0.
    holding = paper.problem.reference.tension - f_1
    bound = abs(mu / gap) * big_l**3 + abs(holding / paper.problem.reference.tension) * delta_size
    checks.append(
        make_check(
            names[-1],
            "comparison",
            closed_beta[0],
            paper.beta[0],
            bound / delta_size + unit,
            tol,
            scale=delta_size,
            error_model="a-priori bound on beta_1 from the dropped terms of eq. (17): the tail "
            "mu L^3/|1 - c| of the expansion in x/r_1 and the holding force "
            f"H/T(r_1) = {holding / paper.problem.reference.tension:.3g} at this rate "
            "(beta is a weighted mean of delta); scale: max|delta|",
        )
    )
    return checks


#: The series is taken as converging while each order is at most half the previous one
#: (|b3/b2| <= 1/2); beyond, its comparisons are "outside the theory's range".
SERIES_RATIO_LIMIT = 0.5


def _fem_checks(
    case: Case, plane: str, sol: pt.PerturbationSolution, fem_omega: np.ndarray, stretch: float
) -> list[Check | NotVerified]:
    """First and second order against the FEM, with an a-priori expected difference.

    Kind ``comparison``: the theory is approximate. Expected size (never the difference
    itself): the theory's next order, from its own terms -- the first order misses
    b2 + b3 + ..., the second b3 + ..., with b3 the third-order term and the tail summed as
    geometric with the ratio r = |b3/b2| (measured on the bundled cases: the actual error
    is 0.77-0.98 of the next term) -- times SAFETY, plus what the theory leaves out: the
    stretch (inextensible theory against the stretched FEM, 2 max T/EA) and bending (the
    FEM includes EI; it raises omega_n by 0..EI (n pi/l)^2/(2 T_min)). Where r > 1/2 the
    terms no longer fall and the series is outside its range: NotVerified with the reason.
    The reported ``b`` values are omega^2/omega*^2 - 1 of the same numbers.
    """
    tol = case.tolerances
    checks: list[Check | NotVerified] = []
    first, second = sol.omega_first, sol.omega_second
    reference_sq = sol.omega_reference_squared
    bending = pt.bending_ratio(case.tether, case.tension, sol.modes.size)
    ratio = sol.next_order_ratio()
    for i, k in enumerate(sol.modes):
        names = (
            f"perturbation.{plane}.omega_{k}.fem_vs_first_order",
            f"perturbation.{plane}.omega_{k}.fem_vs_second_order",
        )
        reason = None
        if i >= len(fem_omega) or fem_omega[i] == 0.0:
            reason = "no FEM frequency of this mode to compare with (rigid or not computed)"
        elif not (np.isfinite(first[i]) and np.isfinite(second[i])) or reference_sq[i] <= 0.0:
            continue  # not reported (the method does not apply to this plane or mode)
        elif sol.b3 is None:
            reason = "no third-order estimate (mass gradient eps != 0): no error model"
        elif bending[i] > pt.BENDING_LIMIT:
            reason = (
                f"outside the string theory's range: bending against tension stiffness "
                f"EI (n pi/l)^2/T_min = {bending[i]:.3g} > {pt.BENDING_LIMIT:g}"
            )
        elif not ratio[i] <= SERIES_RATIO_LIMIT and not (sol.b2[i] == 0.0 == sol.b3[i]):
            reason = (
                f"outside the theory's range: the third-order term is {ratio[i]:.3g} x "
                f"the second (above {SERIES_RATIO_LIMIT:g}), the series in the tension "
                "gradient does not converge fast enough to bound its error"
            )
        if reason is not None:
            checks += [NotVerified(name, reason) for name in names]
            continue
        r = 0.0 if sol.b2[i] == 0.0 else float(ratio[i])
        next_2 = abs(sol.b2[i]) * reference_sq[i]
        tail_3 = abs(sol.b3[i]) * reference_sq[i] / (1.0 - r)
        errors = ((next_2 + tail_3) / (2.0 * first[i] ** 2), tail_3 / (2.0 * second[i] ** 2))
        known = 2.0 * stretch + 0.5 * bending[i]
        for name, value, error, order in zip(
            names, (first[i], second[i]), errors, ("b2 + b3/(1 - r)", "b3/(1 - r)"), strict=True
        ):
            checks.append(
                make_check(
                    name,
                    "comparison",
                    value,
                    fem_omega[i],
                    SAFETY * error + known,
                    tol,
                    error_model=f"{SAFETY:g} x the next orders {order} (r = |b3/b2| = {r:.3g}) "
                    f"= {error:.3g} in omega, + stretch 2 max T/EA = "
                    f"{2.0 * stretch:.3g} + bending EI k^2/(2 T_min) = "
                    f"{0.5 * bending[i]:.3g}",
                )
            )
    return checks


#: Sine-basis sizes of the Rayleigh-Ritz solution of the paper's eq. (1) model; its error
#: falls ~ basis^-3, so the finer one's error is below |difference| / 7.
RITZ_BASES = (48, 96)


def _paper_checks(
    case: Case, plane: str, paper: pt.PerturbationSolution
) -> list[Check | NotVerified]:
    """``perturbation_paper`` (eq. 1 as written, no gravity stiffness) against the
    Rayleigh-Ritz solution of that same model in the sine basis (all orders, converged).

    Comparison; expected size: the first order's next orders (b2 + b3/(1 - r), as in
    :func:`_fem_checks`) times SAFETY plus the Ritz solution's own truncation, estimated
    from two basis sizes with its basis^-3 law (a solver's own estimate). Both sides are
    inextensible, so no stretch enters.
    """
    tol = case.tolerances
    n_modes = paper.modes.size
    coarse, fine = (pt.ritz_omega_squared(paper.problem, n_modes, b) for b in RITZ_BASES)
    truncation = np.abs(fine - coarse) / 7.0 / (2.0 * np.abs(fine))
    ratio = paper.next_order_ratio()
    out: list[Check | NotVerified] = []
    for i, k in enumerate(paper.modes):
        name = f"perturbation.{plane}.omega_{k}.paper_first_order_vs_eq1_ritz"
        first = paper.omega_first[i]
        if not np.isfinite(first) or fine[i] <= 0.0:
            continue
        if paper.b3 is None or not (ratio[i] <= SERIES_RATIO_LIMIT):
            out.append(
                NotVerified(
                    name,
                    "outside the theory's range: the third-order term "
                    f"is {ratio[i]:.3g} x the second",
                )
            )
            continue
        r = float(ratio[i]) if paper.b2[i] != 0.0 else 0.0
        w2 = paper.omega_reference_squared[i]
        error = (abs(paper.b2[i]) * w2 + abs(paper.b3[i]) * w2 / (1.0 - r)) / (2.0 * first**2)
        out.append(
            make_check(
                name,
                "comparison",
                first,
                float(np.sqrt(fine[i])),
                SAFETY * error + truncation[i],
                tol,
                error_model=f"{SAFETY:g} x the next orders b2 + b3/(1 - r) (r = {r:.3g}) = "
                f"{error:.3g} + the Ritz truncation {truncation[i]:.2g} (bases "
                f"{RITZ_BASES[0]}, {RITZ_BASES[1]}, error ~ basis^-3)",
            )
        )
    return out


def _fem_modes(previous: Mapping[str, Any], plane: str):
    modal = previous.get("modal")
    data = getattr(modal, "data", None)
    modes = getattr(data, plane, None)
    if modes is None:
        return None, None, None
    return (
        np.asarray(modes.omega, dtype=float),
        np.asarray(modes.s, dtype=float),
        np.asarray(modes.shapes, dtype=float),
    )


def _fragment(sol: pt.PerturbationSolution, second: bool) -> dict:
    omega = sol.omega_second if second else sol.omega_first
    return {
        "omega": [float(w) for w in omega],
        "b": [float(v) for v in (sol.b + sol.b2 if second else sol.b)],
    }


def applies(case: Case) -> bool:
    """Whether the paper's perturbation theory describes the case.

    It expands about a string held at both ends: rotating tethers with an end mass
    M_E > 0 and ``boundary = "fixed"``, and gravity-gradient tethers (both ends held).
    """
    model = case.tension
    if isinstance(model, RotatingTension):
        return model.end_mass > 0.0 and model.boundary == "fixed"
    return isinstance(model, GravityGradientTension) and model.boundary == "fixed"


def run(case: Case, previous: Mapping[str, AnalysisOutput]) -> AnalysisOutput:
    """Perturbation theory of the case, compared with the FEM when it ran first.

    A rotating tether with a free tip (or no end mass) is outside the theory
    (:func:`applies`): the output is then empty (no results, no checks, ``data`` None).

    Raises
    ------
    CaseError
        The case is neither a rotating nor a gravity-gradient tether.
    """
    model = case.tension
    if not isinstance(model, RotatingTension | GravityGradientTension):
        raise CaseError(
            f"{case.source or case.name}: analyses: 'perturbation' applies to the "
            f"rotating and gravity_gradient tension models, not {model.model!r}"
        )
    start = time.perf_counter()
    outside = (
        pt.bending_outside_range(case.tether, model, case.solver.modes) if applies(case) else None
    )
    if outside is not None:
        # asked for explicitly, such a case is refused at validation (fem_tether.cases);
        # from the default list it is left out here, with the reason
        return AnalysisOutput(
            name="perturbation",
            results={},
            checks=(),
            timing=time.perf_counter() - start,
            data=None,
            notes=(f"left out: {outside}",),
        )
    if not applies(case):
        # the paper's reference (a string held at both ends, T_0 = M_E L Omega^2) does not
        # exist for a free tip: the method is left out (contract), nothing is reported
        return AnalysisOutput(
            name="perturbation",
            results={},
            checks=(),
            timing=time.perf_counter() - start,
            data=None,
        )
    if not case.tether.uniform:
        return _run_profile(case, previous, start)
    n_modes = case.solver.modes
    rate = _rate(case)
    tether = case.tether
    x = np.linspace(0.0, tether.length, _STATIONS)
    stations = np.linspace(0.0, tether.length, 2001)
    if isinstance(model, GravityGradientTension):
        t_inext = pt.gravity_gradient_tension(tether, model, stations, rate)
    else:
        t_inext = inextensible_tension(tether, model, stations, rate=rate)
    stretch = float(np.max(np.abs(t_inext)) / tether.axial_stiffness)
    mass_ratio = tether.mass / (
        model.end_mass if isinstance(model, RotatingTension) else model.lower_mass
    )
    results: dict = {"modal": {}}
    checks: list[Check] = []
    planes = {}
    max_delta = 0.0
    for plane in pt.PLANES:
        problem = pt.case_problem(tether, model, plane, gravity_stiffness=True)
        consistent = pt.solve_perturbation(problem, n_modes)
        if isinstance(model, GravityGradientTension):
            paper = pt.solve_perturbation(
                pt.case_problem(tether, model, plane, gravity_stiffness=False), n_modes
            )
        else:
            paper = consistent
        max_delta = max(max_delta, float(np.max(np.abs(problem.tension_gradient(stations)))))
        shapes = np.array([pt.normalise_shape(x, consistent.shape(k, x)) for k in consistent.modes])
        fem_omega, fem_s, fem_shapes = _fem_modes(previous, plane)
        planes[plane] = PlanePerturbation(
            plane, consistent, paper, x, shapes, fem_omega, fem_s, fem_shapes
        )
        entry = {}
        if np.all(consistent.omega_reference_squared > 0.0):
            entry = {
                key: _fragment(sol, second)
                for key, sol, second in (
                    ("perturbation", consistent, False),
                    ("perturbation_2nd", consistent, True),
                    ("perturbation_paper", paper, False),
                )
                if (key != "perturbation_paper" or paper is not consistent)
            }
            entry = {k: v for k, v in entry.items() if np.all(np.isfinite(v["omega"]))}
        if entry:
            results["modal"][plane] = entry
        if isinstance(model, RotatingTension) or plane == "out_of_plane":
            checks += _closed_form_checks(case, plane, consistent, rate, paper)
    for plane, data in planes.items():
        reported = plane in results["modal"]
        if data.fem_omega is not None:
            checks += _fem_checks(case, plane, data.consistent, data.fem_omega, stretch)
        elif reported:
            checks += [
                NotVerified(
                    f"modal.{plane}.{key}.omega",
                    "no FEM frequencies in this run (analysis 'modal' not run "
                    "before 'perturbation'): nothing to compare the theory with",
                )
                for key in ("perturbation", "perturbation_2nd")
            ]
        if (
            reported
            and data.paper is not data.consistent
            and "perturbation_paper" in results["modal"][plane]
        ):
            checks += _paper_checks(case, plane, data.paper)
    timing = time.perf_counter() - start
    data = PerturbationAnalysis(
        planes=planes, mass_ratio=float(mass_ratio), rate=rate, max_delta=max_delta, stretch=stretch
    )
    return AnalysisOutput(
        name="perturbation", results=results, checks=tuple(checks), timing=timing, data=data
    )


#: Sine modes in the sums of a non-uniform tether's perturbation series: a section end
#: or a mass makes K1_mn fall only like 1/m, so the basis is larger than the uniform one's.
PROFILE_BASIS = 200


def _run_profile(
    case: Case, previous: Mapping[str, AnalysisOutput], start: float
) -> AnalysisOutput:
    """A tether with sections, tapers, EA(s) or point masses: the general theory (eqs.
    2-12, first and second order) with its actual delta(s) and eps(s) about the uniform
    mean (``perturbation.profile_problem``), compared mode by mode with the FEM.

    The problem is written on the stretched equilibrium with p = T/(1 + T/EA), the
    equation the FEM solves, so the stretch does not enter the expected difference; the
    third-order term (the next order's size) comes from the same truncated pencil
    (``solve_perturbation(numeric_third_order=True)``). The closed forms of eqs. 14-22 and
    the paper's eq. (1) model are those of a uniform tether: not reported here.
    """
    from fem_tether.tension import equilibrium

    model, tether = case.tension, case.tether
    n_modes = case.solver.modes
    eq = equilibrium(tether, model)
    stations = np.linspace(0.0, tether.length, 2001)
    x = np.linspace(0.0, tether.length, _STATIONS)
    stretch = float(np.max(np.abs(eq.tension_at(stations))) / tether.axial_stiffness)
    end = model.end_mass if isinstance(model, RotatingTension) else model.lower_mass
    mass_ratio = sum(sec.mass for sec in _sections(tether)) / end
    results: dict = {"modal": {}}
    checks: list[Check | NotVerified] = []
    planes = {}
    max_delta = 0.0
    for plane in pt.PLANES:
        problem = pt.profile_problem(tether, model, plane, eq)
        sol = pt.solve_perturbation(
            problem, n_modes, basis=max(PROFILE_BASIS, 4 * n_modes), numeric_third_order=True
        )
        max_delta = max(max_delta, float(np.max(np.abs(problem.tension_gradient(stations[1:-1])))))
        shapes = np.array([pt.normalise_shape(x, sol.shape(k, x)) for k in sol.modes])
        fem_omega, fem_s, fem_shapes = _fem_modes(previous, plane)
        planes[plane] = PlanePerturbation(plane, sol, sol, x, shapes, fem_omega, fem_s, fem_shapes)
        entry = {}
        if np.all(sol.omega_reference_squared > 0.0):
            entry = {
                key: _fragment(sol, second)
                for key, second in (("perturbation", False), ("perturbation_2nd", True))
            }
            entry = {k: v for k, v in entry.items() if np.all(np.isfinite(v["omega"]))}
        if entry:
            results["modal"][plane] = entry
            if fem_omega is not None:
                # the same stretched equation as the FEM: no stretch term (0)
                checks += _series_range(plane, sol, _fem_checks(case, plane, sol, fem_omega, 0.0))
            else:
                checks += [
                    NotVerified(
                        f"modal.{plane}.{key}.omega",
                        "no FEM frequencies in this run (analysis 'modal' "
                        "not run before 'perturbation')",
                    )
                    for key in ("perturbation", "perturbation_2nd")
                ]
    data = PerturbationAnalysis(
        planes=planes,
        mass_ratio=float(mass_ratio),
        rate=eq.rate,
        max_delta=max_delta,
        stretch=stretch,
    )
    return AnalysisOutput(
        name="perturbation",
        results=results,
        checks=tuple(checks),
        timing=time.perf_counter() - start,
        data=data,
    )


#: Largest gradient max(|delta|, |eps|) the series in the gradients is taken to bound
#: (beyond, the terms b1, b2, b3 of the bundled 2:1 taper, delta up to 0.85, do not fall
#: geometrically: the remainder after second order is 5x b3).
GRADIENT_LIMIT = 0.5


def _series_range(
    plane: str, sol: pt.PerturbationSolution, checks: list[Check | NotVerified]
) -> list[Check | NotVerified]:
    """A non-uniform tether's gradients need not be small (a 2:1 taper gives delta ~ 1):
    where max(|delta|, |eps|) > GRADIENT_LIMIT the geometric tail of :func:`_fem_checks`
    does not bound the series, and the comparisons are outside the theory's range
    (NotVerified with the size)."""
    problem = sol.problem
    s = np.linspace(0.0, problem.reference.length, 2001)[1:-1]
    size = max(
        float(np.max(np.abs(problem.tension_gradient(s)))),
        float(np.max(np.abs(problem.mass_gradient(s)))),
    )
    if size <= GRADIENT_LIMIT:
        return checks
    return [
        NotVerified(
            check.name,
            (
                f"outside the theory's range: the gradients max(|delta|, |eps|) = {size:.2g} of "
                f"this tether exceed {GRADIENT_LIMIT:g}, the series in them has no error bound"
            ),
        )
        if isinstance(check, Check)
        else check
        for check in checks
    ]


def _sections(tether):
    from fem_tether.profile import sections_of

    return sections_of(tether)
