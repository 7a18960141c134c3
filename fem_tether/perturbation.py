"""Perturbation theory of the paper's Section II (eqs. 2-22), derived and corrected.

The problem (paper eq. 1, generalised by a transverse body-force stiffness q):

    (T(x) V')' + rho(x) (omega^2 - q(x)) V = 0,    V(0) = V(l) = 0,

with T = T_0 (1 + delta) and rho = rho_0 (1 + eps) (eqs. 2-3). The paper's eq. (1)
is q = -Omega^2 (in plane; out of plane it is q = 0). The reference (gradient-free)
problem has T_0, rho_0 and a constant q_0:

    V_n = sin(n pi x / l)                                               (6)
    omega*_n^2 = T_0 (n pi / l)^2 / rho_0 + q_0                          (7)

so that with q_0 = -Omega^2 and T_0 = M_E l Omega^2 eq. (7) reads
omega*_n^2 = M_E (Omega n pi)^2 / (rho_0 l) - Omega^2 (dimensionally right when read
with rho_0 l in the denominator).

Two normalisations of the frequency change are used, and the paper mixes them:

- eq. (5): omega_n^2 = omega*_n^2 (1 + b_n)                   (``b``)
- the *string eigenvalue* lambda_n = omega_n^2 - q_0 (= omega_n^2 + Omega^2 in plane),
  lambda_n = lambda*_n (1 + beta_n), lambda*_n = T_0 (n pi/l)^2/rho_0   (``beta``)

Eqs. (10b), (15), (20) and (21) as printed are ``beta`` (the Rayleigh quotient of
the string), not the ``b`` of eq. (5); b_n = beta_n lambda*_n / omega*_n^2. Out of
plane (q_0 = 0) the two coincide. Both give the same first-order omega_n^2.

Derivation (Galerkin matrices in the sine basis, exact for the operator):

    K_mn = int T V_m' V_n' dx + int rho q V_m V_n dx,   M_mn = int rho V_m V_n dx
    K = K0 + K1, M = M0 + M1, K0 = diag(rho_0 k_n omega*_n^2), M0 = diag(rho_0 k_n),
    k_n = int V_n^2 dx = l/2                                                      (12)

First order (eqs. 9-10, corrected):

    a_m = (K1_mn - omega*_n^2 M1_mn) / (rho_0 k_m (omega*_n^2 - omega*_m^2))       (10a)
        = [T_0 int (delta V_n')' V_m + rho_0 omega*_n^2 int eps V_n V_m
           - rho_0 int ((1+eps) q - q_0) V_n V_m] / [k_m rho_0 (omega*_m^2 - omega*_n^2)]

    omega*_n^2 b_n = (K1_nn - omega*_n^2 M1_nn) / (rho_0 k_n)                       (10b)

(for q = q_0 = -Omega^2 the eps terms of a_m combine to rho_0 (omega*_n^2 + Omega^2)
int eps V_n V_m, the numerator of the printed eq. 10a;
the printed (10a) has a spurious factor (1 + Omega^2/omega_n^2) in the denominator,
from the wrong index n in eq. (11); the printed (10b) squares [delta V_n'] instead of
differentiating it). Integrals int (delta V_n')' V_m are evaluated in the weak form
-int delta V_n' V_m' (V_m vanishes at both ends), so delta' is never needed.

Second order (beyond the paper), from the first-order a_m:

    rho_0 k_n omega*_n^2 b2_n = sum_{m != n} a_m (K1_nm - omega*_n^2 M1_nm)
                                - omega*_n^2 b_n M1_nn

with omega_n^2 = omega*_n^2 (1 + b_n + b2_n). Third order (the size of the next term,
used only as the error estimate of second order), for eps = 0 (M1 = 0: the standard
symmetric problem D + V, V = K1/(rho_0 k), D = diag(omega*_m^2); Rayleigh-Schroedinger):

    omega*_n^2 b3_n = sum_{m,k != n} a_m V_mk a_k - V_nn sum_{m != n} a_m^2.

Everything is SI; frequencies are circular [rad/s]. No I/O, no plotting.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from fem_tether.errors import SlackTetherError
from fem_tether.loads import transverse_stiffness
from fem_tether.model import (
    GravityGradientTension,
    RotatingTension,
    TensionModel,
    Tether,
)
from fem_tether.tension import RateParameter, orbit_rate_inextensible, rate_parameter

__all__ = [
    "PLANES",
    "ReferenceString",
    "PerturbationProblem",
    "PerturbationSolution",
    "RotatingTensionGradient",
    "GravityGradientTensionGradient",
    "GravityGradientStiffness",
    "CubicTensionGradient",
    "solve_perturbation",
    "galerkin_matrices",
    "ritz_omega_squared",
    "case_problem",
    "profile_problem",
    "rotating_problem",
    "gravity_gradient_problem",
    "gravity_gradient_tension",
    "gravity_gradient_cubic_problem",
    "gravity_gradient_rate_parameter",
    "gravity_gradient_rate",
    "b_from_beta",
    "rotating_beta",
    "rotating_beta_printed",
    "rotating_b",
    "rotating_a",
    "rotating_a_printed",
    "gravity_gradient_beta",
    "gravity_gradient_beta_printed",
    "gravity_gradient_beta_small_rate",
    "gravity_gradient_amplitude_integral",
    "gravity_gradient_amplitude_integral_printed",
    "gravity_gradient_amplitude_integral_magnitude",
    "gravity_gradient_beta_magnitude",
    "gravity_gradient_cubic_magnitude",
    "gravity_gradient_a",
    "percent_change",
    "BENDING_LIMIT",
    "bending_outside_range",
    "bending_ratio",
    "minimum_tension",
    "PERCENT_FORMULAS",
    "node_positions",
    "peak_position",
    "normalise_shape",
]

PLANES = ("in_plane", "out_of_plane")

ScalarField = Callable[[np.ndarray], np.ndarray]


# --------------------------------------------------------------------------- problem data
@dataclass(frozen=True)
class ReferenceString:
    """The gradient-free reference problem of eqs. (6)-(7).

    Parameters
    ----------
    length : float [m]
        l; the reference modes are sin(n pi x / l) on [0, l].
    tension : float [N]
        T_0 (> 0).
    mass_per_length : float [kg/m]
        rho_0 (> 0).
    stiffness : float [1/s^2]
        q_0, the constant transverse body-force stiffness per unit mass of the
        reference (paper eq. 1 in plane: -Omega^2; out of plane: 0).
    """

    length: float
    tension: float
    mass_per_length: float
    stiffness: float = 0.0

    def wavenumber(self, n) -> np.ndarray:
        """k_n = n pi / l [1/m]."""
        return np.asarray(n, dtype=float) * np.pi / self.length

    def string_eigenvalue(self, n) -> np.ndarray:
        """lambda*_n = T_0 k_n^2 / rho_0 [1/s^2] (omega*_n^2 - q_0)."""
        return self.tension * self.wavenumber(n) ** 2 / self.mass_per_length

    def omega_squared(self, n) -> np.ndarray:
        """omega*_n^2 of eq. (7) [1/s^2]: T_0 k_n^2 / rho_0 + q_0."""
        return self.string_eigenvalue(n) + self.stiffness


@dataclass(frozen=True)
class PerturbationProblem:
    """A tether problem written as reference + gradients (eqs. 2-3).

    Parameters
    ----------
    reference : ReferenceString
    tension_gradient : callable
        delta(x) [-] on x in [0, l] [m], vectorised: T(x) = T_0 (1 + delta(x)).
    mass_gradient : callable or None
        eps(x) [-]: rho(x) = rho_0 (1 + eps(x)); None: eps = 0.
    stiffness : callable or None
        q(x) [1/s^2], the actual transverse body-force stiffness per unit mass;
        None: q = q_0 of the reference (the paper's eq. 1).
    description : str
    point_masses : tuple of (x [m], mass [kg], q [1/s^2])
        Masses along the line: eps(x) holds M delta(x - x_m) / rho_0, so M1 gains
        M V_m(x_m) V_n(x_m) and K1 gains M q V_m(x_m) V_n(x_m) (q: the transverse
        stiffness at the mass).
    breakpoints : tuple of float [m]
        Where delta or eps jump (section ends, masses): the quadrature panels end there,
        so the integrals of piecewise smooth data keep their Gauss accuracy.

    Notes
    -----
    The problems built here hold their fields as small frozen dataclasses with a
    ``__call__`` (:class:`RotatingTensionGradient`, ...), never closures, so that a problem
    and every result keeping one pickle. A problem built with a lambda still solves, but
    does not pickle.
    """

    reference: ReferenceString
    tension_gradient: ScalarField
    mass_gradient: ScalarField | None = None
    stiffness: ScalarField | None = None
    description: str = ""
    point_masses: tuple = ()
    breakpoints: tuple = ()


@dataclass(frozen=True)
class PerturbationSolution:
    """First- and second-order perturbation result for modes 1..N.

    Attributes
    ----------
    problem : PerturbationProblem
    modes : ndarray of int
        n = 1..N.
    omega_reference_squared : ndarray [1/s^2]
        omega*_n^2 of eq. (7).
    string_eigenvalue : ndarray [1/s^2]
        lambda*_n = T_0 k_n^2 / rho_0.
    b : ndarray [-]
        First-order coefficient of eq. (5): omega_n^2 = omega*_n^2 (1 + b_n).
    b2 : ndarray [-]
        Second-order term: omega_n^2 = omega*_n^2 (1 + b_n + b2_n).
    amplitude : ndarray [-], shape (N, basis)
        a_m of eq. (4)/(10a), column m-1 for mode m; a_n = 0.
    b3 : ndarray [-] or None
        Third-order term (not used in the frequencies: the size of the next order, the
        error estimate of second order); None when the mass gradient eps is not zero.
    """

    problem: PerturbationProblem
    modes: np.ndarray
    omega_reference_squared: np.ndarray
    string_eigenvalue: np.ndarray
    b: np.ndarray
    b2: np.ndarray
    amplitude: np.ndarray
    b3: np.ndarray | None = None

    def next_order_ratio(self) -> np.ndarray:
        """|b3_n / b2_n| [-]: how fast the terms of the series fall (the theory's own
        small parameter); >= 1 means the series has stopped converging. NaN without b3."""
        if self.b3 is None:
            return np.full(self.modes.size, np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(self.b3) / np.abs(self.b2)

    @property
    def beta(self) -> np.ndarray:
        """First-order change of the string eigenvalue (the printed eqs. 10b, 15, 20) [-]."""
        return self.b * self.omega_reference_squared / self.string_eigenvalue

    @property
    def omega_squared_first(self) -> np.ndarray:
        """omega*_n^2 (1 + b_n) [1/s^2]."""
        return self.omega_reference_squared * (1.0 + self.b)

    @property
    def omega_squared_second(self) -> np.ndarray:
        """omega*_n^2 (1 + b_n + b2_n) [1/s^2]."""
        return self.omega_reference_squared * (1.0 + self.b + self.b2)

    @property
    def omega_reference(self) -> np.ndarray:
        """omega*_n [rad/s] (NaN where omega*_n^2 < 0)."""
        return _sqrt_or_nan(self.omega_reference_squared)

    @property
    def omega_first(self) -> np.ndarray:
        """First-order frequencies [rad/s] (NaN where omega^2 < 0)."""
        return _sqrt_or_nan(self.omega_squared_first)

    @property
    def omega_second(self) -> np.ndarray:
        """Second-order frequencies [rad/s] (NaN where omega^2 < 0)."""
        return _sqrt_or_nan(self.omega_squared_second)

    def shape(self, n: int, x) -> np.ndarray:
        """First-order mode shape V_n + sum_m a_m V_m of eq. (4) at x [m] (unnormalised)."""
        x = np.asarray(x, dtype=float)
        length = self.problem.reference.length
        m = np.arange(1, self.amplitude.shape[1] + 1)
        basis = np.sin(np.pi * np.multiply.outer(x, m) / length)
        return np.sin(n * np.pi * x / length) + basis @ self.amplitude[n - 1]


def _sqrt_or_nan(value: np.ndarray) -> np.ndarray:
    value = np.asarray(value, dtype=float)
    return np.sqrt(np.where(value >= 0.0, value, np.nan))


# --------------------------------------------------------------------------- quadrature solver
@lru_cache(maxsize=16)
def _gauss_legendre(points: int, panels: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on [0, 1]."""
    xg, wg = np.polynomial.legendre.leggauss(points)
    edges = np.linspace(0.0, 1.0, panels + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    nodes = (mid[:, None] + half[:, None] * xg[None, :]).ravel()
    weights = (half[:, None] * wg[None, :]).ravel()
    return nodes, weights


def galerkin_matrices(problem: PerturbationProblem, basis: int):
    """Perturbation parts K1, M1 of the sine-basis Galerkin matrices.

    K1_mn = T_0 int delta V_m' V_n' dx + rho_0 int ((1 + eps) q - q_0) V_m V_n dx,
    M1_mn = rho_0 int eps V_m V_n dx, m, n = 1..basis, by composite Gauss-Legendre
    quadrature (16 points per panel, ~2 waves of sin(basis pi x / l)^2 per panel).

    The products of the basis are sums of cosines, sin(a) sin(b) = [cos(a - b) -
    cos(a + b)]/2 and cos(a) cos(b) = [cos(a - b) + cos(a + b)]/2, so each weighted
    integral is one cosine moment C_j = int f cos(j pi x/l) dx, j = 0 .. 2 basis, read
    at j = |m - n| and m + n: (2 basis + 1) quadratures instead of basis^2 (the same
    integrands, so the same quadrature error; the sums differ at round-off).

    Returns
    -------
    k1 : ndarray [N/m], shape (basis, basis)
    m1 : ndarray [kg/m], shape (basis, basis)
    """
    ref = problem.reference
    length = ref.length
    panels = basis // 2 + 4  # ~2 waves of sin(m pi x/l)^2 per panel
    if problem.breakpoints:
        u, w = _gauss_legendre_split(
            16, panels, tuple(float(b) / length for b in problem.breakpoints)
        )
    else:
        u, w = _gauss_legendre(16, panels)
    x = u * length
    weights = w * length
    m = np.arange(1, basis + 1)
    k = m * np.pi / length
    delta = np.broadcast_to(np.asarray(problem.tension_gradient(x), dtype=float), x.shape)
    eps = (
        np.zeros_like(x)
        if problem.mass_gradient is None
        else np.broadcast_to(np.asarray(problem.mass_gradient(x), dtype=float), x.shape)
    )
    if problem.stiffness is None:
        extra = ref.stiffness * eps
    else:
        q = np.broadcast_to(np.asarray(problem.stiffness(x), dtype=float), x.shape)
        extra = (1.0 + eps) * q - ref.stiffness
    # cosine moments of the three weights: rows j = 0 .. 2 basis
    moments = np.cos(np.multiply.outer(np.arange(2 * basis + 1) * (np.pi / length), x)) @ (
        weights[:, None] * np.stack([delta, extra, eps], axis=1)
    )
    diff = np.abs(np.subtract.outer(m, m))
    total = np.add.outer(m, m)
    delta_d, extra_d, eps_d = moments[diff].transpose(2, 0, 1)  # at j = |m - n|
    delta_s, extra_s, eps_s = moments[total].transpose(2, 0, 1)  # at j = m + n
    k1 = ref.tension * np.outer(k, k) * (0.5 * (delta_d + delta_s))
    k1 += ref.mass_per_length * (0.5 * (extra_d - extra_s))
    m1 = ref.mass_per_length * (0.5 * (eps_d - eps_s))
    for position, mass, q_mass in problem.point_masses:
        v = np.sin(k * float(position))
        m1 += float(mass) * np.outer(v, v)
        k1 += float(mass) * float(q_mass) * np.outer(v, v)
    return k1, m1


def _gauss_legendre_split(
    points: int, panels: int, cuts: tuple[float, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre on [0, 1] with panel ends also at ``cuts`` (in (0, 1))."""
    xg, wg = np.polynomial.legendre.leggauss(points)
    edges = np.unique(np.concatenate([np.linspace(0.0, 1.0, panels + 1), cuts]))
    edges = edges[np.concatenate([[True], np.diff(edges) > 1e-12])]
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    return (
        (mid[:, None] + half[:, None] * xg[None, :]).ravel(),
        (half[:, None] * wg[None, :]).ravel(),
    )


#: Perturbation size of the odd-part extraction of the third-order term [-].
THIRD_ORDER_STEP = 0.05


def _third_order_numeric(
    k0: np.ndarray, m0: float, k1: np.ndarray, m1: np.ndarray, n_modes: int, lam1: np.ndarray
) -> np.ndarray:
    """Third-order coefficient lambda3_n of the pencil (K0 + t K1, m0 I + t M1) [1/s^2].

    With a mass gradient the closed form of the standard problem does not hold; the
    eigenvalues of the same truncated pencil at t = +-h (Rayleigh-Ritz, all orders) give
    the odd part (lambda(h) - lambda(-h))/2 = h lambda1 + h^3 lambda3 + O(h^5), so
    lambda3 = (odd/h - lambda1)/h^2 with a relative error ~ h^2 |lambda5/lambda3| and a
    round-off ~ eps lambda / h^3 (h = 0.05: 1e-2 of the term and 1e-11 lambda). Used only
    as the size of the next order (the error model of second order), never as a result.
    """
    from scipy.linalg import eigh

    h = THIRD_ORDER_STEP
    mass0 = np.diag(np.full(k0.shape[0], m0))
    plus, minus = (
        eigh(k0 + t * k1, mass0 + t * m1, eigvals_only=True, subset_by_index=[0, n_modes - 1])
        for t in (h, -h)
    )
    return ((plus - minus) / (2.0 * h) - lam1) / h**2


def solve_perturbation(
    problem: PerturbationProblem,
    n_modes: int,
    basis: int | None = None,
    numeric_third_order: bool = False,
) -> PerturbationSolution:
    """First-order (eqs. 4-12, corrected) and second-order perturbation solution.

    Parameters
    ----------
    problem : PerturbationProblem
    n_modes : int
        Modes n = 1..n_modes.
    basis : int, optional
        Number of reference modes V_m in the sums over m (eq. 4 and the second-order
        sum). Default max(4 n_modes, n_modes + 60).
    numeric_third_order : bool
        With a mass gradient (eps != 0, point masses), estimate the third-order term b3
        from the pencil's eigenvalues at t = +-0.05 (:func:`_third_order_numeric`);
        otherwise b3 is None there. With eps = 0 the closed form is used either way.

    Returns
    -------
    PerturbationSolution
    """
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1, got {n_modes}")
    basis = max(4 * n_modes, n_modes + 60) if basis is None else int(basis)
    if basis < n_modes:
        raise ValueError(f"basis ({basis}) must be >= n_modes ({n_modes})")
    ref = problem.reference
    k1, m1 = galerkin_matrices(problem, basis)
    all_modes = np.arange(1, basis + 1)
    omega_ref_sq = ref.omega_squared(all_modes)
    norm = ref.mass_per_length * ref.length / 2.0  # rho_0 k_m, eq. (12)
    modes = np.arange(1, n_modes + 1)
    b = np.empty(n_modes)
    b2 = np.empty(n_modes)
    b3 = np.empty(n_modes)
    amplitude = np.zeros((n_modes, basis))
    standard = not np.any(m1)  # eps = 0: third order in closed form
    for i, n in enumerate(modes):
        w_n = omega_ref_sq[n - 1]
        coupling = k1[:, n - 1] - w_n * m1[:, n - 1]  # K1_mn - w*_n^2 M1_mn
        lam1 = coupling[n - 1] / norm  # (10b): w*_n^2 b_n
        gap = w_n - omega_ref_sq
        gap[n - 1] = 1.0
        a = coupling / (norm * gap)  # (10a)
        a[n - 1] = 0.0
        lam2 = (a @ coupling - lam1 * m1[n - 1, n - 1]) / norm
        b[i] = lam1 / w_n
        b2[i] = lam2 / w_n
        if standard:
            lam3 = a @ (k1 @ a) / norm - lam1 * (a @ a)  # third order
            b3[i] = lam3 / w_n
        amplitude[i] = a
    if not standard and numeric_third_order:
        k0 = np.diag(norm * omega_ref_sq)
        lam3 = _third_order_numeric(k0, norm, k1, m1, n_modes, b * omega_ref_sq[:n_modes])
        b3 = lam3 / omega_ref_sq[:n_modes]
        standard = True
    return PerturbationSolution(
        problem=problem,
        modes=modes,
        omega_reference_squared=omega_ref_sq[:n_modes],
        string_eigenvalue=ref.string_eigenvalue(modes),
        b=b,
        b2=b2,
        amplitude=amplitude,
        b3=b3 if standard else None,
    )


def ritz_omega_squared(problem: PerturbationProblem, n_modes: int, basis: int = 200) -> np.ndarray:
    """Rayleigh-Ritz eigenvalues omega^2 of the full problem in the sine basis [1/s^2].

    Solves (K0 + K1) c = omega^2 (M0 + M1) c with ``basis`` sine modes: not a
    perturbation expansion (all orders), converging as the basis grows (the sines
    meet the fixed-end conditions; the eigenvalue error falls roughly like
    basis^-3 when T'(0) or T'(l) is non-zero). Used to quantify effects for which no
    continuum solver of the same equation exists (the paper's eq. 1 without the
    gravity stiffness).
    """
    from scipy.linalg import eigh

    ref = problem.reference
    k1, m1 = galerkin_matrices(problem, basis)
    m = np.arange(1, basis + 1)
    norm = ref.mass_per_length * ref.length / 2.0
    stiffness = np.diag(norm * ref.omega_squared(m)) + k1
    mass = np.diag(np.full(basis, norm)) + m1
    return eigh(stiffness, mass, eigvals_only=True, subset_by_index=[0, n_modes - 1])


# --------------------------------------------------------------------------- gradient fields
# Plain data with a ``__call__`` (not closures), so that a problem, and every result that
# keeps one, pickles: the report sends results back from worker processes.
@dataclass(frozen=True)
class RotatingTensionGradient:
    """delta(x) = rho_0 (l^2 - x^2) / (2 M_E l) of the rotating tether, eq. (13) [-].

    Parameters
    ----------
    length : float [m]
        l.
    coefficient : float [1/m^2]
        rho_0 / (2 M_E l).
    """

    length: float
    coefficient: float

    def __call__(self, x) -> np.ndarray:
        return self.coefficient * (self.length**2 - np.asarray(x) ** 2)


@dataclass(frozen=True)
class GravityGradientTensionGradient:
    """delta(x) = T(x)/F_1 - 1 of the gravity-gradient tether, eq. (17), exact tension [-].

    Parameters
    ----------
    tether : Tether
    model : GravityGradientTension
    rate : float [rad/s]
        Omega.
    reference_tension : float [N]
        T_0 = T(r_1) (F_1 of eq. 18 at the equilibrium rate).
    """

    tether: Tether
    model: GravityGradientTension
    rate: float
    reference_tension: float

    def __call__(self, x) -> np.ndarray:
        return (
            gravity_gradient_tension(self.tether, self.model, np.asarray(x), self.rate)
            / self.reference_tension
            - 1.0
        )


@dataclass(frozen=True)
class GravityGradientStiffness:
    """q(x) [1/s^2]: GM/r^3 - Omega^2 in plane, GM/r^3 out of plane, r = r_1 + x.

    Parameters
    ----------
    model : GravityGradientTension
    rate : float [rad/s]
    plane : {"in_plane", "out_of_plane"}
    """

    model: GravityGradientTension
    rate: float
    plane: str

    def __call__(self, x) -> np.ndarray:
        q = transverse_stiffness(self.model, self.rate, self.model.lower_radius + np.asarray(x))
        return q.for_plane(self.plane)


@dataclass(frozen=True)
class CubicTensionGradient:
    """delta(x) of eq. (17) to third order in x/r_1 (:func:`gravity_gradient_cubic_problem`).

    mu/(1 - c) [(1 - c) xi - (1 + c/2) L xi^2 + L^2 xi^3], xi = x/l [-].

    Parameters
    ----------
    mass_ratio : float [-]
        mu = M_T/M_1.
    length_ratio : float [-]
        L = l/r_1.
    rate_parameter : float [-]
        c = Omega^2 r_1^3/GM.
    one_minus_c : float [-]
        1 - c (without cancellation).
    length : float [m]
        l.
    """

    mass_ratio: float
    length_ratio: float
    rate_parameter: float
    one_minus_c: float
    length: float

    def __call__(self, x) -> np.ndarray:
        mu, big_l, c, gap = (
            self.mass_ratio,
            self.length_ratio,
            self.rate_parameter,
            self.one_minus_c,
        )
        xi = np.asarray(x) / self.length
        return mu / gap * (gap * xi - (1.0 + c / 2.0) * big_l * xi**2 + big_l**2 * xi**3)


# --------------------------------------------------------------------------- problems of a case
def _check_plane(plane: str) -> None:
    if plane not in PLANES:
        raise ValueError(f"unknown plane {plane!r}; expected one of {PLANES}")


def rotating_problem(
    tether: Tether, model: RotatingTension, plane: str = "in_plane"
) -> PerturbationProblem:
    """Rotating tether with end mass, eq. (13), the paper's eq. (1) (inextensible).

    T_0 = M_E l Omega^2, delta(x) = rho_0 (l^2 - x^2) / (2 M_E l), eps = 0,
    q = -Omega^2 in plane, 0 out of plane (exactly the contract's stiffness).
    """
    _check_plane(plane)
    if model.end_mass <= 0.0:
        raise ValueError("the perturbation reference of eq. (13) needs an end mass M_E > 0")
    length, rho, omega = tether.length, tether.mass_per_length, model.spin_rate
    t0 = model.end_mass * length * omega**2
    q0 = -(omega**2) if plane == "in_plane" else 0.0
    delta = RotatingTensionGradient(length, rho / (2.0 * model.end_mass * length))
    return PerturbationProblem(
        ReferenceString(length, t0, rho, q0),
        delta,
        description=f"rotating tether, eq. (13), {plane}",
    )


def gravity_gradient_rate_parameter(
    tether: Tether, model: GravityGradientTension, rate: float | None = None
) -> float:
    """c = Omega^2 r_1^3 / GM, the parameter of eq. (20) (eq. 21 assumes c << 1).

    Default rate: ``model.orbit_rate`` or eq. (16) solved for Omega. Where 1 - c is
    needed use :func:`gravity_gradient_rate` (never ``1 - c`` of this float).
    """
    return gravity_gradient_rate(tether, model, rate).c


def gravity_gradient_rate(
    tether: Tether, model: GravityGradientTension, rate: float | None = None
) -> RateParameter:
    """Omega, c = Omega^2 r_1^3/GM and 1 - c without cancellation (one place for all).

    Default rate: ``model.orbit_rate`` or eq. (16) solved for Omega (inextensible).
    """
    if rate is None:
        rate = _orbit_rate(tether, model)
    return rate_parameter(model, rate)


def _orbit_rate(tether: Tether, model: GravityGradientTension) -> float:
    if model.orbit_rate is not None:
        return float(model.orbit_rate)
    return orbit_rate_inextensible(tether, model)


def gravity_gradient_tension(
    tether: Tether, model: GravityGradientTension, x, rate: float
) -> np.ndarray:
    """Inextensible tension of the radial tether, integrated down from M_2 [N].

    T(r) = M_2 (Omega^2 r_2 - GM/r_2^2) + rho [Omega^2 (r_2^2 - r^2)/2 - GM (1/r - 1/r_2)],
    r = r_1 + x, r_2 = r_1 + l: M_2 in radial equilibrium (contract), M_1 held at r_1.
    At the equilibrium rate of eq. (16) it is eq. (17) with T(r_1) = F_1 of eq. (18); at
    another rate the difference is the holding force on M_1.

    Evaluated without the cancellation of gravity against centrifugal force (each of
    size GM/r^2, their difference of size (GM/r^2) max(|1 - c|, 3 x/r_1)): with
    c = Omega^2 r_1^3/GM and 1 - c from :func:`fem_tether.tension.rate_parameter`,

        Omega^2 r_2 - GM/r_2^2 = (GM/r_2^2) [c l (3 r_1^2 + 3 r_1 l + l^2)/r_1^3 - (1 - c)],
        int_r^r_2 (Omega^2 r' - GM/r'^2) dr' = GM (l - x)/(r r_2) [c P/(2 r_1^3) - (1 - c)],
        P = r r_2 (r + r_2) - 2 r_1^3 = 3 r_1^2 (x + l) + r_1 ((x + l)^2 + 2 x l) + x l (x + l),

    so the only subtraction left is the physical one (the balance radius).

    Parameters
    ----------
    tether, model
    x : array_like [m]
        Distance from M_1 (eq. 19).
    rate : float [rad/s]
    """
    x = np.asarray(x, dtype=float)
    par = rate_parameter(model, rate)
    c, one_minus_c = par.c, par.one_minus_c
    r_1, ell = float(model.lower_radius), float(tether.length)
    r, r_2 = r_1 + x, r_1 + ell
    gm, rho = model.gm, tether.mass_per_length
    top = (
        model.upper_mass
        * gm
        / r_2**2
        * (c * ell * (3.0 * r_1**2 + 3.0 * r_1 * ell + ell**2) / r_1**3 - one_minus_c)
    )
    poly = 3.0 * r_1**2 * (x + ell) + r_1 * ((x + ell) ** 2 + 2.0 * x * ell) + x * ell * (x + ell)
    along = gm * (ell - x) / (r * r_2) * (c * poly / (2.0 * r_1**3) - one_minus_c)
    return top + rho * along


def gravity_gradient_problem(
    tether: Tether,
    model: GravityGradientTension,
    plane: str = "in_plane",
    *,
    rate: float | None = None,
    gravity_stiffness: bool = True,
) -> PerturbationProblem:
    """Gravity-gradient tether, eqs. (17)-(19), inextensible, x = r - r_1.

    T_0 = T(r_1), the tension at M_1 (= F_1 of eq. 18 at the equilibrium rate), delta from
    the exact tension (:func:`gravity_gradient_tension`, = eq. 17 at the equilibrium
    rate; no expansion in l/r_1), eps = 0.

    Raises
    ------
    SlackTetherError
        The inextensible tension is not positive somewhere.

    Parameters
    ----------
    tether, model
    plane : {"in_plane", "out_of_plane"}
    rate : float, optional [rad/s]
        Orbit rate; default ``model.orbit_rate`` or eq. (16).
    gravity_stiffness : bool
        True: q(x) = GM/r^3 - Omega^2 in plane, GM/r^3 out of plane (the consistent
        linearisation, contract); False: the paper's eq. (1), q = -Omega^2 in plane,
        0 out of plane.
    """
    _check_plane(plane)
    omega = _orbit_rate(tether, model) if rate is None else float(rate)
    length, rho = tether.length, tether.mass_per_length
    probe = np.linspace(0.0, length, 401)
    tension = gravity_gradient_tension(tether, model, probe, omega)
    if np.min(tension) <= 0.0:
        j = int(np.argmin(tension))
        raise SlackTetherError(
            f"gravity-gradient tether slack at Omega = {omega:.6g} rad/s: inextensible "
            f"tension {tension[j]:.6g} N at s = {probe[j]:.6g} m (must be > 0)",
            float(probe[j]),
            float(tension[j]),
        )
    f_1 = float(tension[0])
    q0 = -(omega**2) if plane == "in_plane" else 0.0

    delta = GravityGradientTensionGradient(tether, model, omega, f_1)
    stiffness = GravityGradientStiffness(model, omega, plane) if gravity_stiffness else None
    kind = "with gravity stiffness GM/r^3" if gravity_stiffness else "paper eq. (1)"
    return PerturbationProblem(
        ReferenceString(length, f_1, rho, q0),
        delta,
        stiffness=stiffness,
        description=f"gravity-gradient tether, eq. (17), {kind}, {plane}",
    )


def gravity_gradient_cubic_problem(
    mass_ratio: float,
    length_ratio: float,
    rate_parameter: float,
    *,
    length: float = 1.0,
    plane: str = "out_of_plane",
    one_minus_c: float | None = None,
) -> PerturbationProblem:
    """Eq. (17) expanded to third order in x/r_1: the delta behind eqs. (20) and (22).

    delta(x) = mu/(1 - c) [(1 - c) xi - (1 + c/2) L xi^2 + L^2 xi^3], xi = x/l,
    mu = M_T/M_1, L = l/r_1, c = Omega^2 r_1^3/GM. Dimensionless reference
    (T_0 = rho_0 = 1); only its b/beta and a_m are meaningful.

    Parameters
    ----------
    one_minus_c : float, optional
        1 - c computed without cancellation (:func:`gravity_gradient_rate`); default
        ``1 - rate_parameter`` (exact only when c is not close to 1).

    Raises
    ------
    ValueError
        c = 1: F_1 of eq. (18) vanishes, the reference tension of the expansion is 0.
    """
    mu, big_l, c = float(mass_ratio), float(length_ratio), float(rate_parameter)
    gap = 1.0 - c if one_minus_c is None else float(one_minus_c)
    if gap == 0.0:
        raise ValueError(
            "c = Omega^2 r_1^3/GM = 1: F_1 (eq. 18) = 0, the reference tension "
            "of eqs. (17)-(22) vanishes and delta = T/F_1 - 1 does not exist"
        )

    delta = CubicTensionGradient(mu, big_l, c, gap, length)
    return PerturbationProblem(
        ReferenceString(length, 1.0, 1.0, 0.0),
        delta,
        description="gravity gradient, eq. (17) to O((l/r_1)^2)",
    )


def gravity_gradient_cubic_magnitude(
    mass_ratio: float, length_ratio: float, rate_parameter: float, one_minus_c: float
) -> float:
    """Size of the terms that cancel in delta of :func:`gravity_gradient_cubic_problem` [-].

    max over xi in [0, 1] of |mu/(1 - c)| (|1 - c| xi + |1 + c/2| L xi^2 + L^2 xi^3): the
    round-off of any integral of delta (hence of b_n and a_m by quadrature) is a few
    eps times this (times the integral of the sines), however small the result.
    """
    mu, big_l, c = float(mass_ratio), float(length_ratio), float(rate_parameter)
    return abs(mu / one_minus_c) * (abs(one_minus_c) + abs(1.0 + c / 2.0) * big_l + big_l**2)


@dataclass(frozen=True)
class ProfileTensionPerSlope:
    """p(s) = T/(1 + T/EA(s)) on the stretched equilibrium of a non-uniform tether [N]."""

    tether: Tether
    equilibrium: object

    def __call__(self, x):
        from fem_tether.profile import axial_stiffness_at

        x = np.asarray(x, dtype=float)
        t = np.asarray(self.equilibrium.tension_at(x), dtype=float)
        return t / (1.0 + t / axial_stiffness_at(self.tether, x))


@dataclass(frozen=True)
class ProfileTensionGradient:
    """delta(s) = p(s)/T_0 - 1 [-]."""

    per_slope: ProfileTensionPerSlope
    t_0: float

    def __call__(self, x):
        return self.per_slope(x) / self.t_0 - 1.0


@dataclass(frozen=True)
class ProfileMassGradient:
    """eps(s) = rho(s)/rho_0 - 1 of a non-uniform tether [-]."""

    tether: Tether
    rho_0: float

    def __call__(self, x):
        from fem_tether.profile import mass_per_length_at

        return mass_per_length_at(self.tether, np.asarray(x, dtype=float)) / self.rho_0 - 1.0


@dataclass(frozen=True)
class ProfileStiffness:
    """q(s), the transverse body-force stiffness per unit mass on the equilibrium [1/s^2]."""

    model: TensionModel
    rate: float | None
    equilibrium: object
    plane: str

    def __call__(self, x):
        x = np.asarray(x, dtype=float)
        return np.asarray(
            transverse_stiffness(
                self.model, self.rate, np.asarray(self.equilibrium.position_at(x), dtype=float)
            ).for_plane(self.plane),
            dtype=float,
        )


def profile_problem(
    tether: Tether, model: TensionModel, plane: str, equilibrium
) -> PerturbationProblem:
    """The actual delta(s) and eps(s) of a non-uniform tether (sections, tapers, EA(s),
    point masses) held at both ends, about the uniform mean (eqs. 2-3 in general).

    Written in the unstretched coordinate s in [0, L], on the stretched equilibrium
    (``fem_tether.tension.equilibrium``), it is the same Sturm-Liouville problem the
    FEM solves: -(p w')' + rho q w = omega^2 rho w with p = T/(1 + T/EA(s)) (so no
    stretch error is left out), q(x(s)) the contract's transverse stiffness. Reference:
    T_0 = mean p, rho_0 = M_T/L (the distributed mass), q_0 = the rho-weighted mean of q;
    delta = p/T_0 - 1, eps = rho/rho_0 - 1, each point mass a delta function in eps.

    Parameters
    ----------
    tether : Tether
    model : TensionModel
        Uniform (a taut string), rotating or gravity gradient, ends held.
    plane : {"in_plane", "out_of_plane"}
    equilibrium : fem_tether.tension.Equilibrium
        ``tension_at``, ``position_at``, ``rate``.
    """
    from fem_tether.profile import breakpoints, mass_per_length_at, sections_of

    _check_plane(plane)
    length = tether.length
    rate = equilibrium.rate
    cuts = tuple(float(c) for c in breakpoints(tether))
    u, w = _gauss_legendre_split(16, 64, tuple(c / length for c in cuts))
    s, weights = u * length, w * length

    p_of = ProfileTensionPerSlope(tether, equilibrium)
    q_of = ProfileStiffness(model, rate, equilibrium, plane)
    rho_0 = float(sum(sec.mass for sec in sections_of(tether))) / length
    rho_q = mass_per_length_at(tether, s)
    t_0 = float(weights @ p_of(s)) / length
    q_0 = float(weights @ (rho_q * q_of(s))) / float(weights @ rho_q)
    masses = []
    for pm in tether.point_masses:
        x_m = float(np.asarray(equilibrium.position_at(np.array([pm.position])))[0])
        q_m = float(
            np.asarray(
                transverse_stiffness(model, rate, np.array([x_m])).for_plane(plane), dtype=float
            )[0]
        )
        masses.append((float(pm.position), float(pm.mass), q_m))

    delta = ProfileTensionGradient(p_of, t_0)
    eps = ProfileMassGradient(tether, rho_0)
    return PerturbationProblem(
        reference=ReferenceString(length, t_0, rho_0, q_0),
        tension_gradient=delta,
        mass_gradient=eps,
        stiffness=q_of,
        description=f"non-uniform tether about its mean (T_0 = {t_0:.6g} N, rho_0 = "
        f"{rho_0:.6g} kg/m, {len(masses)} point mass(es))",
        point_masses=tuple(masses),
        breakpoints=cuts,
    )


def case_problem(
    tether: Tether, model: TensionModel, plane: str, gravity_stiffness: bool = True
) -> PerturbationProblem:
    """The perturbation problem of a case's tension model (rotating or gravity gradient)."""
    if isinstance(model, RotatingTension):
        return rotating_problem(tether, model, plane)
    if isinstance(model, GravityGradientTension):
        return gravity_gradient_problem(tether, model, plane, gravity_stiffness=gravity_stiffness)
    raise ValueError(
        f"the perturbation theory applies to the rotating and gravity_gradient "
        f"tension models, not {model.model!r}"
    )


# --------------------------------------------------------------------------- range of the theory
#: The string theory (eq. 1 has no bending) describes mode n while the bending stiffness
#: adds at most this fraction to its string stiffness: EI (n pi/l)^2 / T_min <= limit.
#: Bending raises omega_n^2 by between 0 and that fraction (Rayleigh quotient of the string
#: mode with int EI w''^2 added), so at the limit omega_n moves by up to 5 %, the size of
#: the first-order error of the theory itself at M_T/M_E ~ 0.5.
BENDING_LIMIT = 0.1


def minimum_tension(tether: Tether, model: TensionModel, rate: float | None = None) -> float:
    """Smallest inextensible tension along the tether [N] (the theory's tension, EA -> inf).

    Rotating: T_0 = M_E l Omega^2 at the tip (eq. 13); gravity gradient: the minimum of
    :func:`gravity_gradient_tension` (at an end for a tension that rises then falls).
    """
    if isinstance(model, RotatingTension):
        return float(model.end_mass * tether.length * model.spin_rate**2)
    if isinstance(model, GravityGradientTension):
        omega = _orbit_rate(tether, model) if rate is None else float(rate)
        probe = np.linspace(0.0, tether.length, 401)
        return float(np.min(gravity_gradient_tension(tether, model, probe, omega)))
    raise ValueError(
        f"the perturbation theory applies to the rotating and gravity_gradient "
        f"tension models, not {model.model!r}"
    )


def bending_ratio(
    tether: Tether, model: TensionModel, n_modes: int, rate: float | None = None
) -> np.ndarray:
    """EI (n pi/l)^2 / T_min for n = 1..n_modes [-]: bending against tension stiffness.

    The fraction by which bending stiffens mode n at most (see :data:`BENDING_LIMIT`);
    0 for a cable (EI = 0), inf where T_min <= 0 (the string has no tension to compare).
    """
    n = np.arange(1, int(n_modes) + 1, dtype=float)
    ei = float(tether.bending_stiffness)
    if ei == 0.0:
        return np.zeros(n.size)
    t_min = minimum_tension(tether, model, rate)
    if not t_min > 0.0:
        return np.full(n.size, np.inf)
    return ei * (n * np.pi / tether.length) ** 2 / t_min


def bending_outside_range(tether: Tether, model: TensionModel, n_modes: int) -> str | None:
    """Why the string theory does not describe the tether's first mode, or None.

    Outside when EI (pi/l)^2 / T_min > :data:`BENDING_LIMIT` (a bending-dominated tether,
    e.g. a boom). Modes n > 1 beyond the limit are reported but not compared.
    """
    ratio = bending_ratio(tether, model, 1)[0]
    if ratio <= BENDING_LIMIT:
        return None
    return (
        f"the string perturbation theory (eq. 1 has no bending) does not describe this "
        f"tether: bending against tension stiffness EI (pi/l)^2 / T_min = {ratio:.3g} for "
        f"mode 1 (EI = {tether.bending_stiffness:.6g} N m^2, T_min = "
        f"{minimum_tension(tether, model):.6g} N), above the theory's range "
        f"{BENDING_LIMIT:g}; the FEM (modal) includes bending"
    )


# --------------------------------------------------------------------------- closed forms
def b_from_beta(beta, string_eigenvalue, omega_reference_squared):
    """b_n of eq. (5) from the string-eigenvalue change beta_n: b = beta lambda* / omega*^2."""
    return np.asarray(beta) * np.asarray(string_eigenvalue) / np.asarray(omega_reference_squared)


def rotating_beta(n, mass_ratio):
    """Eq. (15) as printed, which is beta_n (string eigenvalue) [-].

    beta_n = (M_T / 3 M_E) (1 - 3 / (4 n^2 pi^2)); exact first order. It is the b_n of
    eq. (5) out of plane; in plane see :func:`rotating_b`.
    """
    n = np.asarray(n, dtype=float)
    return mass_ratio / 3.0 * (1.0 - 3.0 / (4.0 * n**2 * np.pi**2))


#: The printed eq. (15) is correct as beta; kept as an alias to make the reading explicit.
rotating_beta_printed = rotating_beta


def rotating_b(n, mass_ratio, plane: str = "in_plane"):
    """b_n of eq. (5) for the rotating tether [-] (corrected eq. 15).

    In plane omega*_n^2 = lambda*_n - Omega^2 with Omega^2/lambda*_n = mu/(n pi)^2, so
    b_n = beta_n / (1 - mu/(n pi)^2); out of plane b_n = beta_n.
    """
    _check_plane(plane)
    n = np.asarray(n, dtype=float)
    beta = rotating_beta(n, mass_ratio)
    if plane == "out_of_plane":
        return beta
    return beta / (1.0 - mass_ratio / (n**2 * np.pi**2))


def rotating_a(m, n, mass_ratio):
    """a_m of mode n, eq. (14) corrected (no factor 1 + Omega^2/omega_n^2) [-].

    a_m = 2 mu (-1)^(m+n) m n (m^2 + n^2) / (pi^2 (m+n)^2 (m-n)^2 (m^2 - n^2)), m != n,
    the same in and out of plane (the denominator omega*_m^2 - omega*_n^2 does not
    depend on q_0).
    """
    m = np.asarray(m, dtype=float)
    n = np.asarray(n, dtype=float)
    sign = (-1.0) ** (m + n)
    numerator = 2.0 * mass_ratio * sign * m * n * (m**2 + n**2)
    return numerator / (np.pi**2 * (m + n) ** 2 * (m - n) ** 2 * (m**2 - n**2))


def rotating_a_printed(m, n, mass_ratio):
    """Eq. (14) as printed: :func:`rotating_a` / (1 + Omega^2/omega*_n^2) (in plane)."""
    n_arr = np.asarray(n, dtype=float)
    ratio = mass_ratio / (n_arr**2 * np.pi**2 - mass_ratio)  # Omega^2 / omega*_n^2
    return rotating_a(m, n, mass_ratio) / (1.0 + ratio)


def gravity_gradient_beta(n, mass_ratio, length_ratio, rate_parameter, one_minus_c=None):
    """Eq. (20) corrected: beta_n of the gravity-gradient tether, to O((l/r_1)^2) [-].

    beta_n = (mu/2)/(1 - c) {[1 - L (2/3 + 1/(n pi)^2)] + L^2 (1/2 + 3/(2 (n pi)^2))
                              - c [1 + L (1/3 + 1/(2 (n pi)^2))]}

    mu = M_T/M_1, L = l/r_1, c = Omega^2 r_1^3 / GM. Exact first order for the delta
    of :func:`gravity_gradient_cubic_problem`. Printed: 3/(n pi)^2 in the L^2 term and
    a minus sign inside the c bracket. Evaluated as (mu/2)/(1 - c) {(1 - c)
    - L (2/3 + 1/(n pi)^2) - c L (1/3 + 1/(2 (n pi)^2)) + L^2 (...)} with ``one_minus_c``
    (default ``1 - rate_parameter``), so the 1 and the c of the brace do not cancel.
    """
    n2 = np.asarray(n, dtype=float) ** 2 * np.pi**2
    mu, big_l, c = mass_ratio, length_ratio, rate_parameter
    gap = 1.0 - c if one_minus_c is None else one_minus_c
    brace = (
        gap
        - big_l * (2.0 / 3.0 + 1.0 / n2)
        - c * big_l * (1.0 / 3.0 + 0.5 / n2)
        + big_l**2 * (0.5 + 1.5 / n2)
    )
    return mu / 2.0 / gap * brace


def gravity_gradient_beta_magnitude(n, mass_ratio, length_ratio, rate_parameter, one_minus_c):
    """Size of the terms of :func:`gravity_gradient_beta` that cancel [-] (error model).

    (mu/2)/|1 - c| (|1 - c| + L (2/3 + 1/(n pi)^2) + |c| L (1/3 + 1/(2 (n pi)^2))
    + L^2 (1/2 + 3/(2 (n pi)^2))): the closed form's round-off is a few eps times this.
    """
    n2 = np.asarray(n, dtype=float) ** 2 * np.pi**2
    mu, big_l, c = mass_ratio, length_ratio, rate_parameter
    return abs(mu / 2.0 / one_minus_c) * (
        abs(one_minus_c)
        + big_l * (2.0 / 3.0 + 1.0 / n2)
        + abs(c) * big_l * (1.0 / 3.0 + 0.5 / n2)
        + big_l**2 * (0.5 + 1.5 / n2)
    )


def gravity_gradient_beta_printed(n, mass_ratio, length_ratio, rate_parameter):
    """Eq. (20) exactly as printed [-] (for the errata comparison)."""
    n2 = np.asarray(n, dtype=float) ** 2 * np.pi**2
    mu, big_l, c = mass_ratio, length_ratio, rate_parameter
    brace = (
        (1.0 - big_l * (2.0 / 3.0 + 1.0 / n2))
        + big_l**2 * (0.5 + 3.0 / n2)
        - c * (1.0 - big_l * (1.0 / 3.0 + 0.5 / n2))
    )
    return mu / 2.0 / (1.0 - c) * brace


def gravity_gradient_beta_small_rate(n, mass_ratio, length_ratio, printed: bool = True):
    """Eq. (21): eq. (20) at c = 0 [-]; ``printed`` selects the printed 3/(n pi)^2."""
    n2 = np.asarray(n, dtype=float) ** 2 * np.pi**2
    big_l = length_ratio
    quadratic = 3.0 / n2 if printed else 1.5 / n2
    return mass_ratio / 2.0 * (1.0 - big_l * (2.0 / 3.0 + 1.0 / n2) + big_l**2 * (0.5 + quadratic))


def _parity_pair(m, n):
    m = np.asarray(m, dtype=float)
    n = np.asarray(n, dtype=float)
    return m, n, (-1.0) ** (m + n)


def gravity_gradient_amplitude_integral(
    m, n, *, gm, tether_mass, lower_force, length, lower_radius, rate
):
    """I = int_0^l [delta V_n']' V_m dx of eq. (22), corrected [1/m] (m != n).

    For delta of eq. (17) expanded to third order in x/r_1 (as eq. 20):

    I = (GM M_T/(F_1 l r_1^2) - M_T r_1 Omega^2/(F_1 l)) m n [(n+m)^-2 + (n-m)^-2] *
        + (2 GM M_T/(F_1 r_1^3) + M_T Omega^2/F_1) m n (-1)^(m+n) (m^2+n^2)
          / ((n-m)^2 (n+m)^2)
        - (3 l GM M_T m n / (2 F_1 pi^2 r_1^4))
          { [((n-m)^2 pi^2 - 2)(-1)^(m+n) + 2]/(n-m)^4
          + [((n+m)^2 pi^2 - 2)(-1)^(m+n) + 2]/(n+m)^4 }

    (* zero when m + n is even). Printed: the integrand squared, 1/(n-m) instead of
    1/(n-m)^4 in the last brace and the factor 3 l / 2 missing there.

    Parameters
    ----------
    m, n : int
    gm : float [m^3/s^2]
    tether_mass : float [kg]
    lower_force : float [N]
        F_1 of eq. (18).
    length, lower_radius : float [m]
    rate : float [rad/s]
    """
    m, n, sign = _parity_pair(m, n)
    gmt, f1, ell, r1 = gm * tether_mass, lower_force, length, lower_radius
    odd = np.where(sign < 0, 1.0, 0.0)
    linear = (
        (gmt / (f1 * ell * r1**2) - tether_mass * r1 * rate**2 / (f1 * ell))
        * m
        * n
        * ((n + m) ** -2.0 + (n - m) ** -2.0)
        * odd
    )
    quadratic = (
        (2.0 * gmt / (f1 * r1**3) + tether_mass * rate**2 / f1)
        * m
        * n
        * sign
        * (m**2 + n**2)
        / ((n - m) ** 2 * (n + m) ** 2)
    )
    brace = (((n - m) ** 2 * np.pi**2 - 2.0) * sign + 2.0) / (n - m) ** 4 + (
        ((n + m) ** 2 * np.pi**2 - 2.0) * sign + 2.0
    ) / (n + m) ** 4
    cubic = -1.5 * ell * gmt * m * n / (f1 * np.pi**2 * r1**4) * brace
    return linear + quadratic + cubic


def gravity_gradient_amplitude_integral_magnitude(
    m, n, *, gm, tether_mass, lower_force, length, lower_radius, rate
):
    """Size of the terms of :func:`gravity_gradient_amplitude_integral` [1/m] (error model).

    The same expression with every sum taken of absolute values: the first group's two
    terms GM M_T/(F_1 l r_1^2) and M_T r_1 Omega^2/(F_1 l) are each mu (l)^-1/(1 - c) and
    cancel to mu/l, so the closed form loses a factor 1/(1 - c) to round-off; its error is
    a few eps times this magnitude.
    """
    m, n, sign = _parity_pair(m, n)
    gmt, f1, ell, r1 = gm * tether_mass, abs(lower_force), length, lower_radius
    odd = np.where(sign < 0, 1.0, 0.0)
    linear = (
        (gmt / (f1 * ell * r1**2) + tether_mass * r1 * rate**2 / (f1 * ell))
        * m
        * n
        * ((n + m) ** -2.0 + (n - m) ** -2.0)
        * odd
    )
    quadratic = (
        (2.0 * gmt / (f1 * r1**3) + tether_mass * rate**2 / f1)
        * m
        * n
        * (m**2 + n**2)
        / ((n - m) ** 2 * (n + m) ** 2)
    )
    brace = ((n - m) ** 2 * np.pi**2 + 4.0) / (n - m) ** 4 + ((n + m) ** 2 * np.pi**2 + 4.0) / (
        n + m
    ) ** 4
    cubic = 1.5 * ell * gmt * m * n / (f1 * np.pi**2 * r1**4) * brace
    return linear + quadratic + cubic


def gravity_gradient_amplitude_integral_printed(
    m, n, *, gm, tether_mass, lower_force, length, lower_radius, rate
):
    """Eq. (22) exactly as printed (for the errata comparison) [1/m, except the last term]."""
    m, n, sign = _parity_pair(m, n)
    gmt, f1, ell, r1 = gm * tether_mass, lower_force, length, lower_radius
    odd = np.where(sign < 0, 1.0, 0.0)
    linear = (
        (gmt / (f1 * ell * r1**2) - tether_mass * r1 * rate**2 / (f1 * ell))
        * m
        * n
        * ((n + m) ** -2.0 + (n - m) ** -2.0)
        * odd
    )
    quadratic = (
        (2.0 * gmt / (f1 * r1**3) + tether_mass * rate**2 / f1)
        * m
        * n
        * sign
        * (m**2 + n**2)
        / ((n - m) ** 2 * (n + m) ** 2)
    )
    brace = (((n - m) ** 2 * np.pi**2 - 2.0) * sign + 2.0) / (n - m) + (
        ((n + m) ** 2 * np.pi**2 - 2.0) * sign + 2.0
    ) / (n + m) ** 4
    cubic = -gmt * m * n / (f1 * np.pi**2 * r1**4) * brace
    return linear + quadratic + cubic


def gravity_gradient_a(m, n, amplitude_integral, length):
    """a_m = 2 l I / (pi^2 (m^2 - n^2)) (the text after eq. 21, without the spurious
    factor 1 + Omega^2/omega_n^2) [-]."""
    m = np.asarray(m, dtype=float)
    n = np.asarray(n, dtype=float)
    return 2.0 * length * np.asarray(amplitude_integral) / (np.pi**2 * (m**2 - n**2))


# --------------------------------------------------------------------------- frequency change
PERCENT_FORMULAS = ("sqrt", "series3", "half", "linear")


def percent_change(b, formula: str = "sqrt"):
    """Percent change of the frequency from b of eq. (5) [%].

    ``sqrt``: 100 (sqrt(1 + b) - 1) (exact for omega^2 = omega*^2 (1 + b));
    ``series3``: 100 (b/2 - b^2/8 + b^3/16), the binomial series cut after three terms
    (what Table 1 of the paper turns out to use); ``half``: 100 b / 2; ``linear``: 100 b.
    """
    b = np.asarray(b, dtype=float)
    if formula == "sqrt":
        return 100.0 * (np.sqrt(1.0 + b) - 1.0)
    if formula == "series3":
        return 100.0 * (b / 2.0 - b**2 / 8.0 + b**3 / 16.0)
    if formula == "half":
        return 50.0 * b
    if formula == "linear":
        return 100.0 * b
    raise ValueError(f"unknown percent formula {formula!r}; expected one of {PERCENT_FORMULAS}")


# --------------------------------------------------------------------------- mode-shape features
def normalise_shape(x, w) -> np.ndarray:
    """Scale a sampled shape to max |w| = 1 with w'(0) > 0 (the contract's convention)."""
    x = np.asarray(x, dtype=float)
    w = np.asarray(w, dtype=float)
    w = w / np.max(np.abs(w))
    slope = (w[1] - w[0]) / (x[1] - x[0])
    return -w if slope < 0 else w


def node_positions(x, w) -> np.ndarray:
    """Interior zeros of a sampled shape, by linear interpolation [m] (ends excluded)."""
    x = np.asarray(x, dtype=float)
    w = np.asarray(w, dtype=float)
    span = x[-1] - x[0]
    interior = (x > x[0] + 1e-9 * span) & (x < x[-1] - 1e-9 * span)
    xi, wi = x[interior], w[interior]
    change = np.nonzero(np.sign(wi[:-1]) * np.sign(wi[1:]) < 0)[0]
    return xi[change] - wi[change] * (xi[change + 1] - xi[change]) / (wi[change + 1] - wi[change])


def peak_position(x, w, lobe: int = 0) -> float:
    """Position of the extremum of lobe ``lobe`` (0 = the first from x = 0) [m].

    Refined by a parabola through the largest sample and its neighbours.
    """
    x = np.asarray(x, dtype=float)
    w = np.asarray(w, dtype=float)
    bounds = np.concatenate(([x[0]], node_positions(x, w), [x[-1]]))
    inside = np.nonzero((x >= bounds[lobe]) & (x <= bounds[lobe + 1]))[0]
    j = inside[np.argmax(np.abs(w[inside]))]
    if 0 < j < len(x) - 1:
        y0, y1, y2 = np.abs(w[j - 1 : j + 2])
        denom = y0 - 2.0 * y1 + y2
        if denom != 0.0:
            h = 0.5 * (y0 - y2) / denom
            return float(x[j] + h * 0.5 * (x[j + 1] - x[j - 1]))
    return float(x[j])
