"""In-plane Coriolis-coupled eigenproblem of a rotating or orbiting tether.

In the frame rotating at Omega about z, the Coriolis force -2 rho Omega z x u_t couples
the axial and the in-plane transverse motion: with a = axial and w = in-plane DOFs,

    [M_aa 0; 0 M_nn] [a; w]'' + 2 Omega [0 -M_an; M_an^T 0] [a; w]'
        + [K_aa K_an; K_an^T K_nn] [a; w] = 0,

a gyroscopic quadratic eigenproblem (``fem_tether.fem.eigen``). The low transverse
frequencies are reported (``fem_coriolis``); the axial modes are left out.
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
