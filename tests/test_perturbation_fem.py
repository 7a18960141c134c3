"""Perturbation theory against the nonlinear cable FEM (independent of the theory).

- agreement improving as M_T/M_E -> 0 with the expected order (fitted slopes), in the
  inextensible limit (EA large) so that stretch does not mix into the error;
- node and peak shifts of Figs. 2-4 towards lower tension, from the FEM mode shapes;
- the perturbation analysis plug-in on bundled cases.
"""

from __future__ import annotations

import numpy as np
import pytest

from fem_tether import perturbation as pt
from fem_tether.analyses import perturbation as analysis
from fem_tether.analysis import AnalysisOutput
from fem_tether.cases import load_case
from fem_tether.fem import solve_modal
from fem_tether.model import Case, RotatingTension, Solver, Tether
from fem_tether.resources import cases_dir

LENGTH, RHO, SPIN = 100.0, 0.5, 0.2


def _case(mu, ea=1e13, modes=5):
    tether = Tether(length=LENGTH, mass_per_length=RHO, axial_stiffness=ea)
    model = RotatingTension(spin_rate=SPIN, end_mass=tether.mass / mu)
    return Case(
        name=f"rot-{mu}",
        tether=tether,
        tension=model,
        analyses=("modal", "perturbation"),
        solver=Solver(modes=modes),
    )


@pytest.mark.parametrize("plane", pt.PLANES)
def test_fem_agreement_order_in_inextensible_limit(plane):
    """|omega_pert/omega_FEM - 1| ~ mu^2 (first order), ~ mu^3 (second), EA = 1e13 N."""
    mus = np.array([0.05, 0.1, 0.2, 0.4])
    e1, e2 = [], []
    for mu in mus:
        case = _case(mu)
        fem = getattr(solve_modal(case), plane).omega
        sol = pt.solve_perturbation(pt.case_problem(case.tether, case.tension, plane), 5)
        e1.append(np.abs(sol.omega_first / fem - 1.0))
        e2.append(np.abs(sol.omega_second / fem - 1.0))
    e1, e2 = np.array(e1), np.array(e2)
    for k in range(5):
        s1 = np.polyfit(np.log(mus), np.log(e1[:, k]), 1)[0]
        s2 = np.polyfit(np.log(mus), np.log(e2[:, k]), 1)[0]
        assert abs(s1 - 2.0) < 0.15, f"mode {k + 1}: first-order slope {s1:.3f}"
        assert abs(s2 - 3.0) < 0.2, f"mode {k + 1}: second-order slope {s2:.3f}"
    assert np.all(e2 < e1)


def test_node_and_peak_shift_towards_lower_tension():
    """Figs. 2-4: in the rotating tether the tension falls outward, so the FEM nodes and
    peaks lie beyond those of sin(n pi x/l), towards the tip; first order agrees."""
    case = _case(1.0, modes=3)
    fem = solve_modal(case).in_plane
    sol = pt.solve_perturbation(pt.case_problem(case.tether, case.tension, "in_plane"), 3)
    s = fem.s
    for n in (1, 2, 3):
        w = fem.shapes[n - 1]
        nodes = pt.node_positions(s, w)
        sine_nodes = LENGTH * np.arange(1, n) / n
        assert len(nodes) == n - 1
        assert np.all(nodes > sine_nodes + 0.1), f"mode {n}: nodes {nodes} vs {sine_nodes}"
        first_lobe_peak = pt.peak_position(s, w, 0)
        assert first_lobe_peak > LENGTH / (2 * n) + 0.1
        # the first-order shape shifts the same way (it overestimates the shift by
        # O(mu): ~30 % at mu = 1, see test_first_order_node_shift_error_is_order_mu)
        pert_nodes = pt.node_positions(s, sol.shape(n, s))
        assert np.all(pert_nodes > sine_nodes + 0.1)
    # tension decreases outward (the premise)
    tension = solve_modal(case).equilibrium.tension
    assert np.all(np.diff(tension) < 0)


def test_first_order_node_shift_error_is_order_mu():
    """Relative error of the first-order node shift vs the FEM shrinks like mu."""
    errors = []
    mus = np.array([0.1, 0.2, 0.4])
    for mu in mus:
        case = _case(mu, modes=3)
        fem = solve_modal(case).in_plane
        sol = pt.solve_perturbation(pt.case_problem(case.tether, case.tension, "in_plane"), 3)
        sine_nodes = LENGTH * np.arange(1, 3) / 3
        shift_fem = pt.node_positions(fem.s, fem.shapes[2]) - sine_nodes
        shift_pert = pt.node_positions(fem.s, sol.shape(3, fem.s)) - sine_nodes
        errors.append(np.max(np.abs(shift_pert / shift_fem - 1.0)))
    slope = np.polyfit(np.log(mus), np.log(errors), 1)[0]
    assert abs(slope - 1.0) < 0.25, f"slope {slope:.3f}, expected 1"
    assert errors[0] < 0.06


def _previous(case):
    return {"modal": AnalysisOutput("modal", {}, data=solve_modal(case))}


@pytest.mark.parametrize("name", ["rotating-mass-ratio-0p5", "gravity-gradient-l10-m0p8"])
def test_analysis_on_bundled_case(name):
    case = load_case(cases_dir() / f"{name}.toml")
    out = analysis.run(case, _previous(case))
    n = case.solver.modes
    for plane in pt.PLANES:
        entry = out.results["modal"][plane]
        assert len(entry["perturbation"]["omega"]) == n
        assert len(entry["perturbation_2nd"]["omega"]) == n
        assert np.all(np.diff(entry["perturbation"]["omega"]) > 0)
    names = [c.name for c in out.checks]
    assert len(names) == len(set(names))
    verification = [c for c in out.checks if c.kind == "verification"]
    assert verification and all(c.passed for c in verification)
    comparisons = [c for c in out.checks if c.name.endswith("fem_vs_second_order")]
    assert len(comparisons) == 2 * n and all(c.passed for c in comparisons)
    first = {c.name: c.rel_error for c in out.checks if c.name.endswith("fem_vs_first_order")}
    second = {c.name.replace("second", "first"): c.rel_error for c in comparisons}
    assert all(second[k] < first[k] for k in first)


def test_gravity_stiffness_is_what_the_fem_sees():
    """The FEM includes GM/r^3; the paper's eq. (1) leaves it out: the consistent
    perturbation is much closer to the FEM than the paper's (first mode, both planes)."""
    case = load_case(cases_dir() / "gravity-gradient-l10-m0p8.toml")
    out = analysis.run(case, _previous(case))
    fem = solve_modal(case)
    for plane in pt.PLANES:
        entry = out.results["modal"][plane]
        w_fem = getattr(fem, plane).omega[0]
        consistent = abs(entry["perturbation_2nd"]["omega"][0] / w_fem - 1.0)
        paper = abs(entry["perturbation_paper"]["omega"][0] / w_fem - 1.0)
        assert consistent < 1e-3
        assert paper > 5e-3
        assert paper > 10 * consistent


@pytest.mark.parametrize("plane", pt.PLANES)
def test_ritz_sine_basis_matches_continuum_solver(plane):
    """The sine-basis Rayleigh-Ritz solve (used by the report for the paper's eq. 1 model)
    converges to the independent continuum solver, error ~ basis^-3 (EA -> inf)."""
    from fem_tether.continuum import continuum_modes
    from fem_tether.model import GravityGradientTension

    tether = Tether(length=67780.0, mass_per_length=0.0118, axial_stiffness=1e14)
    model = GravityGradientTension(lower_mass=1000.0, upper_mass=1000.0, lower_radius=6.778e6)
    exact = continuum_modes(tether, model, plane, 4).omega
    problem = pt.case_problem(tether, model, plane)
    errors = [
        np.max(np.abs(np.sqrt(pt.ritz_omega_squared(problem, 4, basis)) / exact - 1.0))
        for basis in (40, 80)
    ]
    assert errors[1] < 3e-8
    rate = np.log(errors[0] / errors[1]) / np.log(2.0)
    assert 2.5 < rate < 3.5, f"observed rate {rate:.2f}"


def test_unstable_reference_is_left_out_not_nan():
    """M_T/M_E = 25 > pi^2: in plane omega_1*^2 of eq. (7) < 0, the theory does not apply."""
    case = _case(25.0, ea=1e9, modes=4)
    out = analysis.run(case, {})
    assert "in_plane" not in out.results["modal"]
    entry = out.results["modal"]["out_of_plane"]["perturbation"]["omega"]
    assert len(entry) == 4 and np.all(np.isfinite(entry))
    assert not [c for c in out.checks if "fem_vs" in c.name]


def test_free_tip_is_outside_the_theory():
    tether = Tether(length=LENGTH, mass_per_length=RHO, axial_stiffness=1e9)
    for model in (
        RotatingTension(SPIN, 20.0, boundary="free"),
        RotatingTension(SPIN, 0.0, boundary="free"),
    ):
        case = Case(name="free", tether=tether, tension=model, solver=Solver(modes=3))
        assert not analysis.applies(case)
        out = analysis.run(case, {})
        assert out.results == {} and out.checks == () and out.data is None
