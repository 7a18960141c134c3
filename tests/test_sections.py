"""Non-uniform tethers: sections, linear tapers and point masses on a taut string.

References are exact and independent of the FEM: the two-section / point-mass frequency
equation p k_1 cot(k_1 a) + p k_2 cot(k_2 b) = M omega^2 (derived by hand here, not the
transfer-matrix code), a shooting solve of (p w')' + rho(s) omega^2 w = 0 by scipy's
DOP853 for the Airy (linear taper) path, and the uniform string's closed form.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import fem_tether as ft
from fem_tether import exact
from fem_tether.fem.solve import solve_modal

T, EA = 100.0, 1e6
P = T / (1.0 + T / EA)  # tension per unit unstretched slope


def _mapping(sections, point_masses=(), tension=None, **tether):
    data = {
        "case": {"name": "sectioned"},
        "tether": {"axial_stiffness": EA, **tether, "sections": [dict(s) for s in sections]},
        "tension": tension or {"model": "uniform", "value": T},
    }
    if point_masses:
        data["tether"]["point_masses"] = [dict(m) for m in point_masses]
    return data


TWO = [{"length": 60.0, "mass_per_length": 0.5}, {"length": 40.0, "mass_per_length": 2.0}]


def _two_section_equation(omega, mass):
    """p k1 cos(k1 a) sin(k2 b) + p k2 sin(k1 a) cos(k2 b) - M w^2 sin sin (no poles)."""
    k1, k2 = omega * np.sqrt(0.5 / P), omega * np.sqrt(2.0 / P)
    s1, c1 = np.sin(k1 * 60.0), np.cos(k1 * 60.0)
    s2, c2 = np.sin(k2 * 40.0), np.cos(k2 * 40.0)
    return P * k1 * c1 * s2 + P * k2 * s1 * c2 - mass * omega**2 * s1 * s2


def _roots(function, count, upper):
    grid = np.linspace(1e-6, upper, 20001)
    values = function(grid)
    brackets = np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0][:count]
    return np.array([brentq(function, grid[i], grid[i + 1], xtol=1e-15) for i in brackets])


@pytest.mark.parametrize("mass", [0.0, 3.0])
def test_transfer_matrix_roots_are_the_two_section_equation(mass):
    reference = _roots(lambda w: _two_section_equation(w, mass), 6, 3.0)
    got = exact.sectioned_string_omega(
        6, P, [(60.0, 0.5, 0.5), (40.0, 2.0, 2.0)], [(60.0, mass)] if mass else ()
    )
    assert_allclose(got, reference, rtol=1e-13)


def test_uniform_sections_give_the_taut_string():
    got = exact.sectioned_string_omega(5, P, [(30.0, 0.5, 0.5), (70.0, 0.5, 0.5)])
    assert_allclose(got, exact.taut_string_omega(np.arange(1, 6), 100.0, T, 0.5, EA), rtol=1e-14)


def _shoot(omega, rho0, rho1, length):
    def rhs(s, y):
        rho = rho0 + (rho1 - rho0) * s / length
        return [y[1] / P, -rho * omega**2 * y[0]]

    sol = solve_ivp(rhs, (0.0, length), [0.0, 1.0], method="DOP853", rtol=1e-13, atol=1e-16)
    return sol.y[0, -1]


def test_airy_taper_against_a_shooting_solve():
    got = exact.sectioned_string_omega(3, P, [(100.0, 0.5, 1.5)])
    for w in got:
        reference = brentq(_shoot, 0.999 * w, 1.001 * w, args=(0.5, 1.5, 100.0), xtol=1e-14)
        assert_allclose(w, reference, rtol=1e-10)


def test_fem_two_sections_and_masses_match_exact_in_both_planes():
    masses = [{"position": 25.0, "mass": 1.0}, {"position": 60.0, "mass": 3.0}]
    sections = [TWO[0], {**TWO[1], "mass_per_length_end": 1.0}]
    case = ft.load_case(_mapping(sections, masses))
    reference = exact.sectioned_string_omega(
        4, P, [(60.0, 0.5, 0.5), (40.0, 2.0, 1.0)], [(25.0, 1.0), (60.0, 3.0)]
    )
    sol = solve_modal(case, n_modes=4)
    assert_allclose(sol.in_plane.omega, reference, rtol=1e-8)
    assert_allclose(sol.out_of_plane.omega, reference, rtol=1e-8)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_fem_keeps_order_2p_with_jumps_on_element_boundaries(order):
    masses = [{"position": 25.0, "mass": 1.0}, {"position": 60.0, "mass": 3.0}]
    sections = [TWO[0], {**TWO[1], "mass_per_length_end": 1.0}]
    case = ft.load_case(_mapping(sections, masses))
    reference = exact.sectioned_string_omega(
        3, P, [(60.0, 0.5, 0.5), (40.0, 2.0, 1.0)], [(25.0, 1.0), (60.0, 3.0)]
    )[2]
    counts = (8, 16, 32, 64) if order < 3 else (6, 12, 24)
    errors = [
        abs(
            solve_modal(case, elements=n, order=order, n_modes=3).in_plane.omega[2] / reference
            - 1.0
        )
        for n in counts
    ]
    rate = -np.polyfit(np.log(counts), np.log(errors), 1)[0]
    assert abs(rate - 2 * order) < 0.35, f"observed rate {rate:.3f}, expected {2 * order}"


@pytest.mark.parametrize(
    "name, label",
    [
        ("two-section-taut-string", "vs_exact"),
        ("climber-on-taut-string", "vs_exact"),
        ("climber-on-rotating-tether", "vs_piecewise"),
    ],
)
def test_bundled_sectioned_cases_pass(name, label):
    # the FEM's checks (the opt-in Exudyn checks of the bundled cases: test_exudyn_sections)
    case = ft.load_case(name)
    result = ft.solve_case(dataclasses.replace(case, analyses=("modal",)))
    assert result.solved and result.passed, result.message
    names = [c.name for c in result.checks if c.kind == "verification"]
    assert f"modal.in_plane.fem.omega_1.{label}" in names
    assert f"modal.out_of_plane.fem.omega_6.{label}" in names


# --------------------------------------------------------------------------- bad input
def _problems(data):
    with pytest.raises(ft.CaseError) as info:
        ft.load_case(data)
    return "\n".join(info.value.problems)


def test_sections_with_tether_length_and_mass_name_both():
    text = _problems(_mapping(TWO, length=100.0, mass_per_length=0.5))
    assert "tether.length = 100.0" in text and "tether.mass_per_length = 0.5" in text


@pytest.mark.parametrize("position", [0.0, 100.0, 150.0, -1.0])
def test_point_mass_at_an_end_or_outside(position):
    text = _problems(_mapping(TWO, [{"position": position, "mass": 1.0}]))
    assert f"tether.point_masses[0].position = {position}" in text
    assert "0 < position < L = 100 [m]" in text


def test_section_of_zero_length():
    text = _problems(_mapping([{"length": 0.0, "mass_per_length": 0.5}, TWO[1]]))
    assert "tether.sections[0].length = 0.0: expected > 0 [m]" in text


def test_end_value_without_its_start():
    sections = [{**TWO[0], "axial_stiffness_end": 2e6}, TWO[1]]
    text = _problems(_mapping(sections))
    assert "tether.sections[0].axial_stiffness_end = 2000000.0" in text
    assert "needs tether.sections[0].axial_stiffness" in text


def test_unknown_section_key_and_mass_without_mass():
    text = _problems(_mapping([{**TWO[0], "density": 1.0}, TWO[1]], [{"position": 10.0}]))
    assert "tether.sections[0].density = 1.0: unknown key" in text
    assert "tether.point_masses[0].mass: missing required key" in text


@pytest.mark.parametrize(
    "tension",
    [
        {"model": "uniform", "value": T, "boundary": "free", "end_mass": 1.0},
        {"model": "rotating", "spin_rate": 1.0, "end_mass": 10.0, "boundary": "free"},
    ],
)
def test_free_ends_are_refused_naming_the_key(tension):
    text = _problems(_mapping(TWO, tension=tension))
    assert "[[tether.sections]]: not supported with tension.model" in text
    assert "boundary = 'free'" in text


def test_bending_is_taken_by_modal_and_refused_for_the_perturbation_theory():
    """EI per section: the FEM's Hermite beam and Exudyn take it; the string perturbation
    theory has no EI: refused when asked for, left out of the default with a note."""
    bent = [{**TWO[0], "axial_stiffness": 2e6}, {**TWO[1], "bending_stiffness": 5.0}]
    assert ft.load_case(_mapping(bent, bending_stiffness=1.0)).analyses == ("modal",)
    rotating = {"model": "rotating", "spin_rate": 0.1, "end_mass": 10.0}
    asked = _mapping(bent, tension=rotating)
    asked["case"]["analyses"] = ["modal", "perturbation"]
    text = _problems(asked)
    assert "not supported with bending_stiffness > 0 and case.analyses ['perturbation']" in text
    default = ft.load_case(_mapping(bent, tension=rotating))
    assert default.analyses == ("modal",)
    assert any("with bending_stiffness > 0" in note for note in default.notes)
    assert ft.load_case(_mapping([{**TWO[0], "axial_stiffness": 2e6}, TWO[1]])).analyses == (
        "modal",
    )


# a soft first section (T/EA = 0.1) spliced to a stiff one: p jumps with EA
SOFT = [
    {"length": 60.0, "mass_per_length": 0.5, "axial_stiffness": 1e3},
    {"length": 40.0, "mass_per_length": 2.0, "axial_stiffness": 1e6},
]


def _two_stiffness_equation(omega):
    """p1 k1 cos(k1 a) sin(k2 b) + p2 k2 sin(k1 a) cos(k2 b) = 0, p_i = T/(1 + T/EA_i),
    k_i = omega sqrt(rho_i / p_i): w and p w' continuous at the splice (by hand)."""
    p1, p2 = T / (1.0 + T / 1e3), T / (1.0 + T / 1e6)
    k1, k2 = omega * np.sqrt(0.5 / p1), omega * np.sqrt(2.0 / p2)
    return p1 * k1 * np.cos(k1 * 60.0) * np.sin(k2 * 40.0) + p2 * k2 * np.sin(k1 * 60.0) * np.cos(
        k2 * 40.0
    )


def test_section_axial_stiffness_against_the_hand_equation():
    reference = _roots(_two_stiffness_equation, 6, 3.0)
    p = [T / (1.0 + T / 1e3), T / (1.0 + T / 1e6)]
    got = exact.sectioned_string_omega(6, p, [(60.0, 0.5, 0.5), (40.0, 2.0, 2.0)])
    assert_allclose(got, reference, rtol=1e-13)
    result = ft.solve_case(ft.load_case(_mapping(SOFT)))
    assert result.solved and result.passed, result.message
    assert_allclose(result.modal.in_plane.omega[:6], reference, rtol=1e-8)
    # the supports sit T int ds/EA apart, so the FEM's tension stays T in both sections;
    # error model: the statics' Newton tolerance 1e-12 on u (~6 m, the soft section's
    # stretch) read through the stiff section's strain 1e-4 over ~4 m elements
    assert_allclose(result.modal.equilibrium.tension, T, rtol=1e-12 * 6.0 / (4.0 * 1e-4))


def test_tapered_axial_stiffness_string_matches_collocation():
    """EA linear 1e3 -> 4e3 along the first section: the support offset T int ds/EA is
    the log integral; p(s) has no closed form, the piecewise collocation (EA(s) of its own)
    is the reference."""
    from fem_tether.piecewise import piecewise_modes
    from fem_tether.tension import equilibrium

    case = ft.load_case(_mapping([{**SOFT[0], "axial_stiffness_end": 4e3}, SOFT[1]]))
    # a wrong support offset (L T / EA of [tether]) would change T by ~10 %, and the
    # frequencies with it; the tension sampled between Gauss points carries the axial
    # polynomial's error (u' = T/EA(s) is rational), so the frequencies are what is checked
    sol = solve_modal(case, n_modes=6, coriolis=False)
    eq = equilibrium(case.tether, case.tension)
    reference = piecewise_modes(case.tether, case.tension, eq, "in_plane", 4).omega
    assert_allclose(sol.in_plane.omega[:4], reference, rtol=1e-8)


ROTATING = {"model": "rotating", "spin_rate": 0.01, "end_mass": 1000.0}
TAPERED = [
    {"length": 12000.0, "mass_per_length": 2.0, "mass_per_length_end": 1.0},
    {"length": 8000.0, "mass_per_length": 1.0, "mass_per_length_end": 0.5},
]
SPLICE = [{"position": 12000.0, "mass": 200.0}]


ORBITING = {
    "model": "gravity_gradient",
    "lower_mass": 1e5,
    "upper_mass": 518.0,
    "lower_radius": 6.671e6,
}


def test_perturbation_takes_sections_and_the_others_are_refused_when_asked():
    case = ft.load_case(_mapping(TAPERED, SPLICE, tension=ROTATING))
    assert case.analyses == ("modal", "perturbation")
    # exudyn (opt-in) takes a rotating and an orbiting non-uniform tether
    for tension in (ROTATING, ORBITING):
        data = _mapping(TAPERED, SPLICE, tension=tension)
        data["case"]["analyses"] = ["modal", "exudyn"]
        assert ft.load_case(data).analyses == ("modal", "exudyn")
    data = _mapping(TAPERED, SPLICE, tension=ROTATING)
    data["case"]["analyses"] = ["modal", "transient"]
    assert "case.analyses ['transient']" in _problems(data)


def _two_section_perturbation(jump):
    from fem_tether import perturbation as pt
    from fem_tether.tension import equilibrium

    r1, r2 = 1.0 - jump, 1.0 + jump
    case = ft.load_case(
        _mapping([{"length": 60.0, "mass_per_length": r1}, {"length": 40.0, "mass_per_length": r2}])
    )
    eq = equilibrium(case.tether, case.tension)
    problem = pt.profile_problem(case.tether, case.tension, "in_plane", eq)
    sol = pt.solve_perturbation(problem, 2, basis=200, numeric_third_order=True)
    reference = exact.sectioned_string_omega(2, P, [(60.0, r1, r1), (40.0, r2, r2)])
    return sol, reference


def test_perturbation_about_the_mean_errors_fall_like_the_jump_squared_and_cubed():
    """Two sections rho_0 (1 -+ j) under one tension: eps = -+j, the theory expands about
    the mean string; against the exact transcendental roots, the first order misses
    O(j^2), the second O(j^3), and the second order's error is the next term b3/2 (in
    omega) to within its own O(j^4)."""
    jumps = np.array([0.1, 0.05, 0.025])
    first, second = [], []
    for jump in jumps:
        sol, reference = _two_section_perturbation(jump)
        first.append(np.abs(sol.omega_first / reference - 1.0))
        second.append(np.abs(sol.omega_second / reference - 1.0))
        error = sol.omega_second / reference - 1.0
        # omega = omega_2nd sqrt(1 + b3 / (1 + b + b2) + ...): relative b3/2 to O(j^4)
        assert_allclose(error, -0.5 * sol.b3, rtol=0.0, atol=20 * jump**4)
    for errors, order in ((np.array(first), 2.0), (np.array(second), 3.0)):
        rates = np.log(errors[:-1] / errors[1:]) / np.log(2.0)
        assert np.all(np.abs(rates - order) < 0.15), (order, rates)


def test_numeric_third_order_is_the_closed_form_when_eps_is_zero():
    from fem_tether import perturbation as pt
    from fem_tether.model import RotatingTension, Tether

    problem = pt.rotating_problem(
        Tether(100.0, 0.5, 1e9), RotatingTension(0.2, 50.0), "out_of_plane"
    )
    closed = pt.solve_perturbation(problem, 4).b3
    k1, m1 = pt.galerkin_matrices(problem, 64)
    ref = problem.reference
    norm = ref.mass_per_length * ref.length / 2.0
    w2 = ref.omega_squared(np.arange(1, 65))
    lam1 = np.diag(k1)[:4] / norm
    numeric = pt._third_order_numeric(np.diag(norm * w2), norm, k1, m1, 4, lam1) / w2[:4]
    # odd part at h = 0.05: relative error h^2 |b5/b3| (~ (M_T/M_E)^2 h^2 ~ 1e-3 here)
    assert_allclose(numeric, closed, rtol=2e-2)


MILD = [
    {"length": 60.0, "mass_per_length": 0.55, "mass_per_length_end": 0.45},
    {"length": 40.0, "mass_per_length": 0.45, "mass_per_length_end": 0.4},
]


def test_perturbation_of_a_mild_taper_against_the_fem_mode_by_mode():
    data = _mapping(
        MILD,
        [{"position": 30.0, "mass": 1.0}],
        tension={"model": "rotating", "spin_rate": 0.2, "end_mass": 100.0},
    )
    result = ft.solve_case(ft.load_case(data))
    assert result.solved and result.passed, result.message
    checks = {c.name: c for c in result.checks if c.name.startswith("perturbation.")}
    for plane in ("in_plane", "out_of_plane"):
        for k in range(1, 5):
            first = checks[f"perturbation.{plane}.omega_{k}.fem_vs_first_order"]
            second = checks[f"perturbation.{plane}.omega_{k}.fem_vs_second_order"]
            assert first.kind == second.kind == "comparison"
            assert first.passed and second.passed
            assert second.rel_error < first.rel_error


def test_rotating_equilibrium_with_sections_and_mass_against_the_hand_integral():
    """EA -> inf: T(s) = M_E Omega^2 L + sum_{s_m > s} M Omega^2 s_m + Omega^2 int_s^L rho s'
    ds' (the linear tapers integrated by hand below)."""
    from fem_tether.tension import equilibrium

    case = ft.load_case(_mapping(TAPERED, SPLICE, tension=ROTATING, axial_stiffness=1e16))
    eq = equilibrium(case.tether, case.tension)
    w2 = 0.01**2

    def hand(s):
        def moment(rho0, rho1, a, b, lo, hi):  # int_lo^hi rho(s) s ds, rho linear on [a, b]
            slope = (rho1 - rho0) / (b - a)
            c0 = rho0 - slope * a

            def f(x):
                return c0 * x**2 / 2 + slope * x**3 / 3

            return f(hi) - f(lo)

        total = 1000.0 * 20000.0 + (200.0 * 12000.0 if s < 12000.0 else 0.0)
        total += moment(2.0, 1.0, 0.0, 12000.0, min(s, 12000.0), 12000.0)
        total += moment(1.0, 0.5, 12000.0, 20000.0, max(s, 12000.0), 20000.0)
        return w2 * total

    s = np.array([0.0, 3000.0, 11999.0, 12001.0, 17000.0, 20000.0])
    assert_allclose(eq.tension_at(s), [hand(v) for v in s], rtol=1e-11)


def test_piecewise_collocation_matches_the_exact_sections():
    from fem_tether.piecewise import piecewise_modes
    from fem_tether.tension import equilibrium

    masses = [{"position": 25.0, "mass": 1.0}, {"position": 60.0, "mass": 3.0}]
    case = ft.load_case(_mapping([TWO[0], {**TWO[1], "mass_per_length_end": 1.0}], masses))
    eq = equilibrium(case.tether, case.tension)
    reference = exact.sectioned_string_omega(
        5, P, [(60.0, 0.5, 0.5), (40.0, 2.0, 1.0)], [(25.0, 1.0), (60.0, 3.0)]
    )
    modes = piecewise_modes(case.tether, case.tension, eq, "in_plane", 5)
    assert_allclose(modes.omega, reference, rtol=1e-11)
    assert np.all(np.abs(modes.omega / reference - 1.0) <= modes.error)


ORBIT = {
    "model": "gravity_gradient",
    "lower_mass": 1e5,
    "upper_mass": 518.0,
    "lower_radius": 6.671e6,
}
ORBIT_SECTIONS = [
    {"length": 12000.0, "mass_per_length": 0.02, "mass_per_length_end": 0.01},
    {"length": 8000.0, "mass_per_length": 0.005},
]
SENSOR = [{"position": 5000.0, "mass": 20.0}]


@pytest.mark.parametrize("which", ["rotating", "rotating-ea", "orbiting"])
def test_fem_against_piecewise_collocation_both_planes(which):
    from fem_tether.piecewise import piecewise_modes
    from fem_tether.tension import equilibrium

    soft_taper = [{**TAPERED[0], "axial_stiffness": 5e6, "axial_stiffness_end": 2e6}, TAPERED[1]]
    data = (
        _mapping(TAPERED, SPLICE, tension=ROTATING, axial_stiffness=5e7)
        if which == "rotating"
        else _mapping(soft_taper, SPLICE, tension=ROTATING, axial_stiffness=5e7)
        if which == "rotating-ea"
        else _mapping(
            ORBIT_SECTIONS, SENSOR, tension={**ORBIT, "orbit_rate": 1.16e-3}, axial_stiffness=1e7
        )
    )
    case = ft.load_case(data)
    eq = equilibrium(case.tether, case.tension)
    sol = solve_modal(case, n_modes=6, coriolis=False)  # the mesh of 6 modes: 1e-8 on 4
    for plane in ("in_plane", "out_of_plane"):
        reference = piecewise_modes(case.tether, case.tension, eq, plane, 4).omega
        assert_allclose(getattr(sol, plane).omega[:4], reference, rtol=1e-8)
    assert_allclose(sol.equilibrium.tension[[0, -1]], [eq.root_tension, eq.tip_tension], rtol=1e-9)


def test_orbiting_equilibrium_rate_with_sections_needs_no_holding_force():
    from fem_tether.tension import equilibrium

    case = ft.load_case(_mapping(ORBIT_SECTIONS, SENSOR, tension=ORBIT, axial_stiffness=1e7))
    eq = equilibrium(case.tether, case.tension)
    # the holding force is a small difference of M_1's gravity and centrifugal force
    gross = 1e5 * case.tension.gm / 6.671e6**2
    assert abs(eq.holding_force) <= 1e-9 * gross


def test_fem_order_2p_on_a_tapered_orbiting_tether():
    from fem_tether.piecewise import piecewise_modes
    from fem_tether.tension import equilibrium

    case = ft.load_case(
        _mapping(
            ORBIT_SECTIONS, SENSOR, tension={**ORBIT, "orbit_rate": 1.16e-3}, axial_stiffness=1e7
        )
    )
    eq = equilibrium(case.tether, case.tension)
    reference = piecewise_modes(case.tether, case.tension, eq, "out_of_plane", 3).omega[2]
    counts = (8, 16, 32)
    errors = [
        abs(
            solve_modal(case, elements=n, order=2, n_modes=3, coriolis=False).out_of_plane.omega[2]
            / reference
            - 1.0
        )
        for n in counts
    ]
    rate = -np.polyfit(np.log(counts), np.log(errors), 1)[0]
    assert abs(rate - 4.0) < 0.35, f"observed rate {rate:.3f}, expected 4"


def test_fluid_with_sections_is_refused_with_the_reason():
    data = _mapping(TWO)
    data["fluid"] = {"mass_per_length": 0.1, "velocity": 1.0}
    text = _problems(data)
    assert "Galerkin flow model and the FEM's fluid terms are for a uniform hose" in text


def test_python_case_with_sections_round_trips():
    from fem_tether.model import Case, PointMass, Section, Tether, UniformTension

    tether = Tether(
        0.0,
        0.0,
        EA,
        sections=(Section(60.0, 0.5), Section(40.0, 2.0)),
        point_masses=(PointMass(60.0, 3.0),),
    )
    case = Case(name="py", tether=tether, tension=UniformTension(T))
    result = ft.solve_case(case)
    assert result.solved and result.passed, result.message
    reference = _roots(lambda w: _two_section_equation(w, 3.0), 2, 3.0)
    assert_allclose(result.modal.in_plane.omega[:2], reference, rtol=1e-8)
