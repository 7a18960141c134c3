"""Eigen solvers: generalized symmetric (one transverse plane) and gyroscopic quadratic.

* ``symmetric_modes``: K phi = omega^2 M phi for one plane's transverse block
  (scipy ``eigh`` with ``subset_by_index``). Solving each plane on its own keeps the
  stiff axial DOFs out (their round-off floor eps * lambda_max / lambda_1) and never
  mixes equal frequencies of the two planes.
* ``gyroscopic_modes``: (-omega^2 M + i omega G + K) x = 0 with G skew (Coriolis
  2 rho Omega, or the moving fluid's 2 rho_F c). For K positive definite it is solved as
  a Hermitian eigenproblem: with z = [lambda x; x], B = diag(M, K) = L L^T and the skew
  A = [[G, K], [-K, 0]], lambda B z + A z = 0, so L^-1 A L^-T is real skew and
  i L^-1 A L^-T is Hermitian with eigenvalues +-omega (absolute round-off eps*omega_max
  instead of eps*omega_max^2 of the companion form). A singular K (a rigid mode, e.g. the
  free-tip swing) falls back to the (scaled) companion linearisation and ``eig``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from fem_tether.errors import ConvergenceError, SolveError

#: |omega^2| below this fraction of the largest reported omega^2 is a rigid-body mode.
RIGID_FRACTION = 1e-8


@dataclass(frozen=True)
class Eigenpairs:
    """Frequencies and eigenvectors of one eigenproblem.

    Parameters
    ----------
    omega : ndarray, shape (m,) [rad/s]
        Ascending, rigid modes exactly 0.
    vectors : ndarray, shape (n, m)
        Eigenvectors (columns), real or complex.
    omega_squared : ndarray, shape (m,) [rad^2/s^2]
        Raw eigenvalues before rigid modes were set to zero.
    """

    omega: np.ndarray
    vectors: np.ndarray
    omega_squared: np.ndarray


def clean_rigid(omega_squared: np.ndarray, what: str) -> np.ndarray:
    """omega from omega^2: rigid modes exactly 0; a clearly negative omega^2 is refused."""
    largest = np.max(np.abs(omega_squared))
    rigid = np.abs(omega_squared) < RIGID_FRACTION * largest
    negative = (omega_squared < 0.0) & ~rigid
    if np.any(negative):
        raise SolveError(
            f"{what}: the equilibrium is unstable, omega^2 = {omega_squared[negative][0]:.6g} "
            f"rad^2/s^2 < 0 (a divergence mode)")
    return np.where(rigid, 0.0, np.sqrt(np.abs(omega_squared)))


def symmetric_modes(stiffness: np.ndarray, mass: np.ndarray, n_modes: int,
                    what: str = "eigenproblem") -> Eigenpairs:
    """Lowest ``n_modes`` of K phi = omega^2 M phi (K symmetric, M positive definite).

    Parameters
    ----------
    stiffness, mass : ndarray, shape (n, n) [N/m], [kg]
    n_modes : int
        At most n.
    what : str
        Name used in error messages.
    """
    n = stiffness.shape[0]
    if n_modes > n:
        raise SolveError(f"{what}: {n_modes} modes asked but the mesh has only {n} DOFs; "
                         f"use more elements or a higher order")
    k = 0.5 * (stiffness + stiffness.T)
    try:
        values, vectors = scipy.linalg.eigh(k, mass, subset_by_index=[0, n_modes - 1])
    except np.linalg.LinAlgError as exc:
        raise ConvergenceError(f"{what}: eigh failed ({exc})") from exc
    return Eigenpairs(clean_rigid(values, what), vectors, values)


def _positive_definite_factor(matrix: np.ndarray) -> np.ndarray | None:
    try:
        return scipy.linalg.cholesky(matrix, lower=True)
    except np.linalg.LinAlgError:
        return None


def gyroscopic_modes(mass: np.ndarray, gyroscopic: np.ndarray, stiffness: np.ndarray,
                     definite: bool = True, what: str = "gyroscopic eigenproblem",
                     count: int | None = None) -> Eigenpairs:
    """All frequencies of M x'' + G x' + K x = 0 (M SPD, G skew, K symmetric).

    Parameters
    ----------
    mass, gyroscopic, stiffness : ndarray, shape (n, n)
    definite : bool
        K is positive definite (Hermitian form). False when K has a rigid-body null
        space (companion form and a general eigen solver).
    what : str
        Name used in error messages.
    count : int, optional
        Return only the lowest ``count`` frequencies (default all n).

    Returns
    -------
    Eigenpairs
        The n (or ``count``) non-negative frequencies, ascending, raw (rigid modes not yet set to 0:
        use :func:`clean_rigid` on the subset that is reported); vectors are the complex
        displacement parts x of the modes x e^{i omega t} (columns).
    """
    n = mass.shape[0]
    m = 0.5 * (mass + mass.T)
    g = 0.5 * (gyroscopic - gyroscopic.T)
    k = 0.5 * (stiffness + stiffness.T)
    lm = _positive_definite_factor(m)
    if lm is None:
        raise ConvergenceError(f"{what}: mass matrix not positive definite")
    lk = _positive_definite_factor(k) if definite else None
    if definite and lk is None:
        raise SolveError(f"{what}: the stiffness is not positive definite - the steady "
                         f"state is statically unstable (divergence)")
    if lk is not None:
        # Hermitian form, z = [lambda x; x]
        zero = np.zeros((n, n))
        a = np.block([[g, k], [-k, zero]])
        lower = scipy.linalg.block_diag(lm, lk)
        tmp = scipy.linalg.solve_triangular(lower, a, lower=True)
        skew = scipy.linalg.solve_triangular(lower, tmp.T, lower=True).T
        skew = 0.5 * (skew - skew.T)
        # spectrum -omega_n..-omega_1, omega_1..omega_n: the lowest `count` positive ones
        count = n if count is None else min(int(count), n)
        values, y = scipy.linalg.eigh(1j * skew, subset_by_index=[n, n + count - 1])
        if np.any(values <= 0.0):
            raise ConvergenceError(f"{what}: a non-positive frequency in the Hermitian form")
        z = scipy.linalg.solve_triangular(lower.T, y, lower=False)
        return Eigenpairs(values, z[n:, :], values**2)
    # companion form, scaled: y = v / scale, [x; y]' = [[0, s I], [-M^-1 K / s, -M^-1 G]]
    minv_k = scipy.linalg.cho_solve((lm, True), k)
    minv_g = scipy.linalg.cho_solve((lm, True), g)
    scale = np.sqrt(np.max(np.abs(minv_k))) or 1.0
    a = np.block([[np.zeros((n, n)), scale * np.eye(n)], [-minv_k / scale, -minv_g]])
    lam, z = scipy.linalg.eig(a)
    magnitude = np.abs(lam)
    if np.any(np.abs(lam.real) > 1e-6 * np.max(magnitude)):
        worst = lam[np.argmax(np.abs(lam.real))]
        raise SolveError(f"{what}: an eigenvalue with a real part ({worst:.6g} 1/s) - "
                         f"the steady state is unstable (divergence or flutter)")
    # eigenvalues come in pairs +-i omega (a rigid mode: a pair near 0): one per pair
    order = np.argsort(magnitude, kind="stable").reshape(-1, 2)
    pick = np.where(lam[order[:, 0]].imag >= lam[order[:, 1]].imag, order[:, 0], order[:, 1])
    pick = pick[: (n if count is None else int(count))]
    omega = magnitude[pick]
    return Eigenpairs(omega, z[:n, pick], omega**2)


def gyroscopic_frequencies(mass: np.ndarray, gyroscopic: np.ndarray, stiffness: np.ndarray,
                           count: int | None = None,
                           what: str = "gyroscopic eigenproblem") -> np.ndarray:
    """Lowest frequencies of M x'' + G x' + K x = 0 (M, K SPD, G skew), values only.

    The Hermitian form's real skew matrix S = L^-1 A L^-T (see the module docstring;
    its blocks are L_M^-1 G L_M^-T, L_M^-1 L_K and -(L_M^-1 L_K)^T) is reduced by
    orthogonal Householder similarity (``scipy.linalg.hessenberg``) to a skew
    tridiagonal matrix, which is unitarily similar (a diagonal phase scaling) to i times
    the symmetric tridiagonal matrix with zero diagonal and the same off-diagonal; its
    eigenvalues are +-omega, found by bisection (``eigvalsh_tridiagonal``). Absolute
    round-off ~ eps omega_max, as for the Hermitian ``eigh``, at a fraction of its cost.

    Parameters
    ----------
    mass, gyroscopic, stiffness : ndarray, shape (n, n)
    count : int, optional
        How many of the lowest frequencies (default all n).

    Returns
    -------
    omega : ndarray, shape (count,) [rad/s]
        Ascending, raw (rigid modes not set to 0).
    """
    n = mass.shape[0]
    count = n if count is None else min(int(count), n)
    lm = _positive_definite_factor(0.5 * (mass + mass.T))
    lk = _positive_definite_factor(0.5 * (stiffness + stiffness.T))
    if lm is None or lk is None:
        raise SolveError(f"{what}: mass or stiffness not positive definite (a rigid or "
                         f"divergent mode)")
    g = 0.5 * (gyroscopic - gyroscopic.T)
    tmp = scipy.linalg.solve_triangular(lm, g, lower=True)
    g_hat = scipy.linalg.solve_triangular(lm, tmp.T, lower=True).T
    coupling = scipy.linalg.solve_triangular(lm, lk, lower=True)
    skew = np.block([[0.5 * (g_hat - g_hat.T), coupling], [-coupling.T, np.zeros((n, n))]])
    tridiagonal = scipy.linalg.hessenberg(skew, overwrite_a=True, check_finite=False)
    off = np.diag(tridiagonal, -1).copy()
    values = scipy.linalg.eigvalsh_tridiagonal(np.zeros(2 * n), off, select="i",
                                               select_range=(n, n + count - 1))
    if np.any(values <= 0.0):
        raise ConvergenceError(f"{what}: a non-positive frequency in the Hermitian form")
    return values
