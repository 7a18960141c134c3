"""Continuum (Legendre-Galerkin) transverse modes against exact and shooting solutions."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import legendre
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from fem_tether.continuum import continuum_modes
from fem_tether.errors import SlackTetherError
from fem_tether.exact import (
    end_mass_string_omega,
    rotating_free_tip_omega,
    rotating_stretched_equilibrium,
    taut_string_omega,
)
from fem_tether.loads import transverse_stiffness
from fem_tether.model import GravityGradientTension, RotatingTension, Tether, UniformTension
from fem_tether.tension import equilibrium

PLANES = ["in_plane", "out_of_plane"]
MODES = np.arange(1, 11)


def _relative(omega, reference):
    """Relative error, absolute where the reference is 0 (rigid modes)."""
    reference = np.asarray(reference, dtype=float)
    return np.abs(omega - reference) / np.where(reference == 0.0, 1.0, reference)


# --------------------------------------------------------------------------- exact references
@pytest.mark.parametrize("plane", PLANES)
def test_taut_string(plane):
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=2.0e4)
    modes = continuum_modes(tether, UniformTension(value=80.0), plane, 10)
    assert_allclose(modes.omega, taut_string_omega(MODES, 100.0, 80.0, 0.5, 2.0e4), rtol=1e-12)
    # shapes: sin(n pi s / L), w'(0) > 0, max |w| = 1
    expected = np.sin(np.outer(MODES, np.pi * modes.s / 100.0))
    expected /= np.max(np.abs(expected), axis=1)[:, None]
    assert_allclose(modes.shapes, expected, atol=1e-11)


@pytest.mark.parametrize("plane", PLANES)
def test_rotating_free_tip_legendre(plane):
    """EA huge: T/EA ~ 1e-18, so the inextensible Legendre frequencies are exact."""
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e20)
    modes = continuum_modes(tether, RotatingTension(0.2, 0.0, "free"), plane, 10)
    reference = rotating_free_tip_omega(10, 0.2, plane)
    assert np.all(_relative(modes.omega, reference) < 1e-12), _relative(modes.omega, reference)
    if plane == "in_plane":
        assert modes.omega[0] == 0.0            # rigid swing, exactly 0 by the contract rule
    # shapes: Legendre P_k, k = 2n - 1, normalised with w'(0) > 0
    xi = modes.s / 100.0
    for n in range(1, 6):
        p_k = legendre.legval(xi, np.eye(2 * n)[2 * n - 1])
        slope = legendre.legval(0.0, legendre.legder(np.eye(2 * n)[2 * n - 1]))
        expected = np.sign(slope) * p_k / np.max(np.abs(p_k))
        assert_allclose(modes.shapes[n - 1], expected, atol=1e-10)


def test_rotating_free_tip_stretch_effect_is_first_order():
    reference = rotating_free_tip_omega(6, 0.2, "in_plane")[1:]
    strain, change = [], []
    for ea in [1e3, 1e4, 1e5, 1e6]:
        tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=ea)
        modes = continuum_modes(tether, RotatingTension(0.2, 0.0, "free"), "in_plane", 6)
        change.append(np.max(_relative(modes.omega[1:], reference)))
        strain.append(equilibrium(tether, RotatingTension(0.2, 0.0, "free")).root_tension / ea)
    slope = np.polyfit(np.log(strain), np.log(change), 1)[0]
    assert abs(slope - 1.0) < 0.03, f"observed order {slope:.4f}, expected 1 (O(T/EA))"


@pytest.mark.parametrize("end_mass", [0.5, 10.0, 400.0])
@pytest.mark.parametrize("plane", PLANES)
def test_uniform_free_end_masses(end_mass, plane):
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=2.0e4)
    modes = continuum_modes(tether, UniformTension(80.0, "free", end_mass), plane, 10)
    reference = end_mass_string_omega(10, 100.0, 80.0, 0.5, end_mass, 2.0e4)
    assert modes.omega[0] == 0.0                 # the rigid translation
    assert_allclose(modes.shapes[0], 1.0, rtol=1e-10)
    assert np.all(_relative(modes.omega, reference) < 1e-12), _relative(modes.omega, reference)
    # shapes: cos / sin(beta (s - L/2)), beta = omega sqrt(rho/p), alternating families
    p = 80.0 / (1.0 + 80.0 / 2.0e4)
    y = modes.s - 50.0
    for n in range(2, 8):
        beta = reference[n - 1] * np.sqrt(0.5 / p)
        w = np.sin(beta * y) if n % 2 == 0 else np.cos(beta * y)
        w *= np.sign(np.gradient(w, modes.s)[0]) / np.max(np.abs(w))
        assert_allclose(modes.shapes[n - 1], w, atol=1e-10)


@pytest.mark.parametrize("end_mass", [0.0, 5.0, 50.0])
@pytest.mark.parametrize("axial_stiffness", [1.0e3, 1.0e6])
def test_rotating_free_tip_rigid_modes_with_stretch(end_mass, axial_stiffness):
    """w = x(s) is exact with stretch: in plane omega = 0 (swing), out of plane omega = Omega."""
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=axial_stiffness)
    model = RotatingTension(0.2, end_mass, "free")
    in_plane = continuum_modes(tether, model, "in_plane", 3)
    out_of_plane = continuum_modes(tether, model, "out_of_plane", 3)
    assert in_plane.omega[0] == 0.0
    assert_allclose(out_of_plane.omega[0], 0.2, rtol=1e-12)
    x = rotating_stretched_equilibrium(out_of_plane.s, 100.0, 0.5, axial_stiffness, 0.2,
                                       end_mass).position
    assert_allclose(out_of_plane.shapes[0], x / x[-1], atol=1e-11)


# --------------------------------------------------------------------------- shooting references
def _shooting_omegas(tension, q, rho, length, count, omega_max, tip_mass=0.0, tip_q=0.0,
                     axial_stiffness=np.inf):
    """Independent: DOP853 shooting w' = y/p, y' = -rho (omega^2 - q) w from w(0)=0, y(0)=1;
    roots of the tip residual found by a scan and brentq."""

    def residual(omega):
        def rhs(s, z):
            t = tension(s)
            p = t / (1.0 + t / axial_stiffness)
            return [z[1] / p, -rho * (omega**2 - q(s)) * z[0]]

        w, y = solve_ivp(rhs, (0.0, length), [0.0, 1.0], method="DOP853", rtol=1e-13,
                         atol=1e-13 * length).y[:, -1]
        if tip_mass == 0.0 and tip_q == 0.0:
            return w                             # fixed tip
        return y - tip_mass * (omega**2 - tip_q) * w

    grid = np.linspace(1e-3 * omega_max, omega_max, 60)
    values = [residual(omega) for omega in grid]
    roots = [brentq(residual, a, b, xtol=1e-14 * omega_max, rtol=1e-14)
             for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True)
             if fa * fb < 0.0]
    return np.array(roots[:count])


@pytest.mark.parametrize("plane", PLANES)
def test_rotating_end_mass_fixed_tip_vs_shooting(plane):
    length, rho, ea, spin, m_e = 100.0, 0.5, 1.0e4, 0.2, 50.0
    tether = Tether(length=length, mass_per_length=rho, axial_stiffness=ea)
    model = RotatingTension(spin, m_e, "fixed")
    modes = continuum_modes(tether, model, plane, 4)
    q_value = -(spin**2) if plane == "in_plane" else 0.0
    reference = _shooting_omegas(
        lambda s: rotating_stretched_equilibrium(s, length, rho, ea, spin, m_e).tension,
        lambda s: q_value, rho, length, 4, 3.2, axial_stiffness=ea)
    assert len(reference) == 4
    assert_allclose(modes.omega, reference, rtol=1e-9)


@pytest.mark.parametrize("plane", PLANES)
def test_rotating_end_mass_free_tip_vs_shooting(plane):
    length, rho, ea, spin, m_e = 100.0, 0.5, 1.0e4, 0.2, 5.0
    tether = Tether(length=length, mass_per_length=rho, axial_stiffness=ea)
    model = RotatingTension(spin, m_e, "free")
    modes = continuum_modes(tether, model, plane, 4)
    q_value = -(spin**2) if plane == "in_plane" else 0.0
    reference = _shooting_omegas(
        lambda s: rotating_stretched_equilibrium(s, length, rho, ea, spin, m_e).tension,
        lambda s: q_value, rho, length, 4, 1.8, tip_mass=m_e, tip_q=q_value,
        axial_stiffness=ea)
    flexible = modes.omega[1:] if plane == "in_plane" else modes.omega
    assert_allclose(flexible, reference[: len(flexible)], rtol=1e-9)


@pytest.mark.parametrize("plane", PLANES)
def test_gravity_gradient_vs_shooting(plane):
    tether = Tether(length=20000.0, mass_per_length=0.02, axial_stiffness=2.0e5)
    model = GravityGradientTension(lower_mass=1000.0, upper_mass=1000.0, lower_radius=6.778e6)
    eq = equilibrium(tether, model)
    modes = continuum_modes(tether, model, plane, 3, equilibrium_state=eq)

    def q(s):
        return float(transverse_stiffness(model, eq.rate, eq.position_at(s)).for_plane(plane))

    reference = _shooting_omegas(lambda s: float(eq.tension_at(s)), q, 0.02, 20000.0, 3,
                                 0.025, axial_stiffness=2.0e5)
    assert len(reference) == 3
    assert_allclose(modes.omega, reference, rtol=1e-9)
    # gravity stiffens both planes; the orbit's centrifugal term softens the in-plane one
    string = taut_string_omega(np.arange(1, 4), 20000.0, np.mean(eq.tension), 0.02, 2.0e5)
    assert np.all(modes.omega > 0.9 * string)


# --------------------------------------------------------------------------- convergence
@pytest.mark.parametrize("model", [RotatingTension(0.2, 0.0, "free"),
                                   RotatingTension(0.2, 50.0, "fixed"),
                                   RotatingTension(0.2, 5.0, "free")],
                         ids=["free-tip-no-mass", "fixed-tip", "free-tip-mass"])
def test_spectral_convergence(model):
    """Error of omega_1..omega_10 falls exponentially with the degree N (log err linear in N).

    Strong stretch (T/EA up to 0.1) so that T is not a low-order polynomial.
    """
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e3)
    converged = continuum_modes(tether, model, "out_of_plane", 10, degree=64).omega
    degrees = np.arange(12, 32, 2)
    errors = np.array([np.max(_relative(continuum_modes(tether, model, "out_of_plane", 10,
                                                        degree=n).omega, converged))
                       for n in degrees])
    above_floor = errors > 1e-12
    assert np.count_nonzero(above_floor) >= 3, errors
    rate = -np.polyfit(degrees[above_floor], np.log10(errors[above_floor]), 1)[0]
    assert rate > 0.3, f"observed {rate:.3f} decades per degree"
    assert errors[-1] < 1e-12, f"finest error {errors[-1]:.3g}"
    # and the adaptive default reaches 1e-12 on the first 10 modes
    adaptive = continuum_modes(tether, model, "out_of_plane", 10).omega
    assert np.max(_relative(adaptive, converged)) < 1e-12


def test_single_rigid_mode_is_zero():
    """Only the rigid swing asked for: still listed as exactly 0."""
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
    modes = continuum_modes(tether, RotatingTension(0.2, 5.0, "free"), "in_plane", 1)
    assert modes.omega.tolist() == [0.0]
    assert abs(modes.omega_squared[0]) < 1e-12 * 0.2**2


# --------------------------------------------------------------------------- errors
def test_slack_tether_propagates():
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
    with pytest.raises(SlackTetherError):
        continuum_modes(tether, RotatingTension(0.2, 0.0, "fixed"), "in_plane", 3)


def test_bad_plane():
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
    with pytest.raises(ValueError, match="unknown plane 'radial'"):
        continuum_modes(tether, UniformTension(80.0), "radial", 3)
