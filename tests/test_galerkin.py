"""Galerkin model of Section III: matrices vs quadrature of the PDE projection, eq. (26)
from eqs. (23)-(25), the errata of eq. (27), steady-flow eigenvalues vs the exact string
with flow, the energy-like invariant and the transient frequency.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from fem_tether.errors import SolveError
from fem_tether.exact import fluid_string_omega, fluid_string_omega_no_gyro
from fem_tether.galerkin import (
    FlowParameters,
    GalerkinModel,
    acceleration_shape_matrix,
    check_divergence,
    gyroscopic_shape_matrix,
    simulate,
    steady_flow_omega,
    zero_crossing_frequency,
)
from fem_tether.model import Case, Fluid, Tether, Transient, UniformTension

L, T, RHO_T, RHO_F, EA = 100.0, 40.0, 0.5, 0.3, 1.0e5
M = RHO_T + RHO_F


def params(c0=5.0, mu=0.0, lam=0.0, zeta=0.0, ea=EA):
    return FlowParameters(L, T, RHO_T, RHO_F, ea, c0, mu, lam, zeta)


def flow_case(c0=5.0, mu=0.0, lam=0.0, zeta=0.0, modes=4, duration=300.0, a=0.01,
              method="DOP853", rtol=1e-10, atol=1e-13):
    return Case(
        name="flow-test",
        tether=Tether(L, RHO_T, EA, damping_ratio=zeta),
        tension=UniformTension(T),
        analyses=("transient",),
        fluid=Fluid(RHO_F, c0, mu, lam),
        transient=Transient(duration, a, modes, initial_midspan_out=0.5 * a, method=method,
                            rtol=rtol, atol=atol),
    )


# Gauss-Legendre quadrature on [0, L], enough points for the products of sines used here.
_XG, _WG = np.polynomial.legendre.leggauss(400)
X = 0.5 * L * (_XG + 1.0)
W = 0.5 * L * _WG


def sines(n_modes):
    k = np.arange(1, n_modes + 1)[:, None] * np.pi / L
    return np.sin(k * X), k * np.cos(k * X), -(k**2) * np.sin(k * X)


def project(field):
    """Galerkin projection of a field (…, x) on sin(r pi x / L), divided by m L / 2."""
    phi, _, _ = sines(N)
    return (field * W) @ phi.T / (M * L / 2.0)


N = 7


def test_gyroscopic_matrix_is_the_quadrature_of_2_rho_f_c_v_xt():
    c = 3.0
    phi, dphi, _ = sines(N)
    # column n: the term 2 rho_F c v_xt for v_n' = 1, projected on every r
    quad = np.array([project(2.0 * RHO_F * c * dphi[n]) for n in range(N)]).T
    model = GalerkinModel.from_params(params(c0=c), N)
    assert_allclose(c * model.gyroscopic, quad, rtol=1e-10, atol=1e-13)
    # it acts on the OTHER modes' velocities: zero diagonal, nonzero off-diagonal, and
    # skew-symmetric; the printed eq. (27) (sum multiplying v_r') would be diagonal
    assert_allclose(np.diag(quad), 0.0, atol=1e-13)
    assert abs(quad[0, 1]) > 1e-3
    assert_allclose(quad, -quad.T, rtol=1e-10, atol=1e-13)
    printed_diag = 4.0 * RHO_F * c / (L * M) * gyroscopic_shape_matrix(N).sum(axis=1)
    assert np.max(np.abs(printed_diag)) > 1e-3  # the misprint is not a harmless no-op


def test_acceleration_matrix_is_the_quadrature_of_the_cdot_term():
    cdot = 0.7
    phi, _, d2phi = sines(N)
    quad = np.array([project(RHO_F * cdot * (L / 2.0 - X) * d2phi[n]) for n in range(N)]).T
    model = GalerkinModel.from_params(params(), N)
    assert_allclose(cdot * model.acceleration, quad, rtol=1e-10, atol=1e-13)
    # the printed denominator (n^2 - r^2) instead of (n^2 - r^2)^2 does not match
    r = np.arange(1, N + 1)[:, None]
    n = np.arange(1, N + 1)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        printed = np.where((r + n) % 2 == 1, 8.0 * n**3 * r / (n**2 - r**2), 0.0)
    printed = -RHO_F * cdot / (L * M) * printed
    assert np.max(np.abs(printed - quad)) > 0.1 * np.max(np.abs(quad))


def test_odd_rule_both_series_vanish_unless_r_plus_n_is_odd():
    phi, dphi, d2phi = sines(N)
    gyro = np.array([project(dphi[n]) for n in range(N)]).T
    acc = np.array([project((L / 2.0 - X) * d2phi[n]) for n in range(N)]).T
    r = np.arange(1, N + 1)[:, None]
    n = np.arange(1, N + 1)[None, :]
    even = (r + n) % 2 == 0
    assert_allclose(gyro[even], 0.0, atol=1e-12)
    assert_allclose(acc[even], 0.0, atol=1e-12)
    assert np.all(np.abs(gyro[~even]) > 1e-4)
    assert np.all(np.abs(acc[~even]) > 1e-6)
    assert_allclose(gyroscopic_shape_matrix(N)[even], 0.0, atol=0)
    assert_allclose(acceleration_shape_matrix(N)[even], 0.0, atol=0)


def test_rhs_is_the_projection_of_pde_26_for_a_random_state():
    """Every term of (26) and its w companion, nonlinear term included, by quadrature."""
    rng = np.random.default_rng(7)
    c, mu, lam, zeta = 4.0, 0.3, 0.45, 0.02
    model = GalerkinModel.from_params(params(c, mu, lam, zeta), N)
    y = rng.normal(scale=[0.5] * (2 * N) + [0.2] * (2 * N))
    t = 3.3
    ct = c * (1 + mu * np.cos(lam * t))
    cdot = -c * mu * lam * np.sin(lam * t)
    phi, dphi, d2phi = sines(N)
    v, w, vt, wt = (y[i * N:(i + 1) * N] @ phi for i in range(4))
    vx, wx = y[:N] @ dphi, y[N:2 * N] @ dphi
    vxt, wxt = y[2 * N:3 * N] @ dphi, y[3 * N:] @ dphi
    vxx, wxx = y[:N] @ d2phi, y[N:2 * N] @ d2phi
    stretch = np.sum((vx**2 + wx**2) * W)
    omega1_rest = np.pi / L * np.sqrt(T / M)
    kappa0 = 2.0 * zeta * omega1_rest * M / RHO_T

    def others(u_xt, u_t, u_xx):  # all terms of (26) except (rho_F + rho_T) u_tt
        return (2 * RHO_F * ct * u_xt + (RHO_F * ct**2 - T) * u_xx + kappa0 * RHO_T * u_t
                - EA / (2 * L) * u_xx * stretch + u_xx * RHO_F * cdot * (L / 2 - X))

    acc_v = -project(others(vxt, vt, vxx))
    acc_w = -project(others(wxt, wt, wxx))
    out = model.rhs(t, y)
    assert_allclose(out[:2 * N], y[2 * N:], rtol=0, atol=0)
    assert_allclose(out[2 * N:], np.concatenate([acc_v, acc_w]), rtol=1e-9,
                    atol=1e-12 * np.max(np.abs(acc_v)))
    # the vectorised form gives the same columns
    ys = np.stack([y, 0.5 * y, -y], axis=1)
    assert_allclose(model.rhs(t, ys), np.stack([model.rhs(t, col) for col in ys.T], axis=1),
                    rtol=1e-13, atol=1e-15)


def test_eq26_follows_from_23_and_24_without_longitudinal_inertia():
    """Quasi-static axial eq. (23) -> u; put it in (24): the rho_F c_dot v_x term cancels
    and (26) remains, up to O(T/EA) and the dropped local terms O(T v_x^2)."""
    rng = np.random.default_rng(3)
    ea = 1.0e9  # T/EA = 4e-8
    a = rng.normal(scale=0.01, size=N)
    b = rng.normal(scale=0.01, size=N)
    phi, dphi, d2phi = sines(N)
    vx, vxx = a @ dphi, a @ d2phi
    wx, wxx = b @ dphi, b @ d2phi
    q = vx**2 + wx**2
    qx = 2 * (vx * vxx + wx * wxx)

    def residuals(cdot):
        # (23) without inertia and axial damping: d/dx [EA u_x + (EA - T) q/2] = rho_F c_dot
        #  -> N(x) = N0 + rho_F c_dot x, N0 from u(0) = u(L) = 0 (int u_x dx = 0)
        n0 = ((ea - T) / 2.0 * np.sum(q * W) - RHO_F * cdot * L**2 / 2.0) / L
        axial = n0 + RHO_F * cdot * X
        ux = (axial - (ea - T) * q / 2.0) / ea
        uxx = (RHO_F * cdot - (ea - T) * qx / 2.0) / ea
        assert abs(np.sum(ux * W)) < 1e-9 * np.max(np.abs(ux)) * L  # u(L) = u(0)
        # x-dependent terms of (24), with u_x^2 dropped (second order in u_x):
        d_bracket = T * vxx + (ea - T) * ((uxx + qx / 2.0) * vx + (ux + q / 2.0) * vxx)
        eq24 = RHO_F * cdot * vx - d_bracket
        eq26 = (-T * vxx - ea / (2 * L) * vxx * np.sum(q * W)
                + vxx * RHO_F * cdot * (L / 2 - X))
        return eq24, eq26

    cdot = 0.9
    e24, e26 = residuals(cdot)
    s24, s26 = residuals(0.0)
    # the c_dot parts (linear in c_dot) agree: rho_F c_dot v_x of (24) has cancelled
    scale = np.max(np.abs(RHO_F * cdot * vx))
    assert_allclose(e24 - s24, e26 - s26, rtol=0, atol=1e-6 * scale)
    # keeping rho_F c_dot v_x in (26) would be an O(1) error of that part
    assert np.max(np.abs((e24 - s24) - (e26 - s26 + RHO_F * cdot * vx))) > 0.5 * scale
    # and the whole residuals agree to the neglected orders: max(q) (local T q/2 terms)
    assert_allclose(e24, e26, rtol=0, atol=(4 * np.max(q) + 4 * T / ea) * np.max(np.abs(e26)))


def test_single_mode_frequency_is_eq30_and_the_gyroscopic_term_lowers_it():
    p = params(c0=5.0)
    assert_allclose(steady_flow_omega(p, 1), fluid_string_omega_no_gyro(1, L, T, RHO_T, RHO_F,
                                                                        5.0), rtol=1e-13)
    exact = fluid_string_omega(np.arange(1, 4), L, T, RHO_T, RHO_F, 5.0)
    assert np.all(steady_flow_omega(p, 32)[:3] < fluid_string_omega_no_gyro(
        np.arange(1, 4), L, T, RHO_T, RHO_F, 5.0))
    assert_allclose(steady_flow_omega(p, 32)[:3], exact, rtol=2e-5)


@pytest.mark.parametrize("c0", [2.0, 5.0, 9.0])
def test_quadratic_eigenvalues_converge_to_the_exact_string_with_flow_at_order_3(c0):
    p = params(c0=c0)
    exact = fluid_string_omega(np.array([1, 2]), L, T, RHO_T, RHO_F, c0)
    ns = np.array([16, 32, 64, 128])
    err = np.array([np.abs(steady_flow_omega(p, n)[:2] - exact) / exact for n in ns])
    for k in range(2):
        slope = np.polyfit(np.log(ns), np.log(err[:, k]), 1)[0]
        assert abs(slope + 3.0) < 0.25, f"mode {k + 1}: observed order {-slope:.3f}, expected 3"
    assert np.all(err[-1] < 1e-6)


def test_divergence_is_refused_with_the_reason():
    c_div = np.sqrt(T / RHO_F)
    check_divergence(params(c0=0.99 * c_div))
    with pytest.raises(SolveError, match="divergence"):
        check_divergence(params(c0=c_div))
    with pytest.raises(SolveError, match=r"c_0 \(1 \+ mu\)"):
        check_divergence(params(c0=0.8 * c_div, mu=0.3, lam=0.5))
    with pytest.raises(SolveError, match="divergence"):
        steady_flow_omega(params(c0=1.01 * c_div), 4)
    with pytest.raises(SolveError, match="divergence"):
        simulate(flow_case(c0=0.8 * c_div, mu=0.3, lam=0.5))


def test_local_tension_from_cdot():
    p = params(c0=5.0, mu=0.4, lam=0.6)
    lt = p.min_local_tension()
    # max |c_dot| = c0 mu lam at phase pi/2, where c = c0: T - rho_F c0 mu lam L / 2
    assert_allclose(lt.tension, T - RHO_F * 5.0 * 0.4 * 0.6 * L / 2, rtol=1e-6)
    assert lt.effective < lt.tension - RHO_F * 5.0**2 * 0.5
    assert params(c0=5.0, mu=0.9, lam=2.0).min_local_tension().tension < 0


def _energy_drift(model, coordinates):
    h = model.energy(coordinates)
    return np.max(np.abs(h - h[0])) / h[0]


def test_energy_invariant_is_conserved_without_damping_and_pulsation():
    case = flow_case(c0=6.0, duration=400.0, a=0.6, modes=5, rtol=1e-12, atol=1e-15)
    tr = simulate(case)
    model = GalerkinModel.from_case(case)
    assert np.max(np.abs(tr.coordinates[5:10])) > 0.1  # out of plane moves, coupled via EA
    assert _energy_drift(model, tr.coordinates) < 1e-9
    # the printed eq. (27) (gyroscopic sum on v_r') is not conservative
    printed = dataclasses.replace(
        model, gyroscopic=np.diag(model.gyroscopic.sum(axis=1)))
    # (its diagonal "damping" c sum_n g_rn is negative for the low modes: the response grows)
    sol = solve_ivp(printed.rhs, (0, 60.0), tr.coordinates[:, 0], method="DOP853",
                    rtol=1e-10, atol=1e-13, t_eval=np.linspace(0.0, 60.0, 200))
    assert _energy_drift(printed, sol.y) > 1e-2


def test_rk4_with_6000_steps_per_cycle_agrees_with_dop853():
    case = flow_case(c0=5.0, mu=0.4, lam=0.565, zeta=0.01, duration=120.0, a=0.1)
    ref = simulate(case)
    rk4 = simulate(case, method="rk4")
    assert rk4.steps >= 6000 * 120.0 * ref.omega1 / (2 * np.pi)
    assert_allclose(rk4.midspan, ref.midspan, rtol=0, atol=1e-9)
    assert_allclose(rk4.midspan_out, ref.midspan_out, rtol=0, atol=1e-9)
    assert_allclose(ref.midspan[0], 0.1, rtol=1e-14)
    assert_allclose(ref.midspan_out[0], 0.05, rtol=1e-14)
    assert ref.t[0] == 0.0 and ref.t[-1] == 120.0


def test_steady_flow_transient_frequency_matches_the_exact_string():
    """Start on the Galerkin mode 1 (N = 16): the midspan oscillates at omega_1."""
    c0, n = 5.0, 16
    p = params(c0=c0)
    model = GalerkinModel.from_params(p, n)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -model.stiffness(c0)
    a[n:, n:] = -c0 * model.gyroscopic
    s, vec = np.linalg.eig(a)
    k = np.argmin(np.where(s.imag > 0, s.imag, np.inf))
    mode = vec[:, k] / vec[0, k]
    y0 = np.zeros(4 * n)
    y0[:n] = 1e-3 * mode[:n].real
    y0[2 * n:3 * n] = 1e-3 * mode[n:].real
    case = flow_case(c0=c0, modes=n, duration=2000.0, a=0.0)
    tr = simulate(case, initial_state_vector=y0, samples=5000)
    omega = zero_crossing_frequency(tr.t, tr.midspan)
    exact = fluid_string_omega(1, L, T, RHO_T, RHO_F, c0)
    assert_allclose(omega, exact, rtol=5e-5)
    assert abs(omega - fluid_string_omega_no_gyro(1, L, T, RHO_T, RHO_F, c0)) > 1e-2 * exact
    # released from the sine shape (the case's initial condition), N = 8: mode 1 dominates
    tr = simulate(flow_case(c0=c0, modes=8, duration=2000.0, a=1e-3), samples=5000)
    assert_allclose(zero_crossing_frequency(tr.t, tr.midspan), exact, rtol=2e-3)


def test_jacobian_matches_finite_differences_of_the_rhs():
    model = GalerkinModel.from_params(params(c0=4.0, mu=0.3, lam=0.5, zeta=0.01), 5)
    rng = np.random.default_rng(11)
    y = rng.normal(scale=0.3, size=20)
    jac = model.jacobian(2.1, y)
    h = 1e-6
    fd = np.stack([(model.rhs(2.1, y + h * e) - model.rhs(2.1, y - h * e)) / (2 * h)
                   for e in np.eye(20)], axis=1)
    assert_allclose(jac, fd, rtol=1e-7, atol=1e-9)
    # Radau (uses it) agrees with DOP853
    case = flow_case(c0=5.0, mu=0.4, lam=0.565, zeta=0.01, duration=30.0, a=0.2)
    assert_allclose(simulate(case, method="Radau").midspan, simulate(case).midspan,
                    rtol=0, atol=1e-8)
