"""Acceptance tests of the cable FEM modal analysis (issue 2, items 5-6).

References: closed forms (``fem_tether.exact``: taut string, end-mass string, Legendre,
string with flow) and the independent spectral continuum solver
(``fem_tether.continuum``), never numbers from the FEM itself.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether import exact
from fem_tether.continuum import continuum_modes
from fem_tether.errors import SolveError
from fem_tether.fem import solve_modal
from fem_tether.model import (
    Case,
    Fluid,
    GravityGradientTension,
    RotatingTension,
    Solver,
    Tether,
    UniformTension,
)
from fem_tether.tension import equilibrium

PLANES = ("in_plane", "out_of_plane")


def _case(tether, tension, **kw):
    return Case(name="test", tether=tether, tension=tension, **kw)


def _rel(value, reference):
    value, reference = np.asarray(value), np.asarray(reference)
    return np.abs(value - reference) / np.where(reference == 0.0, 1.0, np.abs(reference))


TAUT = _case(Tether(100.0, 0.5, 1.0e6), UniformTension(100.0))
ROTATING = _case(Tether(100.0, 0.5, 1.0e6), RotatingTension(spin_rate=0.2, end_mass=50.0))
ORBIT = _case(
    Tether(67780.0, 0.011802891708468575, 1.0e7),
    GravityGradientTension(lower_mass=1000.0, upper_mass=1000.0, lower_radius=6.778e6),
)


def test_taut_string_five_frequencies_default_settings():
    solution = solve_modal(TAUT)
    reference = exact.taut_string_omega(np.arange(1, 6), 100.0, 100.0, 0.5, 1.0e6)
    for plane in PLANES:
        assert_allclose(getattr(solution, plane).omega[:5], reference, rtol=1e-8, atol=0)
    # the stretch is really in: the inextensible formula differs by T/(2 EA) = 5e-5
    inextensible = exact.taut_string_omega(1, 100.0, 100.0, 0.5)
    assert abs(solution.in_plane.omega[0] / inextensible - 1.0) > 4e-5


def test_taut_string_equilibrium_tension_and_supports():
    solution = solve_modal(TAUT)
    assert_allclose(solution.equilibrium.tension, 100.0, rtol=1e-12)
    # supports L (1 + T/EA) apart
    assert_allclose(solution.equilibrium.axial_position[-1], 100.0 * (1 + 1e-4), rtol=1e-14)


def test_end_mass_string_transcendental_and_rigid_translation():
    case = _case(Tether(100.0, 0.5, 1.0e6), UniformTension(100.0, "free", 10.0))
    solution = solve_modal(case)
    reference = exact.end_mass_string_omega(6, 100.0, 100.0, 0.5, 10.0, 1.0e6)
    for plane in PLANES:
        omega = getattr(solution, plane).omega
        assert omega[0] == 0.0  # rigid translation, listed as exactly 0
        assert_allclose(omega[1:], reference[1:], rtol=1e-8, atol=0)
    shape = solution.in_plane.shapes[0]
    assert_allclose(shape, 1.0, atol=1e-10)  # translation, w(0) > 0 convention


def test_rotating_free_tip_legendre_inextensible_limit():
    spin = 0.2
    case = _case(
        Tether(100.0, 0.5, 1.0e15), RotatingTension(spin, 0.0, "free"), solver=Solver(modes=6)
    )
    solution = solve_modal(case)
    for plane in PLANES:
        omega = getattr(solution, plane).omega
        reference = exact.rotating_free_tip_omega(6, spin, plane)
        assert_allclose(omega, reference, rtol=1e-8, atol=0)
    assert solution.in_plane.omega[0] == 0.0  # the rigid swing
    # shapes: odd Legendre polynomials P_k(s/L), normalised max|w| = 1, w'(0) > 0
    x = solution.in_plane.s / 100.0
    assert_allclose(solution.in_plane.shapes[0], x, atol=1e-8)  # swing: w = s/L
    p3 = (5 * x**3 - 3 * x) / 2
    assert_allclose(solution.in_plane.shapes[1], -p3, atol=1e-8)
    assert_allclose(solution.out_of_plane.shapes[1], -p3, atol=1e-8)
    # holding the tip during the statics removed only the neutral rotation
    assert solution.equilibrium.tip_reaction <= 1e-10 * solution.equilibrium.tension.max()
    # zero tension at the free tip, T(0) = rho Omega^2 L^2 / 2
    assert_allclose(solution.equilibrium.tension[0], 0.5 * 0.04 * 1e4 / 2, rtol=1e-12)
    assert abs(solution.equilibrium.tension[-1]) <= 1e-9 * solution.equilibrium.tension[0]


def test_rotating_free_tip_stretch_effect_is_order_t_over_ea():
    spin = 0.2
    stiffness = np.array([1e5, 1e6, 1e7])
    changes = []
    for ea in stiffness:
        case = _case(
            Tether(100.0, 0.5, float(ea)),
            RotatingTension(spin, 0.0, "free"),
            solver=Solver(modes=3),
        )
        omega = solve_modal(case).out_of_plane.omega
        changes.append(
            np.abs(omega[1] / exact.rotating_free_tip_omega(3, spin, "out_of_plane")[1] - 1)
        )
    t_max = 0.5 * spin**2 * 100.0**2 / 2
    slope = np.polyfit(np.log(t_max / stiffness), np.log(changes), 1)[0]
    assert abs(slope - 1.0) < 0.05, f"stretch effect ~ (T/EA)^{slope:.3f}, expected 1"
    assert 0.05 < changes[0] / (t_max / stiffness[0]) < 20.0


@pytest.mark.parametrize("case", [ROTATING, ORBIT], ids=["rotating-end-mass", "orbit"])
def test_against_continuum_both_planes(case):
    solution = solve_modal(case)
    for plane in PLANES:
        reference = continuum_modes(case.tether, case.tension, plane, 6).omega
        assert_allclose(getattr(solution, plane).omega, reference, rtol=1e-8, atol=0)


@pytest.mark.parametrize("case", [ROTATING, ORBIT], ids=["rotating-end-mass", "orbit"])
def test_statics_tension_matches_integrated_equilibrium(case):
    solution = solve_modal(case)
    reference = equilibrium(case.tether, case.tension)
    fem = solution.equilibrium
    assert_allclose(fem.tension, reference.tension_at(fem.s), rtol=1e-9)
    assert_allclose(fem.axial_position, reference.position_at(fem.s), rtol=1e-13)
    assert fem.tip_reaction <= 1e-10 * fem.tension.max()


def test_rotating_free_tip_with_end_mass_against_continuum():
    case = _case(Tether(100.0, 0.5, 1.0e6), RotatingTension(0.2, 20.0, "free"))
    solution = solve_modal(case)
    for plane in PLANES:
        reference = continuum_modes(case.tether, case.tension, plane, 6).omega
        assert_allclose(getattr(solution, plane).omega, reference, rtol=1e-8, atol=0)
    assert solution.in_plane.omega[0] == 0.0  # rigid swing of the free end mass


@pytest.mark.parametrize("end_mass", [0.5, 0.05])
def test_light_end_mass_boundary_layer_resolved_by_default(end_mass):
    """M_T/M_E = 100 and 1000: a tension boundary layer of length M_E/rho at the held
    tip; the default mesh is graded there and keeps 1e-8."""
    case = _case(Tether(100.0, 0.5, 1.0e6), RotatingTension(spin_rate=0.2, end_mass=end_mass))
    solution = solve_modal(case)
    for plane in PLANES:
        reference = continuum_modes(case.tether, case.tension, plane, 6).omega
        assert_allclose(getattr(solution, plane).omega, reference, rtol=1e-8, atol=0)
    # the same number of uniform elements is far off: the grading is what does it
    uniform = solve_modal(case, elements=6, coriolis=False)
    reference = continuum_modes(case.tether, case.tension, "in_plane", 6).omega
    assert np.max(_rel(uniform.in_plane.omega, reference)) > 1e-6


@pytest.mark.parametrize("case", [ROTATING, ORBIT], ids=["rotating-end-mass", "orbit"])
def test_frame_invariance(case):
    base = solve_modal(case)
    turned = solve_modal(case, direction_angle=1.1)
    for plane in PLANES:
        assert_allclose(getattr(turned, plane).omega, getattr(base, plane).omega, rtol=1e-10)
        assert_allclose(getattr(turned, plane).shapes, getattr(base, plane).shapes, atol=1e-8)
    assert_allclose(turned.in_plane_coriolis, base.in_plane_coriolis, rtol=1e-10)
    assert_allclose(turned.equilibrium.tension, base.equilibrium.tension, rtol=1e-10)
    # the axial and transverse blocks decouple also in the turned frame (round-off only)
    assert turned.axial_coupling < 1e-12
    # the tether really lies along the turned direction
    tip = turned.equilibrium.position[-1]
    assert_allclose(np.arctan2(tip[1], tip[0]), 1.1, rtol=1e-12)


def test_coriolis_effect_vanishes_like_one_over_ea():
    """Coriolis forces of transverse motion are axial: they act only through axial
    compliance, so fem_coriolis -> fem as EA -> inf, the difference ~ 1/EA."""
    stiffness = np.array([1e5, 1e6, 1e7])
    differences = []
    for ea in stiffness:
        case = _case(
            Tether(100.0, 0.5, float(ea)), RotatingTension(0.2, 50.0), solver=Solver(modes=3)
        )
        solution = solve_modal(case)
        differences.append(abs(solution.in_plane_coriolis[0] / solution.in_plane.omega[0] - 1))
    assert min(differences) > 1e-9  # the coupling is really there
    slope = np.polyfit(np.log(stiffness), np.log(differences), 1)[0]
    assert abs(slope + 1.0) < 0.05, f"Coriolis shift ~ EA^{slope:.3f}, expected -1"


def test_coriolis_free_tip_keeps_rigid_swing_and_legendre_limit():
    case = _case(
        Tether(100.0, 0.5, 1.0e12), RotatingTension(0.2, 0.0, "free"), solver=Solver(modes=4)
    )
    solution = solve_modal(case)
    reference = exact.rotating_free_tip_omega(4, 0.2, "in_plane")
    assert solution.in_plane_coriolis[0] == 0.0
    assert_allclose(solution.in_plane_coriolis[1:], reference[1:], rtol=1e-7)


def test_fluid_string_against_exact_stretched():
    tether = Tether(100.0, 0.5, 2.0e5)
    fluid = Fluid(mass_per_length=0.3, velocity=2.0)
    case = _case(tether, UniformTension(80.0), fluid=fluid)
    solution = solve_modal(case)
    n = np.arange(1, 7)
    reference = exact.fluid_string_omega(n, 100.0, 80.0, 0.5, 0.3, 2.0, axial_stiffness=2.0e5)
    for plane in PLANES:
        assert_allclose(getattr(solution, plane).omega, reference, rtol=1e-8, atol=0)
    # the gyroscopic term matters: eq. (30) without it is off by more than 1e-3
    no_gyro = exact.fluid_string_omega_no_gyro(1, 100.0, 80.0 / (1 + 80.0 / 2e5), 0.5, 0.3, 2.0)
    assert abs(solution.in_plane.omega[0] / no_gyro - 1) > 1e-3


def test_fluid_string_inextensible_limit_matches_paper_form():
    case = _case(
        Tether(100.0, 0.5, 1.0e16),
        UniformTension(80.0),
        fluid=Fluid(mass_per_length=0.3, velocity=10.0),
    )
    solution = solve_modal(case)
    reference = exact.fluid_string_omega(np.arange(1, 7), 100.0, 80.0, 0.5, 0.3, 10.0)
    assert_allclose(solution.out_of_plane.omega, reference, rtol=1e-8)


def test_fluid_beyond_divergence_speed_is_a_solve_error():
    # p = 80 / (1 + 80/2e5) -> c_div = sqrt(p / 0.3) = 16.33 m/s
    case = _case(
        Tether(100.0, 0.5, 2.0e5),
        UniformTension(80.0),
        fluid=Fluid(mass_per_length=0.3, velocity=16.4),
    )
    with pytest.raises(SolveError, match="divergence speed"):
        solve_modal(case)


@pytest.mark.parametrize("bending", [1e-3, 10.0, 1e4])
def test_bending_pinned_beam_string_exact(bending):
    case = _case(Tether(100.0, 0.5, 1e6, bending_stiffness=bending), UniformTension(100.0))
    solution = solve_modal(case)
    reference = exact.pinned_beam_string_omega(np.arange(1, 7), 100.0, 100.0, 0.5, bending, 1e6)
    for plane in PLANES:
        assert_allclose(getattr(solution, plane).omega, reference, rtol=1e-8, atol=0)
    # bending really enters (at EI = 1e4 N m^2 the first mode is ~6 % stiffer)
    if bending == 1e4:
        string = exact.taut_string_omega(1, 100.0, 100.0, 0.5, 1e6)
        assert solution.in_plane.omega[0] / string - 1 > 0.01


@pytest.mark.parametrize("order", [3, 4])
def test_bending_convergence_order(order):
    """Bending-dominated (EI k^2 >> T): C1 elements of degree q = p + 1 have eigenvalue
    errors ~ h^(2 (q - 1)) = h^(2p) for the fourth-order problem."""
    case = _case(
        Tether(100.0, 0.5, 1e6, bending_stiffness=1e6),
        UniformTension(100.0),
        solver=Solver(modes=3),
    )
    reference = exact.pinned_beam_string_omega(3, 100.0, 100.0, 0.5, 1e6, 1e6)
    elements = np.array([4, 6, 8, 12])
    errors = [
        abs(solve_modal(case, elements=int(n), order=order).in_plane.omega[2] / reference - 1)
        for n in elements
    ]
    assert min(errors) > 1e-11
    rate = np.polyfit(np.log(100.0 / elements), np.log(errors), 1)[0]
    assert abs(rate - 2 * order) < 0.3, f"observed order {rate:.3f}, expected {2 * order}"


def test_small_bending_approaches_the_cable_continuum():
    """EI -> 0 with moment-free ends: the cable frequencies (rotating, both planes)."""
    tension = RotatingTension(spin_rate=0.2, end_mass=50.0)
    base = Tether(100.0, 0.5, 1.0e6)
    solution = solve_modal(_case(Tether(100.0, 0.5, 1.0e6, bending_stiffness=1e-4), tension))
    for plane in PLANES:
        cable = continuum_modes(base, tension, plane, 6).omega
        shift = getattr(solution, plane).omega / cable - 1
        assert np.all(shift > 0.0)  # bending stiffens
        assert np.all(shift < 1e-7)
    assert_allclose(solution.in_plane_coriolis, solve_modal(ROTATING).in_plane_coriolis, rtol=1e-6)


def test_shapes_normalisation_convention():
    solution = solve_modal(ROTATING)
    for plane in PLANES:
        modes = getattr(solution, plane)
        assert_allclose(np.max(np.abs(modes.shapes), axis=1), 1.0, rtol=1e-14)
        slope0 = (modes.shapes[:, 1] - modes.shapes[:, 0]) / (modes.s[1] - modes.s[0])
        assert np.all(slope0 > 0.0)
        assert modes.shapes.shape == (6, modes.s.size)


@pytest.mark.parametrize("fraction", [0.5, 0.9, 0.95])
@pytest.mark.parametrize("rho_f,rho_t", [(0.5, 0.5), (2.0, 0.1), (0.1, 2.0)])
def test_fluid_near_divergence_default_mesh_meets_its_target(fraction, rho_f, rho_t):
    """Up to 95 % of the divergence speed sqrt(p/rho_F): mode n carries the wavenumbers
    n pi/L (1 +- a/b), a/b -> 1 as p - rho_F c^2 -> 0; the default mesh is sized for that
    and keeps 1e-8 on all six modes (the exact gyroscopic string)."""
    tension, ea, length = 100.0, 1.0e6, 100.0
    p = tension / (1.0 + tension / ea)
    c = fraction * np.sqrt(p / rho_f)
    case = _case(
        Tether(length, rho_t, ea),
        UniformTension(tension),
        fluid=Fluid(mass_per_length=rho_f, velocity=c),
    )
    solution = solve_modal(case)
    reference = exact.fluid_string_omega(
        np.arange(1, 7), length, tension, rho_t, rho_f, c, axial_stiffness=ea
    )
    for plane in PLANES:
        assert_allclose(getattr(solution, plane).omega, reference, rtol=1e-8, atol=0)


# --------------------------------------------------------------------------- envelope findings
SKYHOOK = _case(
    Tether(65000.0, 0.004, 1.5e5),
    GravityGradientTension(lower_mass=20.0, upper_mass=4.2e5, lower_radius=6.716e6),
)


def test_heavy_upper_body_equilibrium_is_found_not_refused():
    """A 20 kg probe 65 km below a 420 t station: the tip force is the difference of
    M_2 GM/r_2^2 = 3.6e6 N and M_2 Omega^2 r_2 (the tension ~40 N); Newton's step stops
    at the round-off of those forces, not of the tension (it was refused, exit 3)."""
    solution = solve_modal(SKYHOOK)
    reference = equilibrium(SKYHOOK.tether, SKYHOOK.tension)
    assert reference.tip_tension < 1e-4 * SKYHOOK.tension.upper_mass * 9.0
    fem = solution.equilibrium
    assert_allclose(
        fem.tension, reference.tension_at(fem.s), rtol=0, atol=1e-7 * np.max(reference.tension)
    )
    for plane in PLANES:
        continuum = continuum_modes(SKYHOOK.tether, SKYHOOK.tension, plane, 6).omega
        assert_allclose(getattr(solution, plane).omega, continuum, rtol=1e-7)


def test_spin_beyond_the_static_limit_says_so():
    """A 1 m latex bungee at 1200 rpm (k L = 1.78): no stretched equilibrium exists; the
    message says that (the FEM statics used to report a negative tension instead)."""
    case = _case(Tether(1.0, 0.01, 50.0), RotatingTension(125.664, 0.02))
    with pytest.raises(SolveError, match="no stretched equilibrium"):
        solve_modal(case)


def test_slack_below_the_station_says_slack():
    """A probe below a station orbiting at the station's Kepler rate: gravity exceeds the
    centrifugal force everywhere below, the tether is slack (it used to end in a Newton
    failure)."""
    from fem_tether.errors import SlackTetherError

    case = _case(
        Tether(65000.0, 0.004, 1.5e5),
        GravityGradientTension(200.0, 4.2e5, 6.716e6, orbit_rate=0.0011306502192774683),
    )
    with pytest.raises(SlackTetherError, match="slack"):
        solve_modal(case)


@pytest.mark.parametrize(
    "tension",
    [UniformTension(100.0, "free", 10.0), RotatingTension(0.2, 5.0, "free")],
    ids=["end-masses", "free-tip"],
)
def test_one_mode_of_a_free_tether_is_its_rigid_mode(tension):
    """solver.modes = 1 with free ends: the single reported mode is rigid (0), judged
    against the next eigenvalue, not its own round-off (it was 'unstable, omega^2 =
    -1e-15')."""
    case = _case(Tether(100.0, 0.5, 1.0e6), tension, solver=Solver(modes=1))
    solution = solve_modal(case)
    assert solution.in_plane.omega.tolist() == [0.0]
    if solution.in_plane_coriolis is not None:
        assert solution.in_plane_coriolis.tolist() == [0.0]


def test_free_tip_with_a_light_end_mass_is_graded_by_default():
    """M_T/M_E = 915 on a free tip (EA/T ~ 4e8): the tension falls to M_E Omega^2 x at the
    tip as at a held one; the default mesh grades that layer and keeps 1e-8 (1.3e-7 on
    mode 5 before)."""
    case = _case(
        Tether(100.0, 0.5, 4.0e8), RotatingTension(0.2, 50.0 / 915, "free"), solver=Solver(modes=5)
    )
    solution = solve_modal(case)
    for plane in PLANES:
        reference = continuum_modes(case.tether, case.tension, plane, 5).omega
        assert_allclose(getattr(solution, plane).omega, reference, rtol=1e-8, atol=0)
