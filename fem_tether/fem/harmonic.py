"""Harmonic (forced) response of the linearised cable FEM: matrices, modal and direct solves.

The linearised transverse problem of one plane about the stretched equilibrium is

    M u'' + C u' + K u = f e^(i omega t)                                         (H1)

with K, M the blocks of :mod:`fem_tether.fem.solve` (material + geometric + load
stiffness, consistent mass plus point masses), assembled here on the same mesh and with
the same supports as the modal analysis. In the rotating frame the in-plane problem of
a spinning or orbiting tether couples with the axial DOFs through the Coriolis matrix G
(:mod:`fem_tether.fem.coriolis`): x = [axial; in-plane], (K - omega^2 M + i omega (G + C)).

Damping (modal, ratio zeta on every mode): C = M Phi diag(2 zeta omega_j) Phi^T M with
Phi the mass-normalised modes of (K, M) of the free DOFs, all of them (for the Coriolis
problem the axial and transverse blocks each with their own modes). It has no sparsity:
with zeta > 0 the direct solve is a dense LU per frequency, with zeta = 0 a sparse LU
(``scipy.sparse.linalg.splu``) of the banded dynamic stiffness.

Excitations
-----------
``point_force``: a transverse force of 1 N at s = a, f = N(a)^T (consistent load).
``support_motion``: the transverse displacement of the s = 0 end prescribed, Y = 1 m.
With u_F the free DOFs and r = -K_FF^-1 K_F0 the quasi-static influence vector, the
damping acts on the motion relative to the quasi-static one, v = u_F - r Y:

    (K_FF - omega^2 M_FF + i omega (G + C)_FF) u_F = -(K_F0 - omega^2 M_F0 + i omega G_F0) Y
                                                     + i omega C_FF r Y          (H2)

which for v reads (K - omega^2 M + i omega C) v = omega^2 L Y, L = M_FF r + M_F0
(the effective load of support excitation).

Modal superposition with the static correction of the left-out modes (residual flexibility):

    u = sum_{j<=m} phi_j phi_j^T P / D_j + R_sigma P,                          (H3)
    D_j = omega_j^2 - omega^2 + 2 i zeta omega omega_j,
    R_sigma = (K - sigma M)^-1 - sum_{j<=m} phi_j phi_j^T / (omega_j^2 - sigma)

sigma = 0 (the classic static correction) unless the plane has rigid-body modes (a free
tip or free ends), where sigma = -omega_e^2 (the first elastic eigenvalue) keeps
K - sigma M definite. What (H3) leaves out, per left-out mode j > m, is
phi_j phi_j^T P (omega^2 - sigma - 2 i zeta omega omega_j) / (D_j (omega_j^2 - sigma)); by
Cauchy-Schwarz with the weights 1/(omega_j^2 - sigma) its size at a response row n is at
most F(omega) sqrt(n R_sigma n^T) sqrt(P^T R_sigma P) with
F = (omega^2 - sigma + 2 zeta omega omega_{m+1}) / (omega_{m+1}^2 - omega^2) for
omega < omega_{m+1} (:func:`truncation_bound`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.csgraph

from fem_tether import loads
from fem_tether.errors import SolveError
from fem_tether.fem import setup as fem_setup
from fem_tether.fem import solve as fem_solve
from fem_tether.fem.bending import HermiteMesh
from fem_tether.fem.elements import scalar_matrix
from fem_tether.fem.mesh import mesh_from_boundaries, uniform_mesh
from fem_tether.fem.statics import solve_statics
from fem_tether.limits import MAX_DENSE_NODES
from fem_tether.model import Case

AXIAL = fem_solve.AXIAL
#: An eigenvalue below this fraction of the largest reported one is a rigid-body mode
#: (the contract's threshold, ``fem_tether.fem.eigen.clean_rigid``).
RIGID_FRACTION = 1e-8
_EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class CoriolisBlocks:
    """The axial block and the axial-transverse coupling of the in-plane problem.

    Parameters
    ----------
    stiffness, mass : ndarray, shape (n_nodes, n_nodes) [N/m], [kg]
        Axial (Lagrange) block, all nodes.
    free : ndarray of bool, shape (n_nodes,)
        Axial DOFs that move.
    cross_mass : ndarray, shape (n_nodes, n_w) [kg]
        int rho N_axial N_transverse ds (+ point masses): G = 2 Omega [0 -M_an; M_an^T 0].
    cross_stiffness : ndarray, shape (n_nodes, n_w) [N/m]
        K_an (round-off on a straight equilibrium, kept).
    rate : float [rad/s]
        Omega of the rotating frame.
    """

    stiffness: np.ndarray
    mass: np.ndarray
    free: np.ndarray
    cross_mass: np.ndarray
    cross_stiffness: np.ndarray
    rate: float


@dataclass(frozen=True)
class PlaneSystem:
    """One plane's linearised transverse problem, before the supports are applied.

    Parameters
    ----------
    stiffness, mass : ndarray, shape (n, n) [N/m], [kg]
        All transverse DOFs (held ones included).
    free : ndarray of bool, shape (n,)
        DOFs that move (the supports of the modal analysis removed).
    support_dof : int
        The DOF of w(0) (prescribed by ``support_motion``).
    coriolis : CoriolisBlocks or None
        In-plane problem of a rotating or orbiting tether: the axial block and coupling.
    """

    stiffness: np.ndarray
    mass: np.ndarray
    free: np.ndarray
    support_dof: int
    coriolis: CoriolisBlocks | None = None


@dataclass(frozen=True)
class HarmonicModel:
    """The FEM of a case for harmonic analysis: both planes and the interpolation.

    Parameters
    ----------
    planes : dict of str to PlaneSystem
        ``"in_plane"``, ``"out_of_plane"``.
    length : float [m]
        Unstretched length.
    elements, order : int
        Mesh (Lagrange order of the cable elements).
    hermite : HermiteMesh or None
        The C1 mesh of the transverse DOFs when EI > 0.
    mesh : Mesh
        The cable mesh.
    """

    planes: dict
    length: float
    elements: int
    order: int
    hermite: HermiteMesh | None
    mesh: object

    def interpolation(self, s: np.ndarray) -> np.ndarray:
        """Rows mapping all transverse DOFs to w at material coordinates ``s`` [m]."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if self.hermite is not None:
            return self.hermite.interpolation(s)
        return self.mesh.interpolation(s)


def build_model(
    case: Case,
    *,
    n_modes: int | None = None,
    elements: int | None = None,
    order: int | None = None,
    breakpoints: tuple[float, ...] = (),
) -> HarmonicModel:
    """Assemble the linearised FEM of ``case`` as the modal analysis does.

    The mesh is chosen by :func:`fem_tether.fem.solve.solve_modal`'s rules
    (``case.solver`` or the default for ``n_modes`` modes, graded towards a light held
    end); the statics, the supports and the transverse blocks are its own functions.

    Parameters
    ----------
    case : Case
    n_modes : int, optional
        Modes the default mesh is sized for; default ``case.solver.modes``.
    elements, order : int, optional
        Override the mesh (a coarser model for an error estimate).
    breakpoints : tuple of float [m]
        Material points that must be element boundaries (a point force: the response
        has a kink there, which a polynomial inside an element cannot follow); an
        element is split there unless a boundary lies within 1e-9 L.

    Raises
    ------
    SolveError, SlackTetherError, ConvergenceError
    """
    n_modes = case.solver.modes if n_modes is None else int(n_modes)
    order = case.solver.order if order is None else int(order)
    given = case.solver.elements if elements is None else int(elements)
    default_elements, order = fem_solve.default_mesh(
        n_modes, order, fem_solve.fluid_wavenumber_factor(case)
    )
    count = default_elements if given is None else given
    if count * order + 1 > MAX_DENSE_NODES:
        raise SolveError(
            f"the forced response needs a mesh of {count} elements of order "
            f"{order} (frequency_max resolved), above the dense FEM's "
            f"{MAX_DENSE_NODES} nodes: lower forced.frequency_max"
        )
    if given is None:
        boundaries = fem_setup.default_boundaries(case, count)
    else:
        boundaries = uniform_mesh(case.tether.length, count, order).boundaries
    extra = [b for b in breakpoints if np.min(np.abs(boundaries - b)) > 1e-9 * case.tether.length]
    mesh = mesh_from_boundaries(np.sort(np.concatenate([boundaries, extra])), order)
    frame = fem_setup.axis_frame(0.0)
    from fem_tether.tension import equilibrium

    reference = equilibrium(case.tether, case.tension)
    setup = fem_setup.build_setup(case, mesh, frame, reference.rate)
    statics = solve_statics(setup.model, fem_setup.initial_displacement(case, mesh, setup.rate))
    fem_setup.check_tension(case, statics, mesh)
    stations = np.linspace(0.0, case.tether.length, fem_solve.STATIONS)
    values, slopes = mesh.interpolations(stations)
    scalar_mass = scalar_matrix(mesh, "mass")
    mass = case.tether.mass_per_length * scalar_mass + fem_solve._point_mass_matrix(
        mesh.n_nodes, setup.point_masses
    )
    tangent = statics.tangent
    hermite = None
    if case.tether.bending_stiffness > 0.0:
        blocks = fem_solve._hermite_blocks(case, setup, statics, mesh, stations)
        hermite = HermiteMesh(mesh.boundaries, max(mesh.order + 1, 3))
    else:
        blocks = fem_solve._lagrange_blocks(
            setup, mesh, tangent, mass, scalar_mass, values, slopes, False
        )
    planes = {}
    for name, block in blocks.items():
        coriolis = None
        if name == "in_plane" and loads.has_body_force(case.tension):
            coriolis = CoriolisBlocks(
                np.array(tangent[:, AXIAL, :, AXIAL]),
                mass,
                # free bodies: every axial DOF moves (the centre of mass's radial motion)
                np.ones(mesh.n_nodes, dtype=bool)
                if loads.free_bodies(case.tension)
                else setup.eigen_free[:, AXIAL],
                block.cross_mass,
                block.cross_stiffness,
                float(setup.rate),
            )
        planes[name] = PlaneSystem(
            0.5 * (block.stiffness + block.stiffness.T), block.mass, block.free, 0, coriolis
        )
    return HarmonicModel(planes, float(case.tether.length), mesh.elements, order, hermite, mesh)


# --------------------------------------------------------------------------- modes
@dataclass(frozen=True)
class ModalBasis:
    """All mass-normalised modes of K phi = omega^2 M phi on the free DOFs.

    Parameters
    ----------
    omega_squared : ndarray, shape (n,) [rad^2/s^2]
        Ascending; rigid modes (below ``RIGID_FRACTION`` of the largest of the first
        reported ones) set to exactly 0.
    vectors : ndarray, shape (n, n) [1/sqrt(kg)]
        Phi^T M Phi = I.
    rigid : int
        Number of rigid-body modes.
    """

    omega_squared: np.ndarray
    vectors: np.ndarray
    rigid: int

    @property
    def omega(self) -> np.ndarray:
        """omega_j [rad/s] (rigid: 0)."""
        return np.sqrt(np.maximum(self.omega_squared, 0.0))


def modal_basis(stiffness: np.ndarray, mass: np.ndarray, reported: int) -> ModalBasis:
    """Every mode of (K, M), mass-normalised; rigid modes as the modal analysis finds them.

    Parameters
    ----------
    stiffness, mass : ndarray, shape (n, n)
        Free DOFs.
    reported : int
        Modes the modal analysis reports (the rigid-mode scale is the largest of them,
        as in ``fem_tether.fem.eigen.symmetric_modes``).
    """
    try:
        values, vectors = scipy.linalg.eigh(stiffness, mass)
    except np.linalg.LinAlgError as exc:
        raise SolveError(f"harmonic model: eigh failed ({exc})") from exc
    scale = float(np.max(np.abs(values[: min(values.size, reported + 1)])))
    rigid_mask = np.abs(values) < RIGID_FRACTION * scale
    if np.any(values[~rigid_mask] < 0.0):
        raise SolveError("harmonic model: a negative eigenvalue, the equilibrium is unstable")
    values = np.where(rigid_mask, 0.0, values)
    return ModalBasis(values, vectors, int(np.count_nonzero(rigid_mask)))


def modal_damping(mass: np.ndarray, basis: ModalBasis, zeta: float) -> np.ndarray:
    """C = M Phi diag(2 zeta omega_j) Phi^T M [N s/m], every mode with ratio zeta."""
    left = mass @ basis.vectors
    return (left * (2.0 * zeta * basis.omega)) @ left.T


# --------------------------------------------------------------------------- direct
@dataclass(frozen=True)
class DirectSystem:
    """The free-DOF matrices of (H1)/(H2) and the response rows.

    Parameters
    ----------
    stiffness, mass, gyroscopic, damping : ndarray, shape (n, n)
        K, M, G (zeros without Coriolis), C (None: undamped).
    load : ndarray, shape (n,)
        Point force: N(a) on the free DOFs (omega-independent).
    support : tuple of ndarray or None
        Support motion: (K_F0, M_F0, G_F0, r): the support DOF's columns and the
        quasi-static influence vector (then ``load`` is unused).
    rows : ndarray, shape (n_r, n)
        Free DOFs -> responses; ``offset`` (n_r,) is the support's own contribution.
    offset : ndarray, shape (n_r,)
    """

    stiffness: np.ndarray
    mass: np.ndarray
    gyroscopic: np.ndarray
    damping: np.ndarray | None
    load: np.ndarray
    support: tuple | None
    rows: np.ndarray
    offset: np.ndarray


def direct_response(system: DirectSystem, omega: np.ndarray) -> np.ndarray:
    """Solve (H1)/(H2) at every frequency: responses, shape (n_r, n_omega), complex.

    Undamped: banded LU (``scipy.linalg.solve_banded``) of the dynamic stiffness after a
    reverse Cuthill-McKee ordering (the coupled axial + in-plane problem is banded only
    when its DOFs are interleaved); with the (full) modal damping matrix: dense LU with
    partial pivoting, :data:`DIRECT_BATCH` frequencies per LAPACK call (one
    ``numpy.linalg.solve`` of the stacked matrices; the same factorisation per
    frequency as a loop, without its Python overhead per point).
    """
    omega = np.asarray(omega, dtype=float)
    out = np.empty((system.rows.shape[0], omega.size), dtype=complex)
    if system.damping is not None:
        _dense_responses(system, omega, out)
        return out
    k, m, g = system.stiffness, system.mass, system.gyroscopic
    order, (lower, upper), (kb, mb, gb) = _banded(k, m, g)
    # LAPACK's gbsv directly (solve_banded's checks cost more than the solve here);
    # its storage has `lower` extra rows on top for the fill-in of the pivoting
    gbsv = scipy.linalg.get_lapack_funcs("gbsv", dtype=complex)
    work = np.zeros((2 * lower + upper + 1, k.shape[0]), dtype=complex)
    for i, w in enumerate(omega):
        rhs = harmonic_load(system, w)
        x = np.empty(rhs.size, dtype=complex)
        work[lower:] = kb - (w * w) * mb + (1j * w) * gb
        _, _, solution, info = gbsv(lower, upper, work, rhs[order], overwrite_ab=True)
        if info != 0:  # info > 0: an exactly singular pivot, a resonance on the grid
            raise SolveError(
                f"direct harmonic solve at omega = {w:.9g} rad/s: LAPACK "
                f"gbsv info = {info} (an undamped resonance on the frequency "
                "grid; move the grid or add tether.damping_ratio)"
            )
        x[order] = solution
        out[:, i] = system.rows @ x + system.offset
    return out


#: Frequencies per batched dense solve of :func:`direct_response` (bounds the stacked
#: matrices: 32 x 200^2 complex is 20 MB).
DIRECT_BATCH = 32


def _dense_responses(system: DirectSystem, omega: np.ndarray, out: np.ndarray) -> None:
    """The damped (H1)/(H2) at every frequency into ``out`` (n_r, n_omega), batched."""
    k, m = system.stiffness, system.mass
    d = system.gyroscopic + system.damping
    for start in range(0, omega.size, DIRECT_BATCH):
        w = omega[start : start + DIRECT_BATCH]
        z = k - (w * w)[:, None, None] * m + (1j * w)[:, None, None] * d
        rhs = np.stack([harmonic_load(system, wi) for wi in w])
        try:
            x = np.linalg.solve(z, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError as exc:  # an exactly singular pivot
            raise SolveError(
                f"direct harmonic solve for omega in [{w[0]:.9g}, {w[-1]:.9g}] rad/s: {exc}"
            ) from exc
        out[:, start : start + w.size] = system.rows @ x.T + system.offset[:, None]


def _banded(*matrices: np.ndarray) -> tuple[np.ndarray, tuple[int, int], list]:
    """A bandwidth-reducing ordering of the common pattern and the matrices in
    ``solve_banded``'s storage ((l + u + 1, n) arrays)."""
    pattern = scipy.sparse.csr_matrix(sum(np.abs(x) for x in matrices) != 0)
    order = scipy.sparse.csgraph.reverse_cuthill_mckee(pattern, symmetric_mode=True)
    permuted = [x[order][:, order] for x in matrices]
    rows, cols = np.nonzero(sum(np.abs(x) for x in permuted))
    lower = int(max(np.max(rows - cols), 0))
    upper = int(max(np.max(cols - rows), 0))
    n = matrices[0].shape[0]
    stored = []
    for x in permuted:
        ab = np.zeros((lower + upper + 1, n), dtype=x.dtype)
        for d in range(-lower, upper + 1):
            diagonal = np.diagonal(x, d)
            if d >= 0:
                ab[upper - d, d:] = diagonal
            else:
                ab[upper - d, : n + d] = diagonal
        stored.append(ab)
    return order, (lower, upper), stored


def harmonic_load(system: DirectSystem, omega: float) -> np.ndarray:
    """The complex amplitude F of the load on the free DOFs at ``omega`` [rad/s]: f for
    a point force, the right-hand side of (H2) for support motion."""
    if system.support is None:
        return system.load.astype(complex)
    k0, m0, g0, r = system.support
    rhs = -(k0 - omega * omega * m0 + 1j * omega * g0)
    if system.damping is not None:
        rhs = rhs + 1j * omega * (system.damping @ r)
    return rhs


def harmonic_state(system: DirectSystem, omega: float) -> np.ndarray:
    """The complex amplitude X of the free DOFs at ``omega`` (dense solve of (H1)/(H2))."""
    c = 0.0 if system.damping is None else system.damping
    z = system.stiffness - omega**2 * system.mass + 1j * omega * (system.gyroscopic + c)
    return scipy.linalg.solve(z, harmonic_load(system, omega))


@dataclass(frozen=True)
class TimeDomainFit:
    """Steady-state amplitude of a harmonically driven time integration.

    Parameters
    ----------
    response : ndarray, shape (n_r,), complex
        H fitted as y(t) = Re(H e^(i omega t)) over whole periods [m/N or m/m].
    steps_per_period : int
    periods : int
    """

    response: np.ndarray
    steps_per_period: int
    periods: int


def time_domain_response(
    system: DirectSystem, omega: float, steps_per_period: int, periods: int
) -> TimeDomainFit:
    """Integrate M u'' + (C + G) u' + K u = Re(F e^(i omega t)) in time and fit H.

    The trapezoidal rule (Newmark beta = 1/4, gamma = 1/2: unconditionally stable,
    second order, no numerical damping), started from the steady state the harmonic
    solve predicts (u = Re X, u' = Re(i omega X)): when X is right the history stays on
    it up to the rule's O((omega h)^2) phase error; an error of X appears as free
    vibration of its size. The responses (rows u + offset cos(omega t): the support's
    own motion) are fitted by least squares to cos and sin over the whole periods.
    """
    k, m = system.stiffness, system.mass
    d = system.gyroscopic + (0.0 if system.damping is None else system.damping)
    x = harmonic_state(system, omega)

    def load(time: float) -> np.ndarray:
        # written in the time domain from the support's motion y = cos(omega t), not
        # from harmonic_load: (H2) with y, y', y'' (a wrong i omega term of the
        # frequency-domain load shows as free vibration)
        if system.support is None:
            return system.load * np.cos(omega * time)
        k0, m0, g0, r = system.support
        y, rate = np.cos(omega * time), -omega * np.sin(omega * time)
        force = -k0 * y + m0 * (omega**2 * y) - g0 * rate
        if system.damping is not None:
            force = force + (system.damping @ r) * rate
        return force

    h = 2.0 * np.pi / omega / steps_per_period
    n_steps = steps_per_period * periods
    u = np.real(x).copy()
    v = np.real(1j * omega * x).copy()
    a = np.linalg.solve(m, load(0.0) - d @ v - k @ u)
    effective = scipy.linalg.lu_factor(k + (2.0 / h) * d + (4.0 / h**2) * m)
    t = np.arange(n_steps + 1) * h
    history = np.empty((system.rows.shape[0], n_steps + 1))
    history[:, 0] = system.rows @ u + system.offset
    for step in range(1, n_steps + 1):
        rhs = load(t[step]) + m @ ((4.0 / h**2) * u + (4.0 / h) * v + a) + d @ ((2.0 / h) * u + v)
        u_new = scipy.linalg.lu_solve(effective, rhs, check_finite=False)
        v_new = (2.0 / h) * (u_new - u) - v
        a = (4.0 / h**2) * (u_new - u) - (4.0 / h) * v - a
        u, v = u_new, v_new
        history[:, step] = system.rows @ u + system.offset * np.cos(omega * t[step])
    basis = np.stack([np.cos(omega * t), np.sin(omega * t)], axis=1)
    coefficients, *_ = np.linalg.lstsq(basis, history.T, rcond=None)
    return TimeDomainFit(coefficients[0] - 1j * coefficients[1], steps_per_period, periods)


# --------------------------------------------------------------------------- modal
@dataclass(frozen=True)
class ModalResponse:
    """Modal superposition (H3) at every frequency.

    Parameters
    ----------
    response : ndarray, shape (n_r, n_omega), complex
        With the residual correction.
    truncated : ndarray, shape (n_r, n_omega), complex
        The same without it (the m modes alone).
    bound : ndarray, shape (n_r, n_omega) [m/N or m/m]
        :func:`truncation_bound`: what the correction leaves out (inf at and above
        omega_{m+1}).
    sigma : float [rad^2/s^2]
        Shift of the residual flexibility.
    """

    response: np.ndarray
    truncated: np.ndarray
    bound: np.ndarray
    sigma: float


def modal_response(
    stiffness: np.ndarray,
    mass: np.ndarray,
    basis: ModalBasis,
    modes: int,
    zeta: float,
    load: np.ndarray,
    rows: np.ndarray,
    offset: np.ndarray,
    omega: np.ndarray,
    *,
    support: np.ndarray | None = None,
) -> ModalResponse:
    """Modal superposition of the first ``modes`` modes with the residual correction (H3).

    Parameters
    ----------
    stiffness, mass : ndarray
        K, M of the free DOFs (no Coriolis: the modes of the modal analysis).
    basis : ModalBasis
        All modes; the first ``modes`` are superposed, mode ``modes + 1`` sets the bound.
    zeta : float [-]
    load : ndarray, shape (n,)
        Point force: f; support motion: the effective load L = M r + M_F0 (the load on
        the relative motion is omega^2 L).
    rows, offset : ndarray
        Responses = rows u + offset.
    omega : ndarray [rad/s]
    support : ndarray, optional
        r, the quasi-static influence vector (support motion): u = r + v.
    """
    omega = np.asarray(omega, dtype=float)
    lam = basis.omega_squared
    phi = basis.vectors[:, :modes]
    sigma = 0.0 if basis.rigid == 0 else -float(lam[basis.rigid])
    shifted = stiffness - sigma * mass
    try:
        factor = scipy.linalg.cho_factor(shifted)
    except np.linalg.LinAlgError as exc:
        raise SolveError(f"residual flexibility: K - sigma M not definite ({exc})") from exc

    def residual(x: np.ndarray) -> np.ndarray:
        return scipy.linalg.cho_solve(factor, x) - phi @ (
            (phi.T @ x) / (lam[:modes] - sigma)[:, None]
        )

    modal_load = phi.T @ load  # (m,)
    modal_rows = rows @ phi  # (n_r, m)
    static_rows = rows @ residual(load[:, None])[:, 0]  # (n_r,)
    w2 = omega**2
    d = (
        lam[:modes, None] - w2[None, :] + 2j * zeta * omega[None, :] * np.sqrt(lam[:modes])[:, None]
    )  # (m, n_omega)
    scale = w2 if support is not None else np.ones_like(w2)  # load omega^2 L or f
    sum_modes = modal_rows @ (modal_load[:, None] / d) * scale[None, :]
    correction = static_rows[:, None] * scale[None, :]
    base = offset[:, None] + (0.0 if support is None else (rows @ support)[:, None])
    # what the correction leaves out (module docstring)
    if modes < lam.size:
        next_lam = lam[modes]
        next_w = np.sqrt(next_lam)
        below = w2 < next_lam
        f = np.where(
            below,
            (w2 - sigma + 2 * zeta * omega * next_w) / np.where(below, next_lam - w2, 1.0),
            np.inf,
        )
    else:
        f = np.zeros_like(w2)
    row_flex = np.sqrt(np.maximum(np.einsum("ij,ij->i", rows, residual(rows.T).T), 0.0))
    load_flex = np.sqrt(max(float(load @ residual(load[:, None])[:, 0]), 0.0))
    bound = row_flex[:, None] * load_flex * (f * scale)[None, :]
    return ModalResponse(base + sum_modes + correction, base + sum_modes, bound, sigma)


def round_off(
    basis: ModalBasis, zeta: float, omega: np.ndarray, response: np.ndarray
) -> np.ndarray:
    """Round-off of a harmonic solve: eps kappa(Z) |response| per frequency [same unit].

    kappa(Z) = max_j |omega_j^2 - omega^2| / min_j |D_j| in the modal coordinates (the
    condition of the dynamic stiffness relative to the mass).
    """
    lam = basis.omega_squared
    omega = np.asarray(omega, dtype=float)
    d = np.abs(
        lam[:, None] - omega[None, :] ** 2 + 2j * zeta * omega[None, :] * np.sqrt(lam)[:, None]
    )
    kappa = np.max(np.abs(lam[:, None] - omega[None, :] ** 2), axis=0) / np.min(d, axis=0)
    return _EPS * kappa[None, :] * np.max(np.abs(response), axis=0)[None, :]
