"""Spectral solution of the continuum transverse eigenproblem (independent of the FEM).

About the stretched straight equilibrium (``fem_tether.tension``) each transverse
plane obeys (contract, mechanics conventions)

    (p w')' + rho (omega^2 - q(s)) w = 0,    p = T / (1 + T/EA),   s in [0, L],

with q the transverse body-force stiffness of ``fem_tether.loads``. Boundary
conditions, from the force balance of each end:

- ``fixed`` end: w = 0 (both ends of ``uniform``/``fixed`` and ``gravity_gradient``,
  the pinned inner end of ``rotating``, and its tip when ``fixed``);
- ``rotating`` + ``free`` tip with end mass M_E (pulled back by the tether's
  transverse force -p w', loaded by the body force -M_E q w):
  p(L) w'(L) = M_E (omega^2 - q(L)) w(L); for M_E = 0 the tension vanishes at the
  tip and the condition becomes boundedness (a singular, Legendre-type end);
- ``uniform`` + ``free``: end mass m at each end, dead load T along the undeformed
  axis (no transverse component): p w'(0) = -m omega^2 w(0), p w'(L) = m omega^2 w(L).

Method: Legendre-Galerkin (Ritz) on the weak form

    int p w' v' + rho q w v ds + sum_ends M_e q_e w v
        = omega^2 (int rho w v ds + sum_ends M_e w v),

which contains all the end conditions above as natural conditions. The trial
space is the polynomials of degree N, spanned by integrated Legendre polynomials
whose derivatives are orthonormal (so the stiffness matrix is well conditioned)
plus a constant, restricted to w = 0 at fixed ends. Integrals by Gauss-Legendre
quadrature. The generalized eigenproblem is solved in inverted, shifted form
M x = mu (K + sigma M) x, mu = 1/(omega^2 + sigma), whose largest mu are the
lowest modes, so their relative accuracy does not suffer from the large spread of
the discrete spectrum. The degree is raised until the requested eigenvalues agree
between two degrees to 1e-13.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre
from scipy.linalg import eigh, null_space
from scipy.special import roots_legendre

from fem_tether.errors import ConvergenceError, SolveError
from fem_tether.loads import transverse_stiffness
from fem_tether.model import (
    GravityGradientTension,
    RotatingTension,
    TensionModel,
    Tether,
    UniformTension,
)
from fem_tether.tension import Equilibrium, equilibrium

__all__ = ["ContinuumModes", "continuum_modes"]

_PLANES = ("in_plane", "out_of_plane")
_RIGID = 1e-8            # contract: |omega^2| < 1e-8 of the largest reported is rigid
_AGREEMENT = 1e-13       # adaptive degree: successive degrees agree to this ...
_ROUND_OFF = 1e-11       # ... or stop changing (round-off floor) below this
_MAX_DEGREE = 1024


@dataclass(frozen=True)
class ContinuumModes:
    """Transverse modes of one plane of the continuum problem.

    Attributes
    ----------
    omega : ndarray [rad/s]
        Ascending; rigid-body modes exactly 0 (contract rule).
    omega_squared : ndarray [1/s^2]
        The eigenvalues as computed (before the rigid-mode rule).
    s : ndarray [m]
        Material stations of the shapes (uniform on [0, L]).
    shapes : ndarray, shape (n_modes, len(s))
        Mode shapes w(s), max |w| = 1, w'(0) > 0 (w(0) > 0 where w'(0) = 0).
    plane : str
        ``"in_plane"`` or ``"out_of_plane"``.
    degree : int
        Polynomial degree N of the trial space that was used.
    """

    omega: np.ndarray
    omega_squared: np.ndarray
    s: np.ndarray
    shapes: np.ndarray
    plane: str
    degree: int


@dataclass(frozen=True)
class _Ends:
    """Which ends are held and which masses (with their body-force stiffness) move."""

    fixed_root: bool
    fixed_tip: bool
    root_mass: float
    tip_mass: float
    root_stiffness: float      # q at the root [1/s^2]
    tip_stiffness: float


def _ends(tension_model: TensionModel, eq: Equilibrium, plane: str) -> _Ends:
    if isinstance(tension_model, UniformTension):
        if tension_model.boundary == "free":
            m = float(tension_model.end_mass)
            return _Ends(False, False, m, m, 0.0, 0.0)
        return _Ends(True, True, 0.0, 0.0, 0.0, 0.0)
    if isinstance(tension_model, RotatingTension):
        if tension_model.boundary == "free":
            q_tip = float(transverse_stiffness(tension_model, eq.rate,
                                               eq.position[-1]).for_plane(plane))
            return _Ends(True, False, 0.0, float(tension_model.end_mass), 0.0, q_tip)
        return _Ends(True, True, 0.0, 0.0, 0.0, 0.0)
    if isinstance(tension_model, GravityGradientTension):
        if tension_model.boundary != "fixed":
            raise ValueError("gravity_gradient: only boundary = 'fixed' is defined")
        return _Ends(True, True, 0.0, 0.0, 0.0, 0.0)
    raise TypeError(f"unknown tension model {type(tension_model).__name__}")


@lru_cache(maxsize=16)
def _gauss_legendre(n: int):
    """Gauss-Legendre nodes and weights on [-1, 1] (read-only, cached)."""
    nodes, weights = roots_legendre(n)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def _basis(xi: np.ndarray, degree: int):
    """Constant and derivative-orthonormal integrated Legendre polynomials at ``xi``.

    Returns (values, d/dxi), each of shape (len(xi), degree + 1); column 0 is the
    constant, column k + 1 is I_k = sqrt((2k+1)/2) int_{-1}^xi P_k, k = 0..degree-1.
    """
    p = legendre.legvander(xi, degree)                  # P_0 .. P_degree
    k = np.arange(degree)
    norm = np.sqrt((2 * k + 1) / 2.0)
    values = np.empty((len(xi), degree + 1))
    derivatives = np.empty((len(xi), degree + 1))
    values[:, 0] = 1.0
    derivatives[:, 0] = 0.0
    values[:, 1] = norm[0] * (xi + 1.0)
    if degree > 1:
        kk = k[1:]
        values[:, 2:] = norm[1:] * (p[:, kk + 1] - p[:, kk - 1]) / (2 * kk + 1)
    derivatives[:, 1:] = norm * p[:, :degree]
    return values, derivatives


def _constraint_space(ends: _Ends, degree: int) -> np.ndarray:
    """Orthonormal coefficient basis of the trial functions with w = 0 at fixed ends."""
    at_ends, _ = _basis(np.array([-1.0, 1.0]), degree)
    rows = [at_ends[i] for i, held in enumerate((ends.fixed_root, ends.fixed_tip)) if held]
    if not rows:
        return np.eye(degree + 1)
    return null_space(np.array(rows))


def _solve_degree(tether: Tether, eq: Equilibrium, q_of_s, ends: _Ends, n_modes: int,
                  degree: int):
    length, rho, ea = tether.length, tether.mass_per_length, tether.axial_stiffness
    xg, wg = _gauss_legendre(degree + 64)
    sg = 0.5 * length * (xg + 1.0)
    tension = eq.tension_at(sg)
    p = tension / (1.0 + tension / ea)
    q = q_of_s(sg)
    phi, dphi = _basis(xg, degree)
    at_ends, _ = _basis(np.array([-1.0, 1.0]), degree)
    stiffness = (2.0 / length) * (dphi.T * (wg * p)) @ dphi \
        + (0.5 * length) * (phi.T * (wg * rho * q)) @ phi
    mass = (0.5 * length) * (phi.T * (wg * rho)) @ phi
    for index, m_end, q_end in ((0, ends.root_mass, ends.root_stiffness),
                                (1, ends.tip_mass, ends.tip_stiffness)):
        if m_end:
            outer = np.outer(at_ends[index], at_ends[index])
            mass += m_end * outer
            stiffness += m_end * q_end * outer
    z = _constraint_space(ends, degree)
    stiffness = z.T @ stiffness @ z
    mass = z.T @ mass @ z
    size = stiffness.shape[0]
    if n_modes > size:
        raise ValueError(f"{n_modes} modes requested from a trial space of size {size}")
    # shift: K >= q_min M as quadratic forms, so K + sigma M > 0 for sigma > -q_min
    q_min = min(float(np.min(q)), ends.root_stiffness, ends.tip_stiffness)
    sigma = max(0.0, -q_min) + (np.pi / length) ** 2 * float(np.mean(p)) / rho
    shifted = stiffness + sigma * mass
    mu, vectors = eigh(mass, 0.5 * (shifted + shifted.T), subset_by_index=[size - n_modes,
                                                                           size - 1])
    order = np.argsort(-mu)
    omega_squared = 1.0 / mu[order] - sigma
    return omega_squared, z @ vectors[:, order]


def _shapes(coefficients: np.ndarray, degree: int, s: np.ndarray, length: float) -> np.ndarray:
    phi, _ = _basis(2.0 * s / length - 1.0, degree)
    _, dphi0 = _basis(np.array([-1.0]), degree)
    shapes = (phi @ coefficients).T
    slopes = (dphi0 @ coefficients)[0] * 2.0 / length
    for i, w in enumerate(shapes):
        peak = np.max(np.abs(w))
        sign = np.sign(slopes[i]) if abs(slopes[i]) * length > 1e-8 * peak else np.sign(w[0])
        if sign == 0.0:
            sign = np.sign(w[np.argmax(np.abs(w) > 1e-3 * peak)])
        shapes[i] = sign * w / peak
    return shapes


def continuum_modes(tether: Tether, tension_model: TensionModel, plane: str, n_modes: int,
                    n_points: int = 201, degree: int | None = None,
                    equilibrium_state: Equilibrium | None = None) -> ContinuumModes:
    """Lowest transverse modes of one plane of the stretched continuum tether.

    Parameters
    ----------
    tether : Tether
        ``bending_stiffness`` must be 0 (a string).
    tension_model : UniformTension | RotatingTension | GravityGradientTension
    plane : {"in_plane", "out_of_plane"}
    n_modes : int
        Number of modes (rigid-body modes included) [-].
    n_points : int
        Stations of the mode shapes, uniform on [0, L] [-].
    degree : int or None
        Polynomial degree of the trial space; None: raised until the requested
        eigenvalues agree to 1e-13 between two degrees.
    equilibrium_state : Equilibrium or None
        A precomputed :func:`fem_tether.tension.equilibrium` (None: computed here).

    Returns
    -------
    ContinuumModes

    Raises
    ------
    SlackTetherError
        From the equilibrium.
    SolveError
        A negative eigenvalue (static instability).
    ConvergenceError
        The adaptive degree did not settle.
    """
    if plane not in _PLANES:
        raise ValueError(f"unknown plane {plane!r}; expected one of {list(_PLANES)}")
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1, got {n_modes}")
    if tether.bending_stiffness != 0.0:
        raise ValueError("continuum_modes models a string: bending_stiffness must be 0, got "
                         f"{tether.bending_stiffness} N m^2")
    eq = equilibrium(tether, tension_model) if equilibrium_state is None else equilibrium_state
    ends = _ends(tension_model, eq, plane)

    def q_of_s(s):
        return transverse_stiffness(tension_model, eq.rate, eq.position_at(s)).for_plane(plane)

    # the first string eigenvalue scale: a floor of "largest reported omega^2" for
    # the agreement and rigid-mode tests when only rigid modes are asked for
    p_mean = float(np.mean(eq.tension / (1.0 + eq.tension / tether.axial_stiffness)))
    natural = (np.pi / tether.length) ** 2 * p_mean / tether.mass_per_length

    if degree is not None:
        omega_squared, coefficients = _solve_degree(tether, eq, q_of_s, ends, n_modes, degree)
    else:
        degree = max(24, 2 * n_modes + 16)
        previous, _ = _solve_degree(tether, eq, q_of_s, ends, n_modes, degree)
        last_change = np.inf
        while True:
            finer = degree + max(16, degree // 2)
            omega_squared, coefficients = _solve_degree(tether, eq, q_of_s, ends, n_modes,
                                                        finer)
            degree = finer
            scale = max(float(np.max(np.abs(omega_squared))), natural)
            # rigid modes (omega^2 ~ 0 at both degrees) are settled by definition
            flexible = (np.abs(omega_squared) >= _RIGID * scale) | (
                np.abs(previous) >= _RIGID * scale)
            change = float(np.max(np.abs(omega_squared - previous)
                                  / np.maximum(np.abs(omega_squared), 1e-4 * scale),
                                  where=flexible, initial=0.0))
            if change <= _AGREEMENT:
                break
            if change < _ROUND_OFF and change > 0.5 * last_change:
                break                      # stagnating at the round-off floor
            if degree > _MAX_DEGREE:
                raise ConvergenceError(
                    f"continuum modes not converged at degree {degree}: largest relative "
                    f"change {change:.3g} between the last two degrees")
            previous, last_change = omega_squared, change
    scale = max(float(np.max(np.abs(omega_squared))), natural)
    rigid = np.abs(omega_squared) < _RIGID * scale
    if np.any(omega_squared[~rigid] < 0.0):
        raise SolveError(
            f"continuum {plane} problem is statically unstable: omega^2 = "
            f"{omega_squared[~rigid].min():.6g} 1/s^2 < 0")
    omega = np.where(rigid, 0.0, np.sqrt(np.abs(omega_squared)))
    s = np.linspace(0.0, tether.length, n_points)
    return ContinuumModes(omega=omega, omega_squared=omega_squared, s=s,
                          shapes=_shapes(coefficients, degree, s, tether.length), plane=plane,
                          degree=degree)
