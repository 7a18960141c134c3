"""The axial body-force field of each tension model, in one dimension, and its ends.

Pure functions of the tension model, the rate (spin rate of a rotating tether or
orbit rate of a gravity-gradient tether) and the stretched axial position. Every
function here is a :func:`functools.singledispatch` on the tension model's class, with
one registration per model: this module is **the one place that says what a tension
model means physically** along the tether (its field, the field's gradient, the
transverse stiffness, the end bodies and the rate it brings). A new tension model
registers its field here (see the README, "How to add a tension model"); the stretched
equilibrium (``fem_tether.tension``), the continuum solver (``fem_tether.continuum``)
and the checks call these functions and never ask which model they have.

Frames (contract, mechanics conventions):

- ``rotating``: the frame spins at Omega about the inner end (the origin); the
  centrifugal field is Omega^2 (x, y, 0). The tether lies along x.
- ``gravity_gradient``: the frame orbits at Omega about the Earth's centre; the
  field is Omega^2 (x, y, 0) - GM r_vec / |r_vec|^3. The tether lies along the local
  vertical, x = r.
- ``uniform``: no body force.

"In plane" is the plane of rotation (orbit plane), "out of plane" its normal.

Why this module and ``fem_tether.fem.bodyforce`` both exist (on purpose): this one is the
1-D closed form along the straight axis (a(x), da/dx, q(x) in the axis's own
coordinate), used by the independent references (the spectral equilibrium and the
continuum solver); ``fem_tether.fem.bodyforce`` is the FEM's own 3-D vector field b(x)
and its full gradient, evaluated at the deformed positions of a geometrically exact
cable. Keeping the two separate keeps the FEM's verification against the continuum
solver independent: an error in one field is not copied into its reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import singledispatch

import numpy as np

from fem_tether.model import (
    GravityGradientTension,
    RotatingTension,
    TensionModel,
    UniformTension,
)

__all__ = [
    "Ends",
    "TransverseStiffness",
    "axial_body_acceleration",
    "axial_body_acceleration_gradient",
    "body_force_magnitude",
    "ends",
    "given_rate",
    "has_body_force",
    "slack_advice",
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


@dataclass(frozen=True)
class Ends:
    """The two ends of a tension model: where the tether starts, what is held, what moves.

    Attributes
    ----------
    root_position : float [m]
        Stretched axial coordinate x(0) of the first end (rotating: 0, the spin centre;
        gravity gradient: r_1; uniform: 0).
    root_held, tip_held : bool
        The end is held transversely.
    root_mass, tip_mass : float [kg]
        Body at the end that moves with the tether (transversely at a free end; the tip
        body of a body-force model carries its own body force, T(L) = tip_mass a(x(L))).
    dead_tension : float or None [N]
        A prescribed tension (``uniform``), None when the tension is integrated from the
        body force.
    root_body : float or None [kg]
        A body held at the root (gravity gradient: M_1 at r_1) whose holding force the
        equilibrium reports; None when there is none (a spin centre, a free end).
    """

    root_position: float
    root_held: bool
    tip_held: bool
    root_mass: float
    tip_mass: float
    dead_tension: float | None = None
    root_body: float | None = None


def _unknown(model) -> TypeError:
    return TypeError(
        f"unknown tension model {type(model).__name__} (register it in fem_tether.loads)"
    )


# --------------------------------------------------------------------------- rate
@singledispatch
def has_body_force(model: TensionModel) -> bool:
    """Whether the model's tension comes from a body force (and needs a rate)."""
    raise _unknown(model)


@has_body_force.register
def _(model: UniformTension) -> bool:
    return False


@has_body_force.register
def _(model: RotatingTension) -> bool:
    return True


@has_body_force.register
def _(model: GravityGradientTension) -> bool:
    return True


@singledispatch
def orbiting(model: TensionModel) -> bool:
    """Whether the model is a tether in orbit (its frame rotates at the orbit rate)."""
    raise _unknown(model)


@orbiting.register
def _(model: UniformTension) -> bool:
    return False


@orbiting.register
def _(model: RotatingTension) -> bool:
    return False


@orbiting.register
def _(model: GravityGradientTension) -> bool:
    return True


def free_bodies(model: TensionModel) -> bool:
    """An orbiting tether between two free end bodies (the root is not held)."""
    return orbiting(model) and not ends(model).root_held


@singledispatch
def given_rate(model: TensionModel) -> float | None:
    """The rate the case gives [rad/s]: spin rate, the orbit rate if set, else None.

    None for a body-force model means "the rate of the whole system's equilibrium"
    (:func:`fem_tether.tension.rate` computes it)."""
    raise _unknown(model)


@given_rate.register
def _(model: UniformTension) -> float | None:
    return None


@given_rate.register
def _(model: RotatingTension) -> float | None:
    return float(model.spin_rate)


@given_rate.register
def _(model: GravityGradientTension) -> float | None:
    return None if model.orbit_rate is None else float(model.orbit_rate)


def _rate(model: TensionModel, rate: float | None) -> float:
    if rate is None:
        rate = given_rate(model)
        if rate is None:
            raise ValueError(f"a rate [rad/s] is needed for the {model.model!r} tension model")
    return float(rate)


# --------------------------------------------------------------------------- ends
@singledispatch
def ends(model: TensionModel) -> Ends:
    """The ends of ``model`` (:class:`Ends`)."""
    raise _unknown(model)


@ends.register
def _(model: UniformTension) -> Ends:
    if model.boundary == "free":
        mass = float(model.end_mass)
        return Ends(0.0, False, False, mass, mass, float(model.value))
    return Ends(0.0, True, True, 0.0, 0.0, float(model.value))


@ends.register
def _(model: RotatingTension) -> Ends:
    return Ends(0.0, True, model.boundary == "fixed", 0.0, float(model.end_mass))


@ends.register
def _(model: GravityGradientTension) -> Ends:
    if model.boundary == "free":
        # both bodies free: M_1 sits at its equilibrium radius r_1 (the orbit rate is the
        # system's relative equilibrium, so its holding force vanishes) and moves with
        # the root; its radial balance M_1 a(r_1) + T(0) = 0 is reported as the holding
        # force (zero up to round-off at the equilibrium rate)
        return Ends(
            float(model.lower_radius),
            False,
            False,
            float(model.lower_mass),
            float(model.upper_mass),
            root_body=float(model.lower_mass),
        )
    return Ends(
        float(model.lower_radius),
        True,
        True,
        0.0,
        float(model.upper_mass),
        root_body=float(model.lower_mass),
    )


# --------------------------------------------------------------------------- the field
@singledispatch
def axial_body_acceleration(model: TensionModel, rate: float | None, position) -> np.ndarray:
    """Body force per unit mass along the tether axis, outward positive [m/s^2].

    Parameters
    ----------
    model : UniformTension | RotatingTension | GravityGradientTension
    rate : float or None [rad/s]
        Spin rate (rotating) or orbit rate (gravity gradient); ignored for uniform;
        None: :func:`given_rate`.
    position : array_like [m]
        Stretched axial coordinate: radius from the spin centre (rotating), radius
        from the Earth's centre (gravity gradient).

    Returns
    -------
    ndarray [m/s^2]
        Omega^2 x (rotating), Omega^2 r - GM / r^2 (gravity gradient; the
        integrand of eq. 16-17), 0 (uniform).
    """
    raise _unknown(model)


@axial_body_acceleration.register
def _(model: UniformTension, rate, position) -> np.ndarray:
    return np.zeros_like(np.asarray(position, dtype=float))


@axial_body_acceleration.register
def _(model: RotatingTension, rate, position) -> np.ndarray:
    return _rate(model, rate) ** 2 * np.asarray(position, dtype=float)


@axial_body_acceleration.register
def _(model: GravityGradientTension, rate, position) -> np.ndarray:
    x = np.asarray(position, dtype=float)
    return _rate(model, rate) ** 2 * x - model.gm / x**2


@singledispatch
def axial_body_acceleration_gradient(
    model: TensionModel, rate: float | None, position
) -> np.ndarray:
    """d/dx of :func:`axial_body_acceleration` [1/s^2] (axial load stiffness).

    Omega^2 (rotating), Omega^2 + 2 GM / r^3 (gravity gradient), 0 (uniform).
    """
    raise _unknown(model)


@axial_body_acceleration_gradient.register
def _(model: UniformTension, rate, position) -> np.ndarray:
    return np.zeros_like(np.asarray(position, dtype=float))


@axial_body_acceleration_gradient.register
def _(model: RotatingTension, rate, position) -> np.ndarray:
    return np.full_like(np.asarray(position, dtype=float), _rate(model, rate) ** 2)


@axial_body_acceleration_gradient.register
def _(model: GravityGradientTension, rate, position) -> np.ndarray:
    x = np.asarray(position, dtype=float)
    return _rate(model, rate) ** 2 + 2.0 * model.gm / x**3


@singledispatch
def body_force_magnitude(model: TensionModel, rate: float | None, position) -> np.ndarray:
    """Size of the accelerations summed into the axial field before they cancel [m/s^2].

    Omega^2 |x| (rotating), Omega^2 r + GM/r^2 (gravity gradient: the small difference
    of two large terms), 0 (uniform): the round-off scale of an integrated tension."""
    raise _unknown(model)


@body_force_magnitude.register
def _(model: UniformTension, rate, position) -> np.ndarray:
    return np.zeros_like(np.asarray(position, dtype=float))


@body_force_magnitude.register
def _(model: RotatingTension, rate, position) -> np.ndarray:
    return _rate(model, rate) ** 2 * np.abs(np.asarray(position, dtype=float))


@body_force_magnitude.register
def _(model: GravityGradientTension, rate, position) -> np.ndarray:
    x = np.abs(np.asarray(position, dtype=float))
    return _rate(model, rate) ** 2 * x + model.gm / x**2


@singledispatch
def transverse_stiffness(model: TensionModel, rate: float | None, position) -> TransverseStiffness:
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
    raise _unknown(model)


@transverse_stiffness.register
def _(model: UniformTension, rate, position) -> TransverseStiffness:
    zero = np.zeros_like(np.asarray(position, dtype=float))
    return TransverseStiffness(in_plane=zero, out_of_plane=zero.copy())


@transverse_stiffness.register
def _(model: RotatingTension, rate, position) -> TransverseStiffness:
    x = np.asarray(position, dtype=float)
    return TransverseStiffness(
        in_plane=np.full_like(x, -(_rate(model, rate) ** 2)), out_of_plane=np.zeros_like(x)
    )


@transverse_stiffness.register
def _(model: GravityGradientTension, rate, position) -> TransverseStiffness:
    x = np.asarray(position, dtype=float)
    gravity = model.gm / x**3
    return TransverseStiffness(in_plane=gravity - _rate(model, rate) ** 2, out_of_plane=gravity)


# --------------------------------------------------------------------------- messages
@singledispatch
def slack_advice(model: TensionModel, rate: float | None, at_tip: bool) -> str:
    """What to change when the equilibrium goes slack (a sentence, or "")."""
    return ""


@slack_advice.register
def _(model: RotatingTension, rate, at_tip: bool) -> str:
    if not at_tip:
        return ""
    return (
        " A rotating tether with a fixed tip needs end_mass > 0 (zero tension is "
        'allowed only at a free end: boundary = "free").'
    )


@slack_advice.register
def _(model: GravityGradientTension, rate, at_tip: bool) -> str:
    return (
        f" At orbit_rate {rate:.9g} rad/s the mass above this "
        f"point is pulled inward (it lies below the balance radius "
        f"(GM/Omega^2)^(1/3)): raise the orbit rate or leave it out (the "
        f"equilibrium rate, eq. 16 with stretch)."
    )
