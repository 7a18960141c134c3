"""Modal analysis of a case with the nonlinear cable FEM: statics, linearisation, eigen.

Steps 1-2 (case -> FEM problem data) are :mod:`fem_tether.fem.setup`; this module
linearises about the equilibrium and solves the eigenproblems (steps 3-4).

1. Build the straight reference X(s) = X_0 + s e along ``direction_angle`` in the plane
   of rotation, the body-force field of the case and its supports.
2. Newton's method for the stretched equilibrium (unknown u), started from the
   inextensible tension's strain; a free tip is held transversely during the statics
   (its neutral rigid rotation removed) and the holding force is reported (must be ~0).
3. Linearise: material + geometric stiffness + load stiffness (the gradient of the
   body force, so centrifugal softening and gravity stiffness come from the field).
4. Per plane (in-plane transverse n, out-of-plane transverse b) a generalized symmetric
   eigenproblem (with EI > 0 on C1 Hermite elements, ``fem_tether.fem.bending``, fed
   with the statics' tension and body-force gradient; when the planes' stiffnesses differ
   by c M, as on any straight tether in a centrifugal or orbital field (c = Omega^2), one
   solve serves both: the same vectors and lambda + c, ``fem_tether.fem.eigen.mass_shift``);
   for rotating and orbiting cases
   also the in-plane Coriolis-coupled quadratic eigenproblem (transverse + axial DOFs),
   with the axial DOFs eliminated exactly when the wanted modes are well below the
   axial ones (``fem_tether.fem.coriolis``), else in state space; with a fluid the
   gyroscopic problem of the moving fluid mass.

Fluid model (``case.fluid``): rho_F is per unstretched length and the fluid moves at
speed c along the material coordinate (ds/dt = c for a fluid particle), so its
acceleration is x_tt + 2 c x_st + c^2 x_ss. On the straight equilibrium the
transverse problem is (rho_T + rho_F) w_tt + 2 rho_F c w_st - (p - rho_F c^2) w_ss = 0
with p = T / (1 + T/EA): the exact string-with-flow frequencies with T replaced by p
(``fem_tether.exact.fluid_string_omega(..., axial_stiffness=EA)``); divergence when
rho_F c^2 >= p. The fluid does not change the straight static equilibrium.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from fem_tether import loads
from fem_tether.errors import SolveError
from fem_tether.fem.basis import lagrange_basis
from fem_tether.fem.bending import HermiteMesh, beam_matrices
from fem_tether.fem.coriolis import (
    coriolis_frequencies,
    coriolis_round_off,
    schur_coriolis_frequencies,
    uncoupled_spectra,
)
from fem_tether.fem.eigen import (
    Eigenpairs,
    clean_rigid,
    gyroscopic_modes,
    mass_shift,
    shifted_modes,
    symmetric_modes,
    symmetric_round_off,
    symmetric_spectrum,
)
from fem_tether.fem.elements import scalar_matrix, strain_of
from fem_tether.fem.mesh import Mesh
from fem_tether.fem.setup import (
    AXIAL,
    BINORMAL,
    NORMAL,
    PLANES,
    STATIONS,
    FemEquilibrium,
    FemSetup,
    check_tension,
    default_mesh,
    equilibrium_output,
    fem_problem,
    fluid_wavenumber_factor,
)
from fem_tether.fem.statics import StaticSolution, solve_statics
from fem_tether.limits import DEFAULT_ORDER, MAX_DENSE_NODES, MAX_NODES
from fem_tether.model import (
    Case,
)
from fem_tether.profile import max_bending_stiffness

__all__ = [
    "AXIAL",
    "BINORMAL",
    "DEFAULT_ORDER",
    "MAX_DENSE_NODES",
    "MAX_NODES",
    "NORMAL",
    "PLANES",
    "STATIONS",
    "FemEquilibrium",
    "ModalSolution",
    "PlaneModes",
    "default_mesh",
    "fluid_wavenumber_factor",
    "solve_modal",
]


@dataclass(frozen=True)
class PlaneModes:
    """Transverse modes of one plane.

    Parameters
    ----------
    omega : ndarray, shape (m,) [rad/s]
        Ascending; rigid-body modes exactly 0.
    s : ndarray, shape (n_s,) [m]
        Stations (material coordinate).
    shapes : ndarray, shape (m, n_s) [-]
        Mode shapes at the stations, max |w| = 1, w'(0) > 0 (when w'(0) = 0: w(0) > 0,
        else the first non-zero station value > 0). For gyroscopic (complex) modes: the
        real part after turning the phase so that the largest component is real.
    round_off : ndarray, shape (m,) [-] or None
        Relative round-off estimate of each omega from the eigen solver
        (``fem_tether.fem.eigen``: eps omega_max^2/(2 omega^2) symmetric, eps omega_max/omega
        gyroscopic); inf for rigid modes.
    """

    omega: np.ndarray
    s: np.ndarray
    shapes: np.ndarray
    round_off: np.ndarray | None = None


@dataclass(frozen=True)
class ModalSolution:
    """Result of :func:`solve_modal`.

    Parameters
    ----------
    in_plane, out_of_plane : PlaneModes
        ``fem``: per-plane transverse eigenproblems (Coriolis left out, as the paper);
        with a fluid, the gyroscopic frequencies at steady speed c_0.
    in_plane_coriolis : ndarray or None [rad/s]
        Low transverse frequencies of the Coriolis-coupled in-plane problem (rotating
        and orbiting cases), None otherwise.
    dofs : int
        DOFs of one plane's transverse eigenproblem.
    elements, order : int
        Mesh used (the default mesh may add graded elements near a held end).
    equilibrium : FemEquilibrium
    newton_iterations : int
    axial_coupling : float [-]
        max |K_axial,transverse| / sqrt(max |K_axial,axial| max |K_transverse,transverse|)
        of the linearised stiffness: the blocks decouple on a straight equilibrium, so
        this is round-off (its effect on omega^2 is of its square).
    rate : float or None [rad/s]
        Spin or orbit rate used.
    coriolis_round_off : ndarray or None [-]
        Relative round-off estimate of ``in_plane_coriolis``: eps omega_max / omega (the
        skew form), and with the axial DOFs eliminated the larger of that and the
        transverse block's eps mu_max / (2 omega^2) (its symmetric eigh).
    timing : dict of str to float [s]
        Wall time per phase: ``statics`` (mesh, equilibrium, Newton), ``fem`` (the
        per-plane problems), ``fem_coriolis`` (when solved), ``total``.
    error_estimate : dict of str to float [-] or None
        A-posteriori estimate of the max relative error of each plane's ``fem``
        frequencies (keys ``in_plane``, ``out_of_plane``), set by
        :func:`fem_tether.fem.accuracy.solve_to_tolerance`; None when not estimated.
    free_body_coriolis : fem_tether.fem.gyroscopic.FreeBodyCoriolis or None
        Free orbiting bodies: the state-space solution of the in-plane Coriolis problem
        (``in_plane_coriolis`` is its transverse list; also the bounce mode), else None.
    """

    in_plane: PlaneModes
    out_of_plane: PlaneModes
    in_plane_coriolis: np.ndarray | None
    dofs: int
    elements: int
    order: int
    equilibrium: FemEquilibrium
    newton_iterations: int
    axial_coupling: float
    rate: float | None
    coriolis_round_off: np.ndarray | None = None
    timing: dict = field(default_factory=dict, compare=False)
    error_estimate: dict | None = None
    #: free orbiting bodies: every in-plane Coriolis mode, the bounce (fem.gyroscopic)
    free_body_coriolis: object | None = None


_TINY = np.finfo(float).tiny


def _normalise(nodal: np.ndarray, values: np.ndarray, slopes0: np.ndarray) -> np.ndarray:
    """Sample modes (columns of nodal, real) and normalise: max|w| = 1, w'(0) > 0.

    When w'(0) vanishes (|w'(0)| L < 1e-6 max|w|, e.g. a rigid translation), the sign is
    set by w(0) > 0, else by the first station value above 1e-6 being positive.
    """
    w = values @ nodal  # (n_s, m)
    peak = np.abs(w).max(axis=0)
    w = w / peak
    slope = (slopes0 @ nodal) / peak  # [1/m]
    length = 1.0 / max(float(np.abs(slopes0).max()), _TINY)  # ~ element size
    significant = np.abs(w) > 1e-6
    first = significant.argmax(axis=0)
    fallback = np.sign(w[first, np.arange(w.shape[1])])
    sign = np.where(np.abs(slope) * length > 1e-6, np.sign(slope), fallback)
    return (w * sign).T + 0.0  # + 0.0: no negative zeros


def _real_shapes(vectors: np.ndarray) -> np.ndarray:
    """Complex mode vectors -> real: phase turned so the largest component is real."""
    vectors = np.array(vectors, dtype=complex)
    index = np.argmax(np.abs(vectors), axis=0)
    phase = vectors[index, np.arange(vectors.shape[1])]
    return np.real(vectors * (np.abs(phase) / phase)[None, :])


def _plane_modes(
    eig: Eigenpairs,
    free: np.ndarray,
    values: np.ndarray | None,
    slopes0: np.ndarray | None,
    stations: np.ndarray,
    shapes: np.ndarray | None = None,
) -> PlaneModes:
    """``shapes``: the normalised shapes of these vectors when already known (a copy is
    kept), else sampled with ``values`` and ``slopes0``."""
    omega = np.asarray(eig.omega, dtype=float)
    round_off = None
    if eig.round_off is not None:
        round_off = np.where(omega > 0.0, np.asarray(eig.round_off, dtype=float), np.inf)
    if shapes is not None:
        return PlaneModes(omega, stations.copy(), shapes.copy(), round_off)
    vectors = eig.vectors
    if np.iscomplexobj(vectors):
        vectors = _real_shapes(vectors)
    nodal = np.zeros((free.size, vectors.shape[1]))
    nodal[free] = vectors
    return PlaneModes(omega, stations, _normalise(nodal, values, slopes0), round_off)


def _plane_shift(block: _Block, stiffness: np.ndarray, solved: tuple | None) -> float | None:
    """c with this plane's (supported) K = K + c M of the plane in ``solved`` (the same
    supports, mass and sampling; :func:`fem_tether.fem.eigen.mass_shift`), else None.

    ``solved``: (block, (its supported stiffness, mass), PlaneModes, Eigenpairs) of a
    symmetric solve with its whole spectrum, or None."""
    if solved is None or solved[3].spectrum is None:
        return None
    other = solved[0]
    if not (
        np.array_equal(block.free, other.free)
        and (block.mass is other.mass or np.array_equal(block.mass, other.mass))
        and block.values is other.values
        and block.slopes0 is other.slopes0
    ):
        return None
    other_stiffness, mass = solved[1]
    return mass_shift(stiffness, other_stiffness, mass)


def _fluid_terms(case: Case, block: _Block):
    fluid = case.fluid
    rho_f, c = float(fluid.mass_per_length), float(fluid.velocity)
    model = case.tension
    ends = loads.ends(model)
    if ends.dead_tension is None or not (ends.root_held and ends.tip_held):
        raise SolveError("a conveyed fluid is supported with uniform tension and fixed ends only")
    t = float(model.value)
    p = t / (1.0 + t / case.tether.axial_stiffness)
    if rho_f * c**2 >= p:
        raise SolveError(
            f"fluid speed c0 = {c:.6g} m/s is at or beyond the divergence speed "
            f"sqrt(p/rho_F) = {np.sqrt(p / rho_f):.6g} m/s (p = T/(1 + T/EA) = {p:.6g} N, "
            f"rho_F = {rho_f:.6g} kg/m): the straight line buckles, no oscillation"
        )
    fluid_mass = rho_f * block.scalar_mass
    centrifugal = rho_f * c**2 * block.slope_matrix
    coriolis = 2.0 * rho_f * c * block.convection
    return fluid_mass, centrifugal, coriolis


def _point_mass_matrix(n_nodes: int, point_masses: tuple) -> np.ndarray:
    extra = np.zeros((n_nodes, n_nodes))
    for node, mass in point_masses:
        extra[node, node] += mass
    return extra


@dataclass(frozen=True)
class _Block:
    """One plane's transverse eigenproblem before the supports are applied."""

    stiffness: np.ndarray
    mass: np.ndarray
    free: np.ndarray
    values: np.ndarray  # DOFs -> w at the stations
    slopes0: np.ndarray  # DOFs -> w'(0)
    #: mass coupling with the axial (Lagrange) DOFs, (n_nodes, n_dofs), for Coriolis
    cross_mass: np.ndarray
    #: stiffness coupling with the axial DOFs (the tangent's, round-off on a straight line)
    cross_stiffness: np.ndarray
    #: int N_a' N_b', int N_a N_b' and int N_a N_b (fluid terms; the first two are empty
    #: (0, 0) arrays on Lagrange blocks without a fluid)
    slope_matrix: np.ndarray
    convection: np.ndarray
    scalar_mass: np.ndarray


def _sub(matrix: np.ndarray, rows: np.ndarray, columns: np.ndarray | None = None) -> np.ndarray:
    """matrix[np.ix_(rows, columns)] for boolean masks (columns default rows), a few
    times faster than np.ix_ for these sizes."""
    return matrix[rows][:, rows if columns is None else columns]


def _same_block(block: _Block, other: _Block) -> bool:
    """Both planes' eigenproblems have bitwise equal inputs (matrices, supports, sampling)."""
    names = (  # the stiffness first: where the planes differ, it is what differs
        "stiffness",
        "free",
        "mass",
        "values",
        "slopes0",
        "slope_matrix",
        "convection",
        "scalar_mass",
    )
    return all(np.array_equal(getattr(block, n), getattr(other, n)) for n in names)


def _copy_modes(modes: PlaneModes) -> PlaneModes:
    return PlaneModes(
        modes.omega.copy(),
        modes.s.copy(),
        modes.shapes.copy(),
        None if modes.round_off is None else modes.round_off.copy(),
    )


def _lagrange_blocks(
    setup: FemSetup,
    mesh: Mesh,
    tangent: np.ndarray,
    mass: np.ndarray,
    scalar_mass: np.ndarray,
    values: np.ndarray,
    slopes: np.ndarray,
    fluid: bool,
) -> dict:
    """``scalar_mass``: int N_a N_b ds; ``values``, ``slopes``: interpolation matrices at
    the stations (the first is s = 0); ``fluid``: also build the fluid's matrices (else
    empty placeholders, unused)."""
    slopes0 = slopes[0]
    if fluid:
        slope_matrix = scalar_matrix(mesh, "stiffness")
        convection = scalar_matrix(mesh, "convection")
    else:
        slope_matrix = convection = np.zeros((0, 0))
    return {
        name: _Block(
            tangent[:, c, :, c],
            mass,
            setup.eigen_free[:, c],
            values,
            slopes0,
            mass,
            tangent[:, AXIAL, :, c],
            slope_matrix,
            convection,
            scalar_mass,
        )
        for name, c in PLANES.items()
    }


def _hermite_blocks(
    case: Case, setup: FemSetup, statics: StaticSolution, mesh: Mesh, stations: np.ndarray
) -> dict:
    """Transverse blocks with bending (EI > 0) on C1 elements of degree p + 1.

    p = T/|x'| and the body-force gradient come from the cable FEM's statics at this
    mesh's Gauss points; end masses add their mass and load stiffness at the end w DOF.
    """
    model = setup.model
    beam = HermiteMesh(mesh.boundaries, max(mesh.order + 1, 3))
    xi, weights, s = beam.quadrature()
    points = s.ravel()
    slopes = mesh.interpolation(points, derivative=True) @ statics.displacement
    strain, stretch = strain_of(model.axis, slopes)
    tether = case.tether
    if tether.uniform:
        rho, ea, ei = tether.mass_per_length, tether.axial_stiffness, tether.bending_stiffness
    else:  # sections: rho(s), EA(s), EI(s) at this mesh's Gauss points (aligned elements)
        from fem_tether.profile import (
            axial_stiffness_at,
            bending_stiffness_at,
            mass_per_length_at,
        )

        rho, ea, ei = (
            f(tether, s) for f in (mass_per_length_at, axial_stiffness_at, bending_stiffness_at)
        )
    tension = ea * strain.reshape(s.shape) / stretch.reshape(s.shape)
    position = model.reference_positions(points) + mesh.interpolation(points) @ statics.displacement
    gradient = model.frame.T @ model.field.gradient(position) @ model.frame
    # cross mass int rho N^Lagrange_i N^Hermite_j (same elements, same Gauss points)
    lag_values, _ = lagrange_basis(mesh.reference.nodes, xi)
    density = 1.0 if tether.uniform else rho  # (the uniform form unchanged, bitwise)
    element_cross = (rho if tether.uniform else 1.0) * np.einsum(
        "eq,qa,eqb->eab", weights * density, lag_values, beam.element_basis(xi, 0)
    )
    cross = np.zeros((mesh.n_nodes, beam.n_dofs))
    dofs = beam.element_dofs()
    for e in range(mesh.elements):
        cross[np.ix_(mesh.connectivity[e], dofs[e])] += element_cross[e]
    tip_dof = beam.value_dof(mesh.elements)
    values = beam.interpolation(stations)
    slopes0 = beam.interpolation(np.array([0.0]), derivative=1)[0]
    ones = np.ones_like(tension)
    slope_matrix = beam.weighted(1, 1, ones)
    convection = beam.weighted(0, 1, ones)
    scalar_mass = beam.weighted(0, 0, ones)
    blocks = {}
    for name, c in PLANES.items():
        stiffness, mass = beam_matrices(beam, rho, ei, tension, gradient[:, c, c].reshape(s.shape))
        cross_c = cross.copy()
        for node, point_mass in setup.point_masses:  # end and interior masses (on boundaries)
            dof = beam.value_dof(node // mesh.order)
            x = model.reference_positions(mesh.nodes[[node]]) + statics.displacement[[node]]
            g = model.frame.T @ model.field.gradient(x)[0] @ model.frame
            mass[dof, dof] += point_mass
            stiffness[dof, dof] -= point_mass * g[c, c]
            cross_c[node, dof] += point_mass
        free = np.ones(beam.n_dofs, dtype=bool)
        free[0] = setup.eigen_free[0, c]
        free[tip_dof] = setup.eigen_free[-1, c]
        blocks[name] = _Block(
            stiffness,
            mass,
            free,
            values,
            slopes0,
            cross_c,
            np.zeros((mesh.n_nodes, beam.n_dofs)),
            slope_matrix,
            convection,
            scalar_mass,
        )
    return blocks


#: Largest ``axial_coupling`` for which the Coriolis problem is solved with the axial
#: DOFs eliminated (:func:`fem_tether.fem.coriolis.schur_coriolis_frequencies`, which
#: leaves out the stiffness coupling K_an: its effect on omega^2 is of its square).
SCHUR_COUPLING = 1e-8


def _coriolis_frequencies(
    setup: FemSetup,
    tangent: np.ndarray,
    mass: np.ndarray,
    block: _Block,
    n_modes: int,
    transverse: tuple | None = None,
    axial_coupling: float = np.inf,
) -> tuple[np.ndarray, np.ndarray]:
    """In-plane Coriolis problem: axial (Lagrange) DOFs + the in-plane block's DOFs.

    ``transverse``: the in-plane block's whole spectrum (values, M-orthonormal vectors)
    from the ``fem`` step, when computed; with it and a negligible ``axial_coupling``
    the axial DOFs are eliminated exactly (``schur_coriolis_frequencies``, one
    n_a eigenproblem and a few stacked n_t ones), else the full gyroscopic problem of
    2 (n_a + n_t) rows is solved. Returns the frequencies and their relative round-off
    estimate."""
    free_a = setup.eigen_free[:, AXIAL]
    free_n = block.free
    k_aa, m_aa = _sub(tangent[:, AXIAL, :, AXIAL], free_a), _sub(mass, free_a)
    if transverse is not None and axial_coupling <= SCHUR_COUPLING:
        what = "in-plane Coriolis eigenproblem"
        axial = symmetric_spectrum(0.5 * (k_aa + k_aa.T), m_aa, what)
        mu = transverse[0]
        nu = schur_coriolis_frequencies(
            setup.rate, axial, transverse, _sub(block.cross_mass, free_a, free_n), n_modes
        )
        if nu is not None:
            omega = clean_rigid(nu, what, float(np.max(np.abs(mu[: n_modes + 1]))))
            # the gyroscopic estimate of coriolis_round_off, or the symmetric one of the
            # blocks' eigh (eps mu_max / (2 omega^2)), whichever is larger
            spectra = (axial[0], mu)
            gyroscopic = coriolis_round_off(
                omega, setup.rate, None, None, None, None, spectra=spectra
            )
            return omega, np.maximum(gyroscopic, symmetric_round_off(omega, float(mu[-1])))
    k_nn, m_nn = _sub(block.stiffness, free_n), _sub(block.mass, free_n)
    # both blocks' spectra once: the mode matching, the rigid scale and the round-off
    # estimate all read them (they were 6 separate eigh calls)
    spectra = uncoupled_spectra(k_aa, m_aa, k_nn, m_nn)
    omega = coriolis_frequencies(
        setup.rate,
        k_aa,
        m_aa,
        k_nn,
        m_nn,
        _sub(block.cross_mass, free_a, free_n),
        _sub(block.cross_stiffness, free_a, free_n),
        n_modes,
        spectra=spectra,
    )
    return omega, coriolis_round_off(omega, setup.rate, k_aa, m_aa, k_nn, m_nn, spectra=spectra)


def solve_modal(
    case: Case,
    *,
    elements: int | None = None,
    order: int | None = None,
    n_modes: int | None = None,
    direction_angle: float = 0.0,
    coriolis: bool = True,
    sparse: bool | None = None,
    refine: int = 0,
) -> ModalSolution:
    """Stretched equilibrium and transverse modes of ``case`` by the nonlinear cable FEM.

    Parameters
    ----------
    case : Case
    elements, order : int, optional
        Mesh; default ``case.solver`` or :func:`default_mesh`. Given elements give a
        uniform mesh; the default one is refined towards a held end with a small
        tension (``default_boundaries``), so ``elements`` in the result may be larger.
    n_modes : int, optional
        Frequencies per plane; default ``case.solver.modes``.
    direction_angle : float [rad]
        Direction of the tether axis in the plane of rotation (frame-invariance checks).
    coriolis : bool
        Also solve the Coriolis-coupled in-plane problem (rotating and orbiting cases);
        False leaves ``in_plane_coriolis`` None.
    sparse : bool, optional
        Solve on sparse matrices (``fem_tether.fem.large``: cost linear in the DOFs,
        strings without fluid only); default: above ``MAX_DENSE_NODES`` nodes.
    refine : int
        Elements added to the default mesh (graded as the default; ignored when
        ``elements`` is given): the a-posteriori check of
        :func:`fem_tether.fem.accuracy.solve_to_tolerance`.

    Returns
    -------
    ModalSolution

    Raises
    ------
    SolveError
        Divergence (fluid), an unstable equilibrium, a mesh too large.
    SlackTetherError, ConvergenceError
    """
    start = time.perf_counter()
    n_modes = case.solver.modes if n_modes is None else int(n_modes)
    problem = fem_problem(
        case,
        elements=elements,
        order=order,
        n_modes=n_modes,
        direction_angle=direction_angle,
        sparse=sparse,
        refine=refine,
    )
    mesh, order, setup, u0 = problem.mesh, problem.order, problem.setup, problem.start
    if problem.sparse:
        from fem_tether.fem.large import solve_sparse

        return solve_sparse(case, setup, mesh, u0, n_modes, coriolis, start)
    statics = solve_statics(setup.model, u0)
    check_tension(case, statics, mesh)
    if mesh.length == case.tether.length:
        stations, values, slopes = mesh.station_interpolations(STATIONS)  # cached per mesh
    else:  # a sectioned tether's summed length may differ from the mesh's by round-off
        stations = np.linspace(0.0, case.tether.length, STATIONS)
        values, slopes = mesh.interpolations(stations)
    equilibrium = equilibrium_output(setup, statics, stations, values, slopes, case.tether)

    tangent = statics.tangent
    n = mesh.n_nodes
    rho = case.tether.mass_per_length
    scalar_mass = scalar_matrix(mesh, "mass")
    if case.tether.uniform:
        mass = rho * scalar_mass + _point_mass_matrix(n, setup.point_masses)
    else:
        from fem_tether.profile import mass_per_length_at

        rho_q = mass_per_length_at(case.tether, mesh.quadrature_points)
        mass = scalar_matrix(mesh, "mass", rho_q) + _point_mass_matrix(n, setup.point_masses)
    diagonal = np.abs(np.einsum("iaia->ia", tangent))  # (n_nodes, 3)
    scale = np.sqrt(np.max(diagonal[:, AXIAL]) * np.max(diagonal[:, NORMAL:]))
    axial_coupling = float(np.max(np.abs(tangent[:, AXIAL, :, NORMAL:])) / scale)

    statics_done = time.perf_counter()
    if max_bending_stiffness(case.tether) > 0.0:  # [tether] or a section's EI
        blocks = _hermite_blocks(case, setup, statics, mesh, stations)
    else:
        blocks = _lagrange_blocks(
            setup, mesh, tangent, mass, scalar_mass, values, slopes, case.fluid is not None
        )
    planes = {}
    spectra = {}  # whole spectra of the planes' blocks, where computed (Coriolis reuses)
    previous = None
    solved = None  # (block, its free stiffness and mass, modes, Eigenpairs) of a symmetric solve
    for name, block in blocks.items():
        if previous is not None and _same_block(block, previous[0]):
            # identical matrices (uniform tension: no body force tells the planes apart):
            # the same eigenproblem, solved once (bitwise the same result)
            planes[name] = _copy_modes(previous[1])
            continue
        free = block.free
        what = f"{name.replace('_', '-')} transverse eigenproblem"
        if case.fluid is not None:
            fluid_mass, centrifugal, fluid_coriolis = _fluid_terms(case, block)
            eig = gyroscopic_modes(
                _sub(block.mass + fluid_mass, free),
                _sub(fluid_coriolis, free),
                _sub(block.stiffness - centrifugal, free),
                what=what,
                count=n_modes,
            )
            eig = Eigenpairs(
                clean_rigid(eig.omega_squared[:n_modes], what),
                eig.vectors[:, :n_modes],
                eig.omega_squared[:n_modes],
                eig.round_off[:n_modes],
            )
        else:
            stiffness = _sub(block.stiffness, free)
            shift = _plane_shift(block, stiffness, solved)
            if shift is not None:
                # K = K_other + c M (the planes differ by the field's Omega^2 only): the
                # other plane's vectors and lambda + c, no second eigen solve (issue 14)
                eig = shifted_modes(solved[3].spectrum, shift, n_modes, what)
                spectra[name] = eig.spectrum
                planes[name] = _plane_modes(eig, free, None, None, stations, solved[2].shapes)
                previous = (block, planes[name])
                continue
            mass_free = _sub(block.mass, free)
            eig = symmetric_modes(stiffness, mass_free, n_modes, what=what)
            spectra[name] = eig.spectrum
        planes[name] = _plane_modes(eig, free, block.values, block.slopes0, stations)
        previous = (block, planes[name])
        if case.fluid is None:
            solved = (block, (stiffness, mass_free), planes[name], eig)
    coriolis_omega = coriolis_error = None
    timing = {"statics": statics_done - start, "fem": time.perf_counter() - statics_done}
    # free orbiting bodies (root not held): the FEM holds the root axially (the centre of
    # mass's radial and along-track coupling is not modelled), so its Coriolis problem is
    # left out
    free_body_modes = None
    if coriolis and loads.has_body_force(case.tension) and loads.ends(case.tension).root_held:
        fem_done = time.perf_counter()
        coriolis_omega, coriolis_error = _coriolis_frequencies(
            setup,
            tangent,
            mass,
            blocks["in_plane"],
            n_modes,
            spectra.get("in_plane"),
            axial_coupling,
        )
        timing["fem_coriolis"] = time.perf_counter() - fem_done
    elif coriolis and loads.free_bodies(case.tension):
        # K indefinite (Hill's radial direction): the state-space solve of fem.gyroscopic
        from fem_tether.fem.gyroscopic import free_body_problem

        fem_done = time.perf_counter()
        free_body_modes = free_body_problem(setup.rate, tangent, mass, blocks["in_plane"], n_modes)
        if free_body_modes is not None:  # None: above the dense state-space size
            coriolis_omega, coriolis_error = free_body_modes.omega, free_body_modes.round_off
            timing["fem_coriolis"] = time.perf_counter() - fem_done
    dofs = int(np.count_nonzero(blocks["in_plane"].free))
    timing["total"] = time.perf_counter() - start
    return ModalSolution(
        planes["in_plane"],
        planes["out_of_plane"],
        coriolis_omega,
        dofs,
        mesh.elements,
        order,
        equilibrium,
        statics.iterations,
        axial_coupling,
        setup.rate,
        coriolis_error,
        timing,
        free_body_coriolis=free_body_modes,
    )
