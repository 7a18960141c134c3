"""Geometrically exact cable elements (vectorised over elements and Gauss points).

Kinematics (contract): material coordinate s, reference X(s) = X_0 + s e along the unit
axis e, position x(s) = X(s) + u(s), stretch |x'| and engineering strain
eps = |x'| - 1, tension T = EA eps. The strain is evaluated without cancellation as
eps = (2 e.u' + |u'|^2) / (|x'| + 1), so the tension keeps its digits even when
T/EA ~ 1e-12 (why the unknown is u and not x).

Virtual work of one element: delta W = int T(eps) t . delta x' ds, t = x'/|x'|;
tangent: int delta x'^T [EA t t^T + (T/|x'|)(I - t t^T)] Delta x' ds
(material + geometric stiffness; the transverse coefficient T/|x'| is the contract's
p = T/(1 + T/EA) on a straight equilibrium).

All functions work in d = 2 or 3 dimensions; arrays of nodal vectors have shape
(n_nodes, d) and matrices are returned as (n_nodes, d, n_nodes, d).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_tether.fem.mesh import Mesh


@dataclass(frozen=True)
class CableState:
    """Strain and tension at the Gauss points of a deformed cable.

    Parameters
    ----------
    strain : ndarray, shape (elements, nq) [-]
    tension : ndarray, shape (elements, nq) [N]
    tangent : ndarray, shape (elements, nq, d) [-]
        Unit tangent t = x'/|x'|.
    stretch : ndarray, shape (elements, nq) [-]
        |x'| = 1 + eps.
    """

    strain: np.ndarray
    tension: np.ndarray
    tangent: np.ndarray
    stretch: np.ndarray


def strain_of(axis: np.ndarray, displacement_gradient: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Engineering strain and stretch from u' (cancellation-free).

    Parameters
    ----------
    axis : ndarray, shape (d,)
        Unit reference tangent e = X'.
    displacement_gradient : ndarray, shape (..., d)
        u' = du/ds.

    Returns
    -------
    strain, stretch : ndarray, shape (...,)
    """
    x_prime = axis + displacement_gradient
    stretch = np.sqrt((x_prime * x_prime).sum(axis=-1))  # |x'| (as numpy.linalg.norm)
    numerator = 2.0 * displacement_gradient @ axis + (displacement_gradient**2).sum(axis=-1)
    return numerator / (stretch + 1.0), stretch


def cable_state(
    mesh: Mesh, axis: np.ndarray, axial_stiffness: float, displacement: np.ndarray
) -> CableState:
    """Strain, tension and tangent at every Gauss point.

    Parameters
    ----------
    mesh : Mesh
    axis : ndarray, shape (d,)
        Unit reference axis e.
    axial_stiffness : float or ndarray, shape (elements, quadrature points) [N]
        EA, constant or at the Gauss points (a sectioned tether's EA(s)).
    displacement : ndarray, shape (n_nodes, d) [m]
        Nodal u.
    """
    ue = displacement[mesh.connectivity]  # (ne, p+1, d)
    u_prime = mesh.shape_gradient @ ue  # (ne, nq, d): one batched matmul
    strain, stretch = strain_of(axis, u_prime)
    tangent = (axis + u_prime) / stretch[..., None]
    return CableState(strain, axial_stiffness * strain, tangent, stretch)


def internal_force_and_tangent(
    mesh: Mesh,
    axis: np.ndarray,
    axial_stiffness: float,
    displacement: np.ndarray,
    frame: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, CableState]:
    """Element internal forces and tangent stiffness (material + geometric).

    Parameters
    ----------
    frame : ndarray, shape (d, d), optional
        Orthonormal columns (local axes in global components). The tangent is returned
        in these components, built from t_local = frame^T t at each Gauss point before
        EA multiplies it: rotating an assembled global matrix instead would smear
        round-off of the EA t t^T part (~eps EA) into the transverse block (~T).

    Returns
    -------
    force : ndarray, shape (elements, p + 1, d) [N]
        int T t dN_a/ds ds per element node, global components.
    stiffness : ndarray, shape (elements, p + 1, d, p + 1, d) [N/m]
        In ``frame`` components (global when None).
    state : CableState
    """
    state = cable_state(mesh, axis, axial_stiffness, displacement)
    # int T t dN_a/ds ds: (ne, p+1, nq) @ (ne, nq, d), the weights w dN_a/ds tabled
    force = mesh.force_table @ (state.tension[..., None] * state.tangent)
    d = axis.size
    t = state.tangent if frame is None else state.tangent @ frame
    tt = t[..., :, None] * t[..., None, :]
    geometric = (state.tension / state.stretch)[..., None, None]
    ea = (
        axial_stiffness
        if getattr(axial_stiffness, "ndim", 0) == 0
        else np.asarray(axial_stiffness)[..., None, None]
    )
    material = ea * tt + geometric * (np.eye(d) - tt)  # (ne, nq, d, d)
    stiffness = _tabled_outer(mesh.stiffness_table, material)
    return force, stiffness, state


def _tabled_outer(table: np.ndarray, coefficient: np.ndarray) -> np.ndarray:
    """sum_q table[e, (a, b), q] coefficient[e, q, i, j] -> (e, a, i, b, j).

    ``table``: a mesh's cached Gauss table (``Mesh.stiffness_table``, ``mass_table``):
    the whole element loop is one batched matmul, (ne, (p+1)^2, nq) @ (ne, nq, d^2).
    """
    ne, nq, d, _ = coefficient.shape
    na = int(round(np.sqrt(table.shape[1])))
    product = table @ coefficient.reshape(ne, nq, d * d)
    return product.reshape(ne, na, na, d, d).transpose(0, 1, 3, 2, 4)


def _weighted_outer(
    w: np.ndarray, left: np.ndarray, right: np.ndarray, coefficient: np.ndarray
) -> np.ndarray:
    """sum_q w[e,q] left[e,q,a] right[e,q,b] coefficient[e,q,i,j] -> (e, a, i, b, j).

    ``left`` and ``right`` may also be shared by all elements, shape (nq, p+1).
    """
    ne, nq, d, _ = coefficient.shape
    left = np.broadcast_to(left, (ne,) + left.shape[-2:])
    right = np.broadcast_to(right, (ne,) + right.shape[-2:])
    basis = w[:, :, None, None] * left[:, :, :, None] * right[:, :, None, :]
    basis = basis.reshape(ne, nq, -1)
    product = np.matmul(basis.transpose(0, 2, 1), coefficient.reshape(ne, nq, d * d))
    na, nb = left.shape[-1], right.shape[-1]
    return product.reshape(ne, na, nb, d, d).transpose(0, 1, 3, 2, 4)


def body_load_and_stiffness(
    mesh: Mesh,
    mass_per_length: float,
    field,
    origin: np.ndarray,
    axis: np.ndarray,
    displacement: np.ndarray,
    frame: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Consistent body-force load int N rho b(x(s)) ds and its gradient.

    Parameters
    ----------
    mass_per_length : float or ndarray, shape (elements, quadrature points) [kg/m]
        rho per unstretched length, constant or at the Gauss points (a sectioned tether).
    field : body-force field
        ``acceleration(x)`` [m/s^2] and ``gradient(x)`` [1/s^2]; a field whose gradient
        is the same everywhere may also have ``constant_gradient(d)`` (shape (d, d)), then
        the load stiffness is the element mass matrices times it (constant rho).
    origin : ndarray, shape (d,) [m]
        X_0, the reference position of s = 0.
    axis : ndarray, shape (d,)
    displacement : ndarray, shape (n_nodes, d) [m]
    frame : ndarray, shape (d, d), optional
        Components of the returned stiffness (see :func:`internal_force_and_tangent`).

    Returns
    -------
    load : ndarray, shape (elements, p + 1, d) [N]
        Global components.
    load_stiffness : ndarray, shape (elements, p + 1, d, p + 1, d) [N/m]
        d(load)/du; the residual's tangent is K_internal - load_stiffness.
    """
    n = mesh.reference.shape
    w = mesh.quadrature_weights
    ue = displacement[mesh.connectivity]
    s = mesh.quadrature_points  # (ne, nq)
    # reference position plus displacement, reference part added last (u keeps its digits)
    x = origin + s[..., None] * axis + n @ ue
    b = field.acceleration(x)
    constant = getattr(field, "constant_gradient", None)
    if getattr(mass_per_length, "ndim", 0) == 0:
        load = mass_per_length * (mesh.load_table @ b)  # int rho N_a b ds
        if constant is not None:
            # a constant gradient G (centrifugal): int rho N_a N_b G ds = rho M_e,ab G,
            # the element mass matrices (the mass table's Gauss sum) times G; no G per point
            g = constant(x.shape[-1])
            if frame is not None:
                g = frame.T @ g @ frame
            return load, mass_per_length * mesh.element_mass * g[:, None, :]
        g = field.gradient(x)
        if frame is not None:
            g = frame.T @ g @ frame
        load_stiffness = mass_per_length * _tabled_outer(mesh.mass_table, g)
    else:
        g = field.gradient(x)
        if frame is not None:
            g = frame.T @ g @ frame
        load = np.einsum("eq,qa,eqd->ead", w * mass_per_length, n, b)
        load_stiffness = _weighted_outer(w * mass_per_length, n, n, g)
    return load, load_stiffness


def scalar_matrix(mesh: Mesh, kind: str, coefficient: float = 1.0) -> np.ndarray:
    """Assembled scalar (one DOF per node) matrix.

    Parameters
    ----------
    kind : {"mass", "stiffness", "convection"}
        ``mass``: int N_a N_b ds; ``stiffness``: int N_a' N_b' ds;
        ``convection``: int N_a N_b' ds (skew up to boundary terms).
    coefficient : float or ndarray, shape (elements, quadrature points)
        Factor (e.g. rho [kg/m]), constant or at the Gauss points (rho(s) of a
        sectioned tether).

    Returns
    -------
    matrix : ndarray, shape (n_nodes, n_nodes)
        With ``coefficient`` 1: cached on the mesh, read-only.
    """
    constant = np.ndim(coefficient) == 0
    if constant and coefficient == 1.0:
        # a property of the mesh: built once per mesh and kind (read-only), not per solve
        cache = mesh.__dict__.setdefault("_scalar_matrices", {})
        if kind not in cache:
            matrix = _scalar_matrix(mesh, kind, 1.0)
            matrix.flags.writeable = False
            cache[kind] = matrix
        return cache[kind]
    return _scalar_matrix(mesh, kind, coefficient)


def _scalar_matrix(mesh: Mesh, kind: str, coefficient) -> np.ndarray:
    n = np.broadcast_to(mesh.reference.shape, (mesh.elements,) + mesh.reference.shape.shape)
    dn = mesh.shape_gradient
    w = mesh.quadrature_weights
    left, right = {"mass": (n, n), "stiffness": (dn, dn), "convection": (n, dn)}[kind]
    if np.ndim(coefficient) == 0:
        element = coefficient * np.einsum("eq,eqa,eqb->eab", w, left, right)
    else:
        element = np.einsum("eq,eqa,eqb->eab", w * coefficient, left, right)
    return assemble_scalar(mesh, element)


def assemble_scalar(mesh: Mesh, element_matrices: np.ndarray) -> np.ndarray:
    """Sum element matrices (elements, p+1, p+1) into (n_nodes, n_nodes)."""
    n = mesh.n_nodes
    _, index = mesh.scatter_index(1)
    flat = np.bincount(index, weights=element_matrices.ravel(), minlength=n * n)
    return flat.reshape(n, n)


def assemble_vector(mesh: Mesh, element_vectors: np.ndarray) -> np.ndarray:
    """Sum element vectors (elements, p+1, d) into nodal vectors (n_nodes, d)."""
    d = element_vectors.shape[-1]
    index, _ = mesh.scatter_index(d)
    flat = np.bincount(index, weights=element_vectors.ravel(), minlength=mesh.n_nodes * d)
    return flat.reshape(mesh.n_nodes, d)


def assemble_matrix(mesh: Mesh, element_matrices: np.ndarray) -> np.ndarray:
    """Sum element matrices (elements, p+1, d, p+1, d) into (n_nodes, d, n_nodes, d)."""
    d = element_matrices.shape[2]
    _, index = mesh.scatter_index(d)
    n = mesh.n_nodes * d
    flat = np.bincount(index, weights=element_matrices.ravel(), minlength=n * n)
    return flat.reshape(mesh.n_nodes, d, mesh.n_nodes, d)
