"""Signal fits and estimators of the transient checks: pure numpy/scipy, no Exudyn.

Every fit the project applies to a time history lives here, whichever model made the
history (Exudyn, the Galerkin model, a test's exact signal):

- one or several sines: :func:`fit_damped_sine` (frequency and growth of
  exp(sigma t)(A cos wt + B sin wt)), :func:`fit_frequencies` (undamped multi-sine, with its
  left-out-component bound);
- frequency estimators: :func:`zero_crossing_frequency`, :func:`phase_frequency` (slope of
  the unwrapped phase of a complex modal coordinate) and its reference for a varying rate,
  :func:`least_squares_slope_of_integral`;
- growth: :func:`envelope`, :func:`fit_growth_rate` (log-envelope), :func:`windowed_growth_rate`
  (log-RMS over windows);
- differences: :func:`normalised_rms_difference`, :func:`cumulative_rms`;
- the integrators' period error on a linear oscillation, to undo on a fitted frequency:
  :func:`trapezoidal_frequency`, :func:`generalized_alpha_frequency` and its inverse
  :func:`generalized_alpha_correction`.

Error models (tests/test_signals.py measures each against exact signals): the
least-squares fits are exact on a noise-free signal of their own model (round-off), and
in white noise of RMS s approach the Cramer-Rao bound on the frequency,
sqrt(12) s / (A T sqrt(N)), falling as T^-3/2 at a fixed sampling rate; the zero-crossing
estimate interpolates each root of a sine linearly, within (omega dt)^3 / (36 sqrt(3) omega)
of it, so its relative error is at most twice that over the record (falls as 1/T); a
sampled envelope peak is low by at most (omega dt)^2 / 8 in log, so the log-envelope slope
errs by at most ~3 (omega dt)^2 / (8 W) over a window W; a left-out component biases a sine
fit by at most ~ 12 r/(Delta T^2) (:func:`fit_frequencies`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fem_tether.errors import SolveError

# ---------------------------------------------------------------------------
# Sine fits
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SignalFit:
    """Frequency and growth rate fitted to a history.

    Parameters
    ----------
    omega : float [rad/s]
        Least-squares frequency of x(t) = exp(sigma t) (A cos wt + B sin wt).
    growth_rate : float [1/s]
        sigma.
    residual : float [-]
        RMS residual of the fit over RMS of the signal.
    """

    omega: float
    growth_rate: float
    residual: float


def fit_damped_sine(t: np.ndarray, x: np.ndarray, omega_guess: float) -> SignalFit:
    """Fit x(t) ~ exp(sigma t) (A cos wt + B sin wt) by variable projection.

    A and B enter linearly (solved exactly for each (w, sigma)); w and sigma
    by ``scipy.optimize.least_squares`` from ``omega_guess`` and sigma = 0.

    Parameters
    ----------
    t : ndarray [s]
    x : ndarray [m]
    omega_guess : float [rad/s]

    Returns
    -------
    SignalFit
    """
    from scipy.optimize import least_squares

    t = np.asarray(t, float)
    x = np.asarray(x, float)
    scale = np.sqrt(np.mean(x**2))

    def residual(p):
        w, sig = p
        env = np.exp(sig * (t - t[0]))
        basis = np.column_stack([env * np.cos(w * t), env * np.sin(w * t)])
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        return (basis @ coef - x) / scale

    # coarse scan around the guess (the cost is multimodal in w)
    ws = omega_guess * np.linspace(0.9, 1.1, 201)
    w0 = ws[np.argmin([np.sum(residual((w, 0.0)) ** 2) for w in ws])]
    sol = least_squares(
        residual,
        x0=[w0, 0.0],
        x_scale=[omega_guess * 1e-3, 1e-4],
        xtol=1e-14,
        ftol=1e-14,
        gtol=1e-14,
    )
    return SignalFit(float(sol.x[0]), float(sol.x[1]), float(np.sqrt(np.mean(sol.fun**2))))


@dataclass(frozen=True)
class FrequencyFit:
    """Frequencies fitted to a multi-sine history.

    Parameters
    ----------
    omega : ndarray [rad/s]
        In the order of the guesses (not sorted).
    residual : float [-]
        RMS of the fit residual over the RMS of the signal (trend removed).
    amplitude : ndarray [m]
        Amplitude sqrt(A_k^2 + B_k^2) of each fitted sine.
    residual_rms : float [m]
        RMS of the fit residual: bounds the RMS of any component left out of the fit.
    """

    omega: np.ndarray
    residual: float
    amplitude: np.ndarray = field(default_factory=lambda: np.zeros(0))
    residual_rms: float = 0.0

    def left_out_ratio(self) -> np.ndarray:
        """Largest amplitude of a component left out, over each fitted amplitude [-]:
        a sine of amplitude A has RMS A/sqrt(2) <= the residual's RMS."""
        with np.errstate(divide="ignore"):
            return math.sqrt(2.0) * self.residual_rms / self.amplitude


def fit_frequencies(
    t: np.ndarray, x: np.ndarray, guesses, *, trend: bool = False, full: bool = False
):
    """Least-squares frequencies [rad/s] of x(t) = sum_k A_k cos w_k t + B_k sin w_k t.

    Variable projection (amplitudes linear), ``scipy.optimize.least_squares``
    from ``guesses`` (e.g. the FFT peaks or an independent estimate), plus a
    constant (and a linear trend with ``trend``). Undamped model: the trapezoidal rule
    has no amplitude error.

    Bias: a component left out of the model, of relative amplitude r at a distance
    Delta [rad/s] from a fitted frequency, shifts it by at most ~ 12 r / (Delta T^2)
    for one fitted sine over a record T (the slope of the periodogram's cross term
    over its curvature T^4/24); measured up to 18 r / (Delta T^2) with several sines
    fitted at once (T = 100 ... 1600 s, Delta = 0.3 ... 3 rad/s).

    Parameters
    ----------
    t : ndarray [s]
    x : ndarray [m]
    guesses : sequence of float [rad/s]
    trend : bool
        Also fit a linear trend (the drift of an index-2 constrained rotation).
    full : bool
        Return a :class:`FrequencyFit` (in the order of the guesses, with the residual)
        instead of the sorted frequencies.

    Returns
    -------
    ndarray [rad/s], sorted; or FrequencyFit
    """
    from scipy.optimize import least_squares

    t = np.asarray(t, float)
    x = np.asarray(x, float)
    scale = np.sqrt(np.mean(x**2))
    guesses = np.asarray(guesses, float)

    def residual(w):
        cols = [np.ones_like(t)] + ([t - t.mean()] if trend else [])
        for wk in w:
            cols += [np.cos(wk * t), np.sin(wk * t)]
        basis = np.column_stack(cols)
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        return (basis @ coef - x) / scale

    # refine each guess on a grid first (FFT resolution 2 pi / duration)
    resolution = 2.0 * np.pi / (t[-1] - t[0])
    w = guesses.copy()
    for k in range(w.size):
        grid = w[k] + resolution * np.linspace(-1.0, 1.0, 41)
        costs = []
        for g in grid:
            trial = w.copy()
            trial[k] = g
            costs.append(np.sum(residual(trial) ** 2))
        w[k] = grid[int(np.argmin(costs))]
    sol = least_squares(
        residual, x0=w, x_scale=resolution * 1e-2, xtol=1e-15, ftol=1e-15, gtol=1e-15
    )
    if not full:
        return np.sort(sol.x)
    base = [np.ones_like(t)] + ([t - t.mean()] if trend else [])
    coef, *_ = np.linalg.lstsq(np.column_stack(base), x, rcond=None)
    oscillation = np.sqrt(np.mean((x - np.column_stack(base) @ coef) ** 2))
    residual_rms = float(np.sqrt(np.mean(sol.fun**2))) * scale
    rms = residual_rms / oscillation if oscillation > 0 else math.inf
    cols = base + [f(wk * t) for wk in sol.x for f in (np.cos, np.sin)]
    coef, *_ = np.linalg.lstsq(np.column_stack(cols), x, rcond=None)
    ab = coef[len(base) :].reshape(-1, 2)
    return FrequencyFit(np.asarray(sol.x, float), rms, np.hypot(ab[:, 0], ab[:, 1]), residual_rms)


# ---------------------------------------------------------------------------
# Frequency estimators
# ---------------------------------------------------------------------------


def zero_crossing_frequency(t: np.ndarray, signal: np.ndarray) -> float:
    """Mean circular frequency [rad/s] from the first and last zero crossing (linear interp.)."""
    s = np.asarray(signal)
    i = np.nonzero(np.sign(s[:-1]) * np.sign(s[1:]) < 0)[0]
    if i.size < 3:
        raise SolveError("frequency estimate: fewer than 3 zero crossings")
    tc = t[i] - s[i] * (t[i + 1] - t[i]) / (s[i + 1] - s[i])
    return float(np.pi * (tc.size - 1) / (tc[-1] - tc[0]))


def phase_frequency(t: np.ndarray, z: np.ndarray) -> float:
    """Least-squares slope [rad/s] of the unwrapped phase of a complex signal z(t).

    For z = z_0 exp((sigma + i omega) t) the phase is omega t + arg z_0 exactly, so the
    slope is omega to round-off for any record length; the samples must follow the
    phase (|omega| dt < pi, else the unwrapping aliases).

    Parameters
    ----------
    t : ndarray [s]
    z : ndarray (complex) [any unit], nowhere 0

    Returns
    -------
    float [rad/s]
    """
    t = np.asarray(t, dtype=float)
    phase = np.unwrap(np.angle(np.asarray(z)))
    slope = np.polyfit(t - t.mean(), phase, 1)[0]
    return float(slope)


def least_squares_slope_of_integral(t: np.ndarray, rate: np.ndarray) -> float:
    """LSQ slope of phi(t) = int_0^t rate dt' on the samples t [unit of rate].

    The reference for :func:`modal_phase_frequency` when the frequency varies over the
    record (a damped nonlinear history): the same estimator applied to the expected phase.
    """
    t = np.asarray(t, dtype=float)
    rate = np.asarray(rate, dtype=float)
    phi = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    tc = t - t.mean()
    return float(np.sum(tc * phi) / np.sum(tc * tc))


# ---------------------------------------------------------------------------
# Growth rates
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class GrowthFit:
    """Exponential growth rate fitted to the envelope of a history.

    Parameters
    ----------
    rate : float [1/s]
        sigma of |v| ~ exp(sigma t).
    window : tuple of float [s]
        (t_start, t_end) of the fit.
    residual : float [-]
        RMS of the log-envelope residual (small: growth is exponential there).
    """

    rate: float
    window: tuple[float, float]
    residual: float


def envelope(t: np.ndarray, signal: np.ndarray):
    """Peaks of |signal| (local maxima): the envelope samples (t_peak [s], |v| [m])."""
    a = np.abs(np.asarray(signal))
    inner = (a[1:-1] >= a[:-2]) & (a[1:-1] > a[2:]) & (a[1:-1] > 0)
    idx = np.nonzero(inner)[0] + 1
    return np.asarray(t)[idx], a[idx]


def fit_growth_rate(
    t: np.ndarray,
    signal: np.ndarray,
    window: tuple[float, float] | None = None,
    saturation: float = 0.3,
) -> GrowthFit:
    """Least-squares slope of log(envelope) over a window where growth is exponential.

    Default window: from the first 10 % of the history (transients of the initial
    shape die out) to the time where the envelope first reaches ``saturation`` times
    its overall maximum (before the stretching term saturates the growth); with a
    decaying or bounded response, the whole history from 10 %.

    Parameters
    ----------
    t : ndarray [s]
    signal : ndarray [m]
    window : (t_start, t_end) [s], optional
    saturation : float [-]

    Returns
    -------
    GrowthFit
    """
    tp, ap = envelope(t, signal)
    if tp.size < 4:
        raise SolveError("growth-rate fit: fewer than 4 envelope peaks in the history")
    if window is None:
        t0 = t[0] + 0.1 * (t[-1] - t[0])
        big = np.nonzero(ap >= saturation * ap.max())[0]
        t1 = tp[big[0]] if big.size and tp[big[0]] > t0 + 0.2 * (t[-1] - t0) else t[-1]
        window = (float(t0), float(t1))
    sel = (tp >= window[0]) & (tp <= window[1])
    if sel.sum() < 4:
        raise SolveError(f"growth-rate fit: fewer than 4 envelope peaks in window {window}")
    coef = np.polyfit(tp[sel], np.log(ap[sel]), 1)
    res = np.log(ap[sel]) - np.polyval(coef, tp[sel])
    return GrowthFit(
        float(coef[0]), (float(window[0]), float(window[1])), float(np.sqrt(np.mean(res**2)))
    )


def windowed_growth_rate(
    t: np.ndarray, x: np.ndarray, window: float, start: float | None = None
) -> float:
    """Growth rate [1/s] of the RMS of x over consecutive windows.

    log RMS(x) over windows of length ``window`` (e.g. a few pulsation
    periods, so the beating of modes averages out) fitted by a straight line
    from ``start`` (default: after the first 15 % of the run).

    Parameters
    ----------
    t : ndarray [s]
    x : ndarray [m]
    window : float [s]
    start : float [s], optional

    Returns
    -------
    float [1/s]
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    n_win = int((t[-1] - t[0]) // window)
    if n_win < 4:
        raise SolveError(f"growth-rate fit: {n_win} windows of {window:g} s in the run; need 4")
    edges = t[0] + window * np.arange(n_win + 1)
    centres, rms = [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (t >= lo) & (t < hi)
        centres.append(t[sel].mean())
        rms.append(np.sqrt(np.mean(x[sel] ** 2)))
    centres = np.array(centres)
    start = t[0] + 0.15 * (t[-1] - t[0]) if start is None else start
    sel = centres >= start
    if sel.sum() < 3:
        raise SolveError("growth-rate fit: fewer than 3 windows after the start")
    return float(np.polyfit(centres[sel], np.log(np.array(rms)[sel]), 1)[0])


# ---------------------------------------------------------------------------
# Differences
# ---------------------------------------------------------------------------


def normalised_rms_difference(x: np.ndarray, reference: np.ndarray) -> float:
    """RMS(x - reference) / RMS(reference) [-] over the whole history."""
    x = np.asarray(x, float)
    reference = np.asarray(reference, float)
    return float(np.sqrt(np.mean((x - reference) ** 2) / np.mean(reference**2)))


def cumulative_rms(x: np.ndarray) -> np.ndarray:
    """RMS of x over the samples 0..k, for every k [unit of x]: the window of a
    history over which a difference stays below a level."""
    x = np.asarray(x, float)
    return np.sqrt(np.cumsum(x**2) / np.arange(1, x.size + 1))


# ---------------------------------------------------------------------------
# Period error of the time integrators
# ---------------------------------------------------------------------------


def trapezoidal_frequency(omega_numerical: np.ndarray | float, step_size: float):
    """Undo the trapezoidal rule's period error on a linear oscillation [rad/s].

    The trapezoidal rule (generalized-alpha with spectral radius 1) advances a
    linear oscillator of frequency w by the phase 2 arctan(w h / 2) per step
    without amplitude error, so a fitted w_num gives w = (2/h) tan(w_num h/2)
    exactly (leading error (w h)^2/12 removed).
    """
    return 2.0 / step_size * np.tan(0.5 * np.asarray(omega_numerical) * step_size)


def generalized_alpha_parameters(spectral_radius: float) -> tuple[float, float, float, float]:
    """(alpha_m, alpha_f, gamma, beta) of Exudyn's generalized-alpha method.

    As in Exudyn's ``CSolverImplicitSecondOrder`` (Arnold and Bruls' form, Chung and
    Hulbert's optimal parameters): alpha_m = (2 rho - 1)/(rho + 1),
    alpha_f = rho/(rho + 1), gamma = 1/2 + alpha_f - alpha_m, beta = (gamma + 1/2)^2/4;
    rho = 1 is the trapezoidal rule.
    """
    rho = float(spectral_radius)
    alpha_m = (2.0 * rho - 1.0) / (rho + 1.0)
    alpha_f = rho / (rho + 1.0)
    gamma = 0.5 + alpha_f - alpha_m
    return alpha_m, alpha_f, gamma, 0.25 * (gamma + 0.5) ** 2


def generalized_alpha_frequency(omega, step_size: float, spectral_radius: float = 1.0):
    """Frequency [rad/s] at which generalized-alpha advances x'' = -omega^2 x.

    The principal (complex) eigenvalue lambda of the one-step amplification matrix of
    q_{n+1} = q_n + h v_n + h^2 ((1/2 - beta) a_n + beta a_{n+1}),
    v_{n+1} = v_n + h ((1 - gamma) a_n + gamma a_{n+1}),
    (1 - alpha_m) a_{n+1} + alpha_m a_n = -omega^2 ((1 - alpha_f) q_{n+1} + alpha_f q_n)
    gives omega_num = arg(lambda)/h (its damping |lambda| < 1 is ~1e-7 per radian for
    rho = 0.9, omega h = 0.1). Checked against Exudyn on a mass-spring oscillator
    (rho = 1 and 0.9, omega h = 0.1 and 0.3: to 1e-8 relative). rho = 1 gives
    2 arctan(omega h/2)/h.

    Parameters
    ----------
    omega : float or ndarray [rad/s]
        Exact frequencies (omega h < pi).
    step_size : float [s]
    spectral_radius : float [-]

    Returns
    -------
    ndarray [rad/s]
    """
    alpha_m, alpha_f, gamma, beta = generalized_alpha_parameters(spectral_radius)
    out = []
    for w in np.atleast_1d(np.asarray(omega, float)):
        w2 = (w * step_size) ** 2
        a = np.array(
            [[1.0, 0.0, -beta], [0.0, 1.0, -gamma], [(1 - alpha_f) * w2, 0.0, 1 - alpha_m]]
        )
        b = np.array(
            [[1.0, 1.0, 0.5 - beta], [0.0, 1.0, 1 - gamma], [-alpha_f * w2, 0.0, -alpha_m]]
        )
        lam = np.linalg.eigvals(np.linalg.solve(a, b))
        out.append(abs(np.angle(lam[np.argmax(np.abs(lam.imag))])) / step_size)
    return np.asarray(out) if np.ndim(omega) else float(out[0])


def generalized_alpha_correction(omega_numerical, step_size: float, spectral_radius: float = 1.0):
    """Invert :func:`generalized_alpha_frequency`: the exact frequency [rad/s] of a linear
    oscillation that the integrator showed at ``omega_numerical`` (exact for a linear
    time-invariant system; rho = 1 is :func:`trapezoidal_frequency`)."""
    from scipy.optimize import brentq

    out = []
    for wn in np.atleast_1d(np.asarray(omega_numerical, float)):
        if not (0.0 < wn * step_size < 2.0):
            out.append(math.nan)
            continue

        def gap(w, wn=wn):
            return generalized_alpha_frequency(w, step_size, spectral_radius) - wn

        out.append(brentq(gap, wn, min(1.5 * wn, 3.0 / step_size), xtol=1e-15 * wn, rtol=1e-15))
    return np.asarray(out) if np.ndim(omega_numerical) else float(out[0])
