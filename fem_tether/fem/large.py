"""Large meshes: the modal solve on sparse matrices, cost ~ linear in the DOFs.

Above ``fem_tether.limits.MAX_DENSE_NODES`` nodes (or when asked), :func:`solve_modal`
(``fem_tether.fem.solve``) hands its mesh, supports and Newton start to
:func:`solve_sparse`, which does the same steps without a dense matrix:

1. Newton statics with a sparse tangent and a sparse LU (``solve_statics(sparse=True)``);
2. per plane, the transverse block (rows/columns ``node * 3 + component`` of the local
   tangent) and the consistent mass, lowest modes by shift-invert Lanczos
   (``fem_tether.fem.eigen.sparse_symmetric_modes``), the round-off from an element
   bound of lambda_max;
3. rotating and orbiting cases: the in-plane Coriolis-coupled problem (axial + in-plane
   DOFs) by shift-invert Arnoldi on its linearisation
   (``fem_tether.fem.eigen.sparse_gyroscopic_modes``), its transverse modes picked by
   their kinetic energy, as the dense path's fallback.

The banded matrices (bandwidth 3 (p + 1)) factor in O(n p^2) and each Lanczos/Arnoldi
step costs O(n p), so time and memory grow linearly with the DOFs. Strings only: EI > 0
(Hermite blocks) and a conveyed fluid are refused above the dense limit by the case
validator (``fem_tether.cases``) and here.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse

from fem_tether import loads
from fem_tether.errors import SolveError
from fem_tether.fem.bodyforce import NoBodyForce
from fem_tether.fem.eigen import (
    clean_rigid,
    element_largest_eigenvalue,
    sparse_gyroscopic_modes,
    sparse_symmetric_modes,
)
from fem_tether.fem.elements import body_load_and_stiffness, internal_force_and_tangent
from fem_tether.fem.mesh import Mesh
from fem_tether.fem.statics import solve_statics
from fem_tether.model import Case

_DIM = 3
_EPS = float(np.finfo(float).eps)


def sparse_interpolations(mesh: Mesh, stations: np.ndarray):
    """Values and d/ds [1/m] interpolation matrices at ``stations``, CSR (m, n_nodes)."""
    from fem_tether.fem.basis import lagrange_basis

    element, xi = mesh.locate(stations)
    values, derivatives = lagrange_basis(mesh.reference.nodes, xi)
    slopes = derivatives * (2.0 / mesh.element_lengths[element])[:, None]
    rows = np.broadcast_to(np.arange(xi.size)[:, None], values.shape).ravel()
    columns = mesh.connectivity[element].ravel()
    shape = (xi.size, mesh.n_nodes)
    return tuple(
        scipy.sparse.csr_matrix((local.ravel(), (rows, columns)), shape=shape)
        for local in (values, slopes)
    )


def sparse_scalar_mass(mesh: Mesh) -> tuple[scipy.sparse.csr_matrix, np.ndarray]:
    """int N_a N_b ds assembled (CSR) and per element (elements, p+1, p+1)."""
    n = mesh.reference.shape
    w = mesh.quadrature_weights
    element = np.einsum("eq,qa,qb->eab", w, n, n)
    c = mesh.connectivity
    rows = np.broadcast_to(c[:, :, None], element.shape).ravel()
    cols = np.broadcast_to(c[:, None, :], element.shape).ravel()
    shape = (mesh.n_nodes, mesh.n_nodes)
    return scipy.sparse.coo_matrix((element.ravel(), (rows, cols)), shape=shape).tocsr(), element


def _element_tangent(model, displacement: np.ndarray) -> np.ndarray:
    """Element tangents (elements, p+1, 3, p+1, 3), local components, at the equilibrium."""
    _, stiffness, _ = internal_force_and_tangent(
        model.mesh, model.axis, model.axial_stiffness, displacement, model.frame
    )
    if isinstance(model.field, NoBodyForce):
        return stiffness
    _, load_stiffness = body_load_and_stiffness(
        model.mesh,
        model.mass_per_length,
        model.field,
        model.origin,
        model.axis,
        displacement,
        model.frame,
    )
    return stiffness - load_stiffness


def _block(matrix, rows: np.ndarray, columns: np.ndarray | None = None):
    columns = rows if columns is None else columns
    return matrix[rows][:, columns]


def solve_sparse(
    case: Case,
    setup,
    mesh: Mesh,
    initial: np.ndarray,
    n_modes: int,
    coriolis: bool,
    start: float | None = None,
):
    """The modal solve of ``fem_tether.fem.solve.solve_modal`` on sparse matrices.

    Parameters
    ----------
    case : Case
        A string (EI = 0) without fluid.
    setup : fem_tether.fem.setup.FemSetup
        Supports, point masses, body-force field of ``mesh``.
    mesh : Mesh
    initial : ndarray, shape (n_nodes, 3) [m]
        Newton start (local components).
    n_modes : int
    coriolis : bool
    start : float, optional
        ``time.perf_counter()`` at the start of the solve (the phases' clock).

    Returns
    -------
    fem_tether.fem.solve.ModalSolution
    """
    from fem_tether.fem import solve as dense

    start = time.perf_counter() if start is None else start
    if not case.tether.uniform:
        raise SolveError(
            f"a mesh of {mesh.n_nodes} nodes needs the sparse path, which handles uniform "
            f"tethers only; use at most {dense.MAX_DENSE_NODES} nodes for a tether with "
            "sections or point masses"
        )
    if case.tether.bending_stiffness > 0.0 or case.fluid is not None:
        raise SolveError(
            f"a mesh of {mesh.n_nodes} nodes needs the sparse path, which handles strings "
            f"(EI = 0) without a conveyed fluid; use at most {dense.MAX_DENSE_NODES} nodes "
            "for a beam or a fluid line"
        )
    statics = solve_statics(setup.model, initial, sparse=True)
    dense.check_tension(case, statics, mesh)
    stations = np.linspace(0.0, case.tether.length, dense.STATIONS)
    values, slopes = sparse_interpolations(mesh, stations)
    equilibrium = dense.equilibrium_output(setup, statics, stations, values, slopes)
    slopes0 = slopes[0].toarray().ravel()
    tangent = statics.tangent.tocsr()
    n = mesh.n_nodes
    rho = float(case.tether.mass_per_length)
    scalar, element_mass = sparse_scalar_mass(mesh)
    point = np.zeros(n)
    for node, mass in setup.point_masses:
        point[node] += mass
    mass = (rho * scalar + scipy.sparse.diags(point)).tocsr()
    element_tangent = _element_tangent(setup.model, statics.displacement)
    statics_done = time.perf_counter()

    nodes = np.arange(n)
    coo = tangent.tocoo()
    axial_rows = coo.row % _DIM == dense.AXIAL
    across = axial_rows & (coo.col % _DIM != dense.AXIAL)
    diagonal = np.abs(tangent.diagonal()).reshape(n, _DIM)
    scale = np.sqrt(np.max(diagonal[:, dense.AXIAL]) * np.max(diagonal[:, dense.NORMAL :]))
    axial_coupling = float(np.max(np.abs(coo.data[across]), initial=0.0) / scale)

    # a shift below the spectrum: minus the lowest string eigenvalue at the largest tension
    t_max = float(np.max(statics.state.tension))
    shift = -((np.pi / case.tether.length) ** 2) * t_max / rho
    planes, raw = {}, {}
    previous = None
    for name, c in dense.PLANES.items():
        free = setup.eigen_free[:, c]
        k = _block(tangent, nodes[free] * _DIM + c)
        m = _block(mass, nodes[free])
        if (
            previous is not None
            and np.array_equal(free, previous[0])
            and (k != previous[1]).nnz == 0
        ):
            planes[name] = dense._copy_modes(planes[previous[2]])
            raw[name] = raw[previous[2]]
            continue
        what = f"{name.replace('_', '-')} transverse eigenproblem"
        bound = element_largest_eigenvalue(element_tangent[:, :, c, :, c], rho * element_mass)
        eig = sparse_symmetric_modes(k, m, n_modes, bound, shift, what=what)
        planes[name] = dense._plane_modes(eig, free, values, slopes0, stations)
        raw[name] = eig.omega_squared
        previous = (free, k, name)
    coriolis_omega = coriolis_error = None
    timing = {"statics": statics_done - start, "fem": time.perf_counter() - statics_done}
    # free orbiting bodies: their Coriolis problem (indefinite K) is the dense state-space
    # solve of fem.gyroscopic, beyond its size here (analyses.modal says so)
    if coriolis and loads.has_body_force(case.tension) and loads.ends(case.tension).root_held:
        fem_done = time.perf_counter()
        coriolis_omega, coriolis_error = _coriolis(
            setup,
            tangent,
            mass,
            element_tangent,
            rho * element_mass,
            planes["in_plane"],
            raw["in_plane"],
            n_modes,
        )
        timing["fem_coriolis"] = time.perf_counter() - fem_done
    timing["total"] = time.perf_counter() - start
    dofs = int(np.count_nonzero(setup.eigen_free[:, dense.NORMAL]))
    return dense.ModalSolution(
        planes["in_plane"],
        planes["out_of_plane"],
        coriolis_omega,
        dofs,
        mesh.elements,
        mesh.order,
        equilibrium,
        statics.iterations,
        axial_coupling,
        setup.rate,
        coriolis_error,
        timing,
    )


def _coriolis(
    setup, tangent, mass, element_tangent, element_mass, in_plane, raw_in_plane, n_modes: int
):
    """In-plane Coriolis-coupled frequencies (sparse) and their relative round-off."""
    from fem_tether.fem import solve as dense

    what = "in-plane Coriolis eigenproblem"
    n = setup.eigen_free.shape[0]
    nodes = np.arange(n)
    axial = nodes[setup.eigen_free[:, dense.AXIAL]]
    normal = nodes[setup.eigen_free[:, dense.NORMAL]]
    rows_a, rows_n = axial * _DIM + dense.AXIAL, normal * _DIM + dense.NORMAL
    k = scipy.sparse.bmat(
        [
            [_block(tangent, rows_a), _block(tangent, rows_a, rows_n)],
            [_block(tangent, rows_n, rows_a), _block(tangent, rows_n)],
        ]
    )
    k = 0.5 * (k + k.T)
    m_an = _block(mass, axial, normal)
    m = scipy.sparse.block_diag((_block(mass, axial), _block(mass, normal)))
    g = 2.0 * setup.rate * scipy.sparse.bmat([[None, -m_an], [m_an.T, None]], format="csr")
    positive = in_plane.omega[in_plane.omega > 0.0]
    shift = float(positive[0]) if positive.size else abs(setup.rate)
    count = n_modes + 4
    na = axial.size
    while True:
        eig = sparse_gyroscopic_modes(m, g, k.tocsr(), count, shift, what=what)
        x = eig.vectors
        total = np.real(np.einsum("im,im->m", x.conj(), m @ x))
        xt = x.copy()
        xt[:na] = 0.0
        transverse = np.real(np.einsum("im,im->m", xt.conj(), m @ xt))
        omega_squared = eig.omega_squared[transverse > 0.5 * total][:n_modes]
        if omega_squared.size == n_modes or 2 * count + 2 >= 2 * m.shape[0] - 2:
            break
        count *= 2
    if omega_squared.size < n_modes:
        raise SolveError(
            f"{what}: only {omega_squared.size} transverse modes found of the "
            f"{n_modes} asked; refine the mesh"
        )
    omega = clean_rigid(omega_squared, what, float(np.max(np.abs(raw_in_plane))))
    largest = max(
        element_largest_eigenvalue(element_tangent[:, :, c, :, c], element_mass)
        for c in (dense.AXIAL, dense.NORMAL)
    )
    omega_max = np.sqrt(max(largest, 0.0)) + 2.0 * abs(setup.rate)
    round_off = np.where(omega > 0.0, _EPS * omega_max / np.where(omega > 0.0, omega, 1.0), np.inf)
    return omega, round_off
