"""Spectral solution of the continuum eigenproblems (independent of the FEM).

Nothing here imports ``fem_tether.fem``: the equations are derived below, discretised by
global polynomials (Legendre-Galerkin) and solved with their own eigen formulation; the
equilibrium comes from ``fem_tether.tension`` (Chebyshev integration of the body force),
the body-force gradients from ``fem_tether.loads``.

Transverse modes, one plane
---------------------------
About the stretched straight equilibrium (``fem_tether.tension``) each transverse plane
obeys (contract, mechanics conventions)

    (EI w'')'' - (p w')' + rho q(s) w = rho omega^2 w,   p = T / (1 + T/EA),  s in [0, L],

with q the transverse body-force stiffness of ``fem_tether.loads`` (EI = 0: a string).
Boundary conditions, from the force balance of each end:

- ``fixed`` end: w = 0 (both ends of ``uniform``/``fixed`` and ``gravity_gradient``,
  the pinned inner end of ``rotating``, and its tip when ``fixed``);
- ``rotating`` + ``free`` tip with end mass M_E (pulled back by the tether's
  transverse force -p w', loaded by the body force -M_E q w):
  p(L) w'(L) = M_E (omega^2 - q(L)) w(L); for M_E = 0 the tension vanishes at the
  tip and the condition becomes boundedness (a singular, Legendre-type end);
- ``uniform`` + ``free``: end mass m at each end, dead load T along the undeformed
  axis (no transverse component): p w'(0) = -m omega^2 w(0), p w'(L) = m omega^2 w(L);
- with EI > 0 every end is moment-free (w'' = 0, contract) and the shear force
  -(EI w'')' joins p w' in the end balances.

Coriolis-coupled in-plane problem (rotating and orbiting tethers)
-----------------------------------------------------------------
Derivation. In the frame rotating at Omega about z (the spin axis, or the orbit normal)
the tether point s is at r(s, t) = (x0(s) + u, w) (x0 the stretched equilibrium radius,
u axial, w in-plane transverse). Per unstretched length, rho (r_tt + 2 Omega z x r_t) =
(T t)' + rho b(r), with z x (v_x, v_y) = (-v_y, v_x), t = r'/|r'| and b the body force
per unit mass (centrifugal Omega^2 (x, y), plus gravity -GM r/|r|^3 when orbiting).
Linearised about (x0, 0): T = EA (|r'| - 1) gives dT = EA u' and dt = (0, w'/x0'),
x0' = 1 + T/EA, so d(T t) = ((EA u')', (p w')'); b(x0 + u, w) = b(x0, 0) + (a'(x0) u,
-q w), with a'(x) = d/dx of the axial body force (``loads.axial_body_acceleration_
gradient``: Omega^2, or Omega^2 + 2 GM/r^3) and q as above (b_xy = 0 on the axis by
symmetry). Hence

    rho (u_tt - 2 Omega w_t) = (EA u')' + rho a'(x0) u,
    rho (w_tt + 2 Omega u_t) = (p w')' - (EI w'')'' - rho q w,

with u(0) = 0 (the root is held in every direction) and, at a tip body of mass M that
is free axially (always: the rotating tip and the upper mass M_2),
M (u_tt - 2 Omega w_t) = -EA u'(L) + M a'(x0(L)) u(L); its transverse condition is
w(L) = 0 when held, else M (w_tt + 2 Omega u_t) = -p w'(L) - M q(L) w(L). The weak form
with (x = [u; w]) e^{i omega t} is

    (-omega^2 M + i omega G + K) x = 0,   G = 2 Omega [[0, -C], [C^T, 0]],

    M = diag(int rho u v + M u_L v_L,  int rho w v + M w_L v_L),
    C = int rho u w + M u_L w_L (the tip term only when the tip moves transversely),
    K = diag(int EA u' v' - int rho a' u v - M a'_L u_L v_L,
             int p w' v' + EI w'' v'' + rho q w v + M q_L w_L v_L).

Checks of the derivation (tests/test_continuum.py): Omega -> 0 and EA -> inf give the
uncoupled transverse problem, the latter with the shift of the axial DOFs condensed,
omega^2 -> omega^2 (1 - 4 Omega^2 int (int_s^L rho w)^2 ds / (EA int rho w^2)) to first
order in 1/EA (fixed tip); the free tip keeps its rigid swing omega = 0 (w = x0(s), u = 0
solves K x = 0 exactly).

Method
------
Legendre-Galerkin (Ritz) on the weak forms, which contain all the end conditions above
as natural conditions. The trial space is the polynomials of degree N in a coordinate
xi in [-1, 1]: for EI = 0 spanned by a constant and integrated Legendre polynomials
whose derivatives are orthonormal, for EI > 0 by 1, 1 + xi and twice-integrated
Legendre polynomials whose second derivatives are orthonormal (well conditioned
stiffness matrices), restricted to w = 0 at held ends. Where an end carries a tension
boundary layer of length l = T_end/|T'(end)| << L (a light end body under a heavy
tether), s(xi) is the square-root map of that end, L - s + l ~ (sqrt(l) + c (1 - xi))^2:
the modes behave like J_0(k sqrt(L - s + l)) there, entire in sqrt(L - s + l), so
the polynomials converge at a rate independent of l (EI = 0; with bending the map is
linear). Integrals by Gauss-Legendre quadrature. The symmetric problem is solved in
inverted, shifted form M x = mu (K + sigma M) x, mu = 1/(omega^2 + sigma); the
gyroscopic one as the Hermitian-definite pencil [[-iG, M], [M, 0]] z = (1/omega)
diag(K, M) z (z = [x; omega x]), whose largest |1/omega| are the lowest modes, so their
relative accuracy does not suffer from the spread of the discrete spectrum; a rigid
swing (K singular) is deflated first (its Jordan chain and the B-orthogonal complement).
The degree is raised until the requested eigenvalues agree between two degrees to 1e-12
(or stop changing at the round-off floor).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre
from scipy.linalg import eigh, null_space
from scipy.special import roots_legendre

from fem_tether import loads
from fem_tether.errors import ConvergenceError, SolveError
from fem_tether.loads import (
    axial_body_acceleration,
    axial_body_acceleration_gradient,
    transverse_stiffness,
)
from fem_tether.model import TensionModel, Tether
from fem_tether.tension import Equilibrium, equilibrium

__all__ = ["ContinuumModes", "CoriolisModes", "continuum_coriolis_modes", "continuum_modes"]

_PLANES = ("in_plane", "out_of_plane")
_RIGID = 1e-8  # contract: |omega^2| < 1e-8 of the largest reported is rigid
_AGREEMENT = 1e-12  # adaptive degree: successive degrees agree to this ...
_ROUND_OFF = 1e-11  # ... or stop changing (round-off floor) below this
_MAX_DEGREE = 1024
_EPS = float(np.finfo(float).eps)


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
    change : float [-]
        Largest relative change of the omega^2 between the last two degrees (the
        solver's own error estimate; 0 when ``degree`` was given).
    """

    omega: np.ndarray
    omega_squared: np.ndarray
    s: np.ndarray
    shapes: np.ndarray
    plane: str
    degree: int
    change: float = 0.0


@dataclass(frozen=True)
class CoriolisModes:
    """Transverse modes of the Coriolis-coupled in-plane continuum problem.

    Attributes
    ----------
    omega : ndarray [rad/s]
        Ascending, the transverse modes only (kinetic energy mostly transverse; the
        axial modes are left out as in the contract); rigid modes exactly 0.
    degree : int
    change : float [-]
        Largest relative change of omega between the last two degrees.
    """

    omega: np.ndarray
    degree: int
    change: float = 0.0


@dataclass(frozen=True)
class _Ends:
    """Which ends are held and which masses (with their body-force stiffness) move."""

    fixed_root: bool
    fixed_tip: bool
    root_mass: float
    tip_mass: float
    root_stiffness: float  # q at the root [1/s^2]
    tip_stiffness: float


def _ends(tension_model: TensionModel, eq: Equilibrium, plane: str) -> _Ends:
    """Held ends and moving end masses from ``fem_tether.loads.ends``; a free end's mass
    carries the field's transverse stiffness q at its position."""
    ends = loads.ends(tension_model)

    def q_at(index: int, held: bool) -> float:
        if held:
            return 0.0
        return float(
            transverse_stiffness(tension_model, eq.rate, eq.position[index]).for_plane(plane)
        )

    return _Ends(
        ends.root_held,
        ends.tip_held,
        0.0 if ends.root_held else float(ends.root_mass),
        0.0 if ends.tip_held else float(ends.tip_mass),
        q_at(0, ends.root_held),
        q_at(-1, ends.tip_held),
    )


def _tip_body(tension_model: TensionModel) -> float:
    """Mass of the body at the tip that moves axially [kg] (rotating M_E, orbiting M_2)."""
    if not loads.has_body_force(tension_model):
        raise TypeError("the Coriolis problem is defined for rotating and orbiting tethers")
    return float(loads.ends(tension_model).tip_mass)


@lru_cache(maxsize=16)
def _gauss_legendre(n: int):
    """Gauss-Legendre nodes and weights on [-1, 1] (read-only, cached)."""
    nodes, weights = roots_legendre(n)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


# --------------------------------------------------------------------------- trial spaces
def _basis(xi: np.ndarray, degree: int):
    """Constant and derivative-orthonormal integrated Legendre polynomials at ``xi``.

    Returns (values, d/dxi), each of shape (len(xi), degree + 1); column 0 is the
    constant, column k + 1 is I_k = sqrt((2k+1)/2) int_{-1}^xi P_k, k = 0..degree-1.
    """
    p = legendre.legvander(xi, degree)  # P_0 .. P_degree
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


def _beam_basis(xi: np.ndarray, degree: int):
    """1, 1 + xi and twice-integrated Legendre polynomials (second derivatives orthonormal).

    Returns (values, d/dxi, d^2/dxi^2), each (len(xi), degree + 1): columns 0, 1 are 1 and
    1 + xi; column k + 2 is J_k with J_k'' = sqrt((2k+1)/2) P_k, J_k(-1) = J_k'(-1) = 0,
    k = 0..degree-2 (J_k' = I_k of :func:`_basis`; int_{-1}^xi P_m = (P_{m+1} - P_{m-1})/
    (2m + 1), m >= 1).
    """
    p = legendre.legvander(xi, degree)
    values = np.zeros((len(xi), degree + 1))
    first = np.zeros_like(values)
    second = np.zeros_like(values)
    values[:, 0] = 1.0
    values[:, 1] = xi + 1.0
    first[:, 1] = 1.0
    for k in range(degree - 1):
        norm = np.sqrt((2 * k + 1) / 2.0)
        second[:, k + 2] = norm * p[:, k]
        if k == 0:
            first[:, 2] = norm * (xi + 1.0)
            values[:, 2] = norm * 0.5 * (xi + 1.0) ** 2
            continue
        first[:, k + 2] = norm * (p[:, k + 1] - p[:, k - 1]) / (2 * k + 1)
        upper = (p[:, k + 2] - p[:, k]) / (2 * k + 3)
        lower = (p[:, k] - p[:, k - 2]) / (2 * k - 1) if k >= 2 else (xi + 1.0)
        values[:, k + 2] = norm * (upper - lower) / (2 * k + 1)
    return values, first, second


# --------------------------------------------------------------------------- coordinate map
@dataclass(frozen=True)
class _Map:
    """s(xi) on [-1, 1] -> [0, L] and its derivatives (callables of xi)."""

    length: float
    position: Callable[[np.ndarray], np.ndarray]
    jacobian: Callable[[np.ndarray], np.ndarray]
    curvature: Callable[[np.ndarray], np.ndarray]
    #: polynomial degree of s(xi) (1 linear, 2 one square-root end, 4 both)
    order: int = 1


def _one_sided(ratio: float):
    """g(u) on [0, 1] -> [0, 1] clustering at u = 1 for a layer l = ratio L at s = L.

    1 + ratio - g = (1 + ratio)(a + (1 - a)(1 - u))^2, a = sqrt(ratio/(1 + ratio)):
    g(0) = 0, g(1) = 1, near u = 1 it is the square-root coordinate of the layer."""
    a = np.sqrt(ratio / (1.0 + ratio))
    scale = 1.0 + ratio

    def g(u):
        return scale * (1.0 - (a + (1.0 - a) * (1.0 - u)) ** 2)

    def dg(u):
        return 2.0 * scale * (1.0 - a) * (a + (1.0 - a) * (1.0 - u))

    def ddg(u):
        return -2.0 * scale * (1.0 - a) ** 2 + 0.0 * u

    return g, dg, ddg


def _coordinate_map(length: float, root_layer: float | None, tip_layer: float | None) -> _Map:
    """Linear map, or the square-root map of each end with a thin layer (l < L)."""

    def identity(u):
        return u

    def one(u):
        return np.ones_like(u)

    def zero(u):
        return np.zeros_like(u)

    tip = _one_sided(tip_layer / length) if tip_layer is not None else (identity, one, zero)
    if root_layer is not None:
        gr, dgr, ddgr = _one_sided(root_layer / length)
        root = (lambda u: 1.0 - gr(1.0 - u), lambda u: dgr(1.0 - u), lambda u: -ddgr(1.0 - u))
    else:
        root = (identity, one, zero)

    def position(xi):
        return length * tip[0](root[0](0.5 * (xi + 1.0)))

    def jacobian(xi):
        u = 0.5 * (xi + 1.0)
        return 0.5 * length * tip[1](root[0](u)) * root[1](u)

    def curvature(xi):
        u = 0.5 * (xi + 1.0)
        v = root[0](u)
        return 0.25 * length * (tip[2](v) * root[1](u) ** 2 + tip[1](v) * root[2](u))

    order = (2 if tip_layer is not None else 1) * (2 if root_layer is not None else 1)
    return _Map(length, position, jacobian, curvature, order)


def _layers(
    tether: Tether, tension_model: TensionModel, eq: Equilibrium
) -> tuple[float | None, float | None]:
    """Tension boundary-layer lengths T_end/|T'(end)| [m] at root and tip, where < L.

    T' = -rho a(x) (the axial body force); a string only (with bending: None, None)."""
    if tether.bending_stiffness > 0.0 or not loads.has_body_force(tension_model):
        return None, None
    rho, length = tether.mass_per_length, tether.length
    out = []
    for index in (0, -1):
        slope = rho * abs(
            float(axial_body_acceleration(tension_model, eq.rate, eq.position[index]))
        )
        tension = max(float(eq.tension[index]), 0.0)
        layer = tension / slope if slope > 0.0 else np.inf
        out.append(layer if layer < length else None)
    return out[0], out[1]


# --------------------------------------------------------------------------- assembly
@dataclass(frozen=True)
class _Grid:
    """Quadrature points of a degree, with the basis differentiated in s."""

    weights: np.ndarray  # int f ds ~ sum weights f (Jacobian included) [m]
    s: np.ndarray  # [m]
    phi: np.ndarray  # w basis values
    dphi: np.ndarray  # d/ds [1/m]
    ddphi: np.ndarray | None  # d^2/ds^2 [1/m^2] (EI > 0)
    ends: np.ndarray  # basis values at s = 0, L (2, size)
    psi: np.ndarray  # axial basis (integrated Legendre) values
    dpsi: np.ndarray  # d/ds
    psi_ends: np.ndarray


def _grid(mapping: _Map, degree: int, bending: bool, axial: bool = False) -> _Grid:
    """``axial``: also integrate the axial basis (polynomials in s, of degree
    ``mapping.order`` x degree in xi) exactly, products with the w basis included."""
    points = degree + 64 if not axial else (mapping.order + 1) * degree // 2 + 64
    xg, wg = _gauss_legendre(points)
    jac = mapping.jacobian(xg)
    s = mapping.position(xg)
    # the axial field has no tension boundary layer: its basis is polynomial in s itself
    psi, dpsi_dx = _basis(2.0 * s / mapping.length - 1.0, degree)
    psi_ends, _ = _basis(np.array([-1.0, 1.0]), degree)
    if bending:
        phi, d1, d2 = _beam_basis(xg, degree)
        ends, _, _ = _beam_basis(np.array([-1.0, 1.0]), degree)
        curv = mapping.curvature(xg)
        dphi = d1 / jac[:, None]
        ddphi = (d2 - dphi * curv[:, None]) / jac[:, None] ** 2
    else:
        phi, d1 = _basis(xg, degree)
        ends = psi_ends
        dphi = d1 / jac[:, None]
        ddphi = None
    return _Grid(wg * jac, s, phi, dphi, ddphi, ends, psi, dpsi_dx * 2.0 / mapping.length, psi_ends)


def _transverse_matrices(tether: Tether, eq: Equilibrium, q_of_s, ends: _Ends, grid: _Grid):
    """Stiffness and mass of one transverse plane on the full trial space."""
    rho, ea, ei = tether.mass_per_length, tether.axial_stiffness, tether.bending_stiffness
    tension = eq.tension_at(grid.s)
    p = tension / (1.0 + tension / ea)
    q = q_of_s(grid.s)
    w = grid.weights
    stiffness = (grid.dphi.T * (w * p)) @ grid.dphi + (grid.phi.T * (w * rho * q)) @ grid.phi
    if grid.ddphi is not None:
        stiffness += ei * (grid.ddphi.T * w) @ grid.ddphi
    mass = (grid.phi.T * (w * rho)) @ grid.phi
    for index, m_end, q_end in (
        (0, ends.root_mass, ends.root_stiffness),
        (1, ends.tip_mass, ends.tip_stiffness),
    ):
        if m_end:
            outer = np.outer(grid.ends[index], grid.ends[index])
            mass += m_end * outer
            stiffness += m_end * q_end * outer
    return 0.5 * (stiffness + stiffness.T), 0.5 * (mass + mass.T), float(np.min(q))


def _constraint_space(at_ends: np.ndarray, held: tuple[bool, bool]) -> np.ndarray:
    """Orthonormal coefficient basis of the trial functions vanishing at the held ends."""
    rows = [at_ends[i] for i, h in enumerate(held) if h]
    if not rows:
        return np.eye(at_ends.shape[1])
    return null_space(np.array(rows))


def _solve_degree(
    tether: Tether, eq: Equilibrium, q_of_s, ends: _Ends, n_modes: int, degree: int, mapping: _Map
):
    grid = _grid(mapping, degree, tether.bending_stiffness > 0.0)
    stiffness, mass, q_min = _transverse_matrices(tether, eq, q_of_s, ends, grid)
    z = _constraint_space(grid.ends, (ends.fixed_root, ends.fixed_tip))
    stiffness = z.T @ stiffness @ z
    mass = z.T @ mass @ z
    size = stiffness.shape[0]
    if n_modes > size:
        raise ValueError(f"{n_modes} modes requested from a trial space of size {size}")
    # shift: K >= q_min M as quadratic forms, so K + sigma M > 0 for sigma > -q_min
    q_min = min(q_min, ends.root_stiffness, ends.tip_stiffness)
    p_mean = float(np.mean(eq.tension / (1.0 + eq.tension / tether.axial_stiffness)))
    floor = max(0.0, -q_min)
    sigma = floor + (np.pi / tether.length) ** 2 * p_mean / tether.mass_per_length

    def shifted_solve(shift):
        shifted = stiffness + shift * mass
        mu, vectors = eigh(
            mass, 0.5 * (shifted + shifted.T), subset_by_index=[size - n_modes, size - 1]
        )
        order = np.argsort(-mu)
        return 1.0 / mu[order] - shift, vectors[:, order]

    omega_squared, vectors = shifted_solve(sigma)
    # omega^2 = 1/mu - sigma loses digits for a mode far below sigma (heavy end bodies
    # swinging against the string, relative error eps sigma/omega^2): such modes are
    # taken from a second solve shifted to the lowest of them
    scale = np.max(np.abs(omega_squared))
    low = (omega_squared > _RIGID * scale) & (omega_squared < 0.0625 * (sigma - floor))
    if np.any(low):
        again, vectors_again = shifted_solve(floor + float(np.min(omega_squared[low])))
        omega_squared = np.where(low, again, omega_squared)
        vectors = np.where(low[None, :], vectors_again, vectors)
    return omega_squared, z @ vectors


def _inverse_map(mapping: _Map, s: np.ndarray) -> np.ndarray:
    """xi in [-1, 1] with s(xi) = s at every station ``s`` [m], all stations at once.

    The map is increasing (positive jacobian), so each root is bracketed by [-1, 1];
    Newton steps that leave the current bracket are replaced by bisection (the
    safeguarded Newton of Numerical Recipes' rtsafe, vectorised), to |step| <= 1e-15 +
    4 eps |xi| (the tolerances of the per-station brentq this replaces). Stations at or
    beyond the ends map to -1 and 1.
    """
    length = mapping.length
    lo = np.full(s.shape, -1.0)
    hi = np.full(s.shape, 1.0)
    xi = np.clip(2.0 * s / length - 1.0, -1.0, 1.0)
    inside = (s > 0.0) & (s < length)
    for _ in range(200):
        residual = mapping.position(xi) - s
        below = residual < 0.0
        lo = np.where(below, xi, lo)
        hi = np.where(below, hi, xi)
        with np.errstate(divide="ignore", invalid="ignore"):  # s'(xi) = 0 at a layer's end
            newton = xi - residual / mapping.jacobian(xi)
        bisect = ~((newton >= lo) & (newton <= hi))  # also where newton is not finite
        step = np.where(bisect, 0.5 * (lo + hi), newton) - xi
        step = np.where(inside & (residual != 0.0), step, 0.0)
        xi = xi + step
        if np.all(np.abs(step) <= 1e-15 + 4 * _EPS * np.abs(xi)):
            break
    else:  # pragma: no cover - a monotone map converges in a few steps
        raise ConvergenceError("continuum: the coordinate map could not be inverted")
    return np.where(s <= 0.0, -1.0, np.where(s >= length, 1.0, xi))


def _shapes(
    coefficients: np.ndarray, degree: int, s: np.ndarray, mapping: _Map, bending: bool
) -> np.ndarray:
    """Sampled, normalised shapes at material stations ``s`` (inverting the map)."""
    length = mapping.length
    xi = _inverse_map(mapping, np.asarray(s, dtype=float))
    if bending:
        phi, dphi_dxi, _ = _beam_basis(xi, degree)
        _, d0, _ = _beam_basis(np.array([-1.0]), degree)
    else:
        phi, _ = _basis(xi, degree)
        _, d0 = _basis(np.array([-1.0]), degree)
    shapes = (phi @ coefficients).T
    slopes = (d0 @ coefficients)[0] / float(mapping.jacobian(np.array([-1.0]))[0])
    for i, w in enumerate(shapes):
        peak = np.max(np.abs(w))
        sign = np.sign(slopes[i]) if abs(slopes[i]) * length > 1e-8 * peak else np.sign(w[0])
        if sign == 0.0:
            sign = np.sign(w[np.argmax(np.abs(w) > 1e-3 * peak)])
        shapes[i] = sign * w / peak
    return shapes


def error_bound(change: float) -> float:
    """The stated relative error of converged eigenvalues, from their last ``change`` [-].

    The adaptive degree stops when two degrees agree to ``_AGREEMENT`` (1e-12) or stop
    changing below ``_ROUND_OFF`` (1e-11); the change itself is then round-off noise, so
    the bound is that stopping level, not the noisy change (a tolerance built on the
    noise would move with the machine's rounding). A larger change is returned as is.
    """
    if change <= _AGREEMENT:
        return _AGREEMENT
    if change < _ROUND_OFF:
        return _ROUND_OFF
    return float(change)


def _relative_change(new: np.ndarray, old: np.ndarray, scale: float) -> float:
    """Largest relative change of the flexible entries (rigid ones settle by definition)."""
    flexible = (np.abs(new) >= _RIGID * scale) | (np.abs(old) >= _RIGID * scale)
    return float(
        np.max(
            np.abs(new - old) / np.maximum(np.abs(new), 1e-4 * scale), where=flexible, initial=0.0
        )
    )


def _adaptive(solve, n_modes: int, natural: float, what: str, degree: int | None):
    """Raise the degree until the eigenvalues settle; returns (values, extra, degree, change)."""
    if degree is not None:
        values, extra = solve(degree)
        return values, extra, degree, 0.0
    degree = max(24, 2 * n_modes + 16)
    previous, _ = solve(degree)
    last_change = np.inf
    while True:
        finer = degree + max(16, degree // 2)
        values, extra = solve(finer)
        degree = finer
        scale = max(float(np.max(np.abs(values))), natural)
        change = _relative_change(values, previous, scale)
        if change <= _AGREEMENT:
            return values, extra, degree, change
        if change < _ROUND_OFF and change > 0.5 * last_change:
            return values, extra, degree, change  # stagnating at the round-off floor
        if degree > _MAX_DEGREE:
            raise ConvergenceError(
                f"{what} not converged at degree {degree}: largest relative change "
                f"{change:.3g} between the last two degrees"
            )
        previous, last_change = values, change


def continuum_modes(
    tether: Tether,
    tension_model: TensionModel,
    plane: str,
    n_modes: int,
    n_points: int = 201,
    degree: int | None = None,
    equilibrium_state: Equilibrium | None = None,
) -> ContinuumModes:
    """Lowest transverse modes of one plane of the stretched continuum tether.

    Parameters
    ----------
    tether : Tether
        A string (EI = 0) or, with ``bending_stiffness`` > 0, a tensioned beam with
        moment-free ends.
    tension_model : UniformTension | RotatingTension | GravityGradientTension
    plane : {"in_plane", "out_of_plane"}
    n_modes : int
        Number of modes (rigid-body modes included) [-].
    n_points : int
        Stations of the mode shapes, uniform on [0, L] [-].
    degree : int or None
        Polynomial degree of the trial space; None: raised until the requested
        eigenvalues agree to 1e-12 between two degrees.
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
    eq = equilibrium(tether, tension_model) if equilibrium_state is None else equilibrium_state
    ends = _ends(tension_model, eq, plane)
    mapping = _coordinate_map(tether.length, *_layers(tether, tension_model, eq))
    bending = tether.bending_stiffness > 0.0

    def q_of_s(s):
        return transverse_stiffness(tension_model, eq.rate, eq.position_at(s)).for_plane(plane)

    natural = _natural_scale(tether, eq)

    def solve(n):
        return _solve_degree(tether, eq, q_of_s, ends, n_modes, n, mapping)

    omega_squared, coefficients, degree, change = _adaptive(
        solve, n_modes, natural, f"continuum {plane} modes", degree
    )
    scale = max(float(np.max(np.abs(omega_squared))), natural)
    rigid = np.abs(omega_squared) < _RIGID * scale
    if np.any(omega_squared[~rigid] < 0.0):
        raise SolveError(
            f"continuum {plane} problem is statically unstable: omega^2 = "
            f"{omega_squared[~rigid].min():.6g} 1/s^2 < 0"
        )
    omega = np.where(rigid, 0.0, np.sqrt(np.abs(omega_squared)))
    s = np.linspace(0.0, tether.length, n_points)
    return ContinuumModes(
        omega=omega,
        omega_squared=omega_squared,
        s=s,
        shapes=_shapes(coefficients, degree, s, mapping, bending),
        plane=plane,
        degree=degree,
        change=change,
    )


def _natural_scale(tether: Tether, eq: Equilibrium) -> float:
    """The first string eigenvalue scale (pi/L)^2 mean(p)/rho [1/s^2]: a floor of "largest
    reported omega^2" for the agreement and rigid-mode tests when only rigid modes are
    asked for."""
    p_mean = float(np.mean(eq.tension / (1.0 + eq.tension / tether.axial_stiffness)))
    return (np.pi / tether.length) ** 2 * p_mean / tether.mass_per_length


# --------------------------------------------------------------------------- Coriolis problem
def _coriolis_matrices(tether: Tether, tension_model: TensionModel, eq: Equilibrium, grid: _Grid):
    """(M, G/(2 Omega) = [[0, -C], [C^T, 0]] parts, K) on the constrained trial spaces.

    Returns mass, coupling C, stiffness as full (axial + transverse) matrices and the
    number of axial unknowns."""
    rho, ea = tether.mass_per_length, tether.axial_stiffness
    ends = _ends(tension_model, eq, "in_plane")
    tip_mass = _tip_body(tension_model)
    w = grid.weights

    def q_of_s(s):
        return transverse_stiffness(tension_model, eq.rate, eq.position_at(s)).in_plane

    k_ww, m_ww, _ = _transverse_matrices(tether, eq, q_of_s, ends, grid)
    gradient = axial_body_acceleration_gradient(tension_model, eq.rate, eq.position_at(grid.s))
    gradient_tip = float(axial_body_acceleration_gradient(tension_model, eq.rate, eq.position[-1]))
    k_aa = ea * (grid.dpsi.T * w) @ grid.dpsi - (grid.psi.T * (w * rho * gradient)) @ grid.psi
    m_aa = (grid.psi.T * (w * rho)) @ grid.psi
    tip_axial = grid.psi_ends[1]
    k_aa -= tip_mass * gradient_tip * np.outer(tip_axial, tip_axial)
    m_aa += tip_mass * np.outer(tip_axial, tip_axial)
    coupling = (grid.psi.T * (w * rho)) @ grid.phi
    if not ends.fixed_tip:
        coupling += tip_mass * np.outer(tip_axial, grid.ends[1])
    za = _constraint_space(grid.psi_ends, (True, False))  # u(0) = 0
    zw = _constraint_space(grid.ends, (ends.fixed_root, ends.fixed_tip))
    k_aa, m_aa = za.T @ k_aa @ za, za.T @ m_aa @ za
    k_ww, m_ww = zw.T @ k_ww @ zw, zw.T @ m_ww @ zw
    coupling = za.T @ coupling @ zw
    na, nw = k_aa.shape[0], k_ww.shape[0]
    mass = np.block([[m_aa, np.zeros((na, nw))], [np.zeros((nw, na)), m_ww]])
    stiffness = np.block([[k_aa, np.zeros((na, nw))], [np.zeros((nw, na)), k_ww]])
    gyro = np.block([[np.zeros((na, na)), -coupling], [coupling.T, np.zeros((nw, nw))]])
    return 0.5 * (mass + mass.T), gyro, 0.5 * (stiffness + stiffness.T), na


def _pencil_modes(
    mass: np.ndarray,
    gyroscopic: np.ndarray,
    stiffness: np.ndarray,
    count: int,
    rigid: int,
    n_axial: int,
):
    """Lowest ``count`` frequencies omega >= 0 and displacement vectors of
    M x'' + G x' + K x = 0, by the Hermitian-definite pencil of the module docstring.

    x = [u; w] with ``n_axial`` axial unknowns; M, K block diagonal. ``rigid``: number of
    rigid modes to deflate first (null vectors of the transverse K; the axial K is
    definite); each is listed once as omega = 0 (vector: the null vector). Deflation:
    with z0 = [x0; 0] (K x0 = 0) and its Jordan chain z1 = [x1; x0], A z1 = B z0
    (x1 = -i K^+ G x0, axial only), the other eigenvectors are B-orthogonal to both; the
    two conditions are solved for one transverse entry each (of y_w and of x_w, where
    their coefficients are O(M x0)), so the stiff axial K is never mixed into the rest.
    """
    n = mass.shape[0]
    a_mat = np.block([[stiffness, np.zeros((n, n))], [np.zeros((n, n)), mass]]).astype(complex)
    b_mat = np.block([[-1j * gyroscopic, mass], [mass, np.zeros((n, n))]])
    rigid_vectors = []
    transform = None
    if rigid:
        na = n_axial
        k_ww, m_ww = stiffness[na:, na:], mass[na:, na:]
        values, vectors = eigh(k_ww, m_ww)
        order = np.argsort(np.abs(values))[:rigid]
        rows, pivots = [], []
        for j in order:
            x0 = np.zeros(n, dtype=complex)
            x0[na:] = vectors[:, j]
            rhs = -1j * gyroscopic @ x0  # axial entries only
            x1 = np.zeros(n, dtype=complex)
            x1[:na] = np.linalg.solve(stiffness[:na, :na], rhs[:na])
            z0 = np.concatenate([x0, np.zeros(n)])
            z1 = np.concatenate([x1, x0])
            rows += [z0.conj() @ b_mat, z1.conj() @ b_mat]
            rigid_vectors.append(x0)
        rows = np.array(rows)
        # one pivot per condition where its row is O(M w0): the transverse velocity block
        # y_w for z0, the transverse displacement block x_w for z1 (never the axial
        # displacements, whose rows of A hold the stiff axial K)
        for i, (lo, hi) in enumerate([(n + na, 2 * n), (na, n)] * rigid):
            candidates = [k for k in range(lo, hi) if k not in pivots]
            pivots.append(max(candidates, key=lambda k, i=i: abs(rows[i, k])))
        free = np.setdiff1d(np.arange(2 * n), pivots)
        transform = np.zeros((2 * n, free.size), dtype=complex)
        transform[free, np.arange(free.size)] = 1.0
        transform[pivots, :] = -np.linalg.solve(rows[:, pivots], rows[:, free])
        a_mat = transform.conj().T @ a_mat @ transform
        b_mat = transform.conj().T @ b_mat @ transform
    a_mat = 0.5 * (a_mat + a_mat.conj().T)
    b_mat = 0.5 * (b_mat + b_mat.conj().T)
    size = a_mat.shape[0]
    nu, z = eigh(b_mat, a_mat)  # nu = 1/omega, ascending
    take = min(size, 2 * count + 8)
    largest = np.argsort(-np.abs(nu))[:take]
    positive = [i for i in largest if nu[i] > 0.0][:count]
    omega = 1.0 / nu[positive]
    vectors = z[:, positive] if transform is None else transform @ z[:, positive]
    vectors = vectors[:n]
    order = np.argsort(omega)
    omega, vectors = omega[order], vectors[:, order]
    if rigid:
        omega = np.concatenate([np.zeros(rigid), omega])
        vectors = np.concatenate([np.array(rigid_vectors).T, vectors], axis=1)
    return omega, vectors


def _rigid_count(tension_model: TensionModel) -> int:
    """Rigid modes of the in-plane Coriolis problem: a free tip's swing about the pin."""
    ends = loads.ends(tension_model)
    return int(ends.root_held and not ends.tip_held)


def continuum_coriolis_modes(
    tether: Tether,
    tension_model: TensionModel,
    n_modes: int,
    degree: int | None = None,
    equilibrium_state: Equilibrium | None = None,
) -> CoriolisModes:
    """Lowest transverse frequencies of the Coriolis-coupled in-plane continuum problem.

    Parameters
    ----------
    tether : Tether
        EI >= 0.
    tension_model : RotatingTension | GravityGradientTension
    n_modes : int
        Transverse modes (rigid modes included) [-].
    degree : int or None
        Polynomial degree of both trial spaces; None: adaptive (as :func:`continuum_modes`).
    equilibrium_state : Equilibrium or None

    Returns
    -------
    CoriolisModes

    Raises
    ------
    SolveError
        Not enough transverse modes found, or an unstable equilibrium.
    ConvergenceError
    """
    if not loads.has_body_force(tension_model):
        raise ValueError("the Coriolis problem is defined for rotating and orbiting tethers")
    eq = equilibrium(tether, tension_model) if equilibrium_state is None else equilibrium_state
    rate = float(eq.rate)
    mapping = _coordinate_map(tether.length, *_layers(tether, tension_model, eq))
    bending = tether.bending_stiffness > 0.0
    rigid = _rigid_count(tension_model)

    def solve(n):
        grid = _grid(mapping, n, bending, axial=True)
        mass, gyro, stiffness, na = _coriolis_matrices(tether, tension_model, eq, grid)
        count = n_modes + 4
        while True:
            omega, vectors = _pencil_modes(mass, 2.0 * rate * gyro, stiffness, count, rigid, na)
            kinetic = np.real(np.einsum("im,ij,jm->m", vectors.conj(), mass, vectors))
            vt = vectors.copy()
            vt[:na] = 0.0
            transverse = np.real(np.einsum("im,ij,jm->m", vt.conj(), mass, vt))
            keep = transverse > 0.5 * kinetic
            if rigid:
                keep[:rigid] = True
            found = omega[keep]
            if found.size >= n_modes or count >= mass.shape[0]:
                break
            count *= 2
        if found.size < n_modes:
            raise SolveError(
                f"continuum Coriolis problem: only {found.size} transverse modes "
                f"of the {n_modes} asked at degree {n}"
            )
        return found[:n_modes] ** 2, None

    natural = _natural_scale(tether, eq)
    omega_squared, _, degree, change = _adaptive(
        solve, n_modes, natural, "continuum Coriolis modes", degree
    )
    omega = np.sqrt(np.abs(omega_squared))
    scale = max(float(np.max(omega_squared)), natural)
    omega[omega_squared < _RIGID * scale] = 0.0
    return CoriolisModes(omega=omega, degree=degree, change=change)
