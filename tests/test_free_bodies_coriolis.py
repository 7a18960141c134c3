"""The Coriolis-coupled in-plane problem of a tether between free orbiting bodies.

References independent of the FEM (``fem_tether.dumbbell``): Hill's elastic dumbbell in
closed form (checked here against a direct eigen solve of its two relative equations
and its a >> Omega^2 expansion derived by hand: pitch sqrt(3) Omega (1 - 2 Omega^2/a),
bounce^2 = a + Omega^2, a = k/m_r), the same dumbbell in the exact inverse-square field
(4 DOFs, closed-form Hessian), and the free rod with end masses (a transcendental
equation, its m_1 -> infinity limit beta tan(beta) = M_T/m_2 solved here on its own).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize
from numpy.testing import assert_allclose

import fem_tether as ft
from fem_tether import dumbbell as db
from fem_tether.errors import ConvergenceError, SolveError
from fem_tether.fem.gyroscopic import state_space_modes
from fem_tether.fem.solve import solve_modal

GM = 3.986004418e14
R1 = 6.671e6
M1, M2 = 1e5, 518.0


def _case(length=20000.0, rho=0.0082, ea=6.1e5, m1=M1, m2=M2, **solver):
    data = {
        "case": {"name": "free-coriolis"},
        "tether": {"length": length, "mass_per_length": rho, "axial_stiffness": ea},
        "tension": {
            "model": "gravity_gradient",
            "boundary": "free",
            "lower_mass": m1,
            "upper_mass": m2,
            "lower_radius": R1,
        },
    }
    if solver:
        data["solver"] = solver
    return ft.load_case(data)


# ----------------------------------------------------------------- the references themselves
def test_hill_dumbbell_quartic_against_a_direct_solve_of_the_relative_equations():
    rate, k, mr = 1.1e-3, 30.0, db.reduced_mass(M1, M2)
    a = k / mr
    # xi'' - 2 W eta' + (a - 3 W^2) xi = 0, eta'' + 2 W xi' + 3 W^2 eta = 0 as a 4 x 4 system
    stiffness = np.diag([a - 3 * rate**2, 3 * rate**2])
    gyro = np.array([[0.0, -2 * rate], [2 * rate, 0.0]])
    state = np.block([[np.zeros((2, 2)), np.eye(2)], [-stiffness, -gyro]])
    lam = np.linalg.eigvals(state)
    direct = np.sort(lam.imag[lam.imag > 0])
    hill = db.hill_dumbbell_in_plane(rate, k, M1, M2)
    assert_allclose([hill.pitch, hill.bounce], direct, rtol=1e-10)
    assert hill.orbit == rate and hill.rigid == 0.0
    # hand expansion in s = Omega^2/a of the roots x = omega^2/Omega^2 of
    # x^2 - (1/s + 4) x + 3 (1/s - 3) = 0: x_low = 3 (1 - 4 s - 8 s^2), x_high = 1/s + 1 + 12 s,
    # so pitch = sqrt(3) Omega (1 - 2 s - 6 s^2), remainders O(s^3)
    small = rate**2 / a
    assert_allclose(
        hill.pitch, np.sqrt(3) * rate * (1 - 2 * small - 6 * small**2), rtol=100 * small**3
    )
    assert_allclose(hill.bounce**2, a + rate**2 + 12 * rate**4 / a, rtol=100 * small**3)
    plain = db.hill_dumbbell_in_plane(rate, k, M1, M2, coriolis=False)
    assert_allclose([plain.pitch, plain.bounce], [np.sqrt(3) * rate, np.sqrt(a - 3 * rate**2)])


def test_rod_with_end_masses_limits():
    """m_1 -> infinity: beta tan(beta) = M_T/m_2; a light rod: k/m_r."""
    rho, ea, ell, m2 = 0.0082, 6.1e5, 20000.0, M2
    mt = rho * ell
    beta = scipy.optimize.brentq(lambda b: b * np.tan(b) - mt / m2, 1e-6, 1.5)
    heavy = db.rod_bounce_omega(ell, rho, ea, 1e12, m2)
    assert_allclose(heavy, beta * np.sqrt(ea / rho) / ell, rtol=1e-9)
    # a light rod: k over Rayleigh's reduced mass (exact to O((M_T/m_r)^2) = 1e-15; the
    # massless dumbbell's k/m_r is 6e-9 off)
    light = db.rod_bounce_omega(ell, 1e-9, ea, M1, m2)
    rayleigh_light = np.sqrt(ea / ell / db.rayleigh_bounce_mass(M1, m2, 1e-9 * ell))
    assert_allclose(light, rayleigh_light, rtol=1e-12)
    assert abs(light / np.sqrt(ea / ell / db.reduced_mass(M1, m2)) - 1) > 1e-9
    # Rayleigh's estimate is within its second-order error of the exact rod
    rayleigh = np.sqrt(ea / ell / db.rayleigh_bounce_mass(M1, m2, mt))
    assert abs(rayleigh / db.rod_bounce_omega(ell, rho, ea, M1, m2) - 1) < (mt / m2) ** 2 / 10


@pytest.mark.parametrize("ratio", [1e-4, 1e-3])
def test_hill_against_the_exact_field_dumbbell_differs_by_l_over_r(ratio):
    """Hill's equations leave out O(l/r): the pitch differs by ~ l/r (M_1 >> M_2, the
    rigid dumbbell's sqrt(3)(1 - l/r)), the epicycle by O((m_r/M)(l/r)^2)."""
    ell = ratio * R1
    two = db.two_body_in_plane(GM, R1, ell, 1e9, M1, M2)
    hill = db.hill_dumbbell_in_plane(two.rate, 1e9 / ell, M1, M2)
    assert_allclose(two.pitch / hill.pitch - 1, -ratio, rtol=0.05)
    eps = db.reduced_mass(M1, M2) / (M1 + M2) * ratio**2
    assert abs(two.orbit / two.rate - 1) < 10 * eps
    assert abs(two.bounce / hill.bounce - 1) < 10 * ratio * (two.rate / two.bounce) ** 2 + 1e-12


# ------------------------------------------------------------------------- the FEM against them
def test_light_tether_tends_to_the_exact_field_elastic_dumbbell():
    """rho = 1e-5 kg/m (M_T = 0.2 kg): the tether's mass moves the pitch by less than
    (M_T/M_2)(l/r) = 1.2e-6 and the epicycle by ~(M_T/M_2)(l/r)^2; the bounce is compared
    with Rayleigh's tether-mass correction (second-order remainder (M_T/m_r)^2 ~ 1e-7)."""
    rho, ea, ell = 1e-5, 6.1e5, 20000.0
    sol = solve_modal(_case(rho=rho, ea=ea), n_modes=4)
    two = db.two_body_in_plane(GM, R1, ell, ea, M1, M2)
    fem = sol.in_plane_coriolis
    assert fem[0] == 0.0
    assert_allclose(fem[1:3], [two.orbit, two.pitch], rtol=1e-6)
    correction = np.sqrt(db.reduced_mass(M1, M2) / db.rayleigh_bounce_mass(M1, M2, rho * ell))
    assert_allclose(sol.free_body_coriolis.bounce, two.bounce * correction, rtol=1e-6)
    assert sol.free_body_coriolis.bounce_axial_fraction > 0.999


def test_pitch_difference_falls_with_the_tether_mass():
    diffs = []
    for rho in (1e-3, 1e-4):
        sol = solve_modal(_case(rho=rho), n_modes=3)
        two = db.two_body_in_plane(GM, R1, 20000.0, 6.1e5, M1, M2)
        diffs.append(sol.in_plane_coriolis[2] / two.pitch - 1)
    assert abs(diffs[0] / diffs[1] - 10.0) < 0.5, diffs


def test_bundled_bounce_against_the_rod_in_the_orbit_frame():
    """The 164 kg tether on a 518 kg satellite: omega^2 = omega_rod^2 + Omega^2 with
    Hill's neglected O(l/r) of the Omega^2 term: (Omega/omega)^2 10 l/r = 7.5e-7."""
    sol = solve_modal(ft.load_case("tss1r-free-bodies"), n_modes=4)
    rod = db.rod_bounce_omega(20000.0, 0.0082, 6.1e5, M1, M2)
    ref = np.sqrt(rod**2 + sol.rate**2)
    assert_allclose(sol.free_body_coriolis.bounce, ref, rtol=10 * 3e-3 * (sol.rate / ref) ** 2)
    # the Coriolis coupling matters at this level: without it the bounce would be
    # sqrt(omega_rod^2 - 3 Omega^2), 2 Omega^2/omega^2 = 5e-5 lower
    assert sol.free_body_coriolis.bounce / np.sqrt(rod**2 - 3 * sol.rate**2) - 1 > 4e-5


def test_coriolis_string_modes_converge_at_order_2p():
    """Order-2 elements: the Coriolis-coupled string modes against a fine mesh fall by
    2^(2p) = 16 per halving of the elements."""
    case = ft.load_case("tss1r-free-bodies")
    fine = solve_modal(case, elements=40, order=4, n_modes=6).in_plane_coriolis
    errors = []
    for elements in (8, 16, 32):
        coarse = solve_modal(case, elements=elements, order=2, n_modes=6).in_plane_coriolis
        errors.append(np.abs(coarse[3:] / fine[3:] - 1))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(rates - 4.0) < 0.15), rates


# ------------------------------------------------------------------------ the state-space solver
def test_hill_centre_of_mass_alone_gives_zero_and_omega():
    """x'' - 2 W y' - 3 W^2 x = 0, y'' + 2 W x' = 0: lambda^2 (lambda^2 + W^2) = 0, the
    double root at 0 defective (the drift): listed once, as exactly 0."""
    rate = 1.1e-3
    modes = state_space_modes(
        np.eye(2),
        2 * rate * np.array([[0.0, -1.0], [1.0, 0.0]]),
        np.diag([-3 * rate**2, 0.0]),
        n_axial=1,
    )
    assert modes.rigid == 1 and modes.omega[0] == 0.0
    assert_allclose(modes.omega[1], rate, rtol=1e-12)
    assert_allclose(modes.axial_fraction[1], 0.2, rtol=1e-10)  # y = 2 x on the epicycle
    assert modes.round_off[1] < 1e-13


def test_unstable_equilibrium_is_refused_with_the_growth_rate():
    rate = 1.1e-3
    with pytest.raises(SolveError, match="unstable"):
        state_space_modes(np.eye(2), np.zeros((2, 2)), np.diag([-3 * rate**2, rate**2]))


def test_mass_not_positive_definite_is_refused():
    with pytest.raises(ConvergenceError, match="mass matrix"):
        state_space_modes(np.diag([1.0, -1.0]), np.zeros((2, 2)), np.eye(2))


def test_results_list_the_bounce_and_every_mode_up_to_it():
    result = ft.solve_case(ft.load_case("tss1r-free-bodies"))
    coriolis = result.results["modal"]["in_plane"]["fem_coriolis"]
    assert coriolis["all_omega"][-1] == coriolis["bounce"]["omega"]
    assert len(coriolis["all_omega"]) == len(coriolis["axial_fraction"])
    kinds = {c.name: c.kind for c in result.checks if "fem_coriolis" in c.name}
    assert kinds["modal.in_plane.fem_coriolis.bounce.vs_refined"] == "consistency"
    assert kinds["modal.in_plane.fem_coriolis.omega_3.pitch_vs_elastic_dumbbell"] == "comparison"


# ------------------------------------------------------------------------- forced response
def _forced_case(rho):
    data = {
        "case": {"name": "free-forced", "analyses": ["modal", "forced"]},
        "tether": {"length": 20000.0, "mass_per_length": rho, "axial_stiffness": 6.1e5},
        "tension": {
            "model": "gravity_gradient",
            "boundary": "free",
            "lower_mass": M1,
            "upper_mass": M2,
            "lower_radius": R1,
        },
        "forced": {
            "force_position": 20000.0,
            "response_positions": [20000.0],
            "frequency_min": 3e-3,
            "frequency_max": 0.1,
            "points": 40,
        },
    }
    return ft.load_case(data)


def _two_body_receptance(omega):
    """y_2 / F_y2 of the exact-field elastic dumbbell (an along-track force on the upper
    body), (K - omega^2 M + i omega G)^-1 of its 4 DOFs [m/N]."""
    rate, ell, tension = db.two_body_equilibrium(GM, R1, 20000.0, 6.1e5, M1, M2)
    r, m = np.array([R1, R1 + ell]), np.array([M1, M2])
    k = np.diag([6.1e5 / 20000.0, tension / ell])
    stiffness = np.block([[k, -k], [-k, k]])
    gyro = np.zeros((4, 4))
    for i in range(2):
        stiffness[2 * i, 2 * i] += m[i] * (-2 * GM / r[i] ** 3 - rate**2)
        stiffness[2 * i + 1, 2 * i + 1] += m[i] * (GM / r[i] ** 3 - rate**2)
        gyro[2 * i, 2 * i + 1], gyro[2 * i + 1, 2 * i] = -2 * rate * m[i], 2 * rate * m[i]
    mass = np.diag(np.repeat(m, 2))
    unit = np.eye(4)[3]
    return np.array(
        [np.linalg.solve(stiffness - w * w * mass + 1j * w * gyro, unit)[3] for w in omega]
    )


def test_forced_response_of_free_bodies_tends_to_the_elastic_dumbbell():
    """A 0.02 kg tether: the Coriolis-coupled direct receptance of the upper body (between
    the pitch and the bounce) within M_T/M_2 = 4e-5 of max |H| of the exact-field dumbbell
    (measured 0.33 M_T/M_2: the rod's M_T/3); without the Coriolis matrix 2e-3 off."""
    result = ft.solve_case(_forced_case(1e-6))
    assert result.solved and result.passed, result.message
    plane = result.results["forced"]["in_plane"]
    omega = np.array(plane["direct"]["omega"])
    reference = _two_body_receptance(omega)
    scale = np.max(np.abs(reference))

    def response(method):
        data = plane[method]
        return np.array(data["response_real"][0]) + 1j * np.array(data["response_imag"][0])

    mass_ratio = 1e-6 * 20000.0 / M2
    assert np.max(np.abs(response("direct") - reference)) / scale < mass_ratio
    assert np.max(np.abs(response("direct_no_coriolis") - reference)) / scale > 1e-3
    names = {c.name for c in result.checks}
    assert "forced.in_plane.direct.vs_time_domain" in names


def test_a_doubled_coriolis_matrix_fails_the_verification_checks(monkeypatch):
    """2 Omega -> 4 Omega in G: the epicycle and the bounce checks (verification) fail."""
    import fem_tether.fem.gyroscopic as gyroscopic

    honest = gyroscopic.free_body_problem

    def doubled(rate, *args):
        return honest(2.0 * rate, *args)

    monkeypatch.setattr(gyroscopic, "free_body_problem", doubled)
    result = ft.solve_case(ft.load_case("tss1r-free-bodies"))
    checks = {c.name: c for c in result.checks}
    for name in (
        "modal.in_plane.fem_coriolis.omega_2.orbit_vs_hill",
        "modal.in_plane.fem_coriolis.bounce.vs_rod_with_end_masses",
    ):
        assert not checks[name].passed, name
    assert not result.passed


def test_a_mesh_beyond_the_dense_state_space_says_why(monkeypatch):
    import fem_tether.fem.gyroscopic as gyroscopic

    monkeypatch.setattr(gyroscopic, "MAX_STATE_SPACE_DOFS", 10)
    result = ft.solve_case(ft.load_case("tss1r-free-bodies"))
    assert "fem_coriolis" not in result.results["modal"]["in_plane"]
    reasons = {n.name: n.reason for n in result.not_verified}
    assert "above 10" in reasons["modal.in_plane.fem_coriolis"]


def test_a_coarse_mesh_keeps_one_rigid_mode():
    """2 linear elements: the discrete equilibrium at the continuum's orbit rate is a
    discretisation error away from the free system's (the root's holding force is not 0),
    so the rotation about the Earth's centre is only nearly a null vector of K: its
    eigenvalue pair +-sqrt(3 delta) ~ 4e-9 1/s is one rigid mode, reported as 0, and the
    epicycle and pitch stay within the coarse mesh's error of the fine ones."""
    case = ft.load_case("tss1r-free-bodies")
    coarse = solve_modal(case, n_modes=3, elements=2, order=1)
    fine = solve_modal(case, n_modes=3)
    assert coarse.free_body_coriolis.modes.rigid == 1 and coarse.in_plane_coriolis[0] == 0.0
    assert_allclose(coarse.in_plane_coriolis[1:], fine.in_plane_coriolis[1:], rtol=1e-6)
