"""Perturbation theory of the paper's Section II: closed forms, errata, orders, Table 1.

References used here are independent of ``fem_tether.perturbation``: a Chebyshev
collocation solution of (T V')' + rho (omega^2 - q) V = 0 written in this file,
hand-derived integrals, and the paper's printed numbers (validation/paper/table1.toml).
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.interpolate import BarycentricInterpolator
from scipy.linalg import eig

from fem_tether import perturbation as pt
from fem_tether.model import GravityGradientTension, RotatingTension, Tether
from fem_tether.resources import validation_file
from fem_tether.tension import orbit_rate_inextensible


# --------------------------------------------------------------------------- reference solver
def _cheb(n):
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.hstack([2.0, np.ones(n - 1), 2.0]) * (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    d = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    return d - np.diag(d.sum(axis=1)), x


def reference_modes(length, tension, rho, q, n_modes, nodes=96):
    """Chebyshev collocation of -(T V')' + rho q V = omega^2 rho V, V(0) = V(l) = 0.

    Returns omega^2 (ascending) and the eigenvectors at the interior nodes x.
    """
    d, xi = _cheb(nodes)
    x = (xi + 1.0) * length / 2.0
    d = d * 2.0 / length
    t = tension(x) * np.ones_like(x)
    r = rho(x) * np.ones_like(x)
    qq = q(x) * np.ones_like(x)
    a = (-d @ np.diag(t) @ d + np.diag(r * qq))[1:-1, 1:-1]
    b = np.diag(r)[1:-1, 1:-1]
    w, v = eig(a, b)
    order = np.argsort(w.real)[:n_modes]
    return w.real[order], x[1:-1], v[:, order].real


def sine_coefficients(x_interior, values, length, n_coeff):
    """c_m = (2/l) int V sin(m pi x/l) dx of a mode given at the interior collocation nodes."""
    xs = np.concatenate(([length], x_interior, [0.0]))
    vs = np.concatenate(([0.0], values, [0.0]))
    interp = BarycentricInterpolator(xs, vs)
    g, w = np.polynomial.legendre.leggauss(200)
    xg = (g + 1.0) * length / 2.0
    wg = w * length / 2.0
    m = np.arange(1, n_coeff + 1)
    return 2.0 / length * (np.sin(np.outer(m, xg) * np.pi / length) @ (wg * interp(xg)))


# --------------------------------------------------------------------------- helpers
def _rotating(mu, ea=1e6):
    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=ea)
    return tether, RotatingTension(spin_rate=0.2, end_mass=tether.mass / mu)


def _rotating_reference(mu, plane, n_modes=10):
    tether, model = _rotating(mu)
    omega2 = model.spin_rate**2
    q0 = -omega2 if plane == "in_plane" else 0.0
    t0 = model.end_mass * tether.length * omega2

    def tension(x):
        return t0 + tether.mass_per_length * omega2 * (tether.length**2 - x**2) / 2.0

    w2, _, _ = reference_modes(
        tether.length, tension, lambda x: tether.mass_per_length, lambda x: q0, n_modes
    )
    return w2


# --------------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("plane", pt.PLANES)
@pytest.mark.parametrize("mu", [0.05, 0.5, 2.0])
def test_eq15_closed_form_matches_quadrature(plane, mu):
    tether, model = _rotating(mu)
    sol = pt.solve_perturbation(pt.rotating_problem(tether, model, plane), 8)
    assert_allclose(sol.b, pt.rotating_b(sol.modes, mu, plane), rtol=1e-10, atol=0)
    # the printed eq. (15) is beta, the relative change of omega^2 + Omega^2 (in plane)
    assert_allclose(sol.beta, pt.rotating_beta_printed(sol.modes, mu), rtol=1e-10, atol=0)


@pytest.mark.parametrize("n", [1, 2, 5])
def test_eq14_closed_form_matches_quadrature(n):
    mu = 0.7
    tether, model = _rotating(mu)
    sol = pt.solve_perturbation(pt.rotating_problem(tether, model, "in_plane"), 6)
    m = np.arange(1, sol.amplitude.shape[1] + 1)
    other = m != n
    assert_allclose(sol.amplitude[n - 1, other], pt.rotating_a(m[other], n, mu), rtol=0, atol=1e-12)
    assert sol.amplitude[n - 1, n - 1] == 0.0


def test_eq15_by_hand_integral():
    """beta_n = int delta V_n'^2 / int V_n'^2 with delta = (mu/2)(1 - xi^2): hand integral."""
    mu, n = 0.3, np.arange(1, 6)
    # int_0^1 (1 - xi^2) cos^2(n pi xi) d xi = 1/3 - 1/(4 n^2 pi^2)
    hand = mu / 2.0 * 2.0 * (1.0 / 3.0 - 1.0 / (4.0 * n**2 * np.pi**2))
    assert_allclose(pt.rotating_beta(n, mu), hand, rtol=1e-14)


@pytest.mark.parametrize("c", [0.0, 0.5, 0.99])
@pytest.mark.parametrize("big_l", [0.005, 0.015, 0.1])
def test_eq20_corrected_matches_quadrature(big_l, c):
    mu = 0.8
    sol = pt.solve_perturbation(pt.gravity_gradient_cubic_problem(mu, big_l, c), 6)
    assert_allclose(sol.beta, pt.gravity_gradient_beta(sol.modes, mu, big_l, c), rtol=1e-10, atol=0)


def test_eq20_printed_is_wrong():
    """Printed (20): 3/(n pi)^2 in the (l/r_1)^2 term and -L inside the c bracket."""
    mu, big_l, c = 0.8, 0.1, 0.5
    sol = pt.solve_perturbation(pt.gravity_gradient_cubic_problem(mu, big_l, c), 3)
    printed = pt.gravity_gradient_beta_printed(sol.modes, mu, big_l, c)
    assert np.all(np.abs(printed / sol.beta - 1.0) > 0.05)
    # at c = 0 only the (l/r_1)^2 coefficient differs: mu/2 L^2 (3/2)/(n pi)^2
    sol0 = pt.solve_perturbation(pt.gravity_gradient_cubic_problem(mu, big_l, 0.0), 3)
    diff = pt.gravity_gradient_beta_printed(sol0.modes, mu, big_l, 0.0) - sol0.beta
    assert_allclose(diff, mu / 2.0 * big_l**2 * 1.5 / (sol0.modes * np.pi) ** 2, rtol=1e-9)


def test_eq22_corrected_matches_quadrature():
    tether = Tether(length=67780.0, mass_per_length=0.0118, axial_stiffness=1e7)
    model = GravityGradientTension(lower_mass=1000.0, upper_mass=1000.0, lower_radius=6.778e6)
    rate = orbit_rate_inextensible(tether, model)
    mu = tether.mass / model.lower_mass
    big_l = tether.length / model.lower_radius
    c = pt.gravity_gradient_rate_parameter(tether, model, rate)
    f_1 = model.lower_mass * (model.gm / model.lower_radius**2 - model.lower_radius * rate**2)
    sol = pt.solve_perturbation(
        pt.gravity_gradient_cubic_problem(mu, big_l, c, length=tether.length), 4
    )
    m = np.arange(1, sol.amplitude.shape[1] + 1)
    kw = dict(
        gm=model.gm,
        tether_mass=tether.mass,
        lower_force=f_1,
        length=tether.length,
        lower_radius=model.lower_radius,
        rate=rate,
    )
    for n in sol.modes:
        other = m != n
        integral = pt.gravity_gradient_amplitude_integral(m[other], n, **kw)
        closed = pt.gravity_gradient_a(m[other], n, integral, tether.length)
        assert_allclose(closed, sol.amplitude[n - 1, other], rtol=0, atol=1e-12)
        printed = pt.gravity_gradient_a(
            m[other],
            n,
            pt.gravity_gradient_amplitude_integral_printed(m[other], n, **kw),
            tether.length,
        )
        assert np.max(np.abs(printed - sol.amplitude[n - 1, other])) > 1e-3 * np.max(np.abs(closed))


# --------------------------------------------------------------------------- errata evidence
def _generic_problem(eta, omega2):
    """T_0 = rho_0 = l = 1, delta = eta (1 - x^2), in plane q = -Omega^2 (Omega fixed)."""
    return pt.PerturbationProblem(
        pt.ReferenceString(1.0, 1.0, 1.0, -omega2), lambda x: eta * (1.0 - np.asarray(x) ** 2)
    )


def _generic_exact(eta, omega2, n_modes=3):
    w2, x, v = reference_modes(
        1.0, lambda x: 1.0 + eta * (1.0 - x**2), lambda x: 1.0, lambda x: -omega2, n_modes, nodes=64
    )
    return w2, x, v


def test_eq5_b_is_relative_to_omega_star_not_to_string_eigenvalue():
    """(10b)/(15) print beta (change of omega^2 + Omega^2); eq. (5) needs b = beta lambda*/omega*^2.

    With Omega^2 = pi^2/2 fixed, omega*_1^2 = pi^2/2 and lambda*_1 = pi^2: the factor is 2.
    """
    omega2, eta = np.pi**2 / 2.0, 1e-4
    sol = pt.solve_perturbation(_generic_problem(eta, omega2), 3)
    up, _, _ = _generic_exact(eta, omega2)
    down, _, _ = _generic_exact(-eta, omega2)
    slope = (up - down) / (2.0 * eta) / sol.omega_reference_squared  # d b / d eta, exact
    assert_allclose(sol.b / eta, slope, rtol=1e-6)
    assert abs(sol.beta[0] / eta / slope[0] - 1.0) > 0.4  # the printed reading is off by 2


def test_eq10b_printed_square_is_not_first_order():
    """Printed (10b) has [delta V_n']^2: quadratic in delta, so not the first-order b_n."""
    omega2, eta = np.pi**2 / 2.0, 1e-3
    sol = pt.solve_perturbation(_generic_problem(eta, omega2), 1)
    g, w = np.polynomial.legendre.leggauss(80)
    x, wx = (g + 1.0) / 2.0, w / 2.0
    k = np.pi
    delta = eta * (1.0 - x**2)
    # [delta V']' integrated against V (correct) and the printed [delta V']^2 V
    correct = -np.sum(wx * delta * (k * np.cos(k * x)) ** 2)
    printed = np.sum(wx * (delta * k * np.cos(k * x)) ** 2 * np.sin(k * x))
    lam_star = sol.string_eigenvalue[0]
    assert_allclose(-correct / (0.5 * lam_star), sol.beta[0], rtol=1e-12)
    assert abs(-printed / (0.5 * lam_star)) < 1e-2 * abs(sol.beta[0])


def test_eq10a_has_no_factor_one_plus_omega_ratio():
    """a_m from the exact eigenvector (Chebyshev) vs (10a): the printed factor
    (1 + Omega^2/omega_n^2) in the denominator (from the index n in eq. (11)) is wrong."""
    omega2, eta = np.pi**2 / 2.0, 1e-4
    sol = pt.solve_perturbation(_generic_problem(eta, omega2), 1)
    coeffs = []
    for sign in (1.0, -1.0):
        _, x, v = _generic_exact(sign * eta, omega2, 1)
        c = sine_coefficients(x, v[:, 0], 1.0, 6)
        coeffs.append(c / c[0])
    exact = (coeffs[0] - coeffs[1]) / (2.0 * eta)  # d a_m / d eta
    model_a = sol.amplitude[0, :6] / eta
    assert_allclose(model_a[1:], exact[1:], rtol=1e-5, atol=1e-9)
    factor = 1.0 + omega2 / sol.omega_reference_squared[0]  # = 2
    assert abs(model_a[1] / factor / exact[1] - 1.0) > 0.4


def test_eq7_reference_frequency_is_dimensionally_consistent():
    """omega*_n^2 = M_E (Omega n pi)^2 / (rho_0 l) - Omega^2 (eq. 7), read with rho_0 l in the
    denominator, is the uniform string T_0 = M_E l Omega^2 of eq. (1)."""
    tether, model = _rotating(0.5)
    omega2 = model.spin_rate**2
    t0 = model.end_mass * tether.length * omega2
    w2, _, _ = reference_modes(
        tether.length, lambda x: t0 + 0 * x, lambda x: tether.mass_per_length, lambda x: -omega2, 4
    )
    n = np.arange(1, 5)
    eq7 = (
        model.end_mass
        * (model.spin_rate * n * np.pi) ** 2
        / (tether.mass_per_length * tether.length)
        - omega2
    )
    assert_allclose(eq7, w2, rtol=1e-10)
    ref = pt.rotating_problem(tether, model, "in_plane").reference
    assert_allclose(ref.omega_squared(n), w2, rtol=1e-10)


def test_eq21_assumption_contradicts_equilibrium_eq16():
    """Omega from eq. (16) puts c = Omega^2 r_1^3/GM within ~1.5 l/r_1 of 1, not << 1."""
    r_1 = 6.778e6
    for big_l in (0.005, 0.010, 0.015):
        for mu in (0.4, 0.8, 1.2):
            tether = Tether(
                length=big_l * r_1, mass_per_length=mu * 1000.0 / (big_l * r_1), axial_stiffness=1e7
            )
            model = GravityGradientTension(1000.0, 1000.0, r_1)
            c = pt.gravity_gradient_rate_parameter(tether, model)
            assert_allclose(1.0 - c, 1.5 * big_l, rtol=0.05)
            consistent = pt.gravity_gradient_beta(1, mu, big_l, c)
            eq21 = pt.gravity_gradient_beta_small_rate(1, mu, big_l)
            assert consistent < 0.5 * eq21


# --------------------------------------------------------------------------- orders of accuracy
@pytest.mark.parametrize("plane", pt.PLANES)
def test_first_and_second_order_error_slopes_vs_reference(plane):
    """Inextensible rotating tether: error of omega ~ mu^2 (first), ~ mu^3 (second)."""
    mus = np.array([0.02, 0.04, 0.08, 0.16, 0.32])
    e1, e2 = [], []
    for mu in mus:
        tether, model = _rotating(mu)
        sol = pt.solve_perturbation(pt.rotating_problem(tether, model, plane), 10)
        exact = np.sqrt(_rotating_reference(mu, plane))
        e1.append(np.abs(sol.omega_first / exact - 1.0))
        e2.append(np.abs(sol.omega_second / exact - 1.0))
    e1, e2 = np.array(e1), np.array(e2)
    for k in range(10):
        s1 = np.polyfit(np.log(mus), np.log(e1[:, k]), 1)[0]
        s2 = np.polyfit(np.log(mus), np.log(e2[:, k]), 1)[0]
        assert abs(s1 - 2.0) < 0.1, f"mode {k + 1}: first-order slope {s1:.3f}, expected 2"
        assert abs(s2 - 3.0) < 0.1, f"mode {k + 1}: second-order slope {s2:.3f}, expected 3"
    assert np.all(e2 < e1)


def test_second_order_converges_in_basis_size():
    tether, model = _rotating(0.5)
    problem = pt.rotating_problem(tether, model, "in_plane")
    sols = {n: pt.solve_perturbation(problem, 5, basis=n) for n in (40, 80, 320)}
    err40 = np.max(np.abs(sols[40].b2 / sols[320].b2 - 1.0))
    err80 = np.max(np.abs(sols[80].b2 / sols[320].b2 - 1.0))
    # the tail of the second-order sum decays like basis^-3 (a_m K1_nm ~ m^-4)
    assert err40 < 3e-5
    assert err40 / err80 > 6.0, f"tail ratio {err40 / err80:.2f}, expected ~8"
    assert_allclose(sols[40].b, sols[320].b, rtol=1e-13)


def test_perturbed_shape_matches_reference_shape():
    """First-order shape (eq. 4) vs the exact mode shape, error O(mu^2) of max |w| = 1."""
    mu = 0.1
    tether, model = _rotating(mu)
    sol = pt.solve_perturbation(pt.rotating_problem(tether, model, "in_plane"), 3)
    omega2 = model.spin_rate**2
    t0 = model.end_mass * tether.length * omega2
    _, x, v = reference_modes(
        tether.length,
        lambda s: t0 + tether.mass_per_length * omega2 * (tether.length**2 - s**2) / 2.0,
        lambda s: tether.mass_per_length,
        lambda s: -omega2,
        3,
    )
    order = np.argsort(x)
    x, v = x[order], v[order]
    for n in (1, 2, 3):
        exact = pt.normalise_shape(x, v[:, n - 1])
        first = pt.normalise_shape(x, sol.shape(n, x))
        sine = pt.normalise_shape(x, np.sin(n * np.pi * x / tether.length))
        assert np.max(np.abs(first - exact)) < 0.1 * np.max(np.abs(sine - exact))
        assert np.max(np.abs(first - exact)) < 2.0 * mu**2


# --------------------------------------------------------------------------- Table 1
def _table1():
    return tomllib.loads(validation_file("paper/table1.toml").read_text(encoding="utf-8"))


def _table1_residuals(swap_rows: bool, formula: str, printed: bool):
    data = _table1()
    res = []
    for row in data["row"]:
        big_l = row["length_ratio"]
        if swap_rows:
            big_l = {0.010: 0.015, 0.015: 0.010}.get(big_l, big_l)
        for mu, value in zip(data["mass_ratios"], row["values"], strict=True):
            b = pt.gravity_gradient_beta_small_rate(row["n"], mu, big_l, printed=printed)
            res.append(float(pt.percent_change(b, formula)) - value)
    return np.array(res)


def test_table1_reproduced_by_eq21_series3_with_rows_swapped():
    """Eq. (21) as printed, percent = 100 (b/2 - b^2/8 + b^3/16), rows l/r_1 = 0.010 and
    0.015 swapped: all 18 numbers within half a unit of the last printed digit."""
    res = _table1_residuals(True, "series3", True)
    assert len(res) == 18
    assert np.max(np.abs(res)) <= 0.0005 + 1e-9


@pytest.mark.parametrize(
    "swap,formula", [(False, "series3"), (True, "sqrt"), (True, "half"), (False, "sqrt")]
)
def test_table1_other_readings_fail(swap, formula):
    res = _table1_residuals(swap, formula, True)
    assert np.max(np.abs(res)) > 0.02


def test_gravity_tension_from_the_top_is_eq17_at_the_equilibrium_rate():
    from fem_tether.tension import inextensible_tension

    tether = Tether(length=67780.0, mass_per_length=0.0118, axial_stiffness=1e7)
    model = GravityGradientTension(lower_mass=1000.0, upper_mass=700.0, lower_radius=6.778e6)
    s = np.linspace(0.0, tether.length, 50)
    rate = orbit_rate_inextensible(tether, model)
    eq17 = inextensible_tension(tether, model, s, rate=rate)
    assert_allclose(pt.gravity_gradient_tension(tether, model, s, rate), eq17, rtol=1e-9)
    # at another rate they differ by the force that holds M_1 at r_1
    other = 1.001 * rate
    diff = pt.gravity_gradient_tension(tether, model, s, other) - inextensible_tension(
        tether, model, s, rate=other
    )
    assert_allclose(diff, diff[0], rtol=1e-9)
    assert abs(diff[0]) > 1e-3 * abs(eq17[0])


@pytest.mark.parametrize("plane_q0", [-(np.pi**2) / 2.0, 0.0])
def test_general_tension_and_mass_gradient_orders(plane_q0):
    """Any delta(x), eps(x) (eqs. 2-3): first-order error ~ eta^2, second ~ eta^3, with
    Omega fixed (q_0 = -Omega^2 or 0); reference: Chebyshev with variable T and rho."""
    etas = np.array([0.01, 0.02, 0.04, 0.08])
    e1, e2 = [], []
    for eta in etas:
        problem = pt.PerturbationProblem(
            pt.ReferenceString(1.0, 1.0, 1.0, plane_q0),
            tension_gradient=lambda x, eta=eta: eta * (0.5 - np.asarray(x) ** 2),
            mass_gradient=lambda x, eta=eta: eta * np.sin(2.0 * np.asarray(x)),
        )
        sol = pt.solve_perturbation(problem, 4)
        w2, _, _ = reference_modes(
            1.0,
            lambda x, eta=eta: 1.0 + eta * (0.5 - x**2),
            lambda x, eta=eta: 1.0 + eta * np.sin(2.0 * x),
            lambda x: plane_q0,
            4,
            nodes=64,
        )
        e1.append(np.abs(sol.omega_squared_first / w2 - 1.0))
        e2.append(np.abs(sol.omega_squared_second / w2 - 1.0))
    e1, e2 = np.array(e1), np.array(e2)
    for k in range(4):
        s1 = np.polyfit(np.log(etas), np.log(e1[:, k]), 1)[0]
        s2 = np.polyfit(np.log(etas), np.log(e2[:, k]), 1)[0]
        assert abs(s1 - 2.0) < 0.1, f"mode {k + 1}: first-order slope {s1:.3f}"
        assert abs(s2 - 3.0) < 0.15, f"mode {k + 1}: second-order slope {s2:.3f}"
