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
        assert modes.omega[0] == 0.0  # rigid swing, exactly 0 by the contract rule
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
    assert modes.omega[0] == 0.0  # the rigid translation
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
    x = rotating_stretched_equilibrium(
        out_of_plane.s, 100.0, 0.5, axial_stiffness, 0.2, end_mass
    ).position
    assert_allclose(out_of_plane.shapes[0], x / x[-1], atol=1e-11)


# --------------------------------------------------------------------------- shooting references
def _shooting_omegas(
    tension, q, rho, length, count, omega_max, tip_mass=0.0, tip_q=0.0, axial_stiffness=np.inf
):
    """Independent: DOP853 shooting w' = y/p, y' = -rho (omega^2 - q) w from w(0)=0, y(0)=1;
    roots of the tip residual found by a scan and brentq."""

    def residual(omega):
        def rhs(s, z):
            t = tension(s)
            p = t / (1.0 + t / axial_stiffness)
            return [z[1] / p, -rho * (omega**2 - q(s)) * z[0]]

        w, y = solve_ivp(
            rhs, (0.0, length), [0.0, 1.0], method="DOP853", rtol=1e-13, atol=1e-13 * length
        ).y[:, -1]
        if tip_mass == 0.0 and tip_q == 0.0:
            return w  # fixed tip
        return y - tip_mass * (omega**2 - tip_q) * w

    grid = np.linspace(1e-3 * omega_max, omega_max, 60)
    values = [residual(omega) for omega in grid]
    roots = [
        brentq(residual, a, b, xtol=1e-14 * omega_max, rtol=1e-14)
        for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True)
        if fa * fb < 0.0
    ]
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
        lambda s: q_value,
        rho,
        length,
        4,
        3.2,
        axial_stiffness=ea,
    )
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
        lambda s: q_value,
        rho,
        length,
        4,
        1.8,
        tip_mass=m_e,
        tip_q=q_value,
        axial_stiffness=ea,
    )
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

    reference = _shooting_omegas(
        lambda s: float(eq.tension_at(s)), q, 0.02, 20000.0, 3, 0.025, axial_stiffness=2.0e5
    )
    assert len(reference) == 3
    assert_allclose(modes.omega, reference, rtol=1e-9)
    # gravity stiffens both planes; the orbit's centrifugal term softens the in-plane one
    string = taut_string_omega(np.arange(1, 4), 20000.0, np.mean(eq.tension), 0.02, 2.0e5)
    assert np.all(modes.omega > 0.9 * string)


# --------------------------------------------------------------------------- convergence
@pytest.mark.parametrize(
    "model",
    [
        RotatingTension(0.2, 0.0, "free"),
        RotatingTension(0.2, 50.0, "fixed"),
        RotatingTension(0.2, 5.0, "free"),
    ],
    ids=["free-tip-no-mass", "fixed-tip", "free-tip-mass"],
)
def test_spectral_convergence(model):
    """Error of omega_1..omega_10 falls exponentially with the degree N (log err linear in N).

    Strong stretch (T/EA up to 0.1) so that T is not a low-order polynomial.
    """
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e3)
    converged = continuum_modes(tether, model, "out_of_plane", 10, degree=64).omega
    degrees = np.arange(12, 32, 2)
    errors = np.array(
        [
            np.max(
                _relative(
                    continuum_modes(tether, model, "out_of_plane", 10, degree=n).omega, converged
                )
            )
            for n in degrees
        ]
    )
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


# --------------------------------------------------------------------------- Coriolis problem
def _coriolis_shooting(length, rho, ea, spin, m_e, omega_guesses, width=0.02):
    """Independent: shooting of the coupled equations of fem_tether.continuum's docstring.

    With u e^{i omega t} and w = i v e^{i omega t} the system is real:
    (EA u')' + rho Omega^2 u + rho omega^2 u - 2 rho omega Omega v = 0,
    (p v')' + rho (omega^2 - q) v - 2 rho omega Omega u = 0   (q = -Omega^2, a' = Omega^2),
    u(0) = v(0) = 0; fixed tip: v(L) = 0, EA u'(L) = m_e (omega^2 + Omega^2) u(L).
    State (u, N = EA u', v, P = p v'), two shots from (N, P)(0) = (1, 0), (0, 1); the
    frequency makes the 2 x 2 determinant of the tip residuals vanish."""

    def equilibrium_at(s):
        eq = rotating_stretched_equilibrium(s, length, rho, ea, spin, m_e)
        return eq.tension

    def residuals(omega):
        def rhs(s, z):
            u, n, v, p_v = z
            t = equilibrium_at(s)
            p = t / (1.0 + t / ea)
            return [
                n / ea,
                -rho * (spin**2 + omega**2) * u + 2 * rho * omega * spin * v,
                p_v / p,
                -rho * (omega**2 + spin**2) * v + 2 * rho * omega * spin * u,
            ]

        rows = []
        for start in ([0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]):
            u, n, v, _ = solve_ivp(
                rhs, (0.0, length), start, method="DOP853", rtol=1e-13, atol=1e-16
            ).y[:, -1]
            rows.append([v, n - m_e * (omega**2 + spin**2) * u])
        return np.linalg.det(np.array(rows).T)

    roots = []
    for guess in omega_guesses:
        grid = np.linspace(guess * (1 - width), guess * (1 + width), 9)
        values = [residuals(w) for w in grid]
        brackets = [
            (a, b)
            for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True)
            if fa * fb < 0
        ]
        assert len(brackets) == 1, (guess, values)
        roots.append(brentq(residuals, *brackets[0], xtol=1e-15 * guess, rtol=1e-14))
    return np.array(roots)


def test_coriolis_against_shooting_of_the_coupled_equations():
    """EA = 1e4 N: the Coriolis coupling moves omega_1 by ~1 %; the spectral solution of the
    coupled problem agrees with an independent shooting of the same ODEs to 1e-9."""
    from fem_tether.continuum import continuum_coriolis_modes

    length, rho, ea, spin, m_e = 100.0, 0.5, 1.0e4, 0.2, 50.0
    tether = Tether(length=length, mass_per_length=rho, axial_stiffness=ea)
    model = RotatingTension(spin, m_e, "fixed")
    coupled = continuum_coriolis_modes(tether, model, 3).omega
    plain = continuum_modes(tether, model, "in_plane", 3).omega
    assert abs(coupled[0] / plain[0] - 1.0) > 1e-2  # the coupling really acts
    reference = _coriolis_shooting(length, rho, ea, spin, m_e, coupled)
    assert_allclose(coupled, reference, rtol=1e-9)


def _condensed_shift(tether, model, n_modes):
    """EA -> inf with the axial DOFs condensed: the axial Coriolis force 2 rho Omega w_t
    loads the (static) axial spring, u' = F/EA, F(s) = int_s^L (force), giving
    d(omega^2)/omega^2 = -4 Omega^2 int F^2 ds / (EA int rho w^2 ds) with
    F = int_s^L rho w ds' (fixed tip: the tip body does not move transversely)."""
    from scipy.integrate import cumulative_trapezoid, trapezoid

    modes = continuum_modes(tether, model, "in_plane", n_modes, n_points=4001)
    s, rho = modes.s, tether.mass_per_length
    shifts = []
    for w in modes.shapes:
        running = cumulative_trapezoid(rho * w, s, initial=0.0)
        force = running[-1] - running
        shifts.append(
            -4.0
            * model.spin_rate**2
            * trapezoid(force**2, s)
            / (tether.axial_stiffness * trapezoid(rho * w**2, s))
        )
    return np.array(shifts)


def test_coriolis_condensed_limit_for_stiff_tethers():
    """The Coriolis shift tends to the condensed first-order formula as EA -> inf (the
    relative difference ~ 1/EA): the factor 2 Omega of the Coriolis force and its sign
    are fixed independently of the discretisation (a doubled matrix gives 4 x the shift)."""
    from fem_tether.continuum import continuum_coriolis_modes

    model = RotatingTension(0.2, 50.0, "fixed")
    stiffness = np.array([1e7, 1e8, 1e9])
    errors = []
    for ea in stiffness:
        tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=float(ea))
        coupled = continuum_coriolis_modes(tether, model, 3).omega
        plain = continuum_modes(tether, model, "in_plane", 3).omega
        shift = coupled**2 / plain**2 - 1.0
        predicted = _condensed_shift(tether, model, 3)
        assert np.all(shift < 0.0)  # Coriolis coupling lowers omega
        errors.append(np.max(np.abs(shift / predicted - 1.0)))
    errors = np.array(errors)
    assert errors[-1] < 1e-3
    slope = np.polyfit(np.log(stiffness), np.log(errors), 1)[0]
    assert abs(slope + 1.0) < 0.1, f"approach ~ EA^{slope:.2f}, expected EA^-1"


@pytest.mark.parametrize("end_mass", [0.0, 5.0])
def test_coriolis_free_tip_keeps_the_rigid_swing_and_the_legendre_limit(end_mass):
    """w = x0(s), u = 0 solves K x = 0 also with Coriolis: omega_1 = 0 exactly; without
    end mass and with EA -> inf the other modes are Legendre's (Coriolis acts only
    through the axial compliance)."""
    from fem_tether.continuum import continuum_coriolis_modes

    for ea in (1.0e4, 1.0e12):
        tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=ea)
        model = RotatingTension(0.2, end_mass, "free")
        coupled = continuum_coriolis_modes(tether, model, 5).omega
        plain = continuum_modes(tether, model, "in_plane", 5).omega
        assert coupled[0] == 0.0 and plain[0] == 0.0
        if ea == 1.0e4:
            assert np.all(np.abs(coupled[1:] / plain[1:] - 1.0) > 1e-6)
        elif end_mass == 0.0:
            legendre = rotating_free_tip_omega(5, 0.2, "in_plane")
            assert_allclose(coupled[1:], legendre[1:], rtol=1e-9)


def test_coriolis_vanishes_as_the_spin_rate_squared_relative_to_omega():
    """Omega -> 0 at fixed tension scale: the relative Coriolis shift ~ Omega^2 / (EA/...)
    (the tip tension is M_E L Omega^2, so omega ~ Omega; the shift ratio ~ rho Omega^2 L^2
    / EA, slope 2 in Omega)."""
    from fem_tether.continuum import continuum_coriolis_modes

    rates = np.array([0.05, 0.1, 0.2])
    shifts = []
    for rate in rates:
        tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
        model = RotatingTension(float(rate), 50.0, "fixed")
        coupled = continuum_coriolis_modes(tether, model, 2).omega
        plain = continuum_modes(tether, model, "in_plane", 2).omega
        shifts.append(abs(coupled[0] / plain[0] - 1.0))
    slope = np.polyfit(np.log(rates), np.log(shifts), 1)[0]
    assert abs(slope - 2.0) < 0.05, f"shift ~ Omega^{slope:.3f}"


def test_light_end_mass_boundary_layer_converges():
    """M_T/M_E = 1e4: a tension layer of M_E/rho = 1e-4 L at the held tip. The square-root
    map keeps the degree modest and the answer independent of it
    (it did not converge below degree 1024 before)."""
    end_mass = 0.005
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1.0e6)
    model = RotatingTension(0.2, end_mass)
    modes = continuum_modes(tether, model, "in_plane", 3)
    assert modes.degree <= 300 and modes.change < 1e-11
    reference = _shooting_omegas(
        lambda s: rotating_stretched_equilibrium(s, 100.0, 0.5, 1.0e6, 0.2, end_mass).tension,
        lambda s: -0.04,
        0.5,
        100.0,
        3,
        1.0,
        axial_stiffness=1.0e6,
    )
    assert_allclose(modes.omega, reference, rtol=1e-9)


@pytest.mark.parametrize("bending", [1e-2, 1e2, 1e4])
def test_bending_pinned_beam_exact(bending):
    """EI > 0, moment-free held ends: sine modes, omega^2 = (p k^2 + EI k^4)/rho."""
    from fem_tether.exact import pinned_beam_string_omega

    tether = Tether(100.0, 0.5, 1.0e6, bending_stiffness=bending)
    modes = continuum_modes(tether, UniformTension(100.0), "in_plane", 6)
    reference = pinned_beam_string_omega(np.arange(1, 7), 100.0, 100.0, 0.5, bending, 1.0e6)
    assert_allclose(modes.omega, reference, rtol=1e-12)
    expected = np.sin(np.outer(np.arange(1, 7), np.pi * modes.s / 100.0))
    expected /= np.max(np.abs(expected), axis=1)[:, None]
    assert_allclose(modes.shapes, expected, atol=1e-10)
