"""Stretched equilibrium tension against closed forms and independent integrations.

References: the exact stretched rotating solution (``exact.rotating_stretched_equilibrium``,
x = sin(ks)/(kD)), the paper's eqs. (13), (16)-(18) in the limit EA -> inf, and a
shooting solution of the gravity-gradient two-point problem with scipy's DOP853 (an
integrator the module does not use).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from fem_tether.errors import SlackTetherError, SolveError
from fem_tether.exact import rotating_stretched_equilibrium
from fem_tether.loads import (
    axial_body_acceleration,
    axial_body_acceleration_gradient,
    transverse_stiffness,
)
from fem_tether.model import GravityGradientTension, RotatingTension, Tether, UniformTension
from fem_tether.tension import (
    equilibrium,
    equilibrium_orbit_rate,
    inextensible_tension,
    orbit_rate_inextensible,
    stretched_start,
)

STATIONS = np.linspace(0.0, 1.0, 23)  # fractions of L, also off the Chebyshev nodes
ORBIT = GravityGradientTension(lower_mass=1000.0, upper_mass=1000.0, lower_radius=6.778e6)


# --------------------------------------------------------------------------- loads
def test_loads_values():
    rotating = RotatingTension(spin_rate=0.2, end_mass=1.0)
    assert_allclose(axial_body_acceleration(rotating, 0.2, [0.0, 50.0]), [0.0, 2.0], rtol=1e-15)
    q = transverse_stiffness(rotating, 0.2, [10.0, 20.0])
    assert_allclose(q.in_plane, [-0.04, -0.04], rtol=1e-15)
    assert_allclose(q.out_of_plane, [0.0, 0.0], atol=0.0)
    r = 7.0e6
    rate = 1.1e-3
    assert_allclose(
        axial_body_acceleration(ORBIT, rate, r), rate**2 * r - ORBIT.gm / r**2, rtol=1e-15
    )
    q = transverse_stiffness(ORBIT, rate, r)
    assert_allclose(q.in_plane, ORBIT.gm / r**3 - rate**2, rtol=1e-14)
    assert_allclose(q.out_of_plane, ORBIT.gm / r**3, rtol=1e-15)
    uniform = UniformTension(value=3.0)
    assert_allclose(axial_body_acceleration(uniform, None, [1.0]), [0.0], atol=0.0)


@pytest.mark.parametrize(
    "model, rate, x",
    [
        (RotatingTension(spin_rate=0.2, end_mass=1.0), 0.2, np.array([10.0, 60.0])),
        (ORBIT, 1.1e-3, np.array([6.778e6, 6.878e6])),
        (UniformTension(value=3.0), None, np.array([1.0, 2.0])),
    ],
)
def test_axial_load_stiffness_is_the_derivative_of_the_axial_acceleration(model, rate, x):
    """d a/dx against a central difference of a(x), independent of the closed form.

    The mutation run found a sign flip of its gravity part (Omega^2 - 2 GM/r^3) passing
    every other check: it enters only Newton's Jacobian and the axial load stiffness of
    the continuum Coriolis reference, ~1e-6 of EA/L. Error model: truncation h^2 a_xxx/6
    ~ 1e-8 relative (h = 1e-4 x) plus round-off eps |a| / h ~ 1e-12 of a/x; tolerance
    1e-6 of the gradient's scale |a|/x + Omega^2.
    """
    h = 1e-4 * x
    difference = (
        axial_body_acceleration(model, rate, x + h) - axial_body_acceleration(model, rate, x - h)
    ) / (2.0 * h)
    gradient = axial_body_acceleration_gradient(model, rate, x)
    magnitude = np.abs(axial_body_acceleration(model, rate, x)) / x + (rate or 0.0) ** 2
    assert_allclose(gradient, difference, rtol=0, atol=1e-6 * np.max(magnitude) + 1e-300)


# --------------------------------------------------------------------------- uniform
@pytest.mark.parametrize("boundary, end_mass", [("fixed", None), ("free", 2.0)])
def test_uniform(boundary, end_mass):
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=2.0e5)
    eq = equilibrium(tether, UniformTension(value=80.0, boundary=boundary, end_mass=end_mass))
    s = STATIONS * tether.length
    assert_allclose(eq.tension_at(s), 80.0, rtol=1e-15)
    assert_allclose(eq.position_at(s), s * (1.0 + 80.0 / 2.0e5), rtol=1e-14, atol=1e-13)
    assert eq.rate is None


# --------------------------------------------------------------------------- rotating
@pytest.mark.parametrize(
    "end_mass, boundary", [(50.0, "fixed"), (5.0, "free"), (0.0, "free"), (500.0, "fixed")]
)
@pytest.mark.parametrize("axial_stiffness", [1.0e4, 1.0e6])
def test_rotating_matches_exact_stretched_solution(end_mass, boundary, axial_stiffness):
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=axial_stiffness)
    model = RotatingTension(spin_rate=0.2, end_mass=end_mass, boundary=boundary)
    eq = equilibrium(tether, model)
    s = STATIONS * tether.length
    ref = rotating_stretched_equilibrium(s, 100.0, 0.5, axial_stiffness, 0.2, end_mass)
    t_max = np.max(ref.tension)
    assert_allclose(eq.tension_at(s), ref.tension, rtol=1e-12, atol=1e-13 * t_max)
    assert_allclose(eq.position_at(s), ref.position, rtol=1e-13, atol=1e-13)
    # contract: tip tension = M_E Omega^2 x_tip
    assert_allclose(eq.tip_tension, end_mass * 0.2**2 * eq.position[-1], rtol=1e-13, atol=0.0)
    assert eq.rate == 0.2


@pytest.mark.parametrize("end_mass", [50.0, 500.0, 1.0e-3])
@pytest.mark.parametrize("axial_stiffness", [1.0e4, 1.0e6, 1.0e12])
def test_stretched_start_closed_form_matches_the_spectral_solver(end_mass, axial_stiffness):
    """Newton's fast start (the closed form) against the spectral solver (an independent
    method: Chebyshev collocation of the two-point problem), at the spectral nodes, where
    the solver's displacement u = x - s has full digits: both to a few eps of the largest
    value (the collocation's round-off is relative to its largest term, not pointwise)."""
    from fem_tether.tension import _solve

    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=axial_stiffness)
    model = RotatingTension(spin_rate=0.2, end_mass=end_mass)
    fast = stretched_start(tether, model)
    assert type(fast).__name__ == "RotatingStretchedEquilibrium"
    spectral = _solve(tether, model, 0.2)
    t_max, u_max = np.max(spectral.tension), np.max(np.abs(spectral.displacement))
    assert_allclose(fast.tension_at(spectral.s), spectral.tension, rtol=0.0, atol=1e-14 * t_max)
    assert_allclose(
        fast.displacement_at(spectral.s), spectral.displacement, rtol=0.0, atol=1e-14 * u_max
    )
    assert fast.displacement_at(0.0) == 0.0
    assert_allclose(fast.position_at(spectral.s), spectral.position, rtol=1e-15, atol=0.0)
    assert fast.rate == equilibrium(tether, model).rate
    assert_allclose(fast.tip_tension, end_mass * 0.2**2 * fast.position_at(100.0), rtol=1e-14)


def test_stretched_start_falls_back_to_the_spectral_solver_with_its_errors():
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
    free = RotatingTension(spin_rate=0.2, end_mass=0.0, boundary="free")
    assert_allclose(
        stretched_start(tether, free).tension_at(STATIONS * 100.0),
        equilibrium(tether, free).tension_at(STATIONS * 100.0),
        rtol=0.0,
        atol=0.0,
    )
    assert stretched_start(tether, ORBIT).holding_force == equilibrium(tether, ORBIT).holding_force
    # beyond the static limit (k L = 2 > pi/2) with an end mass: the general solver's error
    soft = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1250.0)
    with pytest.raises(SolveError, match="static limit"):
        stretched_start(soft, RotatingTension(spin_rate=1.0, end_mass=5.0))
    with pytest.raises(SlackTetherError):
        stretched_start(tether, RotatingTension(spin_rate=0.2, end_mass=0.0, boundary="fixed"))


def test_rotating_inextensible_limit_is_eq13():
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e18)
    model = RotatingTension(spin_rate=0.2, end_mass=50.0)
    eq = equilibrium(tether, model)
    s = STATIONS * tether.length
    assert_allclose(eq.tension_at(s), inextensible_tension(tether, model, s), rtol=1e-12)
    # eq. (13) itself: T(L) = M_E L Omega^2, T(0) = M_E L Omega^2 + rho Omega^2 L^2 / 2
    assert_allclose(
        inextensible_tension(tether, model, [100.0, 0.0]),
        [50.0 * 100.0 * 0.04, 50.0 * 100.0 * 0.04 + 0.5 * 0.04 * 1e4 / 2],
        rtol=1e-15,
    )


def _fitted_slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


def test_rotating_stretch_effect_is_first_order_in_strain():
    model = RotatingTension(spin_rate=0.2, end_mass=50.0)
    stiffness = np.array([1e5, 1e6, 1e7, 1e8])
    change, strain = [], []
    for ea in stiffness:
        tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=ea)
        eq = equilibrium(tether, model)
        reference = inextensible_tension(tether, model, eq.s)
        change.append(np.max(np.abs(eq.tension / reference - 1.0)))
        strain.append(np.max(eq.tension) / ea)
    slope = _fitted_slope(strain, change)
    assert abs(slope - 1.0) < 0.02, f"observed order {slope:.4f}, expected 1 (O(T/EA))"
    # the size too: the tip moves out by ~ int T/EA, the tip tension grows by that ratio
    assert 0.1 < change[-1] / strain[-1] < 10.0


def test_rotating_fixed_tip_without_end_mass_is_slack():
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
    with pytest.raises(SlackTetherError, match=r"tip s = L.*end_mass > 0") as info:
        equilibrium(tether, RotatingTension(spin_rate=0.2, end_mass=0.0, boundary="fixed"))
    assert info.value.position == 100.0
    assert info.value.tension == 0.0


def test_rotating_beyond_static_limit_has_no_equilibrium():
    """k L = 2 > pi/2 (k = Omega sqrt(rho/EA)): the exact solution's D = cos(k L) < 0."""
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1250.0)
    with pytest.raises(SolveError, match="static limit") as info:
        equilibrium(tether, RotatingTension(spin_rate=1.0, end_mass=0.0, boundary="free"))
    assert not isinstance(info.value, SlackTetherError)


def test_rotating_free_tip_without_end_mass_is_allowed():
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
    eq = equilibrium(tether, RotatingTension(spin_rate=0.2, end_mass=0.0, boundary="free"))
    assert eq.tip_tension == 0.0
    assert np.all(eq.tension[:-1] > 0.0)


# --------------------------------------------------------------------------- gravity gradient
def _shooting_tension(tether, model, rate, s):
    """Independent: DOP853 shooting on T(0) for r' = 1 + T/EA, T' = -rho a(r)."""
    rho, ea = tether.mass_per_length, tether.axial_stiffness

    def rhs(_s, y):
        return [1.0 + y[1] / ea, -rho * axial_body_acceleration(model, rate, y[0])]

    def run(t0, dense=False):
        return solve_ivp(
            rhs,
            (0.0, tether.length),
            [model.lower_radius, t0],
            method="DOP853",
            rtol=1e-13,
            atol=[1e-9, 1e-12],
            dense_output=dense,
        )

    def mismatch(t0):
        end = run(t0).y[:, -1]
        return end[1] - model.upper_mass * axial_body_acceleration(model, rate, end[0])

    # secant iteration on T(0) (the mismatch is nearly linear in it)
    t_a = float(inextensible_tension(tether, model, 0.0, rate))
    t_b = t_a + 1.0
    f_a, f_b = mismatch(t_a), mismatch(t_b)
    for _ in range(30):
        if f_b == f_a:
            break
        t_a, t_b = t_b, t_b - f_b * (t_b - t_a) / (f_b - f_a)
        f_a, f_b = f_b, mismatch(t_b)
        if abs(t_b - t_a) < 1e-12 * abs(t_b):
            break
    return run(t_b, dense=True).sol(s)


def _gauss(function, a, b, n=64):
    """Gauss-Legendre quadrature (independent of the module's Clenshaw-Curtis)."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (b - a) * np.sum(w * function(0.5 * (b - a) * x + 0.5 * (b + a)))


@pytest.mark.parametrize("rate_factor", [None, 1.002])
def test_gravity_gradient_matches_shooting(rate_factor):
    tether = Tether(length=20000.0, mass_per_length=0.02, axial_stiffness=2.0e5)
    model = ORBIT
    if rate_factor is not None:
        model = GravityGradientTension(
            1000.0, 1000.0, 6.778e6, orbit_rate=rate_factor * orbit_rate_inextensible(tether, ORBIT)
        )
    eq = equilibrium(tether, model)
    s = STATIONS * tether.length
    radius, tension = _shooting_tension(tether, model, eq.rate, s)
    assert_allclose(eq.tension_at(s), tension, rtol=1e-10)
    assert_allclose(eq.position_at(s), radius, rtol=1e-14)


def test_gravity_gradient_inextensible_limit_is_eq17_and_eq16():
    tether = Tether(length=20000.0, mass_per_length=0.02, axial_stiffness=2.0e18)
    rate = equilibrium_orbit_rate(tether, ORBIT)
    assert_allclose(rate, orbit_rate_inextensible(tether, ORBIT), rtol=1e-12)
    eq = equilibrium(tether, ORBIT)
    s = STATIONS * tether.length
    assert_allclose(eq.tension_at(s), inextensible_tension(tether, ORBIT, s), rtol=1e-11)
    assert_allclose(eq.holding_force, 0.0, atol=1e-10 * eq.root_tension)


def test_eq16_is_the_force_balance_of_the_whole_system():
    """Eq. (16)'s tether terms are rho int r dr and rho GM int dr/r^2 = GM M_T/(r_1 r_2)."""
    tether = Tether(length=20000.0, mass_per_length=0.02, axial_stiffness=np.inf)
    rate = orbit_rate_inextensible(tether, ORBIT)
    r_1, r_2 = ORBIT.lower_radius, ORBIT.lower_radius + tether.length
    rho = tether.mass_per_length
    gravity = _gauss(lambda r: rho * ORBIT.gm / r**2, r_1, r_2)
    centrifugal = _gauss(lambda r: rho * rate**2 * r, r_1, r_2)
    assert_allclose(gravity, ORBIT.gm * tether.mass / (r_1 * r_2), rtol=1e-13)
    total = (
        ORBIT.lower_mass * (rate**2 * r_1 - ORBIT.gm / r_1**2)
        + ORBIT.upper_mass * (rate**2 * r_2 - ORBIT.gm / r_2**2)
        + centrifugal
        - gravity
    )
    assert_allclose(total, 0.0, atol=1e-12 * ORBIT.lower_mass * ORBIT.gm / r_1**2)
    # and eq. (17) meets M_2's radial equilibrium at the top: T(r_2) = M_2 a(r_2)
    top = inextensible_tension(tether, ORBIT, tether.length, rate)
    assert_allclose(top, ORBIT.upper_mass * (rate**2 * r_2 - ORBIT.gm / r_2**2), rtol=1e-10)


@pytest.mark.parametrize("rate_factor", [None, 0.9995, 1.003])
def test_stretched_force_sum_closes_with_holding_force(rate_factor):
    tether = Tether(length=20000.0, mass_per_length=0.02, axial_stiffness=2.0e5)
    model = ORBIT
    if rate_factor is not None:
        rate = rate_factor * equilibrium_orbit_rate(tether, ORBIT)
        model = GravityGradientTension(1000.0, 1000.0, 6.778e6, orbit_rate=rate)
    eq = equilibrium(tether, model)
    body = _gauss(
        lambda s: (
            tether.mass_per_length * axial_body_acceleration(model, eq.rate, eq.position_at(s))
        ),
        0.0,
        tether.length,
    )
    total = (
        model.lower_mass * axial_body_acceleration(model, eq.rate, eq.position[0])
        + body
        + model.upper_mass * axial_body_acceleration(model, eq.rate, eq.position[-1])
    )
    scale = model.lower_mass * model.gm / model.lower_radius**2
    assert_allclose(total + eq.holding_force, 0.0, atol=1e-12 * scale)
    if rate_factor is None:
        assert_allclose(eq.holding_force, 0.0, atol=1e-12 * scale)
    else:
        # a faster orbit throws the system out: the support must pull M_1 inward
        assert np.sign(eq.holding_force) == -np.sign(rate_factor - 1.0)


def test_orbit_rate_stretch_effect_is_first_order():
    change, strain = [], []
    for ea in [2e5, 2e6, 2e7, 2e8]:
        tether = Tether(length=20000.0, mass_per_length=0.02, axial_stiffness=ea)
        rate = equilibrium_orbit_rate(tether, ORBIT)
        change.append(abs(rate / orbit_rate_inextensible(tether, ORBIT) - 1.0))
        strain.append(equilibrium(tether, ORBIT).root_tension / ea)
    slope = _fitted_slope(strain, change)
    assert abs(slope - 1.0) < 0.02, f"observed order {slope:.4f}, expected 1"


def test_gravity_gradient_too_low_orbit_rate_is_slack():
    """Too slow an orbit: the whole tether is below the balance radius and falls onto M_1."""
    tether = Tether(length=20000.0, mass_per_length=0.02, axial_stiffness=2.0e6)
    rate = 0.995 * equilibrium_orbit_rate(tether, ORBIT)
    model = GravityGradientTension(1000.0, 1000.0, 6.778e6, orbit_rate=rate)
    with pytest.raises(SlackTetherError, match=r"tension -[0-9.e+]+ N at the root s = 0") as info:
        equilibrium(tether, model)
    assert info.value.position == 0.0
    # the value: M_2's and the tether's net radial load, summed from the top (EA -> inf)
    r = 6.778e6
    approx = model.upper_mass * axial_body_acceleration(model, rate, r + 20000.0) + _gauss(
        lambda s: 0.02 * axial_body_acceleration(model, rate, r + s), 0, 20000.0
    )
    assert approx < 0.0
    assert_allclose(info.value.tension, approx, rtol=1e-3)


def test_gravity_gradient_too_high_orbit_rate_is_not_slack():
    """With M_1 held, a faster orbit only raises the tension (the support pulls inward)."""
    tether = Tether(length=20000.0, mass_per_length=0.02, axial_stiffness=2.0e6)
    rate = 1.01 * equilibrium_orbit_rate(tether, ORBIT)
    eq = equilibrium(tether, GravityGradientTension(1000.0, 1000.0, 6.778e6, orbit_rate=rate))
    assert np.all(eq.tension > 0.0)
    assert eq.holding_force < 0.0
    # the paper's eq. (17)-(18) assume no holding force: at this rate they go negative at r_1
    assert inextensible_tension(tether, ORBIT, 0.0, rate) < 0.0
