"""The theory's range and its a-priori error model (issue 9 item 8, issue 15 item 2).

- the third-order term b3 is right (its sum converges one order faster than the second);
- the perturbation-vs-FEM expected difference is built from the theory's own next orders,
  never from the difference it judges, and the series beyond its range is refused;
- a bending-dominated tether is outside the string theory: exit 2 when asked for, left
  out with a note from the default list.
References: Chebyshev collocation of the string equation (written in this file).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eig

from fem_tether import perturbation as pt
from fem_tether.analyses import perturbation as analysis
from fem_tether.analysis import AnalysisOutput
from fem_tether.cases import parse_case
from fem_tether.checks import Check, NotVerified
from fem_tether.errors import CaseError
from fem_tether.fem import solve_modal
from fem_tether.model import Case, RotatingTension, Solver, Tether
from fem_tether.pipeline import solve_case

LENGTH, RHO, SPIN = 100.0, 0.5, 0.2


def _chebyshev_omega_squared(mu, plane, n_modes, nodes=96):
    """-(T V')' + rho q V = omega^2 rho V, V(0) = V(l) = 0, T of eq. (13): collocation."""
    x = np.cos(np.pi * np.arange(nodes + 1) / nodes)
    c = np.hstack([2.0, np.ones(nodes - 1), 2.0]) * (-1.0) ** np.arange(nodes + 1)
    dx = x[:, None] - x[None, :]
    d = np.outer(c, 1.0 / c) / (dx + np.eye(nodes + 1))
    d = (d - np.diag(d.sum(axis=1))) * 2.0 / LENGTH
    s = (x + 1.0) * LENGTH / 2.0
    end_mass = RHO * LENGTH / mu
    tension = end_mass * LENGTH * SPIN**2 + RHO * SPIN**2 * (LENGTH**2 - s**2) / 2.0
    q = -(SPIN**2) if plane == "in_plane" else 0.0
    a = (-d @ np.diag(tension) @ d + RHO * q * np.eye(nodes + 1))[1:-1, 1:-1]
    w = np.sort(eig(a, RHO * np.eye(nodes - 1))[0].real)
    return w[:n_modes]


def _rotating_case(mu, ea=1e13, modes=5, bending=0.0):
    tether = Tether(LENGTH, RHO, ea, bending_stiffness=bending)
    return Case(
        name="rot",
        tether=tether,
        tension=RotatingTension(SPIN, tether.mass / mu),
        analyses=("modal", "perturbation"),
        solver=Solver(modes=modes),
    )


@pytest.mark.parametrize("plane", pt.PLANES)
def test_third_order_term_converges_one_order_faster(plane):
    """omega^2 (1 + b + b2 + b3) has an error ~ mu^4 (slope 4), and |b3| estimates the
    second order's error to within a factor 1.5 (it is the next term)."""
    mus = np.array([0.02, 0.04, 0.08, 0.16])
    e2, e3, ratio = [], [], []
    for mu in mus:
        case = _rotating_case(mu)
        sol = pt.solve_perturbation(pt.case_problem(case.tether, case.tension, plane), 4)
        exact = _chebyshev_omega_squared(mu, plane, 4)
        third = sol.omega_squared_second + sol.b3 * sol.omega_reference_squared
        e2.append(np.abs(sol.omega_squared_second / exact - 1.0))
        e3.append(np.abs(third / exact - 1.0))
        ratio.append(
            np.abs(sol.omega_squared_second - exact) / np.abs(sol.b3 * sol.omega_reference_squared)
        )
    e3 = np.array(e3)
    for k in range(4):
        slope = np.polyfit(np.log(mus), np.log(e3[:, k]), 1)[0]
        assert abs(slope - 4.0) < 0.15, f"mode {k + 1}: third-order slope {slope:.3f}"
    assert np.all(e3 < np.array(e2))
    assert np.all((np.array(ratio) > 0.67) & (np.array(ratio) < 1.5))


def _checks_with_fem(case, fem_omega):
    sol = pt.solve_perturbation(pt.case_problem(case.tether, case.tension, "in_plane"), 5)
    return analysis._fem_checks(case, "in_plane", sol, np.asarray(fem_omega), 1e-13)


def test_expected_difference_does_not_depend_on_the_difference_it_judges():
    case = _rotating_case(0.5)
    fem = solve_modal(case).in_plane.omega
    good = _checks_with_fem(case, fem)
    shifted = _checks_with_fem(case, fem * 1.003)
    assert [c.tolerance for c in good] == [c.tolerance for c in shifted]
    assert all(isinstance(c, Check) and c.passed for c in good)
    # a 0.3 % error in the FEM frequencies is far outside the second order's expected size
    second = [c for c in shifted if c.name.endswith("second_order")]
    assert second and not any(c.passed for c in second)
    assert all("b3" in c.error_model for c in good)


def test_diverging_series_is_outside_the_theory_range_not_a_loose_tolerance():
    """M_T/M_E = 5: |b3/b2| = 1.25, the terms grow; no tolerance near 1, NotVerified."""
    case = _rotating_case(5.0, ea=1e9)
    out = analysis.run(case, {"modal": AnalysisOutput("modal", {}, data=solve_modal(case))})
    refused = [n for n in out.not_verified if "fem_vs" in n.name]
    assert len(refused) == 2 * 2 * case.solver.modes
    assert all("outside the theory's range" in n.reason for n in refused)
    comparisons = [c for c in out.checks if c.kind == "comparison" and "fem_vs" in c.name]
    assert not comparisons


def _boom(analyses=None, bending=100.0):
    data = {
        "case": {"name": "boom"},
        "tether": {
            "length": 10.0,
            "mass_per_length": 0.5,
            "axial_stiffness": 1.0e7,
            "bending_stiffness": bending,
        },
        "tension": {"model": "rotating", "spin_rate": 0.2, "end_mass": 1.0},
    }
    if analyses is not None:
        data["case"]["analyses"] = analyses
    return data


def test_bending_dominated_boom_asked_for_is_refused_at_validation():
    """EI (pi/l)^2 / T_min = 24.7: the string theory said 0.013 rad/s against the FEM's
    2.74; asked for explicitly it is bad input, with the reason and the key."""
    with pytest.raises(CaseError) as info:
        parse_case(_boom(["modal", "perturbation"]), "boom.toml")
    message = str(info.value)
    assert "boom.toml" in message and "case.analyses" in message
    assert "bending" in message and "24.7" in message


def test_bending_dominated_boom_from_the_default_list_is_left_out_with_a_note():
    case = parse_case(_boom(), "boom.toml")
    assert "perturbation" in case.analyses
    result = solve_case(case)
    assert result.exit_code == 0
    assert "perturbation" not in str(result.results["modal"])
    notes = result.results["notes"]
    assert any("perturbation: left out" in n and "bending" in n for n in notes)


def test_mild_bending_enters_the_expected_difference_and_limits_the_modes():
    """EI small: mode 1 is in range (the bending allowance EI k^2/(2 T_min) is in the
    tolerance); the modes where EI (n pi/l)^2 / T_min exceeds the limit are not compared."""
    mu = 0.5
    end_tension = RHO * LENGTH / mu * LENGTH * SPIN**2
    bending = 0.03 * end_tension / (np.pi / LENGTH) ** 2  # ratio 0.03 n^2
    case = _rotating_case(mu, ea=1e13, modes=3, bending=bending)
    ratio = pt.bending_ratio(case.tether, case.tension, 3)
    np.testing.assert_allclose(ratio, 0.03 * np.arange(1, 4) ** 2, rtol=1e-12)
    out = analysis.run(case, {"modal": AnalysisOutput("modal", {}, data=solve_modal(case))})
    checks = {c.name: c for c in out.checks}
    first = checks["perturbation.in_plane.omega_1.fem_vs_second_order"]
    assert first.passed and "bending" in first.error_model
    assert first.tolerance >= 0.5 * ratio[0]
    refused = {n.name for n in out.not_verified}
    for n in (2, 3):  # 0.12 and 0.27 > 0.1
        assert f"perturbation.in_plane.omega_{n}.fem_vs_first_order" in refused
    assert isinstance(checks["perturbation.in_plane.omega_1.fem_vs_first_order"], Check)


def test_perturbation_without_modal_says_its_numbers_are_not_verified():
    case = Case(
        name="alone",
        tether=Tether(LENGTH, RHO, 1e9),
        tension=RotatingTension(SPIN, 50.0),
        analyses=("perturbation",),
        solver=Solver(modes=3),
    )
    out = analysis.run(case, {})
    names = {n.name for n in out.not_verified}
    assert {
        "modal.in_plane.perturbation.omega",
        "modal.out_of_plane.perturbation_2nd.omega",
    } <= names
    assert all(isinstance(n, NotVerified) for n in out.not_verified)
