"""One-dimensional mesh of the material coordinate s in [0, L]: uniform elements of order p."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_tether.fem.basis import ReferenceElement, lagrange_basis, reference_element


@dataclass(frozen=True)
class Mesh:
    """Uniform mesh of ``elements`` Lagrange elements of order p on [0, length].

    Parameters
    ----------
    length : float [m]
        Unstretched length L.
    elements : int
        Number of elements.
    reference : ReferenceElement
        Shape functions and Gauss rule.
    nodes : ndarray, shape (n_nodes,) [m]
        Material coordinate of every node, n_nodes = elements * p + 1.
    connectivity : ndarray of int, shape (elements, p + 1)
        Global node numbers of each element's nodes.
    """

    length: float
    elements: int
    reference: ReferenceElement
    nodes: np.ndarray
    connectivity: np.ndarray

    @property
    def order(self) -> int:
        return self.reference.order

    @property
    def n_nodes(self) -> int:
        return self.nodes.size

    @property
    def element_length(self) -> float:
        """h = L / elements [m]."""
        return self.length / self.elements

    @property
    def quadrature_points(self) -> np.ndarray:
        """Material coordinate of every Gauss point, shape (elements, nq) [m]."""
        h = self.element_length
        left = np.arange(self.elements) * h
        return left[:, None] + 0.5 * h * (self.reference.xi[None, :] + 1.0)

    @property
    def quadrature_weights(self) -> np.ndarray:
        """Gauss weights times the Jacobian h/2, shape (nq,) [m]."""
        return 0.5 * self.element_length * self.reference.weights

    @property
    def shape_gradient(self) -> np.ndarray:
        """dN_a/ds at the Gauss points, shape (nq, p + 1) [1/m]."""
        return self.reference.shape_derivative * (2.0 / self.element_length)

    def interpolation(self, stations: np.ndarray, derivative: bool = False) -> np.ndarray:
        """Matrix mapping nodal values to values (or d/ds) at ``stations``.

        Parameters
        ----------
        stations : ndarray, shape (m,) [m]
            Material coordinates in [0, L]. A station on an element boundary is
            evaluated in the element to its right (the last element for s = L).
        derivative : bool
            Return d/ds [1/m] instead of values.

        Returns
        -------
        matrix : ndarray, shape (m, n_nodes)
        """
        stations = np.atleast_1d(np.asarray(stations, dtype=float))
        h = self.element_length
        element = np.clip(np.floor(stations / h).astype(int), 0, self.elements - 1)
        xi = 2.0 * (stations - element * h) / h - 1.0
        values, derivatives = lagrange_basis(self.reference.nodes, xi)
        local = derivatives * (2.0 / h) if derivative else values
        matrix = np.zeros((stations.size, self.n_nodes))
        rows = np.repeat(np.arange(stations.size), self.order + 1)
        np.add.at(matrix, (rows, self.connectivity[element].ravel()), local.ravel())
        return matrix


def uniform_mesh(length: float, elements: int, order: int,
                 quadrature_points: int | None = None) -> Mesh:
    """Mesh [0, length] with ``elements`` equal elements of order ``order``.

    Parameters
    ----------
    length : float [m]
    elements : int
        >= 1.
    order : int
        Lagrange order p >= 1 (GLL nodes).
    quadrature_points : int, optional
        Gauss points per element (default p + 2).
    """
    if elements < 1:
        raise ValueError(f"number of elements must be >= 1, got {elements}")
    reference = reference_element(order, quadrature_points)
    h = length / elements
    local = 0.5 * h * (reference.nodes + 1.0)  # (p + 1,)
    left = np.arange(elements) * h
    coordinates = (left[:, None] + local[None, :])[:, :-1].ravel()
    nodes = np.concatenate((coordinates, [length]))
    connectivity = np.arange(elements)[:, None] * order + np.arange(order + 1)[None, :]
    return Mesh(float(length), int(elements), reference, nodes, connectivity)
