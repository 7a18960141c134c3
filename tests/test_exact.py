"""The closed forms themselves: each checked against the equations it claims to solve."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import Legendre, Polynomial
from numpy.testing import assert_allclose

from fem_tether.exact import (
    end_mass_string_omega,
    end_mass_string_parameter,
    rotating_free_tip_omega,
    rotating_stretched_equilibrium,
)
from fem_tether.model import RotatingTension, Tether
from fem_tether.tension import inextensible_tension

H = 1e-30  # complex-step: f'(s) = Im f(s + iH) / H to round-off


def _complex_step(function, s):
    return np.imag(function(s + 1j * H)) / H


# --------------------------------------------------------------------------- rotating equilibrium
class _ComplexRotating:
    """rotating_stretched_equilibrium for complex s (the formula is analytic in s)."""

    def __init__(self, length, rho, ea, spin, m_e):
        self.args = (length, rho, ea, spin, m_e)

    def tension(self, s):
        length, rho, ea, spin, m_e = self.args
        k = spin * np.sqrt(rho / ea)
        beta = m_e * spin**2 / (ea * k)
        d = np.cos(k * length) - beta * np.sin(k * length)
        return (
            ea
            * (
                2 * np.sin(0.5 * k * (length + s)) * np.sin(0.5 * k * (length - s))
                + beta * np.sin(k * length)
            )
            / d
        )

    def position(self, s):
        length, rho, ea, spin, m_e = self.args
        k = spin * np.sqrt(rho / ea)
        beta = m_e * spin**2 / (ea * k)
        return np.sin(k * s) / (k * (np.cos(k * length) - beta * np.sin(k * length)))


@pytest.mark.parametrize("m_e", [0.0, 5.0, 50.0])
@pytest.mark.parametrize("ea", [1.0e3, 1.0e6])
def test_rotating_stretched_equilibrium_solves_its_problem(m_e, ea):
    length, rho, spin = 100.0, 0.5, 0.2
    s = np.linspace(0.0, length, 11)
    ref = rotating_stretched_equilibrium(s, length, rho, ea, spin, m_e)
    same = _ComplexRotating(length, rho, ea, spin, m_e)
    assert_allclose(same.tension(s).real, ref.tension, rtol=1e-14, atol=1e-12)
    # x' = 1 + T/EA and T' = -rho Omega^2 x (complex-step derivatives)
    assert_allclose(_complex_step(same.position, s), 1.0 + ref.tension / ea, rtol=1e-14)
    assert_allclose(
        _complex_step(same.tension, s), -rho * spin**2 * ref.position, rtol=1e-12, atol=1e-14
    )
    # x(0) = 0 and T(L) = M_E Omega^2 x(L)
    assert ref.position[0] == 0.0
    assert_allclose(ref.tension[-1], m_e * spin**2 * ref.position[-1], rtol=1e-14, atol=1e-14)


def test_rotating_stretched_equilibrium_limit_is_eq13():
    s = np.linspace(0.0, 100.0, 11)
    ref = rotating_stretched_equilibrium(s, 100.0, 0.5, 1.0e16, 0.2, 50.0)
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=np.inf)
    eq13 = inextensible_tension(tether, RotatingTension(spin_rate=0.2, end_mass=50.0), s)
    assert_allclose(ref.tension, eq13, rtol=1e-12)
    assert_allclose(ref.position, s, rtol=1e-12, atol=0.0)


def test_rotating_stretched_equilibrium_beyond_static_limit():
    with pytest.raises(ValueError, match="static limit"):
        # k L = 2 > pi/2 without end mass: cos(k L) < 0
        rotating_stretched_equilibrium([0.0], 100.0, 0.5, 1250.0, 1.0, 0.0)


# --------------------------------------------------------------------------- Legendre
@pytest.mark.parametrize("plane, q_factor", [("in_plane", -1.0), ("out_of_plane", 0.0)])
def test_legendre_frequencies_solve_the_free_tip_problem(plane, q_factor):
    """(T w')' + rho (omega^2 - q) w = 0 with T = rho Omega^2 L^2 (1 - xi^2)/2, w = P_k."""
    length, rho, spin = 100.0, 0.5, 0.2
    omega = rotating_free_tip_omega(8, spin, plane)
    tension = Polynomial([1.0, 0.0, -1.0]).convert(kind=Legendre) * (rho * spin**2 * length**2 / 2)
    xi = np.linspace(-1.0, 1.0, 41)
    for n, w_n in enumerate(omega, start=1):
        mode = Legendre.basis(2 * n - 1)
        residual = (tension * mode.deriv()).deriv() / length**2 + rho * (
            w_n**2 - q_factor * spin**2
        ) * mode
        scale = rho * spin**2 * (2 * n) ** 2
        assert_allclose(residual(xi), 0.0, atol=1e-12 * scale)
        assert mode(0.0) == 0.0  # pinned at the spin centre (odd k)
    expected_first = 0.0 if plane == "in_plane" else spin
    assert_allclose(omega[0], expected_first, atol=1e-15)
    assert_allclose(omega[1], spin * np.sqrt(6.0 + q_factor), rtol=1e-15)


# --------------------------------------------------------------------------- end masses
@pytest.mark.parametrize("ratio", [1e-3, 0.05, 0.4, 3.0])
def test_end_mass_parameter_satisfies_end_conditions(ratio):
    """w = cos / sin(beta (s - L/2)) meets p w'(0) = -m omega^2 w(0), p w'(L) = m omega^2 w(L)."""
    length, rho, tension = 100.0, 0.5, 80.0
    m = ratio * rho * length
    for n in range(2, 12):
        theta = end_mass_string_parameter(n, ratio)
        assert (n - 2) * np.pi / 2 < theta < (n - 1) * np.pi / 2
        beta = 2.0 * theta / length
        omega2 = tension * beta**2 / rho
        symmetric = (n - 1) % 2 == 0
        for s, sign in ((0.0, -1.0), (length, 1.0)):
            y = s - length / 2
            w = np.cos(beta * y) if symmetric else np.sin(beta * y)
            dw = -beta * np.sin(beta * y) if symmetric else beta * np.cos(beta * y)
            assert_allclose(tension * dw, sign * m * omega2 * w, atol=1e-12 * tension * beta)
    assert end_mass_string_parameter(1, ratio) == 0.0


def test_end_mass_parameter_limits():
    n = np.arange(2, 9)
    light = [end_mass_string_parameter(k, 1e-12) for k in n]
    assert_allclose(light, (n - 1) * np.pi / 2, rtol=1e-10)  # free-free string
    heavy = [end_mass_string_parameter(k, 1e12) for k in n[1:]]
    assert_allclose(heavy, (n[1:] - 2) * np.pi / 2, rtol=1e-10)  # fixed-fixed string


MASS_RATIOS = [1e-5, 1e-3, 0.05, 1.0, 400.0, 8.0e3, 1.0e4, 1.0e6]


@pytest.mark.parametrize("ratio", MASS_RATIOS)
def test_end_mass_omega_solves_the_combined_frequency_equation(ratio):
    """Every root of 2 mu k cos(kL) + (1 - mu^2 k^2) sin(kL) = 0 (the 2 x 2 end-condition
    determinant of w = cos(ks) + B sin(ks), mu = M/rho), one per interval
    ((n - 2) pi, (n - 1) pi) of kL and none missed, for M/(rho L) from 1e-5 to 1e6."""
    length, rho, tension = 20.0, 0.01, 100.0
    mass = ratio * rho * length
    omega = end_mass_string_omega(10, length, tension, rho, mass)
    k = omega * np.sqrt(rho / tension)
    assert omega[0] == 0.0
    kl = k[1:] * length
    n = np.arange(2, 11)
    assert np.all((kl > (n - 2) * np.pi) & (kl < (n - 1) * np.pi)), kl
    mu = mass / rho

    def f(kk):
        return 2 * mu * kk * np.cos(kk * length) + (1 - (mu * kk) ** 2) * np.sin(kk * length)

    # a root to 1e-12 (relative): the equation changes sign across [k (1 - d), k (1 + d)]
    assert np.all(f(k[1:] * (1 - 1e-12)) * f(k[1:] * (1 + 1e-12)) < 0.0)


@pytest.mark.parametrize("ratio", MASS_RATIOS)
def test_end_mass_omega_against_the_continuum_solver(ratio):
    """Independent computation: the Legendre-Galerkin continuum solver (end masses as
    natural end conditions, no frequency equation)."""
    from fem_tether.continuum import continuum_modes
    from fem_tether.model import Tether, UniformTension

    length, rho, tension, ea = 20.0, 0.01, 100.0, 1.0e9
    mass = ratio * rho * length
    omega = end_mass_string_omega(6, length, tension, rho, mass, ea)
    reference = continuum_modes(
        Tether(length, rho, ea), UniformTension(tension, "free", mass), "in_plane", 6
    ).omega
    assert reference[0] == 0.0 and omega[0] == 0.0
    assert_allclose(omega[1:], reference[1:], rtol=1e-9, atol=0.0)


def test_two_heavy_spacecraft_on_a_short_line_keep_the_bodies_mode():
    """Two 2000 kg spacecraft on a 20 m line of 0.01 kg/m (M/(rho L) = 1e4): the bodies
    swing against the string at kL = sqrt(2 rho L/M) (1 + O(rho L/M)) = 0.0141, below the
    old scan's first point pi/200; the next modes approach the fixed-fixed string."""
    length, rho, tension, mass = 20.0, 0.01, 100.0, 2000.0
    omega = end_mass_string_omega(4, length, tension, rho, mass)
    c = np.sqrt(tension / rho)
    ratio = mass / (rho * length)
    assert_allclose(omega[1] * length / c, np.sqrt(2.0 / ratio), rtol=1.0 / ratio)
    assert_allclose(omega[2:] * length / c, np.pi * np.arange(1, 3), rtol=2.0 / ratio)


@pytest.mark.parametrize("ratio", [1e-3, 0.2, 5.0, 1e4])
def test_end_mass_shapes_against_the_continuum_solver(ratio):
    """The exact shapes (rigid translation, then sin/cos(beta (s - L/2)) alternately),
    normalised by the contract rule, equal the continuum solver's."""
    from fem_tether.continuum import continuum_modes
    from fem_tether.exact import end_mass_string_shapes, sine_shapes
    from fem_tether.model import Tether, UniformTension

    length, rho = 20.0, 0.01
    mass = ratio * rho * length
    modes = continuum_modes(
        Tether(length, rho, 1e9), UniformTension(100.0, "free", mass), "in_plane", 6, n_points=101
    )
    assert_allclose(end_mass_string_shapes(6, modes.s, length, rho, mass), modes.shapes, atol=1e-8)
    taut = continuum_modes(
        Tether(length, rho, 1e9), UniformTension(100.0), "in_plane", 6, n_points=101
    )
    assert_allclose(sine_shapes(6, taut.s, length), taut.shapes, atol=1e-10)


def test_uniform_case_omega_picks_the_closed_form_of_each_uniform_case():
    """One home for the closed form of a uniform case: each branch against the formula
    written out here (p = T / (1 + T/EA): the contract's stretched line)."""
    from fem_tether.exact import uniform_case_omega
    from fem_tether.model import Case, Fluid, UniformTension

    length, rho, ea, t = 50.0, 0.4, 2.0e5, 80.0
    p = t / (1.0 + t / ea)
    n = np.arange(1, 5)

    def case(ei=0.0, fluid=None, boundary="fixed", model=None):
        tension = model or UniformTension(t, boundary, 2.0 if boundary == "free" else 0.0)
        return Case(
            "c", Tether(length, rho, ea, bending_stiffness=ei), tension, ("modal",), fluid=fluid
        )

    assert_allclose(
        uniform_case_omega(case(), 4), n * np.pi / length * np.sqrt(p / rho), rtol=1e-14
    )
    ei = 30.0
    k = n * np.pi / length
    assert_allclose(
        uniform_case_omega(case(ei=ei), 4), np.sqrt((p * k**2 + ei * k**4) / rho), rtol=1e-12
    )
    # with flow: the gyroscopic string at rest is the string of mass rho + rho_F
    at_rest = uniform_case_omega(case(fluid=Fluid(0.1, 0.0)), 4)
    assert_allclose(at_rest, n * np.pi / length * np.sqrt(p / (rho + 0.1)), rtol=1e-12)
    moving = uniform_case_omega(case(fluid=Fluid(0.1, 3.0)), 4)
    assert np.all(moving < at_rest)
    free = uniform_case_omega(case(boundary="free"), 4)
    assert free[0] == 0.0 and np.all(np.diff(free) > 0.0)
    assert uniform_case_omega(case(ei=ei, boundary="free"), 4) is None
    assert uniform_case_omega(case(ei=ei, fluid=Fluid(0.1, 3.0)), 4) is None
    assert uniform_case_omega(case(model=RotatingTension(0.5, 1.0, "fixed")), 4) is None
