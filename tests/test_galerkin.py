"""Galerkin model of Section III: matrices vs quadrature of the PDE projection, eq. (26)
from eqs. (23)-(25), the errata of eq. (27), steady-flow eigenvalues vs the exact string
with flow, the energy-like invariant and the transient frequency.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from fem_tether.cases import load_case
from fem_tether.errors import CaseError, SolveError
from fem_tether.exact import (
    fluid_string_omega,
    fluid_string_omega_no_gyro,
    pinned_beam_string_omega,
)
from fem_tether.galerkin import (
    DECAY_SAFETY,
    FREQUENCY_SAFETY,
    TRUNCATION_CONSTANT,
    FlowParameters,
    GalerkinModel,
    acceleration_shape_matrix,
    backbone_frequency_ratio,
    backbone_shift_error,
    bending_frequency_shift,
    check_divergence,
    frequency_truncation_bound,
    gyroscopic_shape_matrix,
    initial_state,
    linear_steady_matrix,
    modal_phase_frequency,
    simulate,
    simulate_case,
    steady_flow_omega,
    stretching_frequency_shift,
    string_eigenvalue,
)
from fem_tether.model import Case, Fluid, Tether, Transient, UniformTension
from fem_tether.signals import zero_crossing_frequency

L, T, RHO_T, RHO_F, EA = 100.0, 40.0, 0.5, 0.3, 1.0e5
M = RHO_T + RHO_F


def params(c0=5.0, mu=0.0, lam=0.0, zeta=0.0, ea=EA):
    return FlowParameters(L, T, RHO_T, RHO_F, ea, c0, mu, lam, zeta)


def flow_case(
    c0=5.0,
    mu=0.0,
    lam=0.0,
    zeta=0.0,
    modes=4,
    duration=300.0,
    a=0.01,
    method="DOP853",
    rtol=1e-10,
    atol=1e-13,
    samples=2000,
):
    return Case(
        name="flow-test",
        tether=Tether(L, RHO_T, EA, damping_ratio=zeta),
        tension=UniformTension(T),
        analyses=("transient",),
        fluid=Fluid(RHO_F, c0, mu, lam),
        transient=Transient(
            duration,
            a,
            modes,
            initial_midspan_out=0.5 * a,
            method=method,
            rtol=rtol,
            atol=atol,
            samples=samples,
        ),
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
    v, w, vt, wt = (y[i * N : (i + 1) * N] @ phi for i in range(4))
    vx, wx = y[:N] @ dphi, y[N : 2 * N] @ dphi
    vxt, wxt = y[2 * N : 3 * N] @ dphi, y[3 * N :] @ dphi
    vxx, wxx = y[:N] @ d2phi, y[N : 2 * N] @ d2phi
    stretch = np.sum((vx**2 + wx**2) * W)
    omega1_rest = np.pi / L * np.sqrt(T / M)
    kappa0 = 2.0 * zeta * omega1_rest * M / RHO_T

    def others(u_xt, u_t, u_xx):  # all terms of (26) except (rho_F + rho_T) u_tt
        return (
            2 * RHO_F * ct * u_xt
            + (RHO_F * ct**2 - T) * u_xx
            + kappa0 * RHO_T * u_t
            - EA / (2 * L) * u_xx * stretch
            + u_xx * RHO_F * cdot * (L / 2 - X)
        )

    acc_v = -project(others(vxt, vt, vxx))
    acc_w = -project(others(wxt, wt, wxx))
    out = model.rhs(t, y)
    assert_allclose(out[: 2 * N], y[2 * N :], rtol=0, atol=0)
    assert_allclose(
        out[2 * N :], np.concatenate([acc_v, acc_w]), rtol=1e-9, atol=1e-12 * np.max(np.abs(acc_v))
    )
    # the vectorised form gives the same columns
    ys = np.stack([y, 0.5 * y, -y], axis=1)
    assert_allclose(
        model.rhs(t, ys),
        np.stack([model.rhs(t, col) for col in ys.T], axis=1),
        rtol=1e-13,
        atol=1e-15,
    )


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
        eq26 = -T * vxx - ea / (2 * L) * vxx * np.sum(q * W) + vxx * RHO_F * cdot * (L / 2 - X)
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
    assert_allclose(
        steady_flow_omega(p, 1), fluid_string_omega_no_gyro(1, L, T, RHO_T, RHO_F, 5.0), rtol=1e-13
    )
    exact = fluid_string_omega(np.arange(1, 4), L, T, RHO_T, RHO_F, 5.0)
    assert np.all(
        steady_flow_omega(p, 32)[:3]
        < fluid_string_omega_no_gyro(np.arange(1, 4), L, T, RHO_T, RHO_F, 5.0)
    )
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
        simulate_case(flow_case(c0=0.8 * c_div, mu=0.3, lam=0.5))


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
    tr = simulate_case(case)
    model = GalerkinModel.from_case(case)
    assert np.max(np.abs(tr.coordinates[5:10])) > 0.1  # out of plane moves, coupled via EA
    assert _energy_drift(model, tr.coordinates) < 1e-9
    # the printed eq. (27) (gyroscopic sum on v_r') is not conservative
    printed = dataclasses.replace(model, gyroscopic=np.diag(model.gyroscopic.sum(axis=1)))
    # (its diagonal "damping" c sum_n g_rn is negative for the low modes: the response grows)
    sol = solve_ivp(
        printed.rhs,
        (0, 60.0),
        tr.coordinates[:, 0],
        method="DOP853",
        rtol=1e-10,
        atol=1e-13,
        t_eval=np.linspace(0.0, 60.0, 200),
    )
    assert _energy_drift(printed, sol.y) > 1e-2


def test_rk4_with_6000_steps_per_cycle_agrees_with_dop853():
    case = flow_case(c0=5.0, mu=0.4, lam=0.565, zeta=0.01, duration=120.0, a=0.1)
    ref = simulate_case(case)
    rk4 = simulate_case(
        dataclasses.replace(case, transient=dataclasses.replace(case.transient, method="rk4"))
    )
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
    y0[2 * n : 3 * n] = 1e-3 * mode[n:].real
    tr = simulate(model, y0, np.linspace(0.0, 2000.0, 5000))
    omega = zero_crossing_frequency(tr.t, tr.midspan)
    exact = fluid_string_omega(1, L, T, RHO_T, RHO_F, c0)
    assert_allclose(omega, exact, rtol=5e-5)
    assert abs(omega - fluid_string_omega_no_gyro(1, L, T, RHO_T, RHO_F, c0)) > 1e-2 * exact
    # released from the sine shape (the case's initial condition), N = 8: mode 1 dominates
    tr = simulate_case(flow_case(c0=c0, modes=8, duration=2000.0, a=1e-3, samples=5000))
    assert_allclose(zero_crossing_frequency(tr.t, tr.midspan), exact, rtol=2e-3)


def test_jacobian_matches_finite_differences_of_the_rhs():
    model = GalerkinModel.from_params(params(c0=4.0, mu=0.3, lam=0.5, zeta=0.01), 5)
    rng = np.random.default_rng(11)
    y = rng.normal(scale=0.3, size=20)
    jac = model.jacobian(2.1, y)
    h = 1e-6
    fd = np.stack(
        [(model.rhs(2.1, y + h * e) - model.rhs(2.1, y - h * e)) / (2 * h) for e in np.eye(20)],
        axis=1,
    )
    assert_allclose(jac, fd, rtol=1e-7, atol=1e-9)
    # Radau (uses it) agrees with DOP853
    radau, dop853 = (
        simulate_case(
            flow_case(c0=5.0, mu=0.4, lam=0.565, zeta=0.01, duration=30.0, a=0.2, method=m)
        )
        for m in ("Radau", "DOP853")
    )
    assert_allclose(radau.midspan, dop853.midspan, rtol=0, atol=1e-8)


# --------------------------------------------------------------------------------------
# Independent references of the Galerkin model: the exact damped string with flow, the
# a-priori truncation bound, the stretching backbone, the bending stiffness left out.
# --------------------------------------------------------------------------------------


def test_string_eigenvalue_solves_the_damped_string_with_flow():
    """s from D s^2 + P m d s + (n pi P/l)^2 = 0: the two travelling waves exp(i k x) of the
    PDE at that s satisfy w(0) = w(l) = 0 (k_1 - k_2 = 2 n pi / l)."""
    for c0, zeta in [(0.0, 0.05), (5.0, 0.0), (5.0, 0.05), (10.0, 0.2)]:
        p = params(c0=c0, zeta=zeta)
        d = p.damping_rate
        for n in (1, 3):
            s = string_eigenvalue(p, n)
            # m s^2 + 2 i rho_F c s k + d m s + P k^2 = 0, the dispersion relation of (26)
            k1, k2 = np.roots([T - RHO_F * c0**2, 2j * RHO_F * c0 * s, M * s * (s + d)])
            assert_allclose(abs(k1 - k2), 2 * n * np.pi / L, rtol=1e-12)
            assert_allclose(np.exp(1j * (k1 - k2) * L), 1.0, atol=1e-10)
        if zeta == 0.0:
            assert_allclose(
                string_eigenvalue(p, 2).imag,
                fluid_string_omega(2, L, T, RHO_T, RHO_F, c0),
                rtol=1e-14,
            )
            assert string_eigenvalue(p, 2).real == 0.0
        if c0 == 0.0:  # the classic damped string: Re s = -d/2
            assert_allclose(string_eigenvalue(p, 1).real, -0.5 * d, rtol=1e-14)


def test_truncation_bound_holds_on_the_exact_string_and_its_constant_is_asymptotic():
    """The a-priori N^-3 law: ratio of the true error to 16 k^2 gamma^2 / (3 pi^2 N^3) stays
    below the safety factors on a coarse version of the measured grid, and -> 1 (the
    derived constant) as N grows."""
    from galerkin_truncation_constant import ratios

    fractions = [0.05, 0.4, 0.8, 0.97, 0.999]
    for n in (2, 3, 4, 8, 16):
        freq, decay = ratios(n, fractions, zetas=(0.0, 0.05))
        safety = n if n < 3 else 3
        assert 0.2 < freq <= FREQUENCY_SAFETY[safety], (n, freq)
        assert decay <= DECAY_SAFETY[safety], (n, decay)
    # the constant itself: mode 1, N = 128, at several speeds
    for frac in (0.1, 0.5, 0.9):
        p = params(c0=frac * np.sqrt(T / RHO_F))
        err = (
            steady_flow_omega(p, 128)[0] / fluid_string_omega(1, L, T, RHO_T, RHO_F, p.velocity)
            - 1.0
        )
        law = TRUNCATION_CONSTANT * p.gyroscopic_parameter**2 / 128**3
        assert_allclose(err / law, 1.0, atol=0.03)
    with pytest.raises(ValueError, match="N = 1"):
        frequency_truncation_bound(params(), 1)
    with pytest.raises(ValueError, match="N // 4"):
        frequency_truncation_bound(params(), 8, 3)


@pytest.mark.parametrize("name", ["flow-steady", "flow-fig5-bounded", "flow-fig6-growing"])
def test_the_steady_frequency_check_fails_without_the_gyroscopic_term(name, monkeypatch):
    """Issue 15: with the tolerance taken from the model's own truncation error, a model
    without its gyroscopic term passed (4.2 % error against 12.9 %); the a-priori bound
    catches it at every bundled flow case's parameters (c_0 = 1 m/s too: eq. (30) is
    0.14 % high there, the bound is 3.6e-5)."""
    from fem_tether import galerkin
    from fem_tether.analyses import transient as transient_analysis
    from fem_tether.cases import load_case
    from fem_tether.resources import cases_dir

    case = load_case(cases_dir() / f"{name}.toml")
    short = dataclasses.replace(case, transient=dataclasses.replace(case.transient, duration=60.0))

    def verdicts():
        out = transient_analysis.run(short, {})
        return {c.name: c.passed for c in out.checks if c.kind == "verification"}

    good = verdicts()
    assert good["transient.galerkin.steady_omega_1.vs_exact"]
    assert all(good.values())
    monkeypatch.setattr(galerkin, "gyroscopic_shape_matrix", lambda n: np.zeros((n, n)))
    bad = verdicts()
    assert not bad["transient.galerkin.steady_omega_1.vs_exact"]
    if name == "flow-steady":  # the history's frequency fails too
        assert not bad["transient.galerkin.omega_1.vs_exact"]


def _one_mode_duffing_frequency(omega, beta, amplitude):
    """Direct integration of q'' + omega^2 q + beta q^3 = 0 from rest at A: 2 pi / period,
    the period from the first return to the turning point (dense output, root)."""
    from scipy.optimize import brentq

    period_guess = 2 * np.pi / omega
    sol = solve_ivp(
        lambda t, y: [y[1], -(omega**2) * y[0] - beta * y[0] ** 3],
        (0.0, 1.5 * period_guess),
        [amplitude, 0.0],
        method="DOP853",
        rtol=1e-13,
        atol=1e-15 * amplitude,
        dense_output=True,
    )
    # the velocity, negative from the release on, returns to 0 at the half period (q = -A)
    grid = np.linspace(0.01, 1.5, 3000) * period_guess
    velocity = sol.sol(grid)[1]
    i = int(np.argmax(velocity >= 0.0))
    half = brentq(lambda t: sol.sol(t)[1], grid[i - 1], grid[i], xtol=1e-14)
    return np.pi / half


def test_backbone_without_flow_is_the_exact_one_mode_duffing_frequency():
    """c = 0: a sine release stays in mode 1 and the model is Duffing's oscillator; the
    elliptic-integral backbone matches its direct integration and the N-mode transient."""
    p = params(c0=0.0)
    model = GalerkinModel.from_params(p, 4)
    omega = np.pi / L * np.sqrt(T / M)
    for amplitude in (0.05, 0.5, 2.0):  # shifts 6e-4, 5.5 %, 55 %
        ratio = backbone_frequency_ratio(p, amplitude)
        direct = _one_mode_duffing_frequency(omega, model.stretching[0], amplitude)
        assert_allclose(ratio * omega, direct, rtol=1e-10)
        case = flow_case(c0=0.0, a=amplitude, duration=40 * 2 * np.pi / (ratio * omega))
        case = dataclasses.replace(
            case,
            transient=dataclasses.replace(
                case.transient, initial_midspan_out=0.0, rtol=1e-11, atol=1e-15, samples=4000
            ),
        )
        tr = simulate_case(case)
        measured = modal_phase_frequency(model, tr.t, tr.coordinates).omega / omega - 1.0
        assert_allclose(measured, ratio - 1.0, rtol=1e-3)


@pytest.mark.parametrize("frac", [0.3, 0.8])
def test_backbone_with_flow_within_its_error_model_and_the_issue_formula_is_off(frac):
    """With flow the first-order shift is 3 EA pi^2 A^2 F(gamma) / (32 L^2 (T - rho_F c^2))
    (T - rho_F c^2, not T_EFF); against the model's own transient at three amplitudes, both
    planes released, it holds within backbone_shift_error."""
    c0 = frac * np.sqrt(T / RHO_F)
    p = params(c0=c0)
    n = 8
    model = GalerkinModel.from_params(p, n)
    s = np.linalg.eigvals(linear_steady_matrix(model))
    linear = np.min(s.imag[s.imag > 0])
    for target in (1e-3, 0.05, 0.5):
        amplitude = np.sqrt(target / stretching_frequency_shift(p, 1.0))
        ratio = backbone_frequency_ratio(p, amplitude)
        case = flow_case(
            c0=c0,
            modes=n,
            a=0.8 * amplitude,
            duration=40 * 2 * np.pi / (ratio * linear),
            rtol=1e-11,
            atol=1e-15,
        )
        case = dataclasses.replace(
            case,
            transient=dataclasses.replace(
                case.transient, initial_midspan_out=0.6 * amplitude, samples=4000
            ),
        )
        tr = simulate_case(case)
        measured = modal_phase_frequency(model, tr.t, tr.coordinates).omega / linear - 1.0
        assert abs(measured / (ratio - 1.0) - 1.0) <= backbone_shift_error(p, ratio - 1.0)
        if target == 1e-3:
            # the issue's 3 EA pi^2 a^2 / (32 T_EFF L^2) is off by T / (T - rho_F c^2) and F
            t_eff = 3 * EA * np.pi**2 * amplitude**2 / (32 * T * L**2)
            assert abs(measured / t_eff - 1.0) > 0.1


def hose_case(ea, a=0.002, duration=80.0):
    """A 1 in water hose, 30 m at T_EFF = 200 N, 2 m/s, released from a (issue 9)."""
    return Case(
        name="water-hose",
        tether=Tether(30.0, 0.45, ea),
        tension=UniformTension(200.0),
        analyses=("transient",),
        fluid=Fluid(0.506707, 2.0, 0.0, 0.0),
        transient=Transient(duration, a, 8),
    )


@pytest.mark.parametrize("ea", [1e8, 1e9])
def test_a_stiff_hose_released_from_2_mm_passes_against_the_backbone(ea):
    """Issue 9: the linear frequency with a fixed 2e-3 allowance failed a 2 mm release of a
    30 m hose of EA 1e8 N (shift 2.1e-3) and EA 1e9 N (2.1 %); checked against the exact
    string times the backbone ratio, both pass as verification, and a reference without the
    shift would fail."""
    from fem_tether.analyses import transient as transient_analysis

    out = transient_analysis.run(hose_case(ea), {})
    checks = {c.name: c for c in out.checks}
    check = checks["transient.galerkin.omega_1.vs_exact"]
    assert check.kind == "verification" and check.passed, check
    shift = out.results["transient"]["galerkin"]["amplitude_shift"]
    assert_allclose(shift, 2.1e-3 * ea / 1e8, rtol=0.1)
    linear = check.reference / (1.0 + shift)
    assert abs(check.value - linear) / linear > 10 * check.tolerance  # the shift is seen
    assert checks["transient.galerkin.omega_1.vs_model"].passed


def test_a_strongly_nonlinear_release_is_a_comparison_not_a_verification():
    """A shift of 0.9 (EA 1e10 N, 5 mm) makes the backbone error ~3e-2: above the
    verification ceiling, so the check is refused and compared instead."""
    from fem_tether.analyses import transient as transient_analysis

    out = transient_analysis.run(hose_case(1e10, a=0.005, duration=30.0), {})
    assert "transient.galerkin.omega_1.vs_exact" in {n.name for n in out.not_verified}
    comparison = {c.name: c for c in out.checks}["transient.galerkin.omega_1.vs_backbone"]
    assert comparison.kind == "comparison" and comparison.passed
    assert out.results["transient"]["galerkin"]["amplitude_shift"] > 0.5


def test_energy_drift_is_consistency_with_an_integrator_error_model(monkeypatch):
    """The invariant of the same model is consistency; its tolerance is accepted steps x
    2 (rtol + atol / (omega_1 A)), not 1000 rtol, and the printed eq. (27) fails it."""
    from fem_tether import galerkin
    from fem_tether.analyses import transient as transient_analysis

    case = flow_case(c0=5.0, modes=4, duration=200.0, a=0.01)
    out = transient_analysis.run(case, {})
    drift = {c.name: c for c in out.checks}["transient.galerkin.energy.drift"]
    steps = out.results["transient"]["galerkin"]["steps"]
    omega1 = string_eigenvalue(params(), 1).imag
    assert drift.kind == "consistency" and drift.passed
    assert_allclose(drift.tolerance, 2 * steps * (1e-10 + 1e-13 / (omega1 * 0.01118)), rtol=1e-3)
    coarse = transient_analysis.run(
        flow_case(c0=5.0, modes=4, duration=200.0, a=0.01, rtol=1e-6), {}
    )
    loose = {c.name: c for c in coarse.checks}["transient.galerkin.energy.drift"]
    assert loose.tolerance < 1e-2 and loose.passed
    original = galerkin.gyroscopic_shape_matrix
    monkeypatch.setattr(
        galerkin, "gyroscopic_shape_matrix", lambda n: np.diag(original(n).sum(axis=1))
    )  # the printed v_r'
    printed = transient_analysis.run(flow_case(c0=5.0, modes=4, duration=60.0, a=0.01), {})
    assert not {c.name: c for c in printed.checks}["transient.galerkin.energy.drift"].passed


def test_a_release_from_zero_is_not_verified_and_out_of_plane_alone_is_measured():
    from fem_tether.analyses import transient as transient_analysis

    still = flow_case(c0=5.0, modes=4, duration=60.0, a=0.0)
    out = transient_analysis.run(still, {})
    refused = {n.name: n.reason for n in out.not_verified}
    assert "nothing moves" in refused["transient.galerkin.omega_1"]
    assert "0 by construction" in refused["transient.galerkin.energy.drift"]
    assert not any(
        c.name.startswith(("transient.galerkin.omega_1.vs", "transient.galerkin.energy"))
        for c in out.checks
    )
    side = dataclasses.replace(
        still, transient=dataclasses.replace(still.transient, initial_midspan_out=0.01)
    )
    out = transient_analysis.run(side, {})
    checks = {c.name: c for c in out.checks}
    assert checks["transient.galerkin.omega_1.vs_exact"].passed
    assert checks["transient.galerkin.energy.drift"].passed


def test_eq30_is_checked_as_the_one_mode_model_not_against_its_own_error():
    """The eq. (30) comparison took its tolerance from the difference it judged (always
    0.91); now the one-mode model is verified against eq. (30), its exact solution."""
    from fem_tether.analyses import transient as transient_analysis

    out = transient_analysis.run(flow_case(c0=5.0, modes=4, duration=30.0), {})
    names = {c.name: c for c in out.checks}
    assert "transient.galerkin.omega_1.eq30_vs_exact" not in names
    check = names["transient.galerkin.omega_1.one_mode_vs_eq30"]
    assert check.kind == "verification" and check.passed and check.tolerance < 1e-12


def test_a_growth_fit_that_cannot_be_computed_is_a_note():
    """Issue 9: a diagnostic that cannot be computed becomes a note, never silence or the
    loss of the finished history."""
    from fem_tether.analyses import transient as transient_analysis

    short = flow_case(c0=5.0, mu=0.4, lam=0.565, zeta=0.01, modes=4, duration=40.0)
    out = transient_analysis.run(short, {})
    assert "growth_rate" not in out.results["transient"]["galerkin"]
    assert any(n.startswith("growth rate not computed") for n in out.notes)
    assert len(out.results["transient"]["galerkin"]["midspan"]) == 2000


def test_bending_stiffness_left_out_is_said_and_compared():
    """Issue 9: EI is dropped by the Galerkin model: a note and a comparison of its size."""
    from fem_tether.analyses import transient as transient_analysis

    hose = hose_case(2e6, a=0.02, duration=20.0)
    bent = dataclasses.replace(
        hose, tether=dataclasses.replace(hose.tether, bending_stiffness=50.0)
    )
    plain = transient_analysis.run(hose, {})
    assert not plain.notes
    out = transient_analysis.run(bent, {})
    (note,) = out.notes
    assert "leaves out the bending stiffness EI = 50 N m^2" in note
    check = {c.name: c for c in out.checks}["transient.galerkin.omega_1.vs_pinned_beam"]
    assert check.kind == "comparison" and check.passed
    p = FlowParameters.from_case(bent)
    assert_allclose(check.rel_error, bending_frequency_shift(p, 50.0), rtol=0.05)


def test_bending_shift_with_flow_matches_the_fem_with_ei():
    """The first-order EI shift on the gyroscopic mode, delta = EI kappa^2 [(1 + gamma^2)^2
    + 4 gamma^2] / (2 P), against the FEM of the fluid line with EI (independent), at a
    speed where the flow factor differs from the c = 0 one by 60 %. With flow the string
    mode has curvature 2 i beta kappa at the pinned ends, where the beam's must vanish: a
    boundary layer of width l_b = sqrt(EI / P) removes a fraction ~ 8 gamma^2 l_b / (L F)
    of the bending energy (F = (1 + gamma^2)^2 + 4 gamma^2); at c = 0 it is absent and the
    shift is the pinned beam with tension to second order."""
    from fem_tether.analyses import modal

    rho_t, rho_f, tension, length = 0.45, 0.506707, 200.0, 30.0
    for frac in (0.0, 0.6):
        c0 = frac * np.sqrt(tension / rho_f)
        p = FlowParameters(length, tension, rho_t, rho_f, 1e12, c0)
        string = fluid_string_omega(1, length, tension, rho_t, rho_f, c0)
        g2 = p.gyroscopic_parameter**2
        for ei in (20.0, 2.0):
            case = Case(
                name="bent-hose",
                tether=Tether(length, rho_t, 1e12, bending_stiffness=ei),
                tension=UniformTension(tension),
                analyses=("modal",),
                fluid=Fluid(rho_f, c0, 0.0, 0.0),
            )
            fem = modal.run(case, {}).results["modal"]["in_plane"]["fem"]["omega"][0]
            shift = bending_frequency_shift(p, ei)
            layer = 8 * g2 * np.sqrt(ei / p.effective_tension) / (length * ((1 + g2) ** 2 + 4 * g2))
            assert_allclose(fem / string - 1.0, shift, rtol=3 * layer + 2 * shift)
            if frac == 0.0:
                beam = pinned_beam_string_omega(1, length, tension, rho_t + rho_f, ei)
                assert_allclose(beam / string - 1.0, shift, rtol=shift)
            else:
                assert shift > 1.6 * ei * (np.pi / length) ** 2 / (2 * tension)


def test_the_damping_ratio_is_the_contracts_fraction_of_critical_for_mode_1_at_rest():
    """zeta = -Re(s_1) / |s_1| of the first mode of the line at rest (c = 0), and |s_1| =
    (pi / L) sqrt(T / (rho_T + rho_F)): the contract's definition of kappa_0, from the
    model's own eigenvalues and first principles, not from ``damping_rate`` (the mutation
    run found a halved damping rate passing every bundled check, whose references share
    that rate). Error model: eigenvalues of an 8 x 8 matrix, ~1e-14 relative."""
    zeta = 0.02
    model = GalerkinModel.from_params(params(c0=0.0, zeta=zeta), 4)
    s = np.linalg.eigvals(model.first_order_matrix(0.0))
    s1 = s[np.argmin(np.where(s.imag > 0.0, np.abs(s), np.inf))]
    assert_allclose(-s1.real / abs(s1), zeta, rtol=1e-10)
    assert_allclose(abs(s1), np.pi / L * np.sqrt(T / (RHO_T + RHO_F)), rtol=1e-10)


def test_the_midspan_read_out_is_the_sine_series_at_half_the_length():
    """v(l/2) of modal coordinates against the series sum q_n sin(n pi x / l) evaluated
    at x = l/2 by numpy directly, and the released shape a sin(pi x/l) reads a (the
    mutation run found a shifted read-out point passing every bundled check: frequencies
    and growth fits do not depend on where the history is read). Round-off only."""
    model = GalerkinModel.from_params(params(), 5)
    q = np.array([[0.3], [-0.2], [0.7], [0.05], [-0.4]])
    x = np.linspace(0.0, L, 201)
    series = np.sin(np.outer(np.arange(1, 6), np.pi * x / L)).T @ q  # (201, 1)
    assert_allclose(model.midspan(q), series[100], rtol=0, atol=1e-15)
    released = np.zeros((5, 1))
    released[0] = 0.1
    assert_allclose(model.midspan(released), [0.1], rtol=1e-15)


# --------------------------------------------------------------------------- kernel and adapter

CASES = Path(__file__).resolve().parents[1] / "cases"
FLOW_CASES = sorted(
    p.stem
    for p in CASES.glob("*.toml")
    if {"fluid", "transient"} <= set(tomllib.loads(p.read_text()))
)


def test_the_bundled_flow_cases_are_found():
    assert {"flow-steady", "flow-fig5-bounded", "flow-fig6-growing"} <= set(FLOW_CASES)


@pytest.mark.parametrize("name", FLOW_CASES)
def test_simulate_case_reads_the_transient_table_as_written(name):
    """The adapter against the kernel fed from the TOML file read here with tomllib (the
    table's keys, and Transient's defaults for the keys left out): the same history to the
    bit. The record is cut to 3 s (the mapping of keys, not the physics, is checked)."""
    table = tomllib.loads((CASES / f"{name}.toml").read_text())["transient"]
    case = load_case(CASES / f"{name}.toml")
    case = dataclasses.replace(case, transient=dataclasses.replace(case.transient, duration=3.0))
    model = GalerkinModel.from_params(FlowParameters.from_case(case), table["modes"])
    y0 = np.zeros(4 * model.modes)
    y0[0], y0[model.modes] = table["initial_midspan"], table.get("initial_midspan_out", 0.0)
    t_eval = np.linspace(0.0, 3.0, table.get("samples", 2000))
    kernel = simulate(
        model,
        y0,
        t_eval,
        method=table.get("method", "DOP853"),
        rtol=table.get("rtol", 1e-10),
        atol=table.get("atol", 1e-13),
        steps_per_cycle=table.get("steps_per_cycle", 6000),
    )
    adapter = simulate_case(case)
    np.testing.assert_array_equal(adapter.coordinates, kernel.coordinates)
    np.testing.assert_array_equal(adapter.t, t_eval)
    assert (adapter.method, adapter.steps, adapter.modes) == (
        kernel.method,
        kernel.steps,
        kernel.modes,
    )
    assert_allclose(adapter.midspan[0], table["initial_midspan"], rtol=1e-15)


def test_simulate_refuses_bad_arguments_by_name():
    model = GalerkinModel.from_params(params(), 2)
    y0 = initial_state(model, 0.01)
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="`y0` must have shape"):
        simulate(model, y0[:-1], t)
    with pytest.raises(ValueError, match="`t_eval` must be 1-dimensional"):
        simulate(model, y0, t[:, None])
    with pytest.raises(ValueError, match="`t_eval` must increase strictly"):
        simulate(model, y0, t[::-1])
    with pytest.raises(ValueError, match=r"unknown method\. Supported: \['DOP853'"):
        simulate(model, y0, t, method="euler")
    with pytest.raises(ValueError, match="uniformly spaced for method 'rk4'"):
        simulate(model, y0, t**2, method="rk4")
    with pytest.raises(CaseError, match="a \\[transient\\] table is required"):
        simulate_case(dataclasses.replace(flow_case(), transient=None))


def test_simulate_starts_at_the_first_output_time():
    """The linear, undamped steady system from t0 = 5 s: the same history as from 0,
    shifted (autonomous), against the matrix exponential of the first-order system."""
    from scipy.linalg import expm

    model = GalerkinModel.from_params(params(c0=3.0, ea=0.0), 3)
    y0 = initial_state(model, 1e-3, 5e-4)
    t = 5.0 + np.linspace(0.0, 4.0, 9)
    tr = simulate(model, y0, t, rtol=1e-12, atol=1e-16)
    a = model.first_order_matrix(0.0)
    n = model.modes
    for plane in (slice(0, n), slice(n, 2 * n)):
        state = np.concatenate([y0[plane], y0[2 * n + plane.start : 2 * n + plane.stop]])
        expected = np.stack([expm(a * (tk - t[0])) @ state for tk in t], axis=1)
        assert_allclose(tr.coordinates[plane], expected[:n], rtol=0, atol=1e-13)


@pytest.mark.parametrize("method", ["DOP853", "RK45", "Radau"])
def test_the_adaptive_loop_is_solve_ivps_steps_and_samples(method):
    """simulate() steps scipy's solver class itself (dense output only for the steps that
    hold samples); scipy's own driver, solve_ivp with t_eval, is the independent path: the
    same solver with the same tolerances takes the same steps, so the samples agree to
    round-off (a few ulps of max |y| per sample: the same operations, 1e-12 relative
    leaves room for BLAS kernels that sum in another order)."""
    p = params(c0=5.0, mu=0.3, lam=0.5, zeta=0.01)
    model = GalerkinModel.from_params(p, 5)
    y0 = initial_state(model, 0.02, 0.01)
    t = np.linspace(0.0, 40.0 if method != "Radau" else 8.0, 57)
    ours = simulate(model, y0, t, method=method, rtol=1e-9, atol=1e-12)
    extra = {"jac": model.jacobian} if method == "Radau" else {}
    ref = solve_ivp(
        model.rhs,
        (t[0], t[-1]),
        y0,
        method=method,
        t_eval=t,
        rtol=1e-9,
        atol=1e-12,
        dense_output=True,
        **extra,
    )
    assert ours.steps == len(ref.sol.ts) - 1
    scale = np.max(np.abs(ref.y))
    assert_allclose(ours.coordinates, ref.y, rtol=0, atol=1e-12 * scale)


def test_the_rhs_refuses_a_non_diagonal_modal_stiffness():
    """The rhs takes K_T and K_F as diagonals (as eq. (27) builds them): a non-diagonal
    one is refused, not silently truncated to its diagonal."""
    model = GalerkinModel.from_params(params(), 3)
    bad = dataclasses.replace(model, stiffness_flow=model.stiffness_flow + 1e-3)
    with pytest.raises(ValueError, match="stiffness_flow must be diagonal"):
        bad.rhs(0.0, np.ones(12))
