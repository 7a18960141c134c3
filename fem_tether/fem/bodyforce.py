"""Position-dependent body-force fields (force per unit mass) and their gradients.

The gradient of the field is the load stiffness: linearising the body force
rho * b(x) about the equilibrium gives the transverse stiffness q(s) of the
contract (rotating: -Omega^2 in plane, 0 out of plane; orbiting: GM/r^3 - Omega^2
in plane, GM/r^3 out of plane), so the FEM obtains centrifugal softening and
gravity stiffness from this field and nowhere else.

Each field works in 2-D (x, y: the plane of rotation) and 3-D (x, y, z; z is the
rotation axis): positions have shape (..., d) with d = 2 or 3.

Independent of ``fem_tether.loads`` on purpose: that module is the 1-D closed form of
the same fields along the straight axis, used by the references the FEM is verified
against (the spectral equilibrium of ``fem_tether.tension`` and the continuum solver).
This one is the FEM's own vector field and full gradient at the deformed positions of a
geometrically exact cable. Sharing one implementation would copy an error of the field
into its own reference; written twice, a mistake in either shows up as a failed check.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np


@lru_cache(maxsize=4)
def _planar_projector(d: int) -> np.ndarray:
    """diag(1, 1, 0) in 3-D, the identity in 2-D: the centrifugal gradient / Omega^2
    (built once per d, read-only)."""
    projector = np.eye(d)
    if d == 3:
        projector[2, 2] = 0.0
    projector.flags.writeable = False
    return projector


@dataclass(frozen=True)
class NoBodyForce:
    """No body force (uniform-tension cases)."""

    def acceleration(self, position: np.ndarray) -> np.ndarray:
        """b(x) = 0 [m/s^2], shape of ``position``."""
        return np.zeros_like(position)

    def gradient(self, position: np.ndarray) -> np.ndarray:
        """db/dx = 0 [1/s^2], shape (..., d, d)."""
        d = position.shape[-1]
        return np.zeros(position.shape + (d,))

    def magnitude(self, position: np.ndarray) -> np.ndarray:
        """Size of the accelerations summed into b, before they cancel [m/s^2]: 0."""
        return np.zeros(np.shape(position)[:-1])


@dataclass(frozen=True)
class CentrifugalField:
    """Centrifugal acceleration in a frame spinning at ``spin_rate`` about z.

    b(x) = Omega^2 (x, y, 0) (paper eq. 1's body force before linearisation).

    Parameters
    ----------
    spin_rate : float [rad/s]
    """

    spin_rate: float

    def acceleration(self, position: np.ndarray) -> np.ndarray:
        """b(x) [m/s^2], shape (..., d)."""
        b = self.spin_rate**2 * np.asarray(position, dtype=float)
        if b.shape[-1] == 3:
            b[..., 2] = 0.0
        return b

    def gradient(self, position: np.ndarray) -> np.ndarray:
        """db/dx = Omega^2 diag(1, 1, 0) [1/s^2], shape (..., d, d): a read-only
        broadcast view of :meth:`constant_gradient` (the same matrix at every point, not
        copied per point)."""
        d = position.shape[-1]
        return np.broadcast_to(self.constant_gradient(d), position.shape[:-1] + (d, d))

    def constant_gradient(self, d: int) -> np.ndarray:
        """db/dx = Omega^2 diag(1, 1, 0) [1/s^2], shape (d, d): the same everywhere (the
        load stiffness is then the element mass matrix times it; ``fem.elements``)."""
        return self.spin_rate**2 * _planar_projector(d)

    def magnitude(self, position: np.ndarray) -> np.ndarray:
        """|b| [m/s^2] (a single term: nothing cancels)."""
        return np.linalg.norm(self.acceleration(position), axis=-1)


@dataclass(frozen=True)
class OrbitalField:
    """Point-mass gravity plus centrifugal acceleration in a circular-orbit frame.

    The frame has its origin at the attracting centre and rotates at ``orbit_rate``
    about z (the orbit normal): b(x) = -GM x / |x|^3 + Omega^2 (x, y, 0).
    Its gradient -GM (I - 3 x x^T / |x|^2) / |x|^3 + Omega^2 diag(1, 1, 0) gives, on a
    radial tether, the transverse stiffness per unit mass GM/r^3 - Omega^2 in plane and
    GM/r^3 out of plane (the contract's q).

    Parameters
    ----------
    gm : float [m^3/s^2]
    orbit_rate : float [rad/s]
    """

    gm: float
    orbit_rate: float

    def acceleration(self, position: np.ndarray) -> np.ndarray:
        """b(x) [m/s^2], shape (..., d)."""
        x = np.asarray(position, dtype=float)
        r = np.linalg.norm(x, axis=-1, keepdims=True)
        centrifugal = self.orbit_rate**2 * x
        if x.shape[-1] == 3:
            centrifugal[..., 2] = 0.0
        return -self.gm * x / r**3 + centrifugal

    def gradient(self, position: np.ndarray) -> np.ndarray:
        """db/dx [1/s^2], shape (..., d, d)."""
        x = np.asarray(position, dtype=float)
        d = x.shape[-1]
        r2 = np.sum(x * x, axis=-1)[..., None, None]
        outer = x[..., :, None] * x[..., None, :]
        gravity = -self.gm / r2**1.5 * (np.eye(d) - 3.0 * outer / r2)
        return gravity + self.orbit_rate**2 * _planar_projector(d)

    def magnitude(self, position: np.ndarray) -> np.ndarray:
        """GM/|x|^2 + Omega^2 |x| [m/s^2]: the two terms of b before they cancel (their
        difference is the small gravity-gradient force), the round-off scale of b."""
        r = np.linalg.norm(np.asarray(position, dtype=float), axis=-1)
        return self.gm / r**2 + self.orbit_rate**2 * r
