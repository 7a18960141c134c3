"""Body-force fields acting on the tether, per unit mass, and their gradients.

Pure functions of the tension model, the rate (spin rate of a rotating tether or
orbit rate of a gravity-gradient tether) and the stretched axial position.

Frames (contract, mechanics conventions):

- ``rotating``: the frame spins at Omega about the inner end (the origin); the
  centrifugal field is Omega^2 (x, y, 0). The tether lies along x.
- ``gravity_gradient``: the frame orbits at Omega about the Earth's centre; the
  field is Omega^2 (x, y, 0) - GM r_vec / |r_vec|^3. The tether lies along the local
  vertical, x = r.
- ``uniform``: no body force.

"In plane" is the plane of rotation (orbit plane), "out of plane" its normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_tether.model import (
    GravityGradientTension,
    RotatingTension,
    TensionModel,
    UniformTension,
)

__all__ = [
    "TransverseStiffness",
    "axial_body_acceleration",
    "axial_body_acceleration_gradient",
    "transverse_stiffness",
]


@dataclass(frozen=True)
class TransverseStiffness:
    """Transverse body-force stiffness per unit mass q [1/s^2].

    The transverse body force per unit mass on a point displaced by w from the
    axis is -q w (linearised), so the frequencies satisfy
    (p w')' + rho (omega^2 - q) w = 0.

    Attributes
    ----------
    in_plane : ndarray [1/s^2]
    out_of_plane : ndarray [1/s^2]
    """

    in_plane: np.ndarray
    out_of_plane: np.ndarray

    def for_plane(self, plane: str) -> np.ndarray:
        """The stiffness of ``plane`` (``"in_plane"`` or ``"out_of_plane"``) [1/s^2]."""
        if plane == "in_plane":
            return self.in_plane
        if plane == "out_of_plane":
            return self.out_of_plane
        raise ValueError(f"unknown plane {plane!r}; expected 'in_plane' or 'out_of_plane'")


def _rate(model: TensionModel, rate: float | None) -> float:
    if rate is None:
        if isinstance(model, RotatingTension):
            return float(model.spin_rate)
        if isinstance(model, GravityGradientTension) and model.orbit_rate is not None:
            return float(model.orbit_rate)
        raise ValueError(f"a rate [rad/s] is needed for the {model.model!r} tension model")
    return float(rate)


def axial_body_acceleration(model: TensionModel, rate: float | None,
                            position) -> np.ndarray:
    """Body force per unit mass along the tether axis, outward positive [m/s^2].

    Parameters
    ----------
    model : UniformTension | RotatingTension | GravityGradientTension
    rate : float or None [rad/s]
        Spin rate (rotating) or orbit rate (gravity gradient); ignored for uniform.
    position : array_like [m]
        Stretched axial coordinate: radius from the spin centre (rotating), radius
        from the Earth's centre (gravity gradient).

    Returns
    -------
    ndarray [m/s^2]
        Omega^2 x (rotating), Omega^2 r - GM / r^2 (gravity gradient; the
        integrand of eq. 16-17), 0 (uniform).
    """
    x = np.asarray(position, dtype=float)
    if isinstance(model, UniformTension):
        return np.zeros_like(x)
    omega = _rate(model, rate)
    if isinstance(model, RotatingTension):
        return omega**2 * x
    if isinstance(model, GravityGradientTension):
        return omega**2 * x - model.gm / x**2
    raise TypeError(f"unknown tension model {type(model).__name__}")


def axial_body_acceleration_gradient(model: TensionModel, rate: float | None,
                                     position) -> np.ndarray:
    """d/dx of :func:`axial_body_acceleration` [1/s^2] (axial load stiffness).

    Omega^2 (rotating), Omega^2 + 2 GM / r^3 (gravity gradient), 0 (uniform).
    """
    x = np.asarray(position, dtype=float)
    if isinstance(model, UniformTension):
        return np.zeros_like(x)
    omega = _rate(model, rate)
    if isinstance(model, RotatingTension):
        return np.full_like(x, omega**2)
    if isinstance(model, GravityGradientTension):
        return omega**2 + 2.0 * model.gm / x**3
    raise TypeError(f"unknown tension model {type(model).__name__}")


def transverse_stiffness(model: TensionModel, rate: float | None,
                         position) -> TransverseStiffness:
    """Transverse body-force stiffness per unit mass q(s) [1/s^2] (contract).

    Linearising the body-force field about the straight equilibrium gives, for a
    transverse displacement w, the force per unit mass -q w with

    - rotating: in plane -Omega^2 (centrifugal softening), out of plane 0;
    - gravity gradient: in plane GM/r^3 - Omega^2, out of plane GM/r^3;
    - uniform: 0, 0.

    Parameters
    ----------
    model : UniformTension | RotatingTension | GravityGradientTension
    rate : float or None [rad/s]
    position : array_like [m]
        Stretched axial coordinate (see :func:`axial_body_acceleration`).

    Returns
    -------
    TransverseStiffness
    """
    x = np.asarray(position, dtype=float)
    if isinstance(model, UniformTension):
        zero = np.zeros_like(x)
        return TransverseStiffness(in_plane=zero, out_of_plane=zero.copy())
    omega = _rate(model, rate)
    if isinstance(model, RotatingTension):
        return TransverseStiffness(in_plane=np.full_like(x, -(omega**2)),
                                   out_of_plane=np.zeros_like(x))
    if isinstance(model, GravityGradientTension):
        gravity = model.gm / x**3
        return TransverseStiffness(in_plane=gravity - omega**2, out_of_plane=gravity)
    raise TypeError(f"unknown tension model {type(model).__name__}")
