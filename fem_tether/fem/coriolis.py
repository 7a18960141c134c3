"""In-plane Coriolis-coupled eigenproblem of a rotating or orbiting tether.

In the frame rotating at Omega about z, the Coriolis force -2 rho Omega z x u_t couples
the axial and the in-plane transverse motion: with a = axial and w = in-plane DOFs,

    [M_aa 0; 0 M_nn] [a; w]'' + 2 Omega [0 -M_an; M_an^T 0] [a; w]'
        + [K_aa K_an; K_an^T K_nn] [a; w] = 0,

a gyroscopic quadratic eigenproblem (``fem_tether.fem.eigen``). The low transverse
frequencies are reported (``fem_coriolis``); the axial modes are left out.

Two solvers of the same problem: :func:`schur_coriolis_frequencies` eliminates the axial
DOFs exactly (a symmetric eigenproblem nonlinear in omega, of the transverse size, in
the blocks' modal bases; issue 14: ~4x cheaper than the skew form of 2 (n_a + n_t)
rows), used when the wanted transverse frequencies are well below the axial ones and
K_an is round-off; otherwise :func:`coriolis_frequencies` solves the full problem.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from fem_tether.errors import SolveError
from fem_tether.fem.eigen import (
    Eigenpairs,
    clean_rigid,
    gyroscopic_frequencies,
    gyroscopic_modes,
)


def uncoupled_spectra(
    k_aa: np.ndarray, m_aa: np.ndarray, k_nn: np.ndarray, m_nn: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Whole generalized spectra omega^2 [rad^2/s^2] (ascending) of the axial and the
    transverse block, computed once (one ``eigh`` per block, values only).

    The Coriolis step needs their lowest values (the mode matching of
    :func:`coriolis_frequencies` and its rigid-mode scale) and their largest
    (:func:`coriolis_round_off`); at these sizes one full values-only solve per block
    costs less than the separate subset solves it replaces.
    """
    return tuple(
        scipy.linalg.eigh(kb, mb, eigvals_only=True, check_finite=False)
        for kb, mb in ((k_aa, m_aa), (k_nn, m_nn))
    )


def coriolis_frequencies(
    rate: float,
    k_aa: np.ndarray,
    m_aa: np.ndarray,
    k_nn: np.ndarray,
    m_nn: np.ndarray,
    m_an: np.ndarray,
    k_an: np.ndarray,
    n_modes: int,
    *,
    spectra: tuple | None = None,
) -> np.ndarray:
    """Lowest ``n_modes`` transverse frequencies of the Coriolis-coupled in-plane problem.

    Parameters
    ----------
    rate : float [rad/s]
        Omega of the rotating frame.
    k_aa, m_aa : ndarray
        Axial stiffness [N/m] and mass [kg] (free DOFs).
    k_nn, m_nn : ndarray
        In-plane transverse stiffness and mass (free DOFs).
    m_an, k_an : ndarray
        Axial-transverse mass coupling (the Coriolis matrix / (2 Omega)) and stiffness
        coupling (round-off on a straight equilibrium).
    n_modes : int
    spectra : (ndarray, ndarray), optional
        :func:`uncoupled_spectra` of the blocks (computed here when not given).

    Returns
    -------
    omega : ndarray [rad/s]
        Ascending; rigid modes exactly 0.
    """
    if spectra is None:
        spectra = uncoupled_spectra(k_aa, m_aa, k_nn, m_nn)
    na, nn = m_aa.shape[0], m_nn.shape[0]
    m = np.block([[m_aa, np.zeros((na, nn))], [np.zeros((nn, na)), m_nn]])
    k = np.block([[k_aa, k_an], [k_an.T, k_nn]])
    g = 2.0 * rate * np.block([[np.zeros((na, na)), -m_an], [m_an.T, np.zeros((nn, nn))]])
    what = "in-plane Coriolis eigenproblem"
    # rigid-mode scale: the next transverse eigenvalue of the uncoupled problem
    scale = float(np.max(np.abs(spectra[1][: min(k_nn.shape[0], n_modes + 1)])))
    fast = _by_ordering(m, g, k, spectra, n_modes, what)
    if fast is not None:
        return clean_rigid(fast, what, scale)
    count = n_modes + 4  # axial modes are usually far above: grow if needed
    while True:
        eig = gyroscopic_modes(m, g, k, what=what, count=count)
        omega_squared = _transverse_only(eig, na, m)[:n_modes]
        if omega_squared.size == n_modes or count >= m.shape[0]:
            break
        count *= 2
    if omega_squared.size < n_modes:
        raise SolveError(
            f"{what}: only {omega_squared.size} transverse modes found of the "
            f"{n_modes} asked; refine the mesh"
        )
    return clean_rigid(omega_squared, what, scale)


def coriolis_round_off(
    omega: np.ndarray,
    rate: float,
    k_aa: np.ndarray,
    m_aa: np.ndarray,
    k_nn: np.ndarray,
    m_nn: np.ndarray,
    *,
    spectra: tuple | None = None,
) -> np.ndarray:
    """Relative round-off of the Coriolis frequencies: eps omega_max / omega [-].

    Both solvers (``gyroscopic_frequencies`` and ``gyroscopic_modes``) work on the
    Hermitian skew form, whose eigenvalues carry an absolute error of a few eps ||S||;
    ||S|| <= omega_max of the uncoupled blocks + 2 |Omega| (the mass-normalised cross
    mass has norm <= 1). inf for rigid modes. ``spectra``: :func:`uncoupled_spectra`
    (computed here when not given).
    """
    if spectra is None:
        spectra = uncoupled_spectra(k_aa, m_aa, k_nn, m_nn)
    largest = max(float(values[-1]) for values in spectra)
    omega_max = np.sqrt(max(largest, 0.0)) + 2.0 * abs(rate)
    omega = np.asarray(omega, dtype=float)
    eps = np.finfo(float).eps
    return np.where(omega > 0.0, eps * omega_max / np.where(omega > 0.0, omega, 1.0), np.inf)


def _by_ordering(m, g, k, spectra, n_modes: int, what: str) -> np.ndarray | None:
    """omega^2 of the transverse Coriolis modes without eigenvectors, or None.

    The coupled frequencies (values only, :func:`gyroscopic_frequencies`) are matched in
    order with the union of the uncoupled axial and transverse frequencies
    (``spectra``: :func:`uncoupled_spectra`, axial then transverse); accepted only when
    every coupled frequency lies within a quarter of the neighbouring gaps of its
    uncoupled partner (Coriolis did not reorder the modes). Otherwise None: the caller
    classifies by eigenvectors (kinetic-energy fraction).
    """
    labels, uncoupled = [], []
    for label, spectrum in enumerate(spectra):
        values = spectrum[: min(spectrum.size, n_modes + 4)]
        uncoupled.append(values)
        labels.append(np.full(values.size, label))
    order = np.argsort(np.concatenate(uncoupled))
    union = np.sqrt(np.abs(np.concatenate(uncoupled)[order]))
    label = np.concatenate(labels)[order]
    transverse = np.flatnonzero(label == 1)
    if transverse.size < n_modes:
        return None
    needed = transverse[n_modes - 1] + 1
    if needed >= union.size:  # the last match needs its upper neighbour
        return None
    omega = gyroscopic_frequencies(m, g, k, count=needed + 1, what=what)
    gaps = np.diff(union[: needed + 1])
    lower = np.concatenate(([np.inf], gaps))[:needed]
    upper = gaps[:needed]
    if np.any(np.abs(omega[:needed] - union[:needed]) >= 0.25 * np.minimum(lower, upper)):
        return None
    return omega[transverse[:n_modes]] ** 2


def _transverse_only(eig: Eigenpairs, n_axial: int, m_free: np.ndarray) -> np.ndarray:
    """omega^2 of the modes whose kinetic energy is mostly transverse."""
    x = eig.vectors
    total = np.real(np.einsum("im,ij,jm->m", x.conj(), m_free, x))
    xt = x.copy()
    xt[:n_axial] = 0.0
    transverse = np.real(np.einsum("im,ij,jm->m", xt.conj(), m_free, xt))
    keep = transverse > 0.5 * total
    return eig.omega_squared[keep]


# --- reduced (Schur-complement) path: exact, in the two blocks' own modal bases ---------

#: Largest wanted uncoupled transverse omega^2 as a fraction of the lowest axial one for
#: :func:`schur_coriolis_frequencies` (below it the fixed point contracts fast).
SCHUR_FRACTION = 0.5
#: Largest fixed-point iterations of :func:`schur_coriolis_frequencies`.
SCHUR_ITERATIONS = 40


def schur_coriolis_frequencies(
    rate: float,
    axial: tuple[np.ndarray, np.ndarray],
    transverse: tuple[np.ndarray, np.ndarray],
    m_an: np.ndarray,
    n_modes: int,
) -> np.ndarray | None:
    """omega^2 of the lowest ``n_modes`` transverse Coriolis modes, or None (use
    :func:`coriolis_frequencies`).

    The axial DOFs are eliminated exactly. With A(omega) = K_aa - omega^2 M_aa and the
    Coriolis blocks G_an = -2 Omega M_an, G_na = 2 Omega M_an^T (module docstring; the
    stiffness coupling K_an, round-off on a straight equilibrium, left out: the caller
    checks it is), the axial row gives a = -i omega A^-1 G_an w and the transverse row

        [K_nn - omega^2 (M_nn - G_na A(omega)^-1 G_an)] w = 0,

    a real symmetric nonlinear eigenproblem: the Coriolis force adds the mass
    -G_na A^-1 G_an = 4 Omega^2 M_an^T A^-1 M_an (positive definite below the lowest
    axial frequency, growing with omega). In the blocks' M-orthonormal modal bases
    (K_aa Phi = M_aa Phi diag(lambda), K_nn Psi = M_nn Psi diag(mu), both whole spectra,
    so nothing is truncated) A^-1 = Phi diag(1/(lambda - omega^2)) Phi^T and the problem is
    diag(mu) w = nu [I - g_na diag(1/(lambda - nu)) g_an] w, nu = omega^2, with the
    n_a x n_t and n_t x n_a matrices g_an = Phi^T G_an Psi, g_na = Psi^T G_na Phi. Its
    j-th eigenvalue below lambda_1 is the fixed point nu_j = eig_j(diag(mu), M(nu_j)) (the
    min-max characterisation of such problems: d/dnu of the Rayleigh functional's
    equation is negative), found by iterating from the uncoupled mu_j, all j at once
    (stacked Cholesky and eigvalsh). The map contracts with factor
    ~ nu x^T M'(nu) x / x^T M x << 1 when nu << lambda_1.

    Parameters
    ----------
    rate : float [rad/s]
    axial, transverse : (ndarray, ndarray)
        Whole spectra (values ascending [rad^2/s^2], M-orthonormal vectors) of the free
        axial and in-plane transverse blocks.
    m_an : ndarray, shape (n_a, n_t) [kg]
        Axial-transverse mass coupling (free DOFs).
    n_modes : int

    Returns
    -------
    omega_squared : ndarray, shape (n_modes,) [rad^2/s^2] or None
        None when a wanted uncoupled transverse omega^2 is not below
        ``SCHUR_FRACTION`` of the lowest axial one, or the fixed point does not converge
        in ``SCHUR_ITERATIONS``.
    """
    lam, phi = axial
    mu, psi = transverse
    if n_modes > mu.size or lam.size == 0:
        return None
    if mu[n_modes - 1] >= SCHUR_FRACTION * lam[0]:
        return None
    coupling = phi.T @ m_an @ psi  # (n_a, n_t) [-]: M_an in the modal bases
    gyroscopic = 2.0 * rate * coupling  # the Coriolis matrix 2 Omega M_an, modal
    g_an, g_na = -gyroscopic, gyroscopic.T  # its skew blocks: G_na = -G_an^T
    nu = np.array(mu[:n_modes], dtype=float)
    wanted = np.arange(n_modes)
    identity = np.eye(mu.size)
    root, sign = np.sqrt(np.abs(mu)), np.sign(mu)
    previous = None
    for _ in range(SCHUR_ITERATIONS):
        resolvent = 1.0 / (lam[None, :] - nu[:, None])  # (n_modes, n_a)
        # M(nu_j) = I - g_na diag(1/(lambda - nu_j)) g_an, one per wanted mode
        mass = identity - (g_na * resolvent[:, None, :]) @ g_an
        lower = np.linalg.cholesky(mass)
        # eig(diag(mu), L L^T) = eig(R diag(sign mu) R^T), R = L^-1 diag(sqrt |mu|)
        reduced = np.linalg.solve(lower, np.broadcast_to(np.diag(root), mass.shape))
        values = np.linalg.eigvalsh((reduced * sign) @ np.swapaxes(reduced, 1, 2))
        new = values[wanted, wanted]
        step = np.abs(new - nu)
        nu = new
        # converged: a step within the eigvalsh round-off of R R^T (||.|| ~ mu_max), or
        # the error left after it, step c / (1 - c) with the observed contraction c,
        # below eps nu (c ~ 1e-6 on the bundled cases: two evaluations suffice)
        done = np.all(step <= 4.0 * _EPS * np.maximum(np.abs(nu), abs(mu[-1])))
        if previous is not None and not done:
            ratio = step / np.where(previous > 0.0, previous, np.inf)
            remaining = step * ratio / (1.0 - np.minimum(ratio, 0.5))
            done = bool(np.all(ratio < 0.5) and np.all(remaining <= _EPS * np.abs(nu)))
        if done:
            break
        previous = step
    else:
        return None
    if np.any(nu >= lam[0]):
        return None
    return nu


_EPS = np.finfo(float).eps
