"""Eigen solvers of the FEM: gyroscopic forms against a plain companion linearisation."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from numpy.testing import assert_allclose

from fem_tether.errors import SolveError
from fem_tether.fem.eigen import gyroscopic_frequencies, gyroscopic_modes, symmetric_modes


def _system(n=30, seed=3):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    b = rng.normal(size=(n, n))
    c = rng.normal(size=(n, n))
    return a @ a.T + n * np.eye(n), c - c.T, b @ b.T * 10.0 + np.eye(n)


def _companion_omega(m, g, k):
    """Reference: eig of [[0, I], [-M^-1 K, -M^-1 G]], positive imaginary parts."""
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, g)]])
    lam = scipy.linalg.eigvals(a)
    assert np.max(np.abs(lam.real)) < 1e-8 * np.max(np.abs(lam))  # gyroscopically stable
    return np.sort(lam.imag[lam.imag > 0])


def test_gyroscopic_solvers_agree_with_companion_form():
    m, g, k = _system()
    reference = _companion_omega(m, g, k)
    assert_allclose(gyroscopic_modes(m, g, k).omega, reference, rtol=1e-10)
    assert_allclose(gyroscopic_frequencies(m, g, k, count=8), reference[:8], rtol=1e-10)


def test_gyroscopic_solvers_with_a_rigid_mode():
    """K semidefinite (one null vector): the rigid mode is listed once, ~0."""
    m, g, k = _system(20, seed=5)
    rng = np.random.default_rng(7)
    b = rng.normal(size=(20, 19))
    k = b @ b.T
    lam = _companion_omega_all(m, g, k)
    elastic = np.sort(lam.imag[lam.imag > 1e-6])
    eig = gyroscopic_modes(m, g, k)
    assert abs(eig.omega[0]) < 1e-10 * elastic[-1]
    assert_allclose(eig.omega[1:], elastic, rtol=1e-9)
    fast = gyroscopic_frequencies(m, g, k, count=6)
    assert abs(fast[0]) < 1e-10 * elastic[-1]
    assert_allclose(fast[1:], elastic[:5], rtol=1e-9)
    # the rigid mode's vector is the null vector of K
    x = eig.vectors[:, 0]
    assert np.linalg.norm(k @ x) < 1e-10 * np.linalg.norm(k) * np.linalg.norm(x)


def _companion_omega_all(m, g, k):
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, g)]])
    return scipy.linalg.eigvals(a)


def test_gyroscopic_mode_vectors_satisfy_the_quadratic_problem():
    m, g, k = _system(12)
    eig = gyroscopic_modes(m, g, k)
    for omega, x in zip(eig.omega, eig.vectors.T, strict=True):
        residual = (-(omega**2) * m + 1j * omega * g + k) @ x
        assert np.linalg.norm(residual) < 1e-9 * np.linalg.norm(k) * np.linalg.norm(x)


def test_symmetric_modes_rigid_mode_is_exactly_zero_and_negative_refused():
    k = np.array([[1.0, -1.0], [-1.0, 1.0]])  # free-free spring: a rigid mode
    m = np.eye(2)
    eig = symmetric_modes(k, m, 2)
    assert eig.omega[0] == 0.0
    assert_allclose(eig.omega[1], np.sqrt(2.0), rtol=1e-14)
    with pytest.raises(SolveError, match="unstable"):
        symmetric_modes(np.diag([-1.0, 2.0]), m, 2)


def test_indefinite_stiffness_is_refused_by_the_hermitian_form():
    m, g, k = _system(6)
    with pytest.raises(SolveError, match="not positive semidefinite"):
        gyroscopic_modes(m, g, -k)
    with pytest.raises(SolveError, match="not positive semidefinite"):
        gyroscopic_frequencies(m, g, k - 2 * np.max(np.abs(k)) * np.eye(6))


# ---------------------------------------------------------------- Coriolis, axial eliminated
def _coriolis_blocks(n_a=14, n_t=12, seed=7, axial_scale=400.0, rigid=False):
    """Axial block well above the transverse one, a random mass coupling."""
    rng = np.random.default_rng(seed)

    def spd(n, scale):
        a = rng.normal(size=(n, n))
        return scale * (a @ a.T / n + np.eye(n))

    k_aa, m_aa = spd(n_a, axial_scale), spd(n_a, 1.0)
    k_nn, m_nn = spd(n_t, 1.0), spd(n_t, 1.0)
    if rigid:  # one null vector of K_nn (a free tip's swing)
        v = rng.normal(size=n_t)
        v /= np.linalg.norm(v)
        k_nn = k_nn - (v @ k_nn @ v) * np.outer(v, v)
        k_nn = 0.5 * (k_nn + k_nn.T)
        w, q = np.linalg.eigh(k_nn)
        w[np.argmin(np.abs(w))] = 0.0
        k_nn = (q * w) @ q.T
    m_an = 0.3 * rng.normal(size=(n_a, n_t))
    return k_aa, m_aa, k_nn, m_nn, m_an


def _schur(rate, k_aa, m_aa, k_nn, m_nn, m_an, n_modes):
    from fem_tether.fem.coriolis import schur_coriolis_frequencies
    from fem_tether.fem.eigen import symmetric_spectrum

    return schur_coriolis_frequencies(
        rate, symmetric_spectrum(k_aa, m_aa), symmetric_spectrum(k_nn, m_nn), m_an, n_modes
    )


@pytest.mark.parametrize("rigid", [False, True])
def test_the_axial_eliminated_coriolis_solve_matches_the_full_gyroscopic_one(rigid):
    """Same model two ways: the Schur complement (symmetric, nonlinear in omega) against
    the companion form of the full (n_a + n_t) gyroscopic problem; equal to round-off
    (the elimination is exact), and the Coriolis shift itself is far larger."""
    rate = 0.7
    k_aa, m_aa, k_nn, m_nn, m_an = _coriolis_blocks(rigid=rigid)
    na, nn = m_aa.shape[0], m_nn.shape[0]
    m = scipy.linalg.block_diag(m_aa, m_nn)
    k = scipy.linalg.block_diag(k_aa, k_nn)
    g = 2.0 * rate * np.block([[np.zeros((na, na)), -m_an], [m_an.T, np.zeros((nn, nn))]])
    n = na + nn
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, g)]])
    lam = scipy.linalg.eigvals(a)
    reference = np.sort(lam.imag[lam.imag > 1e-6])  # the moving modes, +i omega
    nu = _schur(rate, k_aa, m_aa, k_nn, m_nn, m_an, 5)
    assert nu is not None
    omega = np.sqrt(np.abs(nu))
    uncoupled = np.sqrt(np.abs(scipy.linalg.eigh(k_nn, m_nn, eigvals_only=True)[:5]))
    moving = uncoupled > 1e-6
    assert np.all(np.abs(omega[moving] / uncoupled[moving] - 1.0) > 1e-4)  # a real shift
    assert np.all(omega[moving] < uncoupled[moving])  # Coriolis lowers the transverse modes
    assert_allclose(omega[moving], reference[: np.count_nonzero(moving)], rtol=1e-9)
    if rigid:
        assert_allclose(omega[~moving], 0.0, atol=1e-6)


def test_the_axial_eliminated_coriolis_solve_declines_near_the_axial_spectrum():
    """A wanted transverse omega^2 above half the lowest axial one: None (the caller
    then solves the full gyroscopic problem)."""
    k_aa, m_aa, k_nn, m_nn, m_an = _coriolis_blocks(axial_scale=1.0)
    assert _schur(0.7, k_aa, m_aa, k_nn, m_nn, m_an, 5) is None


def test_a_mass_shifted_stiffness_reuses_the_other_spectrum():
    """Issue 14: K + c M has K's eigenvectors and lambda + c. mass_shift finds c (and
    refuses a K that is not K + c M beyond round-off); shifted_modes from K's spectrum
    agrees with an independent scipy eigh of (K + c M, M) within the round-off estimate."""
    from fem_tether.fem.eigen import mass_shift, shifted_modes

    rng = np.random.default_rng(7)
    n = 30
    a = rng.standard_normal((n, n))
    stiffness = a @ a.T + n * np.eye(n)
    b = rng.standard_normal((n, n))
    mass = b @ b.T / n + np.eye(n)
    c = -0.37
    shifted = stiffness + c * mass
    assert mass_shift(shifted, stiffness, mass) == pytest.approx(c, rel=1e-13)
    perturbed = shifted.copy()
    perturbed[3, 5] += 1e-9 * np.max(np.abs(shifted))  # not a mass shift
    perturbed[5, 3] = perturbed[3, 5]
    assert mass_shift(perturbed, stiffness, mass) is None
    base = symmetric_modes(stiffness, mass, 6)
    modes = shifted_modes(base.spectrum, c, 6, "test")
    reference = np.sqrt(scipy.linalg.eigh(shifted, mass, eigvals_only=True)[:6])
    assert_allclose(modes.omega, reference, rtol=8.0 * float(np.max(modes.round_off)))
    # the same vectors solve the shifted problem: K_s phi = omega^2 M phi
    residual = shifted @ modes.vectors - mass @ modes.vectors * modes.omega**2
    assert np.max(np.abs(residual)) <= 64 * np.finfo(float).eps * np.max(np.abs(shifted))


def test_the_bar_case_planes_share_one_eigen_solve_within_round_off():
    """The bar case's out-of-plane block is the in-plane one plus Omega^2 M (centrifugal
    softening acts in plane only): its frequencies from the shifted spectrum equal a
    direct eigh of the block (independent solver) within their round-off estimate, and
    the shift is Omega^2 (omega_out^2 = omega_in^2 + Omega^2 with the same shapes)."""
    import dataclasses

    from fem_tether.cases import load_case
    from fem_tether.fem import solve as fem_solve
    from fem_tether.fem import solve_modal
    from fem_tether.resources import cases_dir

    case = load_case(cases_dir() / "rotating-mass-ratio-1p0.toml")
    case = dataclasses.replace(case, solver=dataclasses.replace(case.solver, modes=5))
    sol = solve_modal(case, coriolis=False)
    spin = case.tension.spin_rate
    assert_allclose(
        sol.out_of_plane.omega**2,
        sol.in_plane.omega**2 + spin**2,
        rtol=0.0,
        atol=4.0 * float(np.max(sol.in_plane.round_off * sol.in_plane.omega**2)),
    )
    assert_allclose(sol.out_of_plane.shapes, sol.in_plane.shapes, rtol=0.0, atol=0.0)
    # the out-of-plane block solved on its own by scipy's eigh
    problem = fem_solve.fem_problem(case)
    statics = fem_solve.solve_statics(problem.setup.model, problem.start)
    mesh = problem.mesh
    mass = case.tether.mass_per_length * fem_solve.scalar_matrix(mesh, "mass")
    mass = mass + fem_solve._point_mass_matrix(mesh.n_nodes, problem.setup.point_masses)
    free = problem.setup.eigen_free[:, fem_solve.BINORMAL]
    k = statics.tangent[:, fem_solve.BINORMAL, :, fem_solve.BINORMAL][free][:, free]
    m = mass[free][:, free]
    direct = np.sqrt(scipy.linalg.eigh(0.5 * (k + k.T), m, eigvals_only=True)[:5])
    assert_allclose(
        sol.out_of_plane.omega, direct, rtol=4.0 * float(np.max(sol.out_of_plane.round_off))
    )
