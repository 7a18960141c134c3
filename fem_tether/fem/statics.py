"""Nonlinear static equilibrium of the cable by Newton's method on the displacement u.

The unknown is u = x - X (not x): the strain, hence the tension, is computed from u'
without cancellation. Newton starts from a given displacement (the inextensible
tension's strain T/EA integrated along s), never from the tension-free state, whose
transverse stiffness is zero. The linear solves are done in the tether's local frame
(axis e, normal n, binormal b), where the stiff axial and the soft transverse DOFs are
(nearly) uncoupled.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg.lapack

from fem_tether.errors import ConvergenceError
from fem_tether.fem.bodyforce import NoBodyForce
from fem_tether.fem.elements import (
    CableState,
    assemble_matrix,
    assemble_vector,
    body_load_and_stiffness,
    internal_force_and_tangent,
)
from fem_tether.fem.mesh import Mesh


@dataclass(frozen=True)
class CableModel:
    """A straight cable in its reference state, with loads and supports.

    Parameters
    ----------
    mesh : Mesh
    frame : ndarray, shape (d, d)
        Columns: the local axes in global components; column 0 is the unit reference
        axis e, column 1 the normal n in the plane of rotation, column 2 (3-D) the
        binormal b (the rotation axis z).
    origin : ndarray, shape (d,) [m]
        Reference position X_0 of s = 0; X(s) = X_0 + s e.
    axial_stiffness : float or ndarray, shape (elements, quadrature points) [N]
        EA, constant or EA(s) at the Gauss points (a section's own axial stiffness).
    mass_per_length : float or ndarray, shape (elements, quadrature points) [kg/m]
        Constant, or rho(s) at the Gauss points (a sectioned tether).
        rho, per unstretched length.
    field : body-force field
        ``acceleration(x)``, ``gradient(x)`` (see ``fem_tether.fem.bodyforce``).
    point_masses : tuple of (node, mass [kg])
        Lumped end masses; they feel the body-force field too.
    dead_loads : tuple of (node, ndarray (d,) [N])
        Constant forces in global components.
    held : ndarray of bool, shape (n_nodes, d)
        DOFs held by supports during the statics, in local components (e, n, b).
    prescribed : ndarray, shape (n_nodes, d) [m]
        Local displacement of the held DOFs (ignored elsewhere).
    """

    mesh: Mesh
    frame: np.ndarray
    origin: np.ndarray
    axial_stiffness: float | np.ndarray
    mass_per_length: float | np.ndarray
    field: object
    held: np.ndarray
    prescribed: np.ndarray
    point_masses: tuple = ()
    dead_loads: tuple = ()

    @property
    def dim(self) -> int:
        return self.frame.shape[0]

    @property
    def axis(self) -> np.ndarray:
        return self.frame[:, 0]

    @cached_property
    def point_mass_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``point_masses`` as arrays: nodes (int) and masses [kg] (built once)."""
        nodes = np.array([node for node, _ in self.point_masses], dtype=int)
        masses = np.array([mass for _, mass in self.point_masses], dtype=float)
        return nodes, masses

    def reference_positions(self, s: np.ndarray) -> np.ndarray:
        """X(s) = X_0 + s e [m], shape (len(s), d)."""
        return self.origin + np.asarray(s)[:, None] * self.axis


@dataclass(frozen=True)
class StaticSolution:
    """Converged equilibrium.

    Parameters
    ----------
    displacement : ndarray, shape (n_nodes, d) [m]
        Nodal u in global components.
    local_displacement : ndarray, shape (n_nodes, d) [m]
        The same in local components (e, n, b).
    tangent : ndarray, shape (n_nodes, d, n_nodes, d) [N/m], or CSR (n_nodes d, n_nodes d)
        Tangent of the residual in local components: material + geometric stiffness
        minus the load stiffness (gradient of the body force and of the point-mass loads);
        sparse when solved with ``sparse=True``.
    reactions : ndarray, shape (n_nodes, d) [N]
        Support forces in local components (zero at free DOFs up to the tolerance).
    iterations : int
        Newton iterations.
    state : CableState
        Strain and tension at the Gauss points.
    """

    displacement: np.ndarray
    local_displacement: np.ndarray
    tangent: np.ndarray
    reactions: np.ndarray
    iterations: int
    state: CableState = field(compare=False)


def residual_and_tangent(
    model: CableModel, displacement: np.ndarray, sparse: bool = False
) -> tuple[np.ndarray, np.ndarray, CableState]:
    """Residual f_int - f_ext (global components) and its tangent (local components).

    Parameters
    ----------
    displacement : ndarray, shape (n_nodes, d) [m]
        Global nodal u.
    sparse : bool
        Return the tangent as a ``scipy.sparse`` CSR matrix of shape (n_nodes d, n_nodes d)
        (row/column node * d + component), for meshes too large for a dense matrix.

    Returns
    -------
    residual : ndarray, shape (n_nodes, d) [N]
        Global components.
    tangent : ndarray, shape (n_nodes, d, n_nodes, d) [N/m], or CSR (sparse)
        Local components (e, n, b) of ``model.frame``.
    state : CableState
    """
    mesh = model.mesh
    assemble = sparse_matrix if sparse else _assemble_dense
    frame = model.frame
    force, stiffness, state = internal_force_and_tangent(
        mesh, model.axis, model.axial_stiffness, displacement, frame
    )
    point = []
    if isinstance(model.field, NoBodyForce):  # load and its gradient are exactly 0
        residual = assemble_vector(mesh, force)
        element_tangent = stiffness
    else:
        load, load_stiffness = body_load_and_stiffness(
            mesh, model.mass_per_length, model.field, model.origin, model.axis, displacement, frame
        )
        residual = assemble_vector(mesh, force - load)
        element_tangent = stiffness - load_stiffness
    if model.point_masses:
        nodes, masses = model.point_mass_arrays
        x = model.reference_positions(mesh.nodes[nodes]) + displacement[nodes]
        residual[nodes] -= masses[:, None] * model.field.acceleration(x)
        gradient = frame.T @ model.field.gradient(x) @ frame
        point = [(node, -masses[k] * gradient[k]) for k, node in enumerate(nodes)]
    tangent = assemble(mesh, element_tangent, point)
    for node, vector in model.dead_loads:
        residual[node] -= vector
    return residual, tangent, state


def sparse_matrix(mesh: Mesh, element_matrices: np.ndarray, point: list = ()):
    """CSR (n_nodes d, n_nodes d) from element matrices (elements, p+1, d, p+1, d) plus
    nodal (d, d) blocks ``point`` = [(node, block)]; same sums as :func:`assemble_matrix`."""
    import scipy.sparse

    ne, na, d = element_matrices.shape[:3]
    dofs = mesh.connectivity[:, :, None] * d + np.arange(d)[None, None, :]  # (ne, na, d)
    rows = np.broadcast_to(dofs[:, :, :, None, None], element_matrices.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, None, :, :], element_matrices.shape).ravel()
    data = element_matrices.ravel()
    for node, block in point:  # block[i, j] at (node d + i, node d + j)
        rows = np.concatenate((rows, node * d + np.repeat(np.arange(d), d)))
        cols = np.concatenate((cols, node * d + np.tile(np.arange(d), d)))
        data = np.concatenate((data, np.asarray(block, dtype=float).ravel()))
    n = mesh.n_nodes * d
    return scipy.sparse.coo_matrix((data, (rows, cols)), shape=(n, n)).tocsr()


def _assemble_dense(mesh: Mesh, element_matrices: np.ndarray, point: list = ()):
    tangent = assemble_matrix(mesh, element_matrices)
    for node, block in point:
        tangent[node, :, node, :] += block
    return tangent


def to_local(frame: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Nodal vectors (n, d) from global to local components."""
    return vectors @ frame


def _scaled_solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve with symmetric diagonal (Jacobi) scaling: the stiff axial and the soft
    transverse DOFs differ by EA/T in scale; scaled, the system is well conditioned."""
    if not (np.isfinite(matrix).all() and np.isfinite(rhs).all()):
        raise ValueError("non-finite tangent or residual")
    d = np.sqrt(np.abs(matrix.diagonal()))
    if not d.all():
        raise np.linalg.LinAlgError("zero diagonal entry in the tangent (a DOF without stiffness)")
    scaled = matrix / d[:, None] / d[None, :]
    # LAPACK dgesv (LU with partial pivoting, as numpy.linalg.solve) without its wrapper
    _, _, x, info = scipy.linalg.lapack.dgesv(scaled, rhs / d)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular tangent (dgesv info {info})")
    return x / d


def _scaled_sparse_solve(matrix, rhs: np.ndarray) -> np.ndarray:
    """:func:`_scaled_solve` for a sparse matrix (sparse LU, ``scipy.sparse.linalg.splu``)."""
    import scipy.sparse
    import scipy.sparse.linalg

    if not (np.all(np.isfinite(matrix.data)) and np.all(np.isfinite(rhs))):
        raise ValueError("non-finite tangent or residual")
    d = np.sqrt(np.abs(matrix.diagonal()))
    if np.any(d == 0.0):
        raise np.linalg.LinAlgError("zero diagonal entry in the tangent (a DOF without stiffness)")
    scale = scipy.sparse.diags(1.0 / d)
    scaled = (scale @ matrix @ scale).tocsc()
    try:
        return scipy.sparse.linalg.splu(scaled).solve(rhs / d) / d
    except RuntimeError as exc:  # "Factor is exactly singular"
        raise np.linalg.LinAlgError(str(exc)) from exc


_EPS = float(np.finfo(float).eps)


def _axial_round_off(model: CableModel) -> float:
    """Axial displacement [m] that the round-off of the loads can move: 64 eps times the
    gross force (body forces before they cancel, point-mass loads, dead loads) on the
    tether's compliance L/EA (the smallest EA of a sectioned tether). A heavy upper
    body in orbit pulls ~GM/r^2 M_2 and is pushed back by Omega^2 r M_2; their
    difference, the tension, can be 1e5 x smaller, and Newton's step cannot fall below
    what eps of the gross force displaces."""
    mesh = model.mesh
    positions = model.reference_positions(mesh.quadrature_points.ravel())
    weights = mesh.quadrature_weights.ravel()
    if np.ndim(model.mass_per_length) == 0:
        gross = model.mass_per_length * float(weights @ model.field.magnitude(positions))
    else:
        rho = np.asarray(model.mass_per_length, dtype=float).ravel()
        gross = float((weights * rho) @ model.field.magnitude(positions))
    for node, mass in model.point_masses:
        x = model.reference_positions(mesh.nodes[[node]])
        gross += mass * float(model.field.magnitude(x)[0])
    gross += sum(float(np.linalg.norm(vector)) for _, vector in model.dead_loads)
    return 64.0 * _EPS * gross * mesh.length / float(np.min(model.axial_stiffness))


def solve_statics(
    model: CableModel,
    initial_local_displacement: np.ndarray,
    *,
    rtol: float = 1e-12,
    max_iterations: int = 50,
    sparse: bool = False,
    reuse_final: bool = True,
) -> StaticSolution:
    """Newton's method for the static equilibrium, unknown u (local components).

    Parameters
    ----------
    model : CableModel
    initial_local_displacement : ndarray, shape (n_nodes, d) [m]
        Starting u in local components; held DOFs are overwritten by
        ``model.prescribed``.
    rtol : float
        Converged when the axial step <= max(rtol * max |u_axial|, the round-off floor of
        :func:`_axial_round_off`) and the transverse step <= rtol * max(|u_transverse|, L).
    max_iterations : int
    sparse : bool
        Sparse tangent and sparse LU (large meshes); ``StaticSolution.tangent`` is then
        a CSR matrix of shape (n_nodes d, n_nodes d).
    reuse_final : bool
        When the last Newton step is at the round-off of u itself (every component <=
        ``FINAL_STEP_ULPS`` eps times the convergence scale of its direction), return the
        tangent and state of the last evaluation instead of assembling again at the
        updated u (issue 14: that second assembly was ~a quarter of the bar case's
        solve), with the reactions advanced to first order, r + K du (their error is
        O(K du^2)). Such a step moves u' by no more than storing u in floating point
        does, so the tension, hence the tangent, changes by at most the round-off it
        already carries (``tests/test_fem_statics.py`` compares both). False: always
        re-evaluate at the converged u.

    Raises
    ------
    ConvergenceError
        No convergence, a singular tangent or a non-finite state.
    """
    frame = model.frame
    u = np.array(initial_local_displacement, dtype=float)
    u[model.held] = model.prescribed[model.held]
    free = ~model.held.ravel()
    n = u.size
    axial_floor = None  # computed when first needed (rtol's test alone often decides)
    for iteration in range(1, max_iterations + 1):
        residual, tangent, state = residual_and_tangent(model, u @ frame.T, sparse)
        r = to_local(frame, residual).ravel()
        try:
            if sparse:
                step = -_scaled_sparse_solve(tangent[free][:, free], r[free])
            else:
                k = tangent.reshape(n, n)
                step = -_scaled_solve(k[free][:, free], r[free])  # = k[np.ix_(free, free)]
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ConvergenceError(
                f"Newton statics: singular or non-finite tangent at iteration {iteration} "
                f"({exc}); the tether may be slack or unstable"
            ) from exc
        u.ravel()[free] += step
        signed_step = np.zeros(n)
        signed_step[free] = step
        full_step = np.abs(signed_step.reshape(u.shape))
        if not np.all(np.isfinite(u)):
            raise ConvergenceError(
                f"Newton statics diverged (non-finite u) at iteration {iteration}"
            )
        # axial: relative to the axial displacement (it carries the tension's digits);
        # transverse: relative to max(|u_transverse|, L) (round-off of t is ~eps)
        axial_scale = np.max(np.abs(u[:, 0]))
        transverse_scale = max(np.max(np.abs(u[:, 1:])), model.mesh.length)
        axial_step = np.max(full_step[:, 0])
        if axial_step > rtol * axial_scale and axial_floor is None:
            axial_floor = _axial_round_off(model)
        if (
            axial_step <= max(rtol * axial_scale, axial_floor or 0.0)
            and np.max(full_step[:, 1:]) <= rtol * transverse_scale
        ):
            break
    else:
        raise ConvergenceError(
            f"Newton statics did not converge in {max_iterations} iterations "
            f"(last step {np.max(full_step):.3e} m, axial |u| {axial_scale:.3e} m)"
        )
    ulp = FINAL_STEP_ULPS * _EPS
    if (
        reuse_final
        and axial_step <= ulp * axial_scale
        and np.max(full_step[:, 1:]) <= ulp * transverse_scale
    ):
        # the last evaluation is the converged state to round-off: its tangent and
        # state as they are, the residual advanced by its own tangent (r + K du)
        flat = tangent if sparse else tangent.reshape(n, n)
        reactions = (r + flat @ signed_step).reshape(u.shape)
    else:
        residual, tangent, state = residual_and_tangent(model, u @ frame.T, sparse)
        reactions = to_local(frame, residual)
    return StaticSolution(u @ frame.T, u, tangent, reactions, iteration, state)


#: A last Newton step of at most this many eps times the scale of u (axial: max
#: |u_axial|; transverse: max(|u_transverse|, L)) is round-off (the noise of the
#: Newton solve itself): :func:`solve_statics` then reuses the last evaluation. The
#: bundled uniform, rotating and sectioned cases' last steps are 0.7-6.8 eps of that
#: scale; the gravity-gradient ones (17-183 eps: their Newton stops at the loads'
#: round-off floor) and the flow cases (~1e3 eps) are assembled again.
FINAL_STEP_ULPS = 8.0
