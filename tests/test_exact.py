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

H = 1e-30     # complex-step: f'(s) = Im f(s + iH) / H to round-off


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
        return ea * (2 * np.sin(0.5 * k * (length + s)) * np.sin(0.5 * k * (length - s))
                     + beta * np.sin(k * length)) / d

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
    assert_allclose(_complex_step(same.tension, s), -rho * spin**2 * ref.position, rtol=1e-12,
                    atol=1e-14)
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
        residual = ((tension * mode.deriv()).deriv() / length**2
                    + rho * (w_n**2 - q_factor * spin**2) * mode)
        scale = rho * spin**2 * (2 * n) ** 2
        assert_allclose(residual(xi), 0.0, atol=1e-12 * scale)
        assert mode(0.0) == 0.0                     # pinned at the spin centre (odd k)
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
    assert_allclose(light, (n - 1) * np.pi / 2, rtol=1e-10)        # free-free string
    heavy = [end_mass_string_parameter(k, 1e12) for k in n[1:]]
    assert_allclose(heavy, (n[1:] - 2) * np.pi / 2, rtol=1e-10)     # fixed-fixed string


@pytest.mark.parametrize("end_mass", [0.5, 10.0, 400.0])
def test_end_mass_omega_agrees_with_factored_families(end_mass):
    """Two derivations: the combined frequency equation (end_mass_string_omega) and the
    symmetric/antisymmetric families (end_mass_string_parameter)."""
    length, rho, tension, ea = 100.0, 0.5, 80.0, 2.0e4
    omega = end_mass_string_omega(12, length, tension, rho, end_mass, ea)
    p = tension / (1.0 + tension / ea)
    theta = np.array([end_mass_string_parameter(n, end_mass / (rho * length))
                      for n in range(1, 13)])
    assert_allclose(omega, 2.0 * theta / length * np.sqrt(p / rho), rtol=1e-13, atol=0.0)
