"""C1 (Hermite) transverse elements for a tether with bending stiffness EI > 0.

About the straight stretched equilibrium the transverse motion of one plane obeys

    rho w_tt = (p w')' - (EI w'')'' - rho q w,    p = T / |x'|,

(material coordinate s, primes d/ds; bending energy (EI/2) int (w'')^2 ds in the
material coordinate, a convention that differs from others by O(T/EA)). The Lagrange
(C0) cable elements cannot carry w'', so each plane's transverse block is discretised
with C1 elements: cubic Hermite functions (nodal w and w') plus element bubbles
(1 - xi^2)^2 P_k(xi), k = 0 .. degree - 4, which keep w and w' continuous. The
tension p and the load stiffness q come from the cable FEM's own statics and
body-force gradient (see ``fem_tether.fem.solve``), evaluated at this mesh's Gauss points.

Boundary conditions: a held end has w = 0 with w' free (moment-free, as the contract's
ends); a free end is natural (zero moment, shear balanced by the end mass).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import Legendre, Polynomial

from fem_tether.fem.basis import gauss_rule


def _reference_functions(degree: int) -> list[Polynomial]:
    """Hermite cubic (w_-, w'_-, w_+, w'_+ in xi) and bubbles on [-1, 1]."""
    xi = Polynomial([0.0, 1.0])
    one = Polynomial([1.0])
    functions = [
        (one - xi) ** 2 * (2 * one + xi) / 4,
        (one - xi) ** 2 * (one + xi) / 4,
        (one + xi) ** 2 * (2 * one - xi) / 4,
        -((one + xi) ** 2) * (one - xi) / 4,
    ]
    wall = (one - xi**2) ** 2
    for k in range(degree - 3):
        legendre = Legendre.basis(k).convert(kind=Polynomial)
        functions.append(wall * legendre)
    return functions


@dataclass(frozen=True)
class HermiteMesh:
    """C1 mesh of polynomial ``degree`` >= 3 with element end points ``boundaries``.

    Global DOFs: (w, w') at each of the elements + 1 nodes (2 per node, node-major),
    then the bubbles of each element.
    """

    boundaries: np.ndarray
    degree: int

    @property
    def elements(self) -> int:
        return self.boundaries.size - 1

    @property
    def n_dofs(self) -> int:
        return 2 * (self.elements + 1) + self.elements * (self.degree - 3)

    @property
    def element_lengths(self) -> np.ndarray:
        return np.diff(self.boundaries)

    def element_dofs(self) -> np.ndarray:
        """Global DOF numbers of each element, shape (elements, degree + 1)."""
        e = np.arange(self.elements)
        nodal = np.stack([2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3], axis=1)
        nb = self.degree - 3
        bubbles = 2 * (self.elements + 1) + e[:, None] * nb + np.arange(nb)[None, :]
        return np.concatenate([nodal, bubbles], axis=1)

    def value_dof(self, node: int) -> int:
        """DOF of w at element-boundary node ``node`` (0 .. elements)."""
        return 2 * node

    def basis(self, element: np.ndarray, xi: np.ndarray, derivative: int = 0) -> np.ndarray:
        """d^k/ds^k of the element functions at (element, xi) pairs, shape (m, degree + 1).

        The slope functions are scaled by h/2 so their DOFs are dw/ds [-].
        """
        xi = np.atleast_1d(xi)
        h = self.element_lengths[np.broadcast_to(element, xi.shape)]
        reference = np.empty((xi.size, self.degree + 1))
        for a, f in enumerate(_reference_functions(self.degree)):
            reference[:, a] = f.deriv(derivative)(xi) if derivative else f(xi)
        scale = np.ones((xi.size, self.degree + 1))
        scale[:, 1] = scale[:, 3] = h / 2
        return reference * scale * ((2.0 / h) ** derivative)[:, None]

    def quadrature(self, points: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Gauss points xi (nq,), weights w h_e/2 (elements, nq), material s (elements, nq)."""
        nq = self.degree + 3 if points is None else points
        xi, w = gauss_rule(nq)
        h = self.element_lengths
        s = self.boundaries[:-1, None] + 0.5 * h[:, None] * (xi[None, :] + 1.0)
        return xi, 0.5 * h[:, None] * w[None, :], s

    def element_basis(self, xi: np.ndarray, derivative: int) -> np.ndarray:
        """Basis at the same xi in every element, shape (elements, len(xi), degree + 1)."""
        element = np.repeat(np.arange(self.elements), xi.size)
        values = self.basis(element, np.tile(xi, self.elements), derivative)
        return values.reshape(self.elements, xi.size, self.degree + 1)

    def assemble(self, element_matrices: np.ndarray) -> np.ndarray:
        """Sum (elements, degree+1, degree+1) into (n_dofs, n_dofs)."""
        dofs = self.element_dofs()
        out = np.zeros((self.n_dofs, self.n_dofs))
        rows = np.broadcast_to(dofs[:, :, None], element_matrices.shape)
        cols = np.broadcast_to(dofs[:, None, :], element_matrices.shape)
        np.add.at(out, (rows, cols), element_matrices)
        return out

    def weighted(self, left: int, right: int, coefficient: np.ndarray) -> np.ndarray:
        """Assembled int c(s) d^left N_a d^right N_b ds, c at the Gauss points (ne, nq)."""
        xi, w, _ = self.quadrature()
        a = self.element_basis(xi, left)
        b = self.element_basis(xi, right)
        element = np.einsum("eq,eq,eqa,eqb->eab", w, coefficient, a, b)
        return self.assemble(element)

    def interpolation(self, stations: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Matrix mapping DOFs to d^k w/ds^k at ``stations``, shape (m, n_dofs)."""
        stations = np.atleast_1d(np.asarray(stations, dtype=float))
        element = np.searchsorted(self.boundaries, stations, side="right") - 1
        element = np.clip(element, 0, self.elements - 1)
        h = self.element_lengths[element]
        xi = 2.0 * (stations - self.boundaries[element]) / h - 1.0
        local = self.basis(element, xi, derivative)
        out = np.zeros((stations.size, self.n_dofs))
        dofs = self.element_dofs()[element]
        np.add.at(
            out, (np.repeat(np.arange(stations.size), self.degree + 1), dofs.ravel()), local.ravel()
        )
        return out


def beam_matrices(
    mesh: HermiteMesh,
    mass_per_length: float | np.ndarray,
    bending_stiffness: float | np.ndarray,
    tension_coefficient: np.ndarray,
    load_gradient: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and mass of one transverse plane (point masses not included).

    Parameters
    ----------
    mesh : HermiteMesh
    mass_per_length : float or ndarray, shape (elements, nq) [kg/m]
        rho, or rho(s) at the Gauss points (sections, tapers).
    bending_stiffness : float or ndarray, shape (elements, nq) [N m^2]
        EI, or EI(s) at the Gauss points (a section's own EI; elements aligned with the
        section ends, so EI is constant within each).
    tension_coefficient : ndarray, shape (elements, nq) [N]
        p = T / |x'| at the Gauss points.
    load_gradient : ndarray, shape (elements, nq) [1/s^2]
        The plane's diagonal component of the body-force gradient db/dx at the Gauss
        points (its negative is q).

    Returns
    -------
    stiffness : ndarray [N/m]
        int p w'v' + EI w''v'' - rho (db/dx) w v ds.
    mass : ndarray [kg]
    """
    ones = np.ones_like(tension_coefficient)
    stiffness = (
        mesh.weighted(1, 1, tension_coefficient)
        + mesh.weighted(2, 2, bending_stiffness * ones)
        - mesh.weighted(0, 0, mass_per_length * load_gradient)
    )
    mass = mesh.weighted(0, 0, mass_per_length * ones)
    return stiffness, mass
