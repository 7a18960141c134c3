"""Floquet stability of the linearised pulsating-flow Galerkin model (eqs. (27)-(28)).

Per transverse plane (both planes share the linear matrices, the stretching term is
cubic and drops out of the linearisation about the straight line):

    q'' + (d I + c(t) G) q' + (K_T - c(t)^2 K_F + c_dot(t) A) q = 0,
    c(t) = c_0 (1 + mu cos(lambda t)),

a linear system with period 2 pi / lambda. Its monodromy matrix Phi (the state
transition over one period) has the Floquet multipliers as eigenvalues; the straight
line is asymptotically stable when all |multipliers| < 1. Parametric resonance tongues
open at lambda ~ (omega_r + omega_s) / k (principal: r = s, k = 1, lambda ~ 2 omega_r).

The monodromy is integrated in the phase tau = lambda t in [0, 2 pi] by classical RK4,
batched over points (numpy batched matmul over a stack of 2N x 2N matrices, no Python
loop over points): :func:`monodromy_points` integrates any set of (mu, lambda, steps)
points together, each with its own step h = 2 pi / steps (a point stops when its period
is done), and :func:`floquet_chart` runs a whole (mu, lambda) grid as that one batched
integration (every column with the steps of its largest mu, ``rk4_steps``). A point's
arithmetic does not depend on the batch it is in (the same operations on its own
matrices), so a chart point equals :func:`floquet_multipliers` at that point and steps.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.integrate import solve_ivp

from fem_tether.errors import CaseError, ConvergenceError
from fem_tether.galerkin import FlowParameters, GalerkinModel, check_divergence

#: Target RK4 step size times the largest instantaneous |eigenvalue| of A(t).
STEP_TARGET = 0.04
#: |multiplier| up to 1 + this counts as bounded (an undamped system is marginal, |.| = 1).
MARGINAL = 1e-9


@dataclass(frozen=True)
class FloquetResult:
    """Floquet multipliers of one (mu, lambda) point.

    Parameters
    ----------
    multipliers : ndarray (2N,) complex [-]
        Eigenvalues of the monodromy matrix, sorted by decreasing modulus.
    max_abs : float [-]
        Largest |multiplier|.
    stable : bool
        ``max_abs <= 1 + MARGINAL``: no growing solution (< 1: asymptotically stable;
        an undamped steady system is marginal, |multipliers| = 1, and counts as stable).
    period : float [s]
        2 pi / lambda.
    exponent : float [1/s]
        Largest Floquet exponent ln(max_abs) / period: the growth rate of the
        amplitude of the linearised response.
    monodromy : ndarray (2N, 2N)
    steps : int
        RK4 steps per period (0: adaptive DOP853).
    """

    multipliers: np.ndarray
    max_abs: float
    stable: bool
    period: float
    exponent: float
    monodromy: np.ndarray
    steps: int


@dataclass(frozen=True)
class StabilityChart:
    """Largest Floquet multiplier over a (lambda / omega_1, mu) grid at fixed c_0.

    Parameters
    ----------
    frequency_ratio : ndarray (n_lambda,) [-]
        lambda / omega_1, omega_1 the exact steady-flow fundamental at c_0
        (``fem_tether.exact.fluid_string_omega``, gyroscopic term included).
    amplitude : ndarray (n_mu,) [-]
        mu.
    max_multiplier : ndarray (n_mu, n_lambda) [-]
        Largest |multiplier| (inf where c_0 (1 + mu) reaches divergence).
    omega1 : float [rad/s]
    velocity : float [m/s]
        c_0.
    modes : int
    damping_ratio : float [-]
    steps : ndarray (n_lambda,) of int, optional
        RK4 steps per period of each column (those of its largest finite mu).
    """

    frequency_ratio: np.ndarray
    amplitude: np.ndarray
    max_multiplier: np.ndarray
    omega1: float
    velocity: float
    modes: int
    damping_ratio: float
    steps: np.ndarray | None = None

    @property
    def unstable(self) -> np.ndarray:
        """Mask of the points with a multiplier of modulus >= 1."""
        return self.max_multiplier >= 1.0


def _plane_parts(model: GalerkinModel):
    """(A_0, A_c, A_cc, A_cdot) of one plane: A(t) = A_0 + c A_c + c^2 A_cc + c_dot A_cdot."""
    n = model.modes
    z = np.zeros((2 * n, 2 * n))
    a0 = z.copy()
    a0[:n, n:] = np.eye(n)
    a0[n:, :n] = -model.stiffness_tension
    a0[n:, n:] = -model.damping * np.eye(n)
    ac = z.copy()
    ac[n:, n:] = -model.gyroscopic
    acc = z.copy()
    acc[n:, :n] = model.stiffness_flow
    acd = z.copy()
    acd[n:, :n] = -model.acceleration
    return a0, ac, acc, acd


def _plane_matrix(
    model: GalerkinModel, amplitude, frequency: float, phase, parts=None
) -> np.ndarray:
    """A(phase) for arrays of amplitudes (P,) -> (P, 2N, 2N) [1/s].

    ``parts``: the model's :func:`_plane_parts` when the caller has them (built once).
    """
    a0, ac, acc, acd = _plane_parts(model) if parts is None else parts
    c0 = model.params.velocity
    mu = np.asarray(amplitude, dtype=float)[:, None, None]
    c = c0 * (1.0 + mu * np.cos(phase))
    cdot = -c0 * mu * frequency * np.sin(phase)
    return a0 + c * ac + c * c * acc + cdot * acd


#: Memory for the A(tau) matrices of one chunk of steps of :func:`monodromy_points`, and
#: of one eigenvalue call of :func:`spectral_bounds` [bytes].
CHUNK_BYTES = 16 * 2**20
#: Phases of one period at which :func:`spectral_bounds` samples A(t).
BOUND_PHASES = 16


def spectral_bounds(model: GalerkinModel, amplitudes, frequencies) -> np.ndarray:
    """Largest |eigenvalue| of A(t) over 16 phases of one period, per point [1/s].

    One eigenvalue call over the stack of every point's 16 matrices (the model's parts
    built once); a point's value does not depend on the others (the same operations on
    its own matrices as :func:`spectral_bound`).

    Parameters
    ----------
    model : GalerkinModel
        Supplies the matrices and c_0 (its own mu and lambda are ignored).
    amplitudes : array (P,) or float [-]
        mu of each point.
    frequencies : array (P,) or float [rad/s]
        lambda of each point (broadcast against ``amplitudes``).

    Returns
    -------
    ndarray (P,)
    """
    parts = _plane_parts(model)
    mus, lams = np.broadcast_arrays(
        np.asarray(amplitudes, dtype=float), np.asarray(frequencies, dtype=float)
    )
    mus, lams = mus.ravel(), lams.ravel()
    if not mus.size:
        return np.empty(0)
    phases = np.linspace(0.0, 2.0 * np.pi, BOUND_PHASES, endpoint=False)
    out = np.empty(mus.size)
    # points per eigenvalue call: the stacked A(t) within CHUNK_BYTES
    block = max(1, CHUNK_BYTES // (8 * phases.size * parts[0].size))
    for start in range(0, mus.size, block):
        mu, lam = mus[start : start + block], lams[start : start + block]
        mats = np.empty((mu.size, phases.size) + parts[0].shape)
        for k, phase in enumerate(phases):
            mats[:, k] = _plane_matrix(model, mu, lam[:, None, None], phase, parts)
        out[start : start + mu.size] = np.max(np.abs(np.linalg.eigvals(mats)), axis=(1, 2))
    return out


def spectral_bound(model: GalerkinModel, amplitude: float, frequency: float) -> float:
    """Largest |eigenvalue| of A(t) over 16 phases of one period [1/s] (one point of
    :func:`spectral_bounds`)."""
    return float(spectral_bounds(model, amplitude, frequency)[0])


def rk4_step_counts(model: GalerkinModel, amplitudes, frequencies) -> np.ndarray:
    """RK4 steps per period of each point: h * max|eig A(t)| <= STEP_TARGET, at least 64.

    Parameters
    ----------
    model : GalerkinModel
    amplitudes : array (P,) or float [-]
    frequencies : array (P,) or float [rad/s]
        lambda > 0 (broadcast against ``amplitudes``).

    Returns
    -------
    ndarray (P,) of int
        The :func:`rk4_steps` of each point (one :func:`spectral_bounds` call).
    """
    mus, lams = np.broadcast_arrays(
        np.asarray(amplitudes, dtype=float), np.asarray(frequencies, dtype=float)
    )
    mus, lams = mus.ravel(), lams.ravel()
    period = 2.0 * np.pi / lams
    bound = spectral_bounds(model, mus, lams)
    return np.maximum(64, np.ceil(period * bound / STEP_TARGET).astype(int))


def rk4_steps(model: GalerkinModel, amplitude: float, frequency: float) -> int:
    """RK4 steps per period: h * max|eig A(t)| <= STEP_TARGET, at least 64."""
    return int(rk4_step_counts(model, amplitude, frequency)[0])


def _entry_terms(parts) -> list[tuple[tuple[int, ...], np.ndarray]]:
    """The nonzero entries of A(tau) grouped by which parts (A_0, A_c, A_cc, A_cdot) are
    nonzero there: [(parts, flat entry indices)].

    An entry's value (A_0 + c A_c + c^2 A_cc + c_dot A_cdot) / lambda is the same (bit for
    bit) with its zero parts left out: a term 0 x c is +-0, and x + (+-0) = x. The
    monodromy builds only these entries (about half of A, a quarter of the terms).
    """
    nonzero = np.stack([np.ravel(part) != 0.0 for part in parts])  # (4, (2N)^2)
    groups: dict[tuple[int, ...], list[int]] = {}
    for entry in np.flatnonzero(nonzero.any(axis=0)):
        groups.setdefault(tuple(np.flatnonzero(nonzero[:, entry])), []).append(int(entry))
    return [(terms, np.array(entries)) for terms, entries in groups.items()]


def monodromy_points(
    model: GalerkinModel,
    amplitudes,
    frequencies,
    steps,
    progress: Callable[[int, int], None] | None = None,
) -> np.ndarray:
    """Monodromy matrices of a set of (mu, lambda) points, one batched classical RK4.

    Integrates dPhi/dtau = A(tau) Phi / lambda over tau = lambda t in [0, 2 pi],
    Phi(0) = I, for every point at once: point p takes ``steps[p]`` equal steps
    h_p = 2 pi / steps[p]. The points are ordered by decreasing steps, so the points
    still running at step k are a leading block of the stack (a point stops when its
    period is done); the stages are numpy batched matmuls over that block. A point's
    arithmetic is the same whatever else is in the batch.

    Parameters
    ----------
    model : GalerkinModel
        Supplies the matrices and c_0 (its own mu and lambda are ignored).
    amplitudes : array (P,) [-]
        mu of each point.
    frequencies : array (P,) or float [rad/s]
        lambda of each point (broadcast against ``amplitudes``).
    steps : array (P,) or int
        RK4 steps per period of each point (>= 1).
    progress : callable(finished, total), optional
        Called after each chunk of steps with the number of points finished so far
        (those with the fewest steps finish first).

    Returns
    -------
    ndarray (P, 2N, 2N)
    """
    a0, ac, acc, acd = _plane_parts(model)
    c0 = model.params.velocity
    mus, lams, counts = np.broadcast_arrays(
        np.asarray(amplitudes, dtype=float),
        np.asarray(frequencies, dtype=float),
        np.asarray(steps, dtype=int),
    )
    mus, lams, counts = mus.ravel(), lams.ravel(), counts.ravel()
    if counts.size and counts.min() < 1:
        raise ValueError(f"RK4 steps per period must be >= 1, got {counts.min()}")
    order = np.argsort(-counts, kind="stable")
    mus, lams, counts = mus[order], lams[order], counts[order]
    n2 = a0.shape[0]
    flat = [np.ravel(part) for part in (a0, ac, acc, acd)]
    entries = _entry_terms((a0, ac, acc, acd))
    state = np.broadcast_to(np.eye(n2), (counts.size, n2, n2)).copy()
    # running[k]: the points with more than k steps (a leading block: counts decrease)
    total = int(counts[0]) if counts.size else 0
    running = np.searchsorted(-counts, -np.arange(total), side="left")
    first = 0
    while first < total:
        p = int(running[first])
        count = min(128, total - first, max(1, CHUNK_BYTES // (16 * p * n2 * n2)))
        mu = mus[:p, None, None]
        frequency = lams[:p, None, None]
        steps = counts[:p, None, None]
        h = 2.0 * np.pi / steps
        scale = 1.0 / frequency
        # A at the step starts, midpoints and ends of this chunk: tau = (first + k/2) h
        tau = (first + 0.5 * np.arange(2 * count + 1))[:, None, None, None] * h
        c = c0 * (1.0 + mu * np.cos(tau))
        cdot = -c0 * mu * frequency * np.sin(tau)
        # a = (a0 + c * ac + (c * c) * acc + cdot * acd) * scale, entry by entry without
        # its zero terms (_entry_terms: the same values), the zero entries left zero
        shape = (2 * count + 1, p)
        factors = [None, c.reshape(shape + (1,)), None, cdot.reshape(shape + (1,))]
        factors[2] = factors[1] * factors[1]
        a = np.zeros(shape + (n2 * n2,))
        for terms, idx in entries:
            value = None
            for term in terms:
                part = flat[term][idx]
                x = part if term == 0 else factors[term] * part
                value = x if value is None else value + x
            a[:, :, idx] = value * scale.reshape(p, 1)
        a = a.reshape(shape + (n2, n2))
        for k in range(count):
            q = int(running[first + k])
            phi, hq = state[:q], h[:q]
            a_start, a_mid, a_end = a[2 * k, :q], a[2 * k + 1, :q], a[2 * k + 2, :q]
            k1 = a_start @ phi
            k2 = a_mid @ (phi + (0.5 * hq) * k1)
            k3 = a_mid @ (phi + (0.5 * hq) * k2)
            k4 = a_end @ (phi + hq * k3)
            phi += (hq / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
        first += count
        if progress is not None:
            progress(counts.size - (int(running[first]) if first < total else 0), counts.size)
    out = np.empty_like(state)
    out[order] = state
    return out


def monodromy_batch(model: GalerkinModel, amplitudes, frequency: float, steps: int) -> np.ndarray:
    """Monodromy matrices for several mu at one lambda (:func:`monodromy_points`).

    Parameters
    ----------
    model : GalerkinModel
        Supplies the matrices and c_0 (its own mu and lambda are ignored).
    amplitudes : array (P,) [-]
    frequency : float [rad/s]
        lambda.
    steps : int
        RK4 steps per period.

    Returns
    -------
    ndarray (P, 2N, 2N)
    """
    return monodromy_points(model, amplitudes, float(frequency), int(steps))


def monodromy_reference(
    model: GalerkinModel,
    amplitude: float,
    frequency: float,
    rtol: float = 1e-11,
    atol: float = 1e-13,
) -> np.ndarray:
    """Monodromy matrix by adaptive DOP853 on the time-domain system (independent check)."""
    n2 = 2 * model.modes
    period = 2.0 * np.pi / frequency
    parts = _plane_parts(model)  # once, not per right-hand side

    def fun(t, y):
        a = _plane_matrix(model, [amplitude], frequency, frequency * t, parts)[0]
        return (a @ y.reshape(n2, n2)).ravel()

    sol = solve_ivp(fun, (0.0, period), np.eye(n2).ravel(), method="DOP853", rtol=rtol, atol=atol)
    if sol.status != 0:
        raise ConvergenceError(f"monodromy (DOP853) failed: {sol.message}")
    return sol.y[:, -1].reshape(n2, n2)


def rk4_monodromy_error(
    model: GalerkinModel, amplitude: float, frequency: float, steps: int
) -> float:
    """Error model of the batched RK4 monodromy, relative to ||Phi|| [-].

    Classical RK4 on y' = A(t) y with h max|eig A| = h rho: the local error of an
    oscillatory mode is its phase error (h rho)^5 / 120 per step (amplitude error
    (h rho)^6 / 72), accumulated over the ``steps`` of one period:
    steps (h rho)^5 / 120, h = 2 pi / (lambda steps).
    """
    h_rho = 2.0 * math.pi / (frequency * steps) * spectral_bound(model, amplitude, frequency)
    return steps * h_rho**5 / 120.0


def multiplier_condition(phi: np.ndarray) -> float:
    """Condition number ||l|| ||r|| / |l^H r| of the largest-modulus eigenvalue of Phi [-]."""
    from scipy.linalg import eig

    w, left, right = eig(phi, left=True, right=True)
    k = int(np.argmax(np.abs(w)))
    lv, rv = left[:, k], right[:, k]
    return float(np.linalg.norm(lv) * np.linalg.norm(rv) / abs(np.vdot(lv, rv)))


@dataclass(frozen=True)
class MathieuLimit:
    """First-order principal tongue of the one-mode model at one (c_0, mu).

    With N = 1 the pulsating model is q'' + d q' + omega_bar^2 (1 + eps cos(lambda t)
    + eps_2 cos(2 lambda t)) q = 0 (c^2 = c_0^2 (1 + mu^2/2 + 2 mu cos + (mu^2/2) cos 2)),
    omega_bar^2 = (pi/l)^2 (T - rho_F c_0^2 (1 + mu^2/2)) / m,
    eps = 2 mu rho_F c_0^2 / (T - rho_F c_0^2 (1 + mu^2/2)), eps_2 = eps mu / 4 (the
    c_dot and gyroscopic terms have no diagonal). q = exp(-d t/2) p gives a Mathieu
    equation for p with omega_d^2 = omega_bar^2 - d^2/4; at the tongue centre
    lambda = 2 omega_d its first-order growth rate is eps omega_bar^2 / (4 omega_d), so
    the Floquet exponent is that minus d / 2.

    Parameters
    ----------
    amplitude : float [-]
        mu.
    epsilon : float [-]
        eps.
    frequency : float [rad/s]
        lambda = 2 omega_d (the centre of the principal tongue).
    growth : float [1/s]
        eps omega_bar^2 / (4 omega_d) (first order in eps).
    exponent : float [1/s]
        growth - d / 2.
    """

    amplitude: float
    epsilon: float
    frequency: float
    growth: float
    exponent: float


def mathieu_limit(params: FlowParameters, amplitude: float) -> MathieuLimit:
    """The one-mode Mathieu limit of ``params`` at pulsation amplitude mu (see MathieuLimit).

    Raises
    ------
    ValueError
        No modulation (c_0 = 0), or a mode that is not underdamped.
    """
    mu = float(amplitude)
    rf, c0, m = params.fluid_mass_per_length, params.velocity, params.mass_per_length
    p_mean = params.tension - rf * c0**2 * (1.0 + 0.5 * mu**2)
    eps = 2.0 * mu * rf * c0**2 / p_mean
    if not eps > 0.0 or p_mean <= 0.0:
        raise ValueError("no parametric modulation of the one-mode model (c_0 mu = 0)")
    omega_bar2 = (math.pi / params.length) ** 2 * p_mean / m
    d = params.damping_rate
    omega_d2 = omega_bar2 - 0.25 * d * d
    if omega_d2 <= 0.0:
        raise ValueError("the first mode is overdamped: no principal tongue")
    omega_d = math.sqrt(omega_d2)
    growth = eps * omega_bar2 / (4.0 * omega_d)
    return MathieuLimit(mu, eps, 2.0 * omega_d, growth, growth - 0.5 * d)


def floquet_result(phi: np.ndarray, frequency: float, steps: int) -> FloquetResult:
    """The Floquet multipliers, stability verdict and exponent of one monodromy matrix.

    The one place a monodromy becomes a :class:`FloquetResult` (the analysis, the
    chart and the sweep's batch executor all call it, so their rows cannot drift).

    Parameters
    ----------
    phi : ndarray, shape (2n, 2n)
        Monodromy matrix over one pulsation period.
    frequency : float [rad/s]
        Pulsation frequency lambda (period 2 pi / lambda).
    steps : int
        RK4 steps of the period integration (recorded).

    Returns
    -------
    FloquetResult
        Multipliers sorted by decreasing modulus; stable when the largest is at most
        1 + :data:`MARGINAL`; exponent log|multiplier_max| / period [1/s].
    """
    mult = np.linalg.eigvals(phi)
    mult = mult[np.argsort(-np.abs(mult), kind="stable")]
    max_abs = float(np.abs(mult[0]))
    period = 2.0 * np.pi / frequency
    return FloquetResult(
        mult,
        max_abs,
        bool(max_abs <= 1.0 + MARGINAL),
        period,
        float(math.log(max_abs) / period),
        phi,
        steps,
    )


def floquet_multipliers(
    model: GalerkinModel,
    *,
    pulsation_amplitude: float | None = None,
    pulsation_frequency: float | None = None,
    steps: int | None = None,
    method: str = "rk4",
) -> FloquetResult:
    """Floquet multipliers of the linearised pulsating system at one point.

    Parameters
    ----------
    model : GalerkinModel
        N modes per plane at the flow of ``model.params`` (``GalerkinModel.from_case``
        builds it from a case).
    pulsation_amplitude, pulsation_frequency : float, optional [-], [rad/s]
        Override mu and lambda.
    steps : int, optional
        RK4 steps per period (default from the spectral bound, ``rk4_steps``).
    method : {"rk4", "DOP853"}
        Batched fixed-step RK4 or the adaptive reference.

    Returns
    -------
    FloquetResult

    Raises
    ------
    SolveError
        Divergence: c_0 (1 + mu) >= sqrt(T / rho_F).
    CaseError
        Steady flow (mu = 0 or lambda = 0): no period.
    """
    params = model.params
    mu = params.pulsation_amplitude if pulsation_amplitude is None else pulsation_amplitude
    lam = params.pulsation_frequency if pulsation_frequency is None else pulsation_frequency
    if not lam > 0.0:
        raise CaseError(
            f"fluid.pulsation_frequency = {lam!r} rad/s: Floquet analysis needs a pulsating "
            "flow (lambda > 0)"
        )
    check_divergence(replace(params, pulsation_amplitude=mu))
    if method == "rk4":
        steps = rk4_steps(model, mu, lam) if steps is None else int(steps)
        phi = monodromy_batch(model, [mu], lam, steps)[0]
    elif method == "DOP853":
        phi = monodromy_reference(model, mu, lam)
        steps = 0
    else:
        raise CaseError(f"Floquet method {method!r}: unknown. Supported: ['DOP853', 'rk4']")
    return floquet_result(phi, lam, steps)


@dataclass(frozen=True)
class FloquetChart:
    """Floquet multipliers over a (mu, lambda) grid at fixed c_0 (:func:`floquet_chart`).

    Parameters
    ----------
    frequencies : ndarray (n_lambda,) [rad/s]
        lambda of the columns.
    amplitudes : ndarray (n_mu,) [-]
        mu of the rows.
    steps : ndarray (n_lambda,) of int
        RK4 steps per period of each column (0 where the whole column diverges).
    multipliers : ndarray (n_mu, n_lambda, 2N) complex [-]
        Eigenvalues of each monodromy matrix, by decreasing modulus (nan where
        c_0 (1 + mu) reaches divergence).
    monodromy : ndarray (n_mu, n_lambda, 2N, 2N) [-]
        (nan where divergent.)
    velocity : float [m/s]
        c_0.
    modes : int
    """

    frequencies: np.ndarray
    amplitudes: np.ndarray
    steps: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray = field(repr=False)
    velocity: float
    modes: int

    @property
    def divergent(self) -> np.ndarray:
        """(n_mu, n_lambda) mask of the points at or beyond divergence (not integrated)."""
        return np.isnan(self.multipliers[..., 0])

    @property
    def max_abs(self) -> np.ndarray:
        """Largest |multiplier| (n_mu, n_lambda) [-] (inf where divergent)."""
        return np.where(self.divergent, np.inf, np.abs(self.multipliers[..., 0]))

    @property
    def stable(self) -> np.ndarray:
        """``max_abs <= 1 + MARGINAL`` (the :class:`FloquetResult` verdict), per point."""
        return self.max_abs <= 1.0 + MARGINAL

    @property
    def period(self) -> np.ndarray:
        """2 pi / lambda of the columns (n_lambda,) [s]."""
        return 2.0 * np.pi / self.frequencies

    @property
    def exponent(self) -> np.ndarray:
        """ln(max_abs) / period (n_mu, n_lambda) [1/s] (inf where divergent)."""
        return np.log(self.max_abs) / self.period

    def point(self, i: int, j: int) -> FloquetResult:
        """The :class:`FloquetResult` of amplitude ``i`` and frequency ``j``.

        Raises
        ------
        ValueError
            The point is divergent (no multipliers).
        """
        if self.divergent[i, j]:
            raise ValueError(f"chart point ({i}, {j}) is at or beyond divergence")
        return floquet_result(self.monodromy[i, j], float(self.frequencies[j]), int(self.steps[j]))


def floquet_chart(
    model: GalerkinModel,
    frequencies,
    amplitudes,
    *,
    steps=None,
    progress: Callable[[int, int], None] | None = None,
) -> FloquetChart:
    """Floquet multipliers of every (mu, lambda) of a grid, one batched integration.

    All the grid's monodromy matrices are integrated together (:func:`monodromy_points`);
    a pure function of the model and the arrays (no processes, no state).

    Parameters
    ----------
    model : GalerkinModel
        N modes per plane at c_0 = ``model.params.velocity`` (its mu, lambda ignored).
    frequencies : array (n_lambda,) [rad/s]
        lambda > 0.
    amplitudes : array (n_mu,) [-]
        mu >= 0; those with c_0 (1 + mu) at or beyond the divergence speed are not
        integrated (nan multipliers).
    steps : int or array (n_lambda,), optional
        RK4 steps per period of each column; default ``rk4_steps`` at the column's
        largest finite mu (the steps of :func:`stability_chart`).
    progress : callable(done, total), optional
        Called once per column as the columns finish (fewest steps first).

    Returns
    -------
    FloquetChart
        Point (i, j) equals ``floquet_multipliers(model, pulsation_amplitude=mu_i,
        pulsation_frequency=lambda_j, steps=chart.steps[j])`` (the same arithmetic).

    Raises
    ------
    CaseError
        A frequency that is not positive.
    SolveError
        Divergence at steady flow (c_0 itself).
    """
    params = model.params
    check_divergence(replace(params, pulsation_amplitude=0.0))
    lams = np.atleast_1d(np.asarray(frequencies, dtype=float))
    mus = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    if lams.ndim != 1 or mus.ndim != 1:
        raise ValueError("frequencies and amplitudes must be 1-D arrays")
    if not np.all(lams > 0.0):
        raise CaseError(
            f"pulsation frequencies {lams[~(lams > 0.0)]!r} rad/s: Floquet analysis needs "
            "lambda > 0"
        )
    ok = params.velocity * (1.0 + mus) < params.divergence_speed
    n2 = 2 * model.modes
    if steps is None:
        top = float(np.max(mus[ok])) if np.any(ok) else 0.0
        cols = rk4_step_counts(model, top, lams)
    else:
        cols = np.broadcast_to(np.asarray(steps, dtype=int), lams.shape).copy()
    if not np.any(ok):
        cols[:] = 0
    mult = np.full((mus.size, lams.size, n2), np.nan, dtype=complex)
    phi = np.full((mus.size, lams.size, n2, n2), np.nan)
    if np.any(ok):
        grid_mu, grid_lam = np.meshgrid(mus[ok], lams, indexing="ij")
        grid_steps = np.broadcast_to(cols, grid_mu.shape)
        report = (
            None if progress is None else _ColumnProgress(progress, lams.size, grid_mu.shape[0])
        )
        mono = monodromy_points(
            model, grid_mu.ravel(), grid_lam.ravel(), grid_steps.ravel(), progress=report
        )
        mono = mono.reshape(grid_mu.shape + (n2, n2))
        values = np.linalg.eigvals(mono)
        rank = np.argsort(-np.abs(values), axis=-1, kind="stable")
        phi[ok] = mono
        mult[ok] = np.take_along_axis(values, rank, axis=-1)
    elif progress is not None:
        for done in range(1, lams.size + 1):
            progress(done, lams.size)
    return FloquetChart(lams, mus, cols, mult, phi, params.velocity, model.modes)


@dataclass
class _ColumnProgress:
    """Points finished by :func:`monodromy_points` -> chart columns done, one call each."""

    report: Callable[[int, int], None]
    columns: int
    rows: int
    done: int = 0

    def __call__(self, finished: int, total: int) -> None:
        for column in range(self.done + 1, finished // self.rows + 1):
            self.report(column, self.columns)
        self.done = max(self.done, finished // self.rows)


class _StderrBar:
    """A one-line progress bar on stderr."""

    def __init__(self, label: str):
        self.label = label

    def __call__(self, done: int, total: int) -> None:
        width = 30
        full = int(width * done / total)
        sys.stderr.write(f"\r{self.label} [{'#' * full}{'.' * (width - full)}] {done}/{total}")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def stability_chart(
    model: GalerkinModel,
    *,
    frequency_ratios=None,
    amplitudes=None,
    workers: int | None = None,
    progress: bool | Callable[[int, int], None] | None = None,
) -> StabilityChart:
    """Largest Floquet multiplier over a (lambda / omega_1, mu) grid at the case's c_0.

    The grid is one batched integration (:func:`floquet_chart`); this adapter scales the
    frequencies by the exact omega_1 and keeps the largest moduli.

    Parameters
    ----------
    model : GalerkinModel
        N modes per plane at the case's c_0 (``model.params``).
    frequency_ratios : array, optional [-]
        lambda / omega_1 (default 40 points in [0.5, 4.5]).
    amplitudes : array, optional [-]
        mu (default 40 points in [0, 0.8], cut below divergence).
    workers : int, optional
        Ignored (kept for callers): the chart is one batched integration in this
        process (it used to run its columns in a process pool).
    progress : bool or callable(done, total), optional
        Columns done out of the total, as they finish (the columns with the fewest steps
        first). True: a bar on stderr; None: a bar only when stderr is a terminal;
        False: none.

    Returns
    -------
    StabilityChart
    """
    del workers  # one batched integration: no processes
    params = model.params
    check_divergence(replace(params, pulsation_amplitude=0.0))
    omega1 = float(params.exact_omega(1))
    ratios = (
        np.linspace(0.5, 4.5, 40)
        if frequency_ratios is None
        else np.asarray(frequency_ratios, dtype=float)
    )
    mus = np.linspace(0.0, 0.8, 40) if amplitudes is None else np.asarray(amplitudes, float)
    if progress is None:
        progress = sys.stderr.isatty()
    if progress is True:
        progress = _StderrBar("Floquet chart")
    elif progress is False:
        progress = None
    chart = floquet_chart(model, ratios * omega1, mus, progress=progress or None)
    return StabilityChart(
        ratios,
        mus,
        chart.max_abs,
        omega1,
        params.velocity,
        model.modes,
        params.damping_ratio,
        chart.steps,
    )
