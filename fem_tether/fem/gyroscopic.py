"""Coriolis-coupled in-plane problem of a tether between two free orbiting bodies.

With both end bodies free (``tension.boundary = "free"``) the in-plane problem in the
orbit frame, axial DOFs a and in-plane transverse DOFs w of every node (none held),

    M q'' + G q' + K q = 0,   q = [a; w],   G = 2 Omega [[0, -M_an], [M_an^T, 0]],

has a symmetric stiffness K that is *indefinite and singular*: the orbit-frame potential
of the whole system falls along the local vertical (the centre of mass's radial motion,
-3 Omega^2 M_total in Hill's equations) and is flat along the orbit (a rotation about the
Earth's centre: an exact null vector). Only the Coriolis matrix makes the system stable,
so the symmetric-definite and the Hermitian skew forms of ``fem_tether.fem.eigen`` (K
positive semidefinite) do not apply.

Structured linearisation (the skew form of ``fem_tether.fem.eigen`` with a signature):
K = R_K D R_K^T from the eigen-decomposition of the Jacobi-scaled K (rank r, D = diag(+-1),
the null space dropped), M = L_M L_M^T. With z = [x; lambda x], lambda P z + Q z = 0,
P = [[G, M], [-M, 0]] (skew, invertible) and Q = diag(K, M) = R diag(D, I) R^T,
R = diag(R_K, L_M); for y = R^T z,

    S diag(D, I) y = -lambda y,   S = R^T P^-1 R = [[0, -C^T], [C, G_hat]],

C = L_M^-1 R_K, G_hat = L_M^-1 G L_M^-T: a real matrix of size r + n whose norm is
omega_max (not omega_max^2 as the companion form's), with eigenvalues lambda and -lambda,
conj(lambda), and n - r zeros (the rigid modes, listed once each: the Jordan chain of
Hill's along-track drift is removed with the null space). It is solved dense
(``scipy.linalg.eig`` with left and right eigenvectors): cost O((2n)^3). The
smallest eigenvalues below sqrt(1e-8) of the next are the rigid group (the contract's
rule on omega^2): with K's exact null space each rigid mode leaves one zero; a null
direction the rank test keeps (a coarse mesh's equilibrium a discretisation error away
from the free system's, its root holding force not quite 0) leaves a pair
+-sqrt(3 delta) instead; either way one rigid mode, reported as 0.

Classification: each eigenvalue's condition number kappa = |u||v| / |u^H v| (left u,
right v) gives its round-off, eps ||S|| kappa (absolute, the eig step), plus the
factorisation's eps x^H |diag K| x / (2 omega x^H M x) (absolute in omega: the
eigen-decomposition of the Jacobi-scaled K carries an error of a few eps in its scaled
eigenvalues, which moves omega^2 of mode x by that Rayleigh quotient; far below the
uniform bound eps omega_max^2 / (2 omega) of the symmetric solver for smooth low modes);
a stable equilibrium has |Re lambda| within eps ||S|| kappa for every eigenvalue, else
:class:`SolveError` (divergence or flutter). The n - r smallest |lambda| are the rigid
modes (reported as exactly 0); every other pair +-i omega is one frequency omega > 0.
Modes are labelled by their kinetic energy: ``axial_fraction`` = x_a^H M_aa x_a / x^H M x;
the lowest mode with an axial fraction above 1/2 is the *bounce* (the axial stretching of
the tether between the bodies, raised by the Coriolis coupling from sqrt(k/m - 3 Omega^2)
towards sqrt(k/m + Omega^2) in the dumbbell limit, ``fem_tether.dumbbell``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from fem_tether.errors import ConvergenceError, SolveError
from fem_tether.limits import RIGID_FRACTION

_EPS = float(np.finfo(float).eps)
#: Factor on the round-off bound in the stability test |Re lambda| <= bound.
STABILITY_FACTOR = 64.0
#: Largest DOF count (axial + in-plane) of the dense state-space solve: its eig costs
#: O((2n)^3), about a minute at this size on one core; larger meshes leave the free
#: bodies' Coriolis problem out (``skipped_reason``).
MAX_STATE_SPACE_DOFS = 2000


def skipped_reason(n_dofs: int) -> str:
    """Why the free bodies' Coriolis problem of ``n_dofs`` DOFs was not solved."""
    return (
        f"the free bodies' Coriolis problem is solved dense in state space (cost O((2n)^3)); "
        f"this mesh gives n = {n_dofs} DOFs, above {MAX_STATE_SPACE_DOFS}: use fewer "
        "elements (solver.elements) or fewer modes (solver.modes)"
    )


@dataclass(frozen=True)
class StateSpaceModes:
    """All modes of M q'' + G q' + K q = 0 (K indefinite allowed), one per frequency.

    Parameters
    ----------
    omega : ndarray, shape (m,) [rad/s]
        Ascending; rigid modes exactly 0 (first), every other one the imaginary part of
        an eigenvalue pair +-i omega.
    vectors : ndarray, shape (n, m), complex
        Displacement parts x of the modes x e^{i omega t} (columns).
    axial_fraction : ndarray, shape (m,) [-]
        Kinetic energy in the first ``n_axial`` DOFs over the total (0 when n_axial = 0).
    condition : ndarray, shape (m,) [-]
        Eigenvalue condition number kappa = |u| |v| / |u^H v| of the structured form.
    round_off : ndarray, shape (m,) [-]
        Relative round-off estimate of omega: (eps ||S|| kappa + eps x^H |diag K| x /
        (2 omega x^H M x)) / omega; inf for rigid modes.
    growth : ndarray, shape (m,) [1/s]
        |Re lambda| of each mode (round-off on a stable equilibrium).
    largest : float [rad/s]
        ||S||_2, the largest frequency scale of the discrete problem.
    rigid : int
        Number of rigid modes (the dimension of K's null space).
    """

    omega: np.ndarray
    vectors: np.ndarray
    axial_fraction: np.ndarray
    condition: np.ndarray
    round_off: np.ndarray
    growth: np.ndarray
    largest: float
    rigid: int


def _signed_factor(stiffness: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray]:
    """R_K (n x r) and signs D (r,) with K = R_K diag(D) R_K^T, the null space dropped.

    The eigen-decomposition of the Jacobi-scaled K (the stiff axial and the soft
    transverse DOFs brought to one scale; congruence keeps the signature, Sylvester)
    reveals the rank: eigenvalues below 64 n eps of the largest are the null space.
    (A near-null direction it keeps shows as a tiny eigenvalue pair, which
    :func:`state_space_modes` counts as rigid by the contract's omega^2 rule.)
    """
    k = 0.5 * (stiffness + stiffness.T)
    d = np.sqrt(np.abs(np.diag(k)))
    d[d == 0.0] = 1.0
    scaled = k / d[:, None] / d[None, :]
    try:
        values, vectors = scipy.linalg.eigh(scaled, check_finite=False)
    except np.linalg.LinAlgError as exc:
        raise ConvergenceError(f"{what}: eigh of the stiffness failed ({exc})") from exc
    n = k.shape[0]
    keep = np.abs(values) > 64.0 * n * _EPS * float(np.max(np.abs(values)))
    factor = d[:, None] * vectors[:, keep] * np.sqrt(np.abs(values[keep]))[None, :]
    return factor, np.sign(values[keep])


def state_space_modes(
    mass: np.ndarray,
    gyroscopic: np.ndarray,
    stiffness: np.ndarray,
    n_axial: int = 0,
    what: str = "in-plane Coriolis eigenproblem",
) -> StateSpaceModes:
    """Every mode of M q'' + G q' + K q = 0 with K symmetric, possibly indefinite and
    singular (module docstring).

    Parameters
    ----------
    mass : ndarray, shape (n, n) [kg]
        Symmetric positive definite.
    gyroscopic : ndarray, shape (n, n) [kg/s]
        Skew (Coriolis).
    stiffness : ndarray, shape (n, n) [N/m]
        Symmetric.
    n_axial : int
        The first ``n_axial`` DOFs are axial (for ``axial_fraction``).
    what : str
        Name in error messages.

    Returns
    -------
    StateSpaceModes

    Raises
    ------
    SolveError
        An eigenvalue with a real part beyond round-off (the equilibrium is unstable).
    ConvergenceError
        M not positive definite, or LAPACK failed.
    """
    n = mass.shape[0]
    try:
        lm = scipy.linalg.cholesky(0.5 * (mass + mass.T), lower=True)
    except np.linalg.LinAlgError as exc:
        raise ConvergenceError(f"{what}: mass matrix not positive definite") from exc
    r_k, signs = _signed_factor(stiffness, what)
    rank = r_k.shape[1]
    g = 0.5 * (gyroscopic - gyroscopic.T)
    tmp = scipy.linalg.solve_triangular(lm, g, lower=True)
    g_hat = scipy.linalg.solve_triangular(lm, tmp.T, lower=True).T
    c = scipy.linalg.solve_triangular(lm, r_k, lower=True)  # (n, r)
    skew = np.block([[np.zeros((rank, rank)), -c.T], [c, 0.5 * (g_hat - g_hat.T)]])
    largest = float(np.linalg.norm(skew, 2))
    signature = np.concatenate((signs, np.ones(n)))
    try:
        mu, left, right = scipy.linalg.eig(
            skew * signature[None, :], left=True, right=True, check_finite=False
        )
    except np.linalg.LinAlgError as exc:
        raise ConvergenceError(f"{what}: eig failed ({exc})") from exc
    lam = -mu
    overlap = np.abs(np.einsum("im,im->m", left.conj(), right))
    condition = (
        np.linalg.norm(left, axis=0) * np.linalg.norm(right, axis=0) / np.maximum(overlap, 1e-300)
    )
    size = np.abs(lam)
    # absolute round-off of lambda from the eig step (the factorisation's share is added
    # per mode below, once the displacement parts are known)
    bound = _EPS * largest * condition
    nullity = n - rank
    by_size = np.argsort(size)
    sizes = size[by_size]
    # the rigid group: the smallest eigenvalues, below sqrt(RIGID_FRACTION) of the next
    # (the contract's omega^2 rule). Each rigid mode has two eigenvalues at 0 in the full
    # problem (Hill's drift: a Jordan pair), one per null vector of K is dropped here; a
    # null vector the rank test kept (a discrete equilibrium a round-off or discretisation
    # error away from the free system's, e.g. a coarse mesh's root holding force) leaves
    # its pair, +-sqrt(3 delta), in the group
    limit = min(sizes.size - 1, nullity + 2)
    gaps = [k for k in range(1, limit + 1) if sizes[k - 1] ** 2 < RIGID_FRACTION * sizes[k] ** 2]
    group = max(gaps) if gaps else 0
    if (group + nullity) % 2:
        raise SolveError(
            f"{what}: {group} eigenvalues near 0 with a stiffness null space of dimension "
            f"{nullity} do not make whole rigid modes (|lambda| = "
            f"{np.array2string(sizes[: group + 1], precision=3)} 1/s)"
        )
    n_rigid = (group + nullity) // 2
    rigid_index = by_size[:group][:n_rigid] if group else by_size[:0]
    moving = by_size[group:]
    unstable = moving[np.abs(lam[moving].real) > STABILITY_FACTOR * bound[moving]]
    if unstable.size:
        worst = unstable[np.argmax(np.abs(lam[unstable].real))]
        raise SolveError(
            f"{what}: the equilibrium is unstable, eigenvalue lambda = "
            f"{lam[worst].real:.6g} {lam[worst].imag:+.6g}i 1/s has a real part beyond "
            f"round-off ({STABILITY_FACTOR * bound[worst]:.3g} 1/s): divergence or flutter"
        )
    upper = moving[lam[moving].imag > 0.0]
    if upper.size != moving.size // 2:
        raise SolveError(
            f"{what}: {moving.size} non-rigid eigenvalues do not pair as +-i omega "
            f"({upper.size} with Im > 0)"
        )
    index = np.concatenate((rigid_index, upper[np.argsort(lam[upper].imag)]))
    omega = np.concatenate((np.zeros(n_rigid), lam[upper].imag[np.argsort(lam[upper].imag)]))
    x = scipy.linalg.solve_triangular(lm.T, right[rank:, index], lower=False)
    kinetic = np.real(np.einsum("im,ij,jm->m", x.conj(), 0.5 * (mass + mass.T), x))
    # the factorisation's share, mode by mode: a few eps in the Jacobi-scaled eigenvalues
    # of K moves omega^2 by eps x^H |diag K| x / x^H M x
    diagonal = np.abs(np.diag(stiffness))
    factorisation = (
        _EPS
        * np.real(np.einsum("im,i,im->m", x.conj(), diagonal, x))
        / np.maximum(kinetic, 1e-300)
        / (2.0 * np.maximum(np.abs(lam[index]), 1e-300))
    )
    xa = x[:n_axial]
    axial = np.real(np.einsum("im,ij,jm->m", xa.conj(), mass[:n_axial, :n_axial], xa))
    fraction = axial / np.maximum(kinetic, 1e-300)
    with np.errstate(divide="ignore"):
        round_off = np.where(
            omega > 0.0,
            (bound[index] + factorisation) / np.where(omega > 0.0, omega, 1.0),
            np.inf,
        )
    return StateSpaceModes(
        omega=omega,
        vectors=x,
        axial_fraction=fraction,
        condition=condition[index],
        round_off=round_off,
        growth=np.abs(lam[index].real),
        largest=largest,
        rigid=n_rigid,
    )


@dataclass(frozen=True)
class FreeBodyCoriolis:
    """The in-plane Coriolis-coupled modes of a tether between free bodies.

    Parameters
    ----------
    omega : ndarray, shape (n_modes,) [rad/s]
        The lowest modes whose kinetic energy is mostly transverse (axial fraction <= 1/2),
        as ``fem_coriolis`` of a held case (contract: axial modes are not listed); rigid
        modes exactly 0. With free bodies the list holds the along-track rigid mode (0),
        the centre of mass's epicycle (~ Omega), the pitch libration (~ sqrt(3) Omega)
        and the string modes.
    round_off : ndarray, shape (n_modes,) [-]
        Relative round-off of ``omega`` (:class:`StateSpaceModes`).
    bounce : float [rad/s]
        The lowest mode whose kinetic energy is mostly axial: the tether's stretching
        between the bodies (the bounce mode).
    bounce_round_off : float [-]
    bounce_axial_fraction : float [-]
        Its kinetic-energy fraction in the axial DOFs.
    modes : StateSpaceModes
        Every mode of the discrete problem.
    """

    omega: np.ndarray
    round_off: np.ndarray
    bounce: float
    bounce_round_off: float
    bounce_axial_fraction: float
    modes: StateSpaceModes


def free_body_coriolis(
    rate: float,
    k_aa: np.ndarray,
    m_aa: np.ndarray,
    k_nn: np.ndarray,
    m_nn: np.ndarray,
    m_an: np.ndarray,
    k_an: np.ndarray,
    n_modes: int,
) -> FreeBodyCoriolis:
    """The Coriolis-coupled in-plane modes with both end bodies free.

    Parameters
    ----------
    rate : float [rad/s]
        Orbit rate Omega.
    k_aa, m_aa : ndarray
        Axial stiffness [N/m] and mass [kg] of every node (none held).
    k_nn, m_nn : ndarray
        In-plane transverse stiffness and mass (no DOF held).
    m_an, k_an : ndarray
        Axial-transverse mass coupling (Coriolis / (2 Omega)) and stiffness coupling.
    n_modes : int
        Transverse modes reported.

    Returns
    -------
    FreeBodyCoriolis

    Raises
    ------
    SolveError
        Unstable equilibrium, or fewer than ``n_modes`` transverse modes (or no axial
        mode) in the discrete problem.
    """
    what = "in-plane Coriolis eigenproblem (free bodies)"
    na, nn = m_aa.shape[0], m_nn.shape[0]
    m = np.block([[m_aa, np.zeros((na, nn))], [np.zeros((nn, na)), m_nn]])
    k = np.block([[k_aa, k_an], [k_an.T, k_nn]])
    g = 2.0 * rate * np.block([[np.zeros((na, na)), -m_an], [m_an.T, np.zeros((nn, nn))]])
    modes = state_space_modes(m, g, k, n_axial=na, what=what)
    transverse = np.flatnonzero(modes.axial_fraction <= 0.5)
    axial = np.flatnonzero(modes.axial_fraction > 0.5)
    if transverse.size < n_modes or axial.size == 0:
        raise SolveError(
            f"{what}: {transverse.size} transverse and {axial.size} axial modes in the "
            f"discrete problem, {n_modes} transverse asked; refine the mesh"
        )
    pick = transverse[:n_modes]
    bounce = int(axial[0])
    return FreeBodyCoriolis(
        omega=modes.omega[pick].copy(),
        round_off=modes.round_off[pick].copy(),
        bounce=float(modes.omega[bounce]),
        bounce_round_off=float(modes.round_off[bounce]),
        bounce_axial_fraction=float(modes.axial_fraction[bounce]),
        modes=modes,
    )


def free_body_problem(rate: float, tangent: np.ndarray, mass: np.ndarray, block, n_modes: int):
    """:func:`free_body_coriolis` on the dense FEM's matrices (``fem_tether.fem.solve``).

    Parameters
    ----------
    rate : float [rad/s]
    tangent : ndarray, shape (n_nodes, 3, n_nodes, 3) [N/m]
        Linearised stiffness at the equilibrium (local components).
    mass : ndarray, shape (n_nodes, n_nodes) [kg]
        The Lagrange mass of every node, end bodies included (the axial block).
    block : fem_tether.fem.solve._Block
        The in-plane transverse block (Lagrange or Hermite), its ``free`` DOFs (both ends
        free), ``cross_mass`` and ``cross_stiffness`` with the axial DOFs.
    n_modes : int

    Returns
    -------
    FreeBodyCoriolis or None
        None above ``MAX_STATE_SPACE_DOFS`` (:func:`skipped_reason`).

    Every axial DOF takes part (none held: the lower body's radial motion is the centre
    of mass's, Hill's equations), unlike the held cases' Coriolis problem.
    """
    from fem_tether.fem.setup import AXIAL

    free_n = block.free
    if mass.shape[0] + int(np.count_nonzero(free_n)) > MAX_STATE_SPACE_DOFS:
        return None
    k_nn = block.stiffness[free_n][:, free_n]
    m_nn = block.mass[free_n][:, free_n]
    return free_body_coriolis(
        rate,
        tangent[:, AXIAL, :, AXIAL],
        mass,
        k_nn,
        m_nn,
        block.cross_mass[:, free_n],
        block.cross_stiffness[:, free_n],
        n_modes,
    )
