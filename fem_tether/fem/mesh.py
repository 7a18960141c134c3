"""One-dimensional mesh of the material coordinate s in [0, L]: elements of order p.

Elements may have different lengths (a graded mesh resolves the boundary layer next to a
held end where the tension is small); every element uses the same reference element.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from fem_tether.fem.basis import ReferenceElement, lagrange_basis, reference_element


def _frozen(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class Mesh:
    """Lagrange elements of order p on [0, length].

    Parameters
    ----------
    length : float [m]
        Unstretched length L.
    boundaries : ndarray, shape (elements + 1,) [m]
        Element end points, ascending from 0 to L.
    reference : ReferenceElement
        Shape functions and Gauss rule.
    nodes : ndarray, shape (n_nodes,) [m]
        Material coordinate of every node, n_nodes = elements * p + 1.
    connectivity : ndarray of int, shape (elements, p + 1)
        Global node numbers of each element's nodes.
    """

    length: float
    boundaries: np.ndarray
    reference: ReferenceElement
    nodes: np.ndarray
    connectivity: np.ndarray

    @property
    def elements(self) -> int:
        return self.boundaries.size - 1

    @property
    def order(self) -> int:
        return self.reference.order

    @property
    def n_nodes(self) -> int:
        return self.nodes.size

    @cached_property
    def element_lengths(self) -> np.ndarray:
        """h_e [m], shape (elements,).

        This and the Gauss-point tables below are computed once per mesh (read-only,
        cached: the statics and the eigenproblems read them several times a solve)."""
        return _frozen(np.diff(self.boundaries))

    @cached_property
    def quadrature_points(self) -> np.ndarray:
        """Material coordinate of every Gauss point, shape (elements, nq) [m]."""
        h = self.element_lengths
        return _frozen(
            self.boundaries[:-1, None] + 0.5 * h[:, None] * (self.reference.xi[None, :] + 1)
        )

    @cached_property
    def quadrature_weights(self) -> np.ndarray:
        """Gauss weights times the Jacobian h_e/2, shape (elements, nq) [m]."""
        return _frozen(0.5 * self.element_lengths[:, None] * self.reference.weights[None, :])

    @cached_property
    def shape_gradient(self) -> np.ndarray:
        """dN_a/ds at the Gauss points, shape (elements, nq, p + 1) [1/m]."""
        return _frozen(
            self.reference.shape_derivative[None, :, :]
            * (2.0 / self.element_lengths)[:, None, None]
        )

    @cached_property
    def stiffness_table(self) -> np.ndarray:
        """w_q dN_a/ds dN_b/ds per element, shape (elements, (p+1)^2, nq) [1/m]: the
        Gauss sum of a stiffness-type integrand is one batched matmul with it."""
        w, dn = self.quadrature_weights, self.shape_gradient
        table = w[:, :, None, None] * dn[:, :, :, None] * dn[:, :, None, :]
        return _frozen(np.ascontiguousarray(table.reshape(w.shape + (-1,)).transpose(0, 2, 1)))

    @cached_property
    def mass_table(self) -> np.ndarray:
        """w_q N_a N_b per element, shape (elements, (p+1)^2, nq) [m] (as
        :attr:`stiffness_table`, for mass-type integrands)."""
        w, n = self.quadrature_weights, self.reference.shape
        table = w[:, :, None, None] * n[None, :, :, None] * n[None, :, None, :]
        return _frozen(np.ascontiguousarray(table.reshape(w.shape + (-1,)).transpose(0, 2, 1)))

    @cached_property
    def load_table(self) -> np.ndarray:
        """w_q N_a(xi_q) per element, shape (elements, p + 1, nq) [m]: the consistent
        load int N_a f ds of values f at the Gauss points (elements, nq, d) is one batched
        matmul with it."""
        w, n = self.quadrature_weights, self.reference.shape
        return _frozen(np.ascontiguousarray((w[:, :, None] * n[None, :, :]).transpose(0, 2, 1)))

    @cached_property
    def force_table(self) -> np.ndarray:
        """w_q dN_a/ds(xi_q) per element, shape (elements, p + 1, nq) [-]: as
        :attr:`load_table` for int dN_a/ds f ds (the internal force)."""
        w, dn = self.quadrature_weights, self.shape_gradient
        return _frozen(np.ascontiguousarray((w[:, :, None] * dn).transpose(0, 2, 1)))

    @cached_property
    def element_mass(self) -> np.ndarray:
        """int N_a N_b ds per element (the Gauss sum of :attr:`mass_table`), shape
        (elements, p+1, 1, p+1, 1) [m]: broadcasts against (d, 1, d) coefficients."""
        ne, na = self.connectivity.shape
        return _frozen(self.mass_table.sum(axis=-1).reshape(ne, na, 1, na, 1))

    def scatter_index(self, d: int) -> tuple[np.ndarray, np.ndarray]:
        """Flat indices that sum element arrays into assembled ones, cached per ``d``.

        Returns
        -------
        vector : ndarray of int, shape (elements (p+1) d,)
            Position of element vector entry (e, a, i) in the flat (n_nodes, d) array.
        matrix : ndarray of int, shape (elements ((p+1) d)^2,)
            Position of element matrix entry (e, a, i, b, j) in the flat
            (n_nodes d, n_nodes d) array.
        """
        cache = self.__dict__.setdefault("_scatter", {})
        if d not in cache:
            dofs = self.connectivity[:, :, None] * d + np.arange(d)[None, None, :]
            flat = dofs.reshape(self.elements, -1)
            matrix = flat[:, :, None] * (self.n_nodes * d) + flat[:, None, :]
            cache[d] = (_frozen(dofs.ravel()), _frozen(matrix.ravel()))
        return cache[d]

    def locate(self, stations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Element index and reference coordinate xi of each station.

        A station on an element boundary belongs to the element on its right (the last
        element for s = L).
        """
        stations = np.atleast_1d(np.asarray(stations, dtype=float))
        element = np.searchsorted(self.boundaries, stations, side="right") - 1
        element = np.clip(element, 0, self.elements - 1)
        h = self.element_lengths[element]
        xi = 2.0 * (stations - self.boundaries[element]) / h - 1.0
        return element, xi

    def interpolation(self, stations: np.ndarray, derivative: bool = False) -> np.ndarray:
        """Matrix mapping nodal values to values (or d/ds) at ``stations``.

        Parameters
        ----------
        stations : ndarray, shape (m,) [m]
            Material coordinates in [0, L].
        derivative : bool
            Return d/ds [1/m] instead of values.

        Returns
        -------
        matrix : ndarray, shape (m, n_nodes)
        """
        values, slopes = self.interpolations(stations)
        return slopes if derivative else values

    def station_interpolations(self, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``count`` equally spaced stations on [0, L] and :meth:`interpolations` there,
        cached per ``count`` (read-only): the stations of every mode shape and
        equilibrium read-out.

        Returns
        -------
        stations : ndarray, shape (count,) [m]
        values, slopes : ndarray, shape (count, n_nodes) [-], [1/m]
        """
        cache = self.__dict__.setdefault("_stations", {})
        if count not in cache:
            stations = np.linspace(0.0, self.length, count)
            values, slopes = self.interpolations(stations)
            cache[count] = (_frozen(stations), _frozen(values), _frozen(slopes))
        return cache[count]

    def interpolations(self, stations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both matrices of :meth:`interpolation` (values, d/ds [1/m]) from one basis
        evaluation, each of shape (m, n_nodes)."""
        element, xi = self.locate(stations)
        values, derivatives = lagrange_basis(self.reference.nodes, xi)
        slopes = derivatives * (2.0 / self.element_lengths[element])[:, None]
        rows = np.arange(xi.size)[:, None]
        columns = self.connectivity[element]
        out = []
        for local in (values, slopes):
            matrix = np.zeros((xi.size, self.n_nodes))
            # each row's p + 1 nodes are distinct: plain assignment (no np.add.at needed)
            matrix[rows, columns] = local
            out.append(matrix)
        return out[0], out[1]


def mesh_from_boundaries(
    boundaries: np.ndarray, order: int, quadrature_points: int | None = None
) -> Mesh:
    """Mesh with the given element end points.

    Parameters
    ----------
    boundaries : array_like, shape (elements + 1,) [m]
        Strictly ascending, from 0 to L.
    order : int
        Lagrange order p >= 1 (GLL nodes).
    quadrature_points : int, optional
        Gauss points per element (default p + 2).
    """
    boundaries = np.asarray(boundaries, dtype=float)
    if boundaries.size < 2 or np.any(np.diff(boundaries) <= 0.0) or boundaries[0] != 0.0:
        raise ValueError("element boundaries must ascend strictly from 0")
    # the same mesh is asked for again and again (a sweep, the a-posteriori check, a
    # benchmark): built once with its Gauss tables (a pure function; arrays read-only)
    return _mesh(tuple(float(b) for b in boundaries), int(order), quadrature_points)


@lru_cache(maxsize=64)
def _mesh(boundaries: tuple, order: int, quadrature_points: int | None) -> Mesh:
    boundaries = _frozen(np.array(boundaries))
    reference = reference_element(order, quadrature_points)
    h = np.diff(boundaries)
    local = 0.5 * (reference.nodes + 1.0)  # (p + 1,) in [0, 1]
    coordinates = (boundaries[:-1, None] + h[:, None] * local[None, :])[:, :-1].ravel()
    nodes = np.concatenate((coordinates, boundaries[-1:]))
    elements = h.size
    connectivity = np.arange(elements)[:, None] * order + np.arange(order + 1)[None, :]
    return Mesh(float(boundaries[-1]), boundaries, reference, _frozen(nodes), _frozen(connectivity))


def uniform_mesh(
    length: float, elements: int, order: int, quadrature_points: int | None = None
) -> Mesh:
    """Mesh [0, length] with ``elements`` equal elements of order ``order``."""
    if elements < 1:
        raise ValueError(f"number of elements must be >= 1, got {elements}")
    boundaries = np.linspace(0.0, length, elements + 1)
    return mesh_from_boundaries(boundaries, order, quadrature_points)


def graded_boundaries(
    length: float, elements: int, layers: tuple[float | None, float | None], ratio: float = 2.0
) -> np.ndarray:
    """Uniform element boundaries plus geometric refinement towards the ends.

    Parameters
    ----------
    length : float [m]
    elements : int
        Elements of the uniform part.
    layers : (float or None, float or None) [m]
        Boundary-layer length at s = 0 and at s = L (None: no refinement there).
        Boundaries are added at distances layer * ratio^k (k = 0, 1, ...) from that end
        while they are below the uniform element size.
    ratio : float
        Growth factor of the refined elements.

    Returns
    -------
    ndarray, shape (>= elements + 1,) [m]
    """
    h = length / elements
    uniform = np.linspace(0.0, length, elements + 1)
    points = list(uniform)
    for end, layer in zip((0.0, length), layers, strict=True):
        if layer is None or layer <= 0.0 or layer >= h:
            continue
        distance = layer
        while distance < 0.75 * h:
            points.append(distance if end == 0.0 else length - distance)
            distance *= ratio
    if len(points) == uniform.size:  # no layer refined: the uniform mesh as it is
        return uniform
    points = np.unique(np.asarray(points))
    points[0], points[-1] = 0.0, length
    return points
