"""Stretched equilibrium tension of the tether, by integrating the body-force field.

Material coordinate s in [0, L] (unstretched), cable law T = EA eps. Along the
straight equilibrium the stretched axial position x(s) and the tension T(s) obey

    x' = 1 + T / EA,        T' = -rho a(x),

with a(x) the axial body force per unit mass (``fem_tether.loads``) and rho per
unstretched length. Boundary conditions (contract, mechanics conventions):

- ``uniform``: T = value everywhere (x = s (1 + T/EA) from the first end).
- ``rotating``: x(0) = 0 (pinned at the spin centre); T(L) = M_E Omega^2 x(L).
- ``gravity_gradient``: x(0) = r_1 (M_1 held there); T(L) = M_2 a(x(L)) (M_2 in
  radial equilibrium). The holding force on M_1 is whatever closes the balance;
  :func:`equilibrium_orbit_rate` finds the Omega at which it is zero.

The two-point problem is solved by Chebyshev spectral integration (Clenshaw-Curtis
cumulative-integration matrix on Chebyshev-Lobatto nodes) and Newton's method,
with the number of nodes doubled until the Chebyshev coefficients of T have decayed
to round-off; the paper's closed forms (eqs. 13, 16-18) are its limit EA -> inf.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache, singledispatch
from math import factorial

import numpy as np
from numpy.polynomial import chebyshev as cheb
from scipy.optimize import brentq

from fem_tether import loads
from fem_tether.errors import ConvergenceError, SlackTetherError, SolveError
from fem_tether.loads import axial_body_acceleration, axial_body_acceleration_gradient
from fem_tether.model import (
    GravityGradientTension,
    RotatingTension,
    TensionModel,
    Tether,
    UniformTension,
)

__all__ = [
    "Equilibrium",
    "PiecewiseEquilibrium",
    "equilibrium",
    "RateParameter",
    "equilibrium_orbit_rate",
    "RotatingStretchedEquilibrium",
    "shared_equilibrium",
    "stretched_start",
    "inextensible_tension",
    "lower_force",
    "orbit_rate_inextensible",
    "rate",
    "rate_parameter",
]

_EPS = np.finfo(float).eps
_MIN_NODES = 16
_MAX_NODES = 1024


# --------------------------------------------------------------------------- Chebyshev tools
@lru_cache(maxsize=32)
def _chebyshev_lobatto(n: int) -> np.ndarray:
    """n + 1 Chebyshev-Lobatto points on [-1, 1], ascending."""
    nodes = -np.cos(np.pi * np.arange(n + 1) / n)
    nodes[0], nodes[-1] = -1.0, 1.0
    if n % 2 == 0:
        nodes[n // 2] = 0.0
    nodes.setflags(write=False)
    return nodes


@lru_cache(maxsize=32)
def _values_to_coefficients(n: int) -> np.ndarray:
    """Matrix mapping values at the n + 1 nodes to Chebyshev coefficients."""
    matrix = np.linalg.inv(cheb.chebvander(_chebyshev_lobatto(n), n))
    matrix.setflags(write=False)
    return matrix


@lru_cache(maxsize=32)
def _cumulative_integration(n: int) -> np.ndarray:
    """Matrix Q with (Q f)_j = int_{-1}^{xi_j} p_f, p_f the interpolant of f at the nodes."""
    xi = _chebyshev_lobatto(n)
    vander = cheb.chebvander(xi, n)  # values = vander @ coefficients
    antideriv = cheb.chebint(np.eye(n + 1), lbnd=-1.0, axis=0)  # coefficients, per basis T_k
    values = cheb.chebval(xi, antideriv).T  # [j, k] = int_{-1}^{xi_j} T_k
    matrix = np.linalg.solve(vander.T, values.T).T  # values @ inv(vander)
    matrix.setflags(write=False)
    return matrix


def _barycentric(xi_nodes: np.ndarray, values: np.ndarray, xi) -> np.ndarray:
    """Barycentric interpolation on Chebyshev-Lobatto nodes (second kind formula)."""
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    n = len(xi_nodes) - 1
    weights = (-1.0) ** np.arange(n + 1)
    weights[0] *= 0.5
    weights[-1] *= 0.5
    diff = xi[:, None] - xi_nodes[None, :]
    hit = diff == 0.0
    diff[hit] = 1.0
    kernel = weights / diff
    result = (kernel @ values) / kernel.sum(axis=1)
    rows, cols = np.nonzero(hit)
    result[rows] = values[cols]
    return result


# --------------------------------------------------------------------------- result
@dataclass(frozen=True)
class Equilibrium:
    """Stretched straight equilibrium of the tether.

    Attributes
    ----------
    s : ndarray [m]
        Material stations (Chebyshev-Lobatto nodes on [0, L], ascending, both ends).
    tension : ndarray [N]
        T(s) at the stations.
    position : ndarray [m]
        Stretched axial coordinate x(s): radius from the spin centre (rotating),
        radius from the Earth's centre r(s) (gravity gradient), distance from the
        first end (uniform).
    rate : float or None [rad/s]
        Spin rate (rotating), orbit rate (gravity gradient), None (uniform).
    tip_tension : float [N]
        T(L).
    root_tension : float [N]
        T(0).
    holding_force : float or None [N]
        Gravity gradient only: the radial force the support applies to M_1
        (outward positive) so that M_1 stays at r_1; zero at
        :func:`equilibrium_orbit_rate`.
    """

    s: np.ndarray
    tension: np.ndarray
    position: np.ndarray
    rate: float | None
    tip_tension: float
    root_tension: float
    holding_force: float | None = None

    @property
    def length(self) -> float:
        """Unstretched length L [m]."""
        return float(self.s[-1])

    def _xi(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if np.any(s < -1e-12 * self.length) or np.any(s > self.length * (1 + 1e-12)):
            raise ValueError(f"s must lie in [0, {self.length}] m")
        return 2.0 * s / self.length - 1.0

    def tension_at(self, s) -> np.ndarray:
        """Tension T(s) [N] at material coordinates ``s`` [m] (spectral interpolant)."""
        shape = np.shape(s)
        xi_nodes = 2.0 * self.s / self.length - 1.0
        xi_nodes[0], xi_nodes[-1] = -1.0, 1.0
        return _barycentric(xi_nodes, self.tension, self._xi(s)).reshape(shape)

    def position_at(self, s) -> np.ndarray:
        """Stretched axial position x(s) [m] at material coordinates ``s`` [m]."""
        shape = np.shape(s)
        xi_nodes = 2.0 * self.s / self.length - 1.0
        xi_nodes[0], xi_nodes[-1] = -1.0, 1.0
        # interpolate the displacement x - x(0) - s (smooth and small), then add back
        displacement = self.position - self.position[0] - self.s
        u = _barycentric(xi_nodes, displacement, self._xi(s)).reshape(shape)
        return self.position[0] + np.asarray(s, dtype=float) + u


@dataclass(frozen=True)
class PiecewiseEquilibrium(Equilibrium):
    """Equilibrium of a tether with sections and point masses (``fem_tether.piecewise``'s
    pieces): ``s``, ``tension``, ``position`` sample every piece densely (a point mass's
    position appears twice, with the tension on each side); ``tension_at`` and
    ``position_at`` interpolate piece by piece with cubic Hermite splines on the exact
    derivatives T' = -rho a(x), x' = 1 + T/EA (a mass's own position: the tension of the
    piece after it)."""

    pieces: tuple = ()

    def _piecewise(self, s, which: int) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        flat = np.atleast_1d(s).ravel()
        out = np.empty_like(flat)
        starts = np.array([piece[0] for piece in self.pieces])
        index = np.clip(np.searchsorted(starts, flat, side="right") - 1, 0, len(self.pieces) - 1)
        for k, piece in enumerate(self.pieces):
            here = index == k
            if np.any(here):
                out[here] = piece[which](flat[here])
        return out.reshape(s.shape)

    def tension_at(self, s) -> np.ndarray:
        """T(s) [N]."""
        return self._piecewise(s, 2)

    def position_at(self, s) -> np.ndarray:
        """x(s) [m]."""
        return self._piecewise(s, 3)


# --------------------------------------------------------------------------- solver
@dataclass(frozen=True)
class _Profile:
    s: np.ndarray
    tension: np.ndarray
    position: np.ndarray
    displacement: np.ndarray  # u = x - x(0) - s [m], computed directly (full digits)


def _boundary_data(tension_model: TensionModel, rate: float):
    """(x(0), tip force F(x_L), dF/dx_L): the tip body carries its own body force."""
    ends = loads.ends(tension_model)
    m_tip = float(ends.tip_mass)
    return (
        float(ends.root_position),
        lambda x: m_tip * float(axial_body_acceleration(tension_model, rate, x)),
        lambda x: m_tip * float(axial_body_acceleration_gradient(tension_model, rate, x)),
    )


def _solve_on_nodes(tether: Tether, tension_model: TensionModel, rate: float, n: int) -> _Profile:
    """Newton solution of x' = 1 + T/EA, T' = -rho a(x) on n + 1 Chebyshev nodes.

    Unknown: T at the nodes. u = x - x(0) - s = Q T / EA (exactly 0 at s = 0) and
    T(s) = F_tip(x(L)) + rho int_s^L a(x) ds.
    """
    length, rho, ea = tether.length, tether.mass_per_length, tether.axial_stiffness
    xi = _chebyshev_lobatto(n)
    s = 0.5 * length * (xi + 1.0)
    q = 0.5 * length * _cumulative_integration(n)  # int_0^{s_j}
    q_tail = q[-1][None, :] - q  # int_{s_j}^L
    x_root, tip_force, tip_force_gradient = _boundary_data(tension_model, rate)

    def update(t):
        x = x_root + s + (q @ t) / ea
        a = axial_body_acceleration(tension_model, rate, x)
        return x, tip_force(x[-1]) + rho * (q_tail @ a)

    x, t = update(np.zeros(n + 1))  # inextensible start (x = x(0) + s)
    eye = np.eye(n + 1)
    for _ in range(60):
        x, t_new = update(t)
        residual = t - t_new
        da = axial_body_acceleration_gradient(tension_model, rate, x)
        jac = (
            eye
            - np.outer(np.ones(n + 1), tip_force_gradient(x[-1]) * q[-1] / ea)
            - rho * (q_tail * da[None, :]) @ q / ea
        )
        step = np.linalg.solve(jac, residual)
        t = t - step
        # round-off floor: the tension is a sum of forces that may cancel (a heavy upper
        # body's gravity against its centrifugal force, 3.6e6 N each for an 83 N tension):
        # the step cannot fall below a few eps of their size, not of the tension's
        scale = max(
            np.max(np.abs(t)),
            _force_scale(tension_model, rate, x, rho, length),
            np.finfo(float).tiny,
        )
        if np.max(np.abs(step)) <= 8 * _EPS * scale:
            break
    else:
        raise ConvergenceError(
            f"equilibrium tension: Newton's method did not converge on {n + 1} nodes "
            f"(last correction {np.max(np.abs(step)):.3g} N)"
        )
    u = (q @ t) / ea
    return _Profile(s=s, tension=t, position=x_root + (s + u), displacement=u)


def _force_scale(
    tension_model: TensionModel, rate: float, x: np.ndarray, rho: float, length: float
) -> float:
    """Size of the forces summed into the tension before they cancel [N]: the tip body's
    and the tether's gravity and centrifugal force taken separately."""
    gross = loads.body_force_magnitude(tension_model, rate, np.asarray(x, dtype=float))
    if not np.any(gross):
        return 0.0
    return float(loads.ends(tension_model).tip_mass * gross[-1] + rho * length * np.max(gross))


def _resolved(values: np.ndarray, tol: float = 1e-13, floor: float = 0.0) -> bool:
    """Chebyshev coefficients of ``values`` have decayed to round-off at the tail.

    ``floor``: absolute round-off level of the values themselves (a tension summed from
    cancelling forces); the tail need not fall below a few times it."""
    coefficients = _values_to_coefficients(len(values) - 1) @ values
    scale = np.max(np.abs(coefficients))
    if scale == 0.0:
        return True
    return bool(np.max(np.abs(coefficients[-3:])) <= max(tol * scale, 64.0 * floor))


def _solve(tether: Tether, tension_model: TensionModel, rate: float) -> _Profile:
    n = _MIN_NODES
    while True:
        profile = _solve_on_nodes(tether, tension_model, rate, n)
        floor = _EPS * _force_scale(
            tension_model, rate, profile.position, tether.mass_per_length, tether.length
        )
        if _resolved(profile.tension, floor=floor) and _resolved(
            profile.displacement, floor=floor * tether.length / tether.axial_stiffness
        ):
            return profile
        if 2 * n > _MAX_NODES:
            raise ConvergenceError(f"equilibrium tension not resolved by {n + 1} Chebyshev nodes")
        n *= 2


def _uniform_profile(tether: Tether, tension: float) -> _Profile:
    n = 8
    s = 0.5 * tether.length * (_chebyshev_lobatto(n) + 1.0)
    t = np.full(n + 1, float(tension))
    u = s * t / tether.axial_stiffness
    return _Profile(s=s, tension=t, position=s + u, displacement=u)


def rate(tether: Tether, tension_model: TensionModel) -> float | None:
    """The rate of a case [rad/s]: the one it gives, else its equilibrium rate.

    Spin rate (rotating); ``orbit_rate`` or, when that is not given,
    :func:`equilibrium_orbit_rate` (gravity gradient); None for a model without a body
    force (uniform). The one place the default rate is decided.
    """
    given = loads.given_rate(tension_model)
    if given is not None or not loads.has_body_force(tension_model):
        return given
    return equilibrium_orbit_rate(tether, tension_model)


def _check_slack(
    tether: Tether, tension_model: TensionModel, profile: _Profile, rate: float | None
) -> None:
    """Contract: T > 0 everywhere except at a free end, where T = 0 is allowed."""
    t = profile.tension
    ends = loads.ends(tension_model)
    scale = max(float(np.max(np.abs(t))), np.finfo(float).tiny)
    allowed_zero = np.zeros(len(t), dtype=bool)
    allowed_zero[0] = not ends.root_held
    allowed_zero[-1] = not ends.tip_held
    bad = (t <= 0.0) & ~allowed_zero
    bad |= allowed_zero & (t < -64 * _EPS * scale)
    if not np.any(bad):
        return
    index = int(np.argmin(np.where(bad, t, np.inf)))
    s_bad, t_bad = float(profile.s[index]), float(t[index])
    where = (
        "the root s = 0"
        if index == 0
        else "the tip s = L"
        if index == len(t) - 1
        else "the interior"
    )
    hint = loads.slack_advice(tension_model, rate, index == len(t) - 1)
    raise SlackTetherError(
        f"slack tether ({tension_model.model} tension): tension {t_bad:.6g} N at "
        f"{where}, s = {s_bad:.6g} m of L = {tether.length:.6g} m; the tension must "
        f"be positive everywhere except at a free end.{hint}",
        position=s_bad,
        tension=t_bad,
    )


def equilibrium(tether: Tether, tension_model: TensionModel) -> Equilibrium:
    """Stretched equilibrium tension and position by integrating the body force.

    Parameters
    ----------
    tether : Tether
    tension_model : UniformTension | RotatingTension | GravityGradientTension
        For the gravity gradient without ``orbit_rate`` the rate of
        :func:`equilibrium_orbit_rate` is used.

    Returns
    -------
    Equilibrium

    Raises
    ------
    SlackTetherError
        The tension is not positive somewhere it must be (zero is allowed only at a
        free end); carries the position s [m] and the tension [N].
    SolveError
        No equilibrium: the stretched solution folds back (a rotating tether spun
        beyond its static limit, k L with k = Omega sqrt(rho/EA) too large).
    ConvergenceError
        Newton's method or the spectral resolution failed.
    """
    omega = rate(tether, tension_model)
    dead = loads.ends(tension_model).dead_tension
    if not tether.uniform and dead is None:
        return _piecewise_equilibrium(tether, tension_model, omega)
    if dead is not None:
        profile = _uniform_profile(tether, dead)
    else:
        profile = _solve(tether, tension_model, omega)
    if np.any(1.0 + profile.tension / tether.axial_stiffness <= 0.0) or np.any(
        np.diff(profile.position) <= 0.0
    ):
        raise SolveError(
            f"no stretched equilibrium ({tension_model.model} tension): the solution of "
            f"x' = 1 + T/EA, T' = -rho a(x) folds back (stretch 1 + T/EA down to "
            f"{np.min(1.0 + profile.tension / tether.axial_stiffness):.3g}); the body force "
            f"outgrows the axial stiffness EA = {tether.axial_stiffness:.6g} N (for a rotating "
            f"tether: the spin rate is beyond the static limit)"
        )
    _check_slack(tether, tension_model, profile, omega)
    holding = None
    if loads.ends(tension_model).root_body is not None:
        holding = _holding_force(tension_model, omega, profile)
    return Equilibrium(
        s=profile.s,
        tension=profile.tension,
        position=profile.position,
        rate=omega,
        tip_tension=float(profile.tension[-1]),
        root_tension=float(profile.tension[0]),
        holding_force=holding,
    )


# --------------------------------------------------------------------------- closed forms
#: (-1)^m / (2m + 1)! for m = 1..9: the Taylor coefficients of sin(z) - z over z^(2m+1)
_SINE_TAIL = tuple((-1.0) ** m / float(factorial(2 * m + 1)) for m in range(1, 10))


def _sin_minus_argument(z: np.ndarray) -> np.ndarray:
    """sin(z) - z without the cancellation of sin(z) against z at small |z|: the Taylor
    series to z^19 for |z| <= 0.5 (truncation < 0.5^21 / 21! ~ 1e-26 relative to
    z^3 / 6; fewer terms when every |z| is smaller, each dropped one below 2^-60 of the
    first), the direct difference above (at most ~1.4 digits lost at |z| = 0.5)."""
    z = np.asarray(z, dtype=float)
    z2 = z * z
    # only the terms that can matter at the largest |z| <= 0.5: a term whose size
    # relative to the first, |c_m / c_1| |z|^(2m - 2), is below 2^-60 is dropped
    top = min(float(np.max(z2, initial=0.0)), 0.25)
    terms = 1
    while terms < len(_SINE_TAIL) and (
        abs(_SINE_TAIL[terms] / _SINE_TAIL[0]) * top**terms >= 2.0**-60
    ):
        terms += 1
    series = np.zeros_like(z)
    for coefficient in reversed(_SINE_TAIL[:terms]):
        series = coefficient + z2 * series
    return np.where(np.abs(z) <= 0.5, z * z2 * series, np.sin(z) - z)


@dataclass(frozen=True)
class RotatingStretchedEquilibrium:
    """Closed-form stretched equilibrium of a uniform rotating tether pinned at the spin
    centre (a fast path for Newton's start; :func:`equilibrium` is the general solver).

    With a(x) = Omega^2 x, x' = 1 + T/EA and T' = -rho Omega^2 x give x'' = -k^2 x,
    k = Omega sqrt(rho/EA); x(0) = 0 and T(L) = M_E Omega^2 x(L):

        x(s) = sin(k s) / (k D),   T(s) = EA (cos(k s) - D) / D,
        D = cos(k L) - beta sin(k L),   beta = M_E Omega / sqrt(rho EA),

    written without cancellation: cos(k s) - D = 2 sin(k (L+s)/2) sin(k (L-s)/2)
    + beta sin(k L), 1 - D = 2 sin^2(k L / 2) + beta sin(k L) and
    u(s) = x(s) - s = [k s (1 - D) + sin(k s) - k s] / (k D). Its limit EA -> inf is
    eq. (13). Exists (the stretch stays positive) for D > 0 and k L < pi/2.

    Attributes
    ----------
    length : float [m]
        Unstretched length L.
    rate : float [rad/s]
        Spin rate Omega.
    axial_stiffness : float [N]
        EA.
    wavenumber : float [1/m]
        k.
    beta : float [-]
        M_E Omega / sqrt(rho EA).
    holding_force : None
        (no held body at the root, as for :class:`Equilibrium` of a rotating tether)
    """

    length: float
    rate: float
    axial_stiffness: float
    wavenumber: float
    beta: float
    holding_force: float | None = None

    @property
    def _kl(self) -> float:
        return self.wavenumber * self.length

    @property
    def _d(self) -> float:
        return float(np.cos(self._kl) - self.beta * np.sin(self._kl))

    def tension_at(self, s) -> np.ndarray:
        """T(s) [N] at material coordinates ``s`` [m]."""
        s = np.asarray(s, dtype=float)
        k, kl = self.wavenumber, self._kl
        difference = 2.0 * np.sin(0.5 * (kl + k * s)) * np.sin(0.5 * (kl - k * s))
        return self.axial_stiffness * (difference + self.beta * np.sin(kl)) / self._d

    def displacement_at(self, s) -> np.ndarray:
        """u(s) = x(s) - x(0) - s [m] (x(0) = 0), without cancellation."""
        s = np.asarray(s, dtype=float)
        k, kl = self.wavenumber, self._kl
        one_minus_d = 2.0 * np.sin(0.5 * kl) ** 2 + self.beta * np.sin(kl)
        return (k * s * one_minus_d + _sin_minus_argument(k * s)) / (k * self._d)

    def position_at(self, s) -> np.ndarray:
        """Stretched axial position x(s) [m] (radius from the spin centre)."""
        return np.asarray(s, dtype=float) + self.displacement_at(s)

    @property
    def tip_tension(self) -> float:
        """T(L) [N]."""
        return float(self.tension_at(self.length))

    @property
    def root_tension(self) -> float:
        """T(0) [N]."""
        return float(self.tension_at(0.0))


@singledispatch
def _closed_form_stretched(tension_model, tether: Tether):
    """The closed-form stretched equilibrium of a uniform tether, or None (no closed form)."""
    return None


@_closed_form_stretched.register
def _(tension_model: RotatingTension, tether: Tether):
    omega = float(tension_model.spin_rate)
    rho, ea, length = tether.mass_per_length, tether.axial_stiffness, tether.length
    if not (omega > 0.0 and rho > 0.0 and ea > 0.0 and tension_model.end_mass > 0.0):
        return None  # a free massless tip (T(L) = 0 allowed there): the general solver
    k = omega * float(np.sqrt(rho / ea))
    beta = float(tension_model.end_mass) * omega / float(np.sqrt(rho * ea))
    result = RotatingStretchedEquilibrium(float(length), omega, float(ea), k, beta)
    if not (k * length < 0.5 * np.pi and result._d > 0.0):
        return None  # no stretched equilibrium: the general solver says why
    return result


def stretched_start(tether: Tether, tension_model: TensionModel):
    """The stretched equilibrium for Newton's start of the FEM statics: the closed form
    where one exists (:class:`RotatingStretchedEquilibrium`: a uniform rotating tether
    with an end mass; microseconds), else :func:`equilibrium` (the spectral solver).

    Both give ``rate``, ``length``, ``tension_at`` and ``position_at`` (the closed form
    also ``displacement_at``), agree to round-off, and raise the same errors: where the
    closed form does not exist (slack, folded back) the general solver is called and
    says why.

    Parameters
    ----------
    tether : Tether
    tension_model : UniformTension | RotatingTension | GravityGradientTension

    Returns
    -------
    RotatingStretchedEquilibrium or Equilibrium
    """
    if tether.uniform and loads.ends(tension_model).dead_tension is None:
        closed = _closed_form_stretched(tension_model, tether)
        if closed is not None:
            return closed
    return shared_equilibrium(tether, tension_model)


@lru_cache(maxsize=16)
def _shared_equilibrium(tether: Tether, tension_model: TensionModel) -> Equilibrium:
    result = equilibrium(tether, tension_model)
    for values in (result.s, result.tension, result.position):
        values.setflags(write=False)  # shared by every caller: nobody may change it
    return result


def shared_equilibrium(tether: Tether, tension_model: TensionModel) -> Equilibrium:
    """:func:`equilibrium`, computed once per (tether, tension model) by content.

    A pure function of frozen, hashable problem data memoised (``functools.lru_cache``,
    16 entries): the FEM's start and the modal analysis's checks of one case share one
    spectral solve (for a gravity-gradient case also its orbit-rate root search) instead
    of repeating it. The same values as :func:`equilibrium`; the arrays are read-only
    (one object is shared). Errors are not cached (raised again on every call). Data
    that does not hash is solved afresh.

    Parameters
    ----------
    tether : Tether
    tension_model : UniformTension | RotatingTension | GravityGradientTension

    Returns
    -------
    Equilibrium
    """
    try:
        hash((tether, tension_model))
    except TypeError:
        return equilibrium(tether, tension_model)
    return _shared_equilibrium(tether, tension_model)


def _holding_force(model: TensionModel, rate: float, profile: _Profile) -> float:
    """Radial force on the root body (outward positive) keeping it at x(0):
    M_1 a(r_1) + T(0) + H = 0."""
    ends = loads.ends(model)
    a_1 = float(axial_body_acceleration(model, rate, ends.root_position))
    return -(ends.root_body * a_1 + float(profile.tension[0]))


def _piecewise_equilibrium(
    tether: Tether, model: TensionModel, omega: float, check: bool = True
) -> PiecewiseEquilibrium:
    """Stretched equilibrium of a tether with sections and point masses, by shooting.

    Integrates x' = 1 + T/EA(s), T' = -rho(s) a(x) from the tip down (DOP853, rtol
    1e-13) piece by piece, T(L) = M_tip a(x_L), and at a point mass M at s_m
    T(s_m-) = T(s_m+) + M a(x_m); x(L) is found by the secant method so that
    x(0) = x_0. Independent of the FEM (and of the spectral solver used for a uniform
    tether, whose single Chebyshev expansion cannot carry the jumps)."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicHermiteSpline
    from scipy.optimize import newton

    from fem_tether.piecewise import piece_data, piece_ends

    ends = loads.ends(model)
    cuts = piece_ends(tether)
    masses = {float(pm.position): float(pm.mass) for pm in tether.point_masses}
    x_0, m_tip, length = float(ends.root_position), float(ends.tip_mass), tether.length

    def accel(x):
        return float(axial_body_acceleration(model, omega, np.array([x]))[0])

    props = [piece_data(tether, a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]

    def integrate(x_tip: float, dense: bool = False):
        state = np.array([x_tip, m_tip * accel(x_tip)])
        solutions = []
        for k in range(len(cuts) - 2, -1, -1):
            a, b = cuts[k], cuts[k + 1]
            rho, ea = props[k]
            if k < len(cuts) - 2 and b in masses:  # crossing a mass downwards
                state = np.array([state[0], state[1] + masses[b] * accel(state[0])])

            def rhs(s, y, rho=rho, ea=ea):
                return [1.0 + y[1] / ea(s), -rho(s) * accel(y[0])]

            sol = solve_ivp(
                rhs,
                (b, a),
                state,
                method="DOP853",
                rtol=1e-13,
                atol=[1e-15 * max(abs(x_0), length), 1e-300],
                dense_output=dense,
            )
            if not sol.success:
                raise SolveError(f"equilibrium of the sectioned tether: {sol.message}")
            state = sol.y[:, -1]
            solutions.append((a, b, sol, rho, ea))
        return state, solutions[::-1]

    x_tip = newton(
        lambda xt: integrate(xt)[0][0] - x_0,
        x_0 + length,
        x1=x_0 + length * (1.0 + 1e-6),
        tol=1e-15 * max(abs(x_0), length),
        maxiter=50,
    )
    _, solutions = integrate(float(x_tip), dense=True)
    pieces, s_all, t_all, x_all = [], [], [], []
    for a, b, sol, rho, ea in solutions:
        s = np.linspace(a, b, 257)
        x, t = sol.sol(s)
        dx = 1.0 + t / ea(s)
        dt = -rho(s) * np.asarray(axial_body_acceleration(model, omega, x), dtype=float)
        pieces.append((a, b, CubicHermiteSpline(s, t, dt), CubicHermiteSpline(s, x, dx)))
        s_all.append(s), t_all.append(t), x_all.append(x)
    s, t, x = (np.concatenate(v) for v in (s_all, t_all, x_all))
    holding = None
    if ends.root_body is not None:
        holding = -(ends.root_body * accel(ends.root_position) + float(t[0]))
    result = PiecewiseEquilibrium(
        s=s,
        tension=t,
        position=x,
        rate=omega,
        tip_tension=float(t[-1]),
        root_tension=float(t[0]),
        holding_force=holding,
        pieces=tuple(pieces),
    )
    if check:
        bad = t <= 0.0
        bad[-1] &= ends.tip_held
        bad[0] &= ends.root_held
        if np.any(bad):
            i = int(np.argmin(t))
            raise SlackTetherError(
                f"slack tether ({model.model} tension, sections): tension {t[i]:.6g} N "
                f"at s = {s[i]:.6g} m; the tension must be positive except at a free end."
                + loads.slack_advice(model, omega, i == len(t) - 1),
                position=float(s[i]),
                tension=float(t[i]),
            )
    return result


def equilibrium_orbit_rate(tether: Tether, model: GravityGradientTension) -> float:
    """Orbit rate Omega [rad/s] at which the whole stretched system is in equilibrium.

    Eq. (16) generalised with stretch: the holding force on M_1 vanishes, i.e. the
    radial forces on M_1, on the tether (rho ds at r(s)) and on M_2 sum to zero.

    Parameters
    ----------
    tether : Tether
    model : GravityGradientTension
        ``orbit_rate`` is ignored.

    Returns
    -------
    float [rad/s]
    """
    guess = orbit_rate_inextensible(tether, model)

    def holding(rate: float) -> float:
        if not tether.uniform:
            return _piecewise_equilibrium(tether, model, rate, check=False).holding_force
        return _holding_force(model, rate, _solve(tether, model, rate))

    low, high = 0.99 * guess, 1.01 * guess
    for _ in range(60):
        if holding(low) * holding(high) < 0.0:
            break
        low, high = 0.9 * low, 1.1 * high
    else:
        raise ConvergenceError("equilibrium orbit rate: no sign change of the holding force")
    return float(brentq(holding, low, high, xtol=1e-15 * guess, rtol=4 * _EPS, maxiter=200))


# --------------------------------------------------------------------------- paper closed forms
@dataclass(frozen=True)
class RateParameter:
    """c = Omega^2 r_1^3 / GM of eqs. (18)-(22), and 1 - c, computed once.

    Attributes
    ----------
    rate : float [rad/s]
        Omega, the orbit rate the numbers belong to (exactly this float).
    c : float [-]
        Omega^2 r_1^3 / GM (correctly rounded).
    one_minus_c : float [-]
        1 - c of exactly this Omega, r_1 and GM, correctly rounded: evaluated in exact
        rational arithmetic, so it has full relative precision even when c is within
        1e-7 of 1 (a heavy lower body); 1 - c rounded from a rounded c would have a
        relative error eps c / |1 - c|. Every closed form that divides by 1 - c
        (eqs. 18, 20, 22) takes it from here.
    """

    rate: float
    c: float
    one_minus_c: float

    @property
    def conditioning(self) -> float:
        """max(1, c) / |1 - c| [-]: how much a relative perturbation of c (or of a term of
        size 1 that cancels against c) is amplified in 1 - c; inf at c = 1."""
        if self.one_minus_c == 0.0:
            return float("inf")
        return max(1.0, abs(self.c)) / abs(self.one_minus_c)


def rate_parameter(model: GravityGradientTension, rate: float) -> RateParameter:
    """c = Omega^2 r_1^3/GM and 1 - c without cancellation (:class:`RateParameter`).

    Parameters
    ----------
    model : GravityGradientTension
        r_1 and GM.
    rate : float [rad/s]
        Omega.
    """
    rate, r_1, gm = float(rate), float(model.lower_radius), float(model.gm)
    exact_c = Fraction(rate) ** 2 * Fraction(r_1) ** 3 / Fraction(gm)
    return RateParameter(rate=rate, c=float(exact_c), one_minus_c=float(1 - exact_c))


def lower_force(model: GravityGradientTension, rate: float) -> float:
    """F_1 of eq. (18) [N]: M_1 (GM/r_1^2 - r_1 Omega^2) = M_1 (GM/r_1^2)(1 - c).

    The pull of the tether that keeps M_1 at r_1 when the whole system is in
    equilibrium; written with 1 - c of :func:`rate_parameter` (no cancellation).
    """
    one_minus_c = rate_parameter(model, rate).one_minus_c
    return float(model.lower_mass * model.gm / model.lower_radius**2 * one_minus_c)


def orbit_rate_inextensible(tether: Tether, model: GravityGradientTension) -> float:
    """Eq. (16) solved for Omega [rad/s] (inextensible, r_2 = r_1 + L).

    Omega^2 [M_2 r_2 + M_1 r_1 + M_T (r_2 + r_1)/2]
        = GM [M_1/r_1^2 + M_2/r_2^2 + M_T/(r_1 r_2)]

    the radial force balance of the whole system (the tether terms are rho times
    int r dr and int dr / r^2 over [r_1, r_2]).
    """
    r_1 = float(model.lower_radius)
    r_2 = r_1 + tether.length
    m_1, m_2, m_t = model.lower_mass, model.upper_mass, tether.mass
    gravity = model.gm * (m_1 / r_1**2 + m_2 / r_2**2 + m_t / (r_1 * r_2))
    centrifugal = m_2 * r_2 + m_1 * r_1 + m_t * (r_2 + r_1) / 2.0
    return float(np.sqrt(gravity / centrifugal))


def inextensible_tension(
    tether: Tether, tension_model: TensionModel, s, rate: float | None = None
) -> np.ndarray:
    """The paper's closed-form tensions (EA -> inf), for comparison [N].

    - uniform: T = value;
    - rotating, eq. (13): T(x) = M_E L Omega^2 + rho Omega^2 (L^2 - x^2) / 2, x = s;
    - gravity gradient, eqs. (17)-(18): T(r) = Omega^2 M_T (r_1^2 - r^2)/(2L)
      + GM M_T (1/r_1 - 1/r)/L + F_1, F_1 = GM M_1/r_1^2 - M_1 r_1 Omega^2, r = r_1 + s.
      Eq. (18) assumes M_1 needs no holding force, i.e. Omega from eq. (16); at
      another rate eq. (17) does not meet M_2's equilibrium at the top.

    Dispatched on the model's class (the closed forms are per model); a model without
    a closed form raises ``NotImplementedError`` and its users fall back to
    :func:`equilibrium`.

    Parameters
    ----------
    tether : Tether
    tension_model : UniformTension | RotatingTension | GravityGradientTension
    s : array_like [m]
        Material coordinates.
    rate : float or None [rad/s]
        Default: the spin rate; for the gravity gradient ``orbit_rate`` or, if that
        is None, :func:`orbit_rate_inextensible`.

    Returns
    -------
    ndarray [N]
    """
    return _closed_form_tension(tension_model, tether, s, rate)


@singledispatch
def _closed_form_tension(tension_model, tether, s, rate):
    raise NotImplementedError(
        f"no closed-form tension for the {tension_model.model!r} tension model"
    )


@_closed_form_tension.register
def _(tension_model: UniformTension, tether: Tether, s, rate=None) -> np.ndarray:
    return np.full_like(np.asarray(s, dtype=float), float(tension_model.value))


@_closed_form_tension.register
def _(tension_model: RotatingTension, tether: Tether, s, rate=None) -> np.ndarray:
    s = np.asarray(s, dtype=float)
    length, rho = tether.length, tether.mass_per_length
    omega = tension_model.spin_rate if rate is None else rate
    # eq. (13), T_0 [1 + delta(x)] multiplied out (valid also for M_E = 0)
    return tension_model.end_mass * length * omega**2 + rho * omega**2 * (length**2 - s**2) / 2.0


@_closed_form_tension.register
def _(tension_model: GravityGradientTension, tether: Tether, s, rate=None) -> np.ndarray:
    s = np.asarray(s, dtype=float)
    length = tether.length
    if rate is None:
        rate = (
            tension_model.orbit_rate
            if tension_model.orbit_rate is not None
            else orbit_rate_inextensible(tether, tension_model)
        )
    r_1, gm, m_t = tension_model.lower_radius, tension_model.gm, tether.mass
    r = r_1 + s
    f_1 = lower_force(tension_model, rate)  # eq. (18)
    # eq. (17) with r_1^2 - r^2 = -s (r_1 + r) and 1/r_1 - 1/r = s / (r_1 r),
    # the same expression without the cancellation of nearly equal radii
    return (
        -(rate**2) * m_t * s * (r_1 + r) / (2.0 * length) + gm * m_t * s / (r_1 * r * length) + f_1
    )
