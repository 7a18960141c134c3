"""Eigen solvers: generalized symmetric (one transverse plane) and gyroscopic quadratic.

* ``symmetric_modes``: K phi = omega^2 M phi for one plane's transverse block
  (the whole spectrum by one LAPACK ``dsygvd`` call up to ``FULL_SPECTRUM_DOFS``, its
  vectors reused by the Coriolis step; scipy ``eigh`` with ``subset_by_index`` above).
  Solving each plane on its own keeps the stiff axial DOFs out (their round-off floor
  eps * lambda_max / lambda_1) and never mixes equal frequencies of the two planes.
  ``mass_shift`` / ``shifted_modes``: a plane whose K is the other's plus c M (to
  round-off) takes the other's spectrum shifted by c instead of a second solve.
* ``gyroscopic_modes`` / ``gyroscopic_frequencies``: (-omega^2 M + i omega G + K) x = 0
  with G skew (Coriolis 2 rho Omega, or the moving fluid's 2 rho_F c), M positive
  definite and K positive semidefinite (a rigid mode such as the free-tip swing allowed).
  Linearisation: with z = [x; lambda x], lambda P z + Q z = 0, P = [[G, M], [-M, 0]]
  (skew, invertible), Q = diag(K, M) = R R^T with R = diag(R_K, L_M) (R_K a pivoted
  Cholesky factor of K, rank r; L_M the Cholesky factor of M). For y = R^T z:
  S y = -lambda y with the real skew S = R^T P^-1 R = [[0, -C^T], [C, G_hat]],
  C = L_M^-1 R_K, G_hat = L_M^-1 G L_M^-T, of size r + n. So i S is Hermitian, its
  eigenvalues are +-omega and n - r zeros (the rigid modes, listed once each), the
  absolute round-off is eps * omega_max (the companion form's is eps * omega_max^2), and
  x = L_M^-T y_2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.linalg.lapack

from fem_tether.errors import ConvergenceError, SolveError
from fem_tether.limits import RIGID_FRACTION

_EPS = np.finfo(float).eps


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
    round_off : ndarray, shape (m,) [-]
        Relative round-off estimate of each omega: the eigen solvers' errors are absolute,
        eps lambda_max in omega^2 (symmetric: eps omega_max^2 / (2 omega^2) in omega) or
        eps omega_max in omega (gyroscopic: eps omega_max / omega), omega_max the
        largest frequency of the discrete problem; inf for a rigid mode (omega = 0).
    """

    omega: np.ndarray
    vectors: np.ndarray
    omega_squared: np.ndarray
    round_off: np.ndarray | None = None
    #: the whole spectrum (values ascending, all vectors) when it was computed
    #: (:func:`symmetric_modes` on small problems), else None
    spectrum: tuple | None = None


def clean_rigid(omega_squared: np.ndarray, what: str, scale: float = 0.0) -> np.ndarray:
    """omega from omega^2: rigid modes exactly 0; a clearly negative omega^2 is refused.

    The rigid threshold is ``RIGID_FRACTION`` of the largest reported omega^2 (contract),
    or of ``scale`` [rad^2/s^2] when that is larger: the next eigenvalue, so that a list of
    rigid modes only (``solver.modes = 1`` with free ends) is not judged against its own
    round-off."""
    largest = max(float(np.max(np.abs(omega_squared))), float(scale))
    rigid = np.abs(omega_squared) < RIGID_FRACTION * largest
    negative = (omega_squared < 0.0) & ~rigid
    if np.any(negative):
        raise SolveError(
            f"{what}: the equilibrium is unstable, omega^2 = {omega_squared[negative][0]:.6g} "
            f"rad^2/s^2 < 0 (a divergence mode)"
        )
    return np.where(rigid, 0.0, np.sqrt(np.abs(omega_squared)))


def symmetric_modes(
    stiffness: np.ndarray, mass: np.ndarray, n_modes: int, what: str = "eigenproblem"
) -> Eigenpairs:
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
        raise SolveError(
            f"{what}: {n_modes} modes asked but the mesh has only {n} DOFs; "
            f"use more elements or a higher order"
        )
    k = 0.5 * (stiffness + stiffness.T)
    count = min(n, n_modes + 1)  # one more: the rigid-mode scale (clean_rigid)
    spectrum = None
    if n <= FULL_SPECTRUM_DOFS:
        # one divide-and-conquer call for the whole spectrum: the lowest pairs, the
        # largest value (round-off) and the vectors the Coriolis step reuses
        values, vectors = spectrum = symmetric_spectrum(k, mass, what)
        largest = values[-1]
    else:
        try:
            values, vectors = scipy.linalg.eigh(k, mass, subset_by_index=[0, count - 1])
            largest = scipy.linalg.eigh(k, mass, eigvals_only=True, subset_by_index=[n - 1, n - 1])[
                0
            ]
        except np.linalg.LinAlgError as exc:
            raise ConvergenceError(f"{what}: eigh failed ({exc})") from exc
    return _lowest_pairs(values, vectors, float(largest), n_modes, what, spectrum)


def _lowest_pairs(
    values: np.ndarray,
    vectors: np.ndarray,
    largest: float,
    n_modes: int,
    what: str,
    spectrum: tuple | None,
) -> Eigenpairs:
    """The lowest ``n_modes`` pairs of an ascending spectrum (one more value, when there
    is one, sets the rigid-mode scale of :func:`clean_rigid`)."""
    count = min(values.size, n_modes + 1)
    omega = clean_rigid(values[:n_modes], what, scale=float(np.max(np.abs(values[:count]))))
    return Eigenpairs(
        omega,
        vectors[:, :n_modes],
        values[:n_modes],
        symmetric_round_off(omega, largest),
        spectrum,
    )


#: :func:`mass_shift` accepts K_2 - K_1 = c M when the rest is at most this many eps
#: of max |K_2| (entrywise).
SHIFT_ULPS = 4.0


def mass_shift(
    stiffness: np.ndarray, other_stiffness: np.ndarray, mass: np.ndarray
) -> float | None:
    """c [rad^2/s^2] with ``stiffness`` = ``other_stiffness`` + c ``mass`` to round-off,
    else None.

    Two problems K_2 phi = lambda M phi and K_1 phi = lambda M phi with K_2 = K_1 + c M
    have the same eigenvectors and lambda_2 = lambda_1 + c: the two transverse planes of a
    straight tether in a centrifugal or orbital field (their load stiffnesses differ by
    Omega^2 rho per unit length and Omega^2 m at a point mass, the geometric stiffness is
    the same) and of a uniform tension (c = 0). c is the least-squares fit
    <D, M> / <M, M> of D = K_2 - K_1; accepted when max |D - c M| <= ``SHIFT_ULPS`` eps
    max |K_2|, the size of K_2's own round-off: the residual E = D - c M then moves each
    lambda by at most ||E||_2 / mu_min(M), a few eps ||K_2||_2 / mu_min(M), the order of
    the backward error of solving K_2 directly (eps lambda_max). On every bundled case
    the residual is 0-1.2 eps max |K_2| (0.8 eps lambda_max / mu_min(M)).
    """
    difference = stiffness - other_stiffness
    shift = float(np.vdot(difference, mass) / np.vdot(mass, mass))
    rest = np.max(np.abs(difference - shift * mass))
    return shift if rest <= SHIFT_ULPS * _EPS * np.max(np.abs(stiffness)) else None


def shifted_modes(spectrum: tuple, shift: float, n_modes: int, what: str) -> Eigenpairs:
    """:func:`symmetric_modes` of K + c M from the whole spectrum (values ascending,
    M-orthonormal vectors) of K phi = lambda M phi: the same vectors, lambda + c
    (``mass_shift``); the rigid-mode scale and the round-off as a direct solve."""
    values = spectrum[0] + shift
    if n_modes > values.size:
        raise SolveError(
            f"{what}: {n_modes} modes asked but the mesh has only {values.size} DOFs; "
            f"use more elements or a higher order"
        )
    vectors = spectrum[1]
    return _lowest_pairs(values, vectors, float(values[-1]), n_modes, what, (values, vectors))


#: Up to this size :func:`symmetric_modes` computes the whole spectrum (one LAPACK
#: ``dsygvd`` call: cheaper than the two subset calls it replaces at these sizes).
FULL_SPECTRUM_DOFS = 160


def symmetric_spectrum(
    stiffness: np.ndarray, mass: np.ndarray, what: str = "eigenproblem"
) -> tuple[np.ndarray, np.ndarray]:
    """All of K phi = omega^2 M phi: values ascending [rad^2/s^2] and M-orthonormal
    vectors (columns), by LAPACK ``dsygvd`` called directly (no wrapper overhead: the
    caller passes finite, symmetric K and symmetric positive definite M).

    Raises
    ------
    ConvergenceError
        M not positive definite, or no convergence.
    """
    values, vectors, info = scipy.linalg.lapack.dsygvd(stiffness, mass)
    if info != 0 or not np.all(np.isfinite(values)):
        raise ConvergenceError(f"{what}: dsygvd failed (info {info})")
    return values, vectors


def symmetric_round_off(omega: np.ndarray, largest_omega_squared: float) -> np.ndarray:
    """Relative round-off of omega from K phi = omega^2 M phi: eps lambda_max/(2 omega^2).

    The computed omega^2 carry an absolute error of a few eps lambda_max (backward
    stability of the symmetric-definite solver); inf for rigid modes."""
    omega = np.asarray(omega, dtype=float)
    positive = omega > 0.0  # (the rigid modes' omega replaced by 1: no division by 0)
    return np.where(
        positive,
        _EPS * abs(largest_omega_squared) / (2.0 * np.where(positive, omega, 1.0) ** 2),
        np.inf,
    )


def gyroscopic_round_off(omega: np.ndarray, largest_omega: float) -> np.ndarray:
    """Relative round-off of omega from the Hermitian skew form: eps omega_max / omega."""
    omega = np.asarray(omega, dtype=float)
    return np.where(
        omega > 0.0, _EPS * abs(largest_omega) / np.where(omega > 0.0, omega, 1.0), np.inf
    )


def _positive_definite_factor(matrix: np.ndarray) -> np.ndarray | None:
    try:
        return scipy.linalg.cholesky(matrix, lower=True)
    except np.linalg.LinAlgError:
        return None


def _semidefinite_factor(stiffness: np.ndarray, what: str) -> np.ndarray:
    """R (n x r) with K = R R^T by pivoted Cholesky of the Jacobi-scaled K.

    Scaling by the diagonal keeps the stiff axial and the soft transverse pivots apart;
    the rank r drops below n only for a numerically singular K (rigid modes). An
    indefinite K (a divergent equilibrium) is refused.
    """
    k = 0.5 * (stiffness + stiffness.T)
    d = np.sqrt(np.abs(np.diag(k)))
    d[d == 0.0] = 1.0
    scaled = k / d[:, None] / d[None, :]
    n = k.shape[0]
    factor, piv, rank, info = scipy.linalg.lapack.dpstrf(scaled, tol=64 * n * _EPS, lower=1)
    if info < 0:
        raise ConvergenceError(f"{what}: pivoted Cholesky failed (info {info})")
    lower = np.tril(factor)[:, :rank]
    lower[rank:, :] = np.tril(factor)[rank:, :rank]
    r = np.empty_like(lower)
    r[piv - 1, :] = lower
    if rank < n:
        residual = np.max(np.abs(scaled - r @ r.T))
        if residual > 1e-9:
            raise SolveError(
                f"{what}: the stiffness is not positive semidefinite "
                f"(residual {residual:.3g}) - the steady state is statically "
                f"unstable (divergence)"
            )
    return d[:, None] * r


def _skew_form(mass, gyroscopic, stiffness, what):
    """(S, L_M, r) of the Hermitian linearisation (module docstring)."""
    n = mass.shape[0]
    lm = _positive_definite_factor(0.5 * (mass + mass.T))
    if lm is None:
        raise ConvergenceError(f"{what}: mass matrix not positive definite")
    r_k = _semidefinite_factor(stiffness, what)
    rank = r_k.shape[1]
    g = 0.5 * (gyroscopic - gyroscopic.T)
    tmp = scipy.linalg.solve_triangular(lm, g, lower=True)
    g_hat = scipy.linalg.solve_triangular(lm, tmp.T, lower=True).T
    c = scipy.linalg.solve_triangular(lm, r_k, lower=True)  # (n, r)
    skew = np.block([[np.zeros((rank, rank)), -c.T], [c, 0.5 * (g_hat - g_hat.T)]])
    del n
    return skew, lm, rank


def gyroscopic_modes(
    mass: np.ndarray,
    gyroscopic: np.ndarray,
    stiffness: np.ndarray,
    what: str = "gyroscopic eigenproblem",
    count: int | None = None,
) -> Eigenpairs:
    """Lowest frequencies and modes of M x'' + G x' + K x = 0 (module docstring).

    Parameters
    ----------
    mass, gyroscopic, stiffness : ndarray, shape (n, n)
        M SPD, G skew, K symmetric positive semidefinite.
    what : str
        Name used in error messages.
    count : int, optional
        Return only the lowest ``count`` frequencies (default all n).

    Returns
    -------
    Eigenpairs
        Non-negative frequencies, ascending, raw (rigid modes ~0, not yet set to 0: use
        :func:`clean_rigid` on the subset that is reported); vectors are the complex
        displacement parts x of the modes x e^{i omega t} (columns).

    Raises
    ------
    SolveError
        K indefinite (divergence).
    """
    n = mass.shape[0]
    count = n if count is None else min(int(count), n)
    skew, lm, rank = _skew_form(mass, gyroscopic, stiffness, what)
    # ascending: r negatives, n - r zeros (rigid), r positives
    values, y = scipy.linalg.eigh(1j * skew, subset_by_index=[rank, rank + count - 1])
    values = np.abs(values)
    largest = float(np.linalg.norm(skew, 2))  # omega_max = ||S||_2
    x = scipy.linalg.solve_triangular(lm.T, y[rank:, :], lower=False)
    return Eigenpairs(values, x, values**2, gyroscopic_round_off(values, largest))


def gyroscopic_frequencies(
    mass: np.ndarray,
    gyroscopic: np.ndarray,
    stiffness: np.ndarray,
    count: int | None = None,
    what: str = "gyroscopic eigenproblem",
) -> np.ndarray:
    """Lowest frequencies of M x'' + G x' + K x = 0, values only (fast).

    The real skew S of the module docstring is reduced by orthogonal Householder
    similarity (``scipy.linalg.hessenberg``) to a skew tridiagonal matrix, unitarily
    similar (a diagonal phase scaling) to i times the symmetric tridiagonal matrix with
    zero diagonal and the same off-diagonal, whose eigenvalues (+-omega, and zeros for
    rigid modes) are found by bisection (``eigvalsh_tridiagonal``). Same absolute
    round-off as :func:`gyroscopic_modes` (eps omega_max) at a fraction of its cost.

    Parameters
    ----------
    mass, gyroscopic, stiffness : ndarray, shape (n, n)
    count : int, optional
        How many of the lowest frequencies (default all n).

    Returns
    -------
    omega : ndarray, shape (count,) [rad/s]
        Ascending, raw (rigid modes ~0).
    """
    n = mass.shape[0]
    count = n if count is None else min(int(count), n)
    skew, _, rank = _skew_form(mass, gyroscopic, stiffness, what)
    tridiagonal = scipy.linalg.hessenberg(skew, overwrite_a=True, check_finite=False)
    off = np.diag(tridiagonal, -1).copy()
    values = scipy.linalg.eigvalsh_tridiagonal(
        np.zeros(skew.shape[0]), off, select="i", select_range=(rank, rank + count - 1)
    )
    return np.abs(values)


# --- sparse path (large meshes): cost ~ linear in the DOFs for these banded matrices ---


def element_largest_eigenvalue(stiffness: np.ndarray, mass: np.ndarray) -> float:
    """max_e lambda_max(K_e, M_e): an upper bound of the assembled lambda_max [rad^2/s^2].

    x^T K x / x^T M x = sum_e x_e^T K_e x_e / sum_e x_e^T M_e x_e <= max_e of the element
    Rayleigh quotients (M_e positive definite); supports (a principal submatrix) and
    extra point masses only lower it. Used for the round-off estimate of the sparse
    path, where the assembled lambda_max would cost another solve.

    Parameters
    ----------
    stiffness, mass : ndarray, shape (elements, m, m)
    """
    lower = np.linalg.cholesky(0.5 * (mass + np.swapaxes(mass, 1, 2)))
    inverse = np.linalg.inv(lower)
    reduced = (
        inverse @ (0.5 * (stiffness + np.swapaxes(stiffness, 1, 2))) @ np.swapaxes(inverse, 1, 2)
    )
    return float(np.max(np.linalg.eigvalsh(reduced)[:, -1]))


def sparse_symmetric_modes(
    stiffness, mass, n_modes: int, largest_bound: float, shift: float, what: str = "eigenproblem"
) -> Eigenpairs:
    """Lowest ``n_modes`` of K phi = omega^2 M phi for sparse K, M (shift-invert Lanczos).

    ``scipy.sparse.linalg.eigsh`` in shift-invert mode about ``shift`` < 0 (below the
    spectrum of a positive semidefinite K, so K - shift M is positive definite even with
    rigid modes and the eigenvalues nearest the shift are the lowest), with a sparse LU
    of K - shift M (banded: cost linear in the DOFs), to machine precision (tol = 0) and
    a fixed start vector (deterministic). One more eigenvalue than asked gives the
    rigid-mode scale, as :func:`symmetric_modes`.

    Parameters
    ----------
    stiffness, mass : scipy.sparse matrix, shape (n, n) [N/m], [kg]
    n_modes : int
    largest_bound : float [rad^2/s^2]
        Upper bound of lambda_max (:func:`element_largest_eigenvalue`), for the round-off.
    shift : float [rad^2/s^2]
        Negative.
    what : str
    """
    import scipy.sparse.linalg

    n = stiffness.shape[0]
    if n_modes >= n - 1:
        raise SolveError(f"{what}: {n_modes} modes asked of {n} DOFs on the sparse path")
    k = (0.5 * (stiffness + stiffness.T)).tocsc()
    m = (0.5 * (mass + mass.T)).tocsc()
    count = n_modes + 1
    try:
        values, vectors = scipy.sparse.linalg.eigsh(
            k,
            k=count,
            M=m,
            sigma=shift,
            which="LM",
            tol=0.0,
            v0=np.ones(n),
            ncv=min(n, max(2 * count + 1, 20)),
        )
    except (RuntimeError, scipy.sparse.linalg.ArpackError) as exc:
        raise ConvergenceError(f"{what}: sparse eigsh failed ({exc})") from exc
    order = np.argsort(values)
    values, vectors = values[order], vectors[:, order]
    omega = clean_rigid(values[:n_modes], what, scale=float(np.max(np.abs(values))))
    return Eigenpairs(
        omega, vectors[:, :n_modes], values[:n_modes], symmetric_round_off(omega, largest_bound)
    )


def sparse_gyroscopic_modes(
    mass, gyroscopic, stiffness, count: int, shift: float, what: str = "gyroscopic eigenproblem"
) -> Eigenpairs:
    """Lowest ``count`` frequencies of M x'' + G x' + K x = 0, sparse (shift-invert Arnoldi).

    Linearisation z = [x; lambda x]: A z = lambda B z, A = [[0, I], [-K, -G]],
    B = diag(I, M). Shift-invert about a real ``shift`` sigma > 0: theta = 1/(lambda - sigma)
    are the eigenvalues of (A - sigma B)^-1 B, applied with one sparse LU of the
    quadratic Q(sigma) = K + sigma G + sigma^2 M (nonsingular when K + sigma^2 M is
    positive definite: also with rigid modes): w_1 = -Q^-1 (M v_2 + (G + sigma M) v_1),
    w_2 = v_1 + sigma w_1. For lambda = +-i omega, |lambda - sigma|^2 = omega^2 + sigma^2, so
    the largest |theta| are the lowest omega whatever sigma. ARPACK (``eigs``) to machine
    precision from a fixed start vector. A rigid mode (lambda = 0, a double root) is
    listed once.

    Parameters
    ----------
    mass, gyroscopic, stiffness : scipy.sparse matrix, shape (n, n)
    count : int
    shift : float [rad/s]
        > 0, about the lowest frequency sought.

    Returns
    -------
    Eigenpairs
        Ascending frequencies (raw: rigid modes ~0), displacement parts x (columns);
        ``round_off`` None (the caller knows omega_max).
    """
    import scipy.sparse
    import scipy.sparse.linalg

    n = mass.shape[0]
    sigma = float(shift)
    quadratic = (stiffness + sigma * gyroscopic + sigma**2 * mass).tocsc()
    try:
        lu = scipy.sparse.linalg.splu(quadratic)
    except RuntimeError as exc:
        raise ConvergenceError(f"{what}: singular shifted quadratic ({exc})") from exc
    coupling = (gyroscopic + sigma * mass).tocsr()
    mass = mass.tocsr()

    def apply(v):  # (A - sigma B)^-1 B v
        v1, v2 = v[:n], mass @ v[n:]
        w1 = -lu.solve(np.asarray(v2 + coupling @ v1))
        return np.concatenate((w1, v1 + sigma * w1))

    operator = scipy.sparse.linalg.LinearOperator((2 * n, 2 * n), matvec=apply, dtype=float)
    k = min(2 * count + 2, 2 * n - 2)
    try:
        theta, z = scipy.sparse.linalg.eigs(
            operator, k=k, which="LM", tol=0.0, v0=np.ones(2 * n), ncv=min(2 * n, 2 * k + 1)
        )
    except (RuntimeError, scipy.sparse.linalg.ArpackError) as exc:
        raise ConvergenceError(f"{what}: sparse eigs failed ({exc})") from exc
    lam = sigma + 1.0 / theta
    omega = np.abs(lam.imag)
    scale = float(np.max(np.abs(lam)))
    real = np.abs(lam.imag) <= 1e-8 * scale
    keep = (lam.imag > 0.0) & ~real
    # a real root (rigid, lambda = 0 double): one of each pair
    real_index = np.flatnonzero(real)[np.argsort(np.abs(lam[real]))][::2]
    index = np.concatenate((np.flatnonzero(keep), real_index))
    index = index[np.argsort(np.where(real[index], 0.0, omega[index]))][:count]
    values = np.where(real[index], np.abs(lam[index].real), omega[index])
    return Eigenpairs(values, z[:n, index], values**2, None)
