"""The signal fits (fem_tether.signals) against exact synthetic signals, without Exudyn.

Each estimator is checked on a signal whose frequency, decay and phase are known in
closed form: noise-free (the fit of its own model is exact to round-off, or its
discretisation error is bounded by a formula derived here), and with noise of stated
size against the Cramer-Rao bound and its scaling with the record length.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether import signals
from fem_tether.errors import SolveError

# --------------------------------------------------------------------------- sine fits


@pytest.mark.parametrize("sigma", [-0.01, 0.0, 0.004])
def test_fit_damped_sine_is_exact_on_its_model(sigma):
    t = np.linspace(0.0, 100.0, 2001)
    x = 0.3 * np.exp(sigma * t) * np.cos(0.7 * t + 0.4)
    fit = signals.fit_damped_sine(t, x, 0.68)
    # least squares on an exact model signal: only round-off (~1e-13 of the record)
    assert_allclose(fit.omega, 0.7, rtol=1e-10)
    assert_allclose(fit.growth_rate, sigma, rtol=0, atol=1e-11)
    assert fit.residual < 1e-10


def _crb_omega(amplitude, noise, samples, duration):
    """Cramer-Rao bound on the std of a sine's frequency [rad/s] in white noise:
    var = 12 s^2 / (A^2 dt^2 N (N^2 - 1)) (Rife and Boorstyn 1974)."""
    dt = duration / (samples - 1)
    return math.sqrt(12.0 * noise**2 / (amplitude**2 * dt**2 * samples * (samples**2 - 1)))


def test_fit_damped_sine_noise_error_follows_the_cramer_rao_bound():
    """RMS frequency error over seeded noise realisations within a factor 2 of the bound
    (the decay is fitted too, so the bound is approached, not beaten), and it falls as
    T^-3/2 with the record length (fixed sampling rate)."""
    rng = np.random.default_rng(20261223)
    amplitude, noise, omega, dt = 1.0, 0.05, 1.3, 0.2
    rms = {}
    for duration in (40.0, 160.0):
        t = np.arange(0.0, duration + 0.5 * dt, dt)
        errs = []
        for _ in range(16):
            x = amplitude * np.cos(omega * t + 0.3) + noise * rng.standard_normal(t.size)
            errs.append(signals.fit_damped_sine(t, x, omega * 1.01).omega - omega)
        rms[duration] = float(np.sqrt(np.mean(np.square(errs))))
        bound = _crb_omega(amplitude, noise, t.size, t[-1])
        assert 0.5 * bound < rms[duration] < 2.0 * bound, (duration, rms[duration], bound)
    # T^-3/2: x4 record -> x8 smaller; the RMS of 16 realisations scatters by ~ +-20 %
    assert 4.0 < rms[40.0] / rms[160.0] < 16.0


def test_fit_frequencies_resolves_three_sines():
    t = np.linspace(0.0, 400.0, 4001)
    w = np.array([0.6, 1.35, 2.07])
    x = 0.2 + np.cos(w[0] * t) + 0.3 * np.sin(w[1] * t + 1) + 0.1 * np.cos(w[2] * t - 2)
    assert_allclose(signals.fit_frequencies(t, x, w * (1 + 3e-3)), w, rtol=1e-10)
    full = signals.fit_frequencies(t, x, w * (1 + 3e-3), full=True)
    assert_allclose(full.amplitude, [1.0, 0.3, 0.1], rtol=1e-9)
    assert full.residual < 1e-10


def test_fit_frequencies_trend_removes_a_linear_drift():
    t = np.linspace(0.0, 300.0, 6001)
    x = 0.05 * t + np.sin(0.9 * t)
    assert_allclose(signals.fit_frequencies(t, x, [0.91], trend=True), [0.9], rtol=1e-10)


@pytest.mark.parametrize("duration", [200.0, 400.0, 800.0])
def test_left_out_component_bias_within_its_bound(duration):
    """A component of relative amplitude r at distance Delta left out of a one-sine fit
    shifts it by at most ~12 r / (Delta T^2) (fit_frequencies' docstring)."""
    r, delta, omega = 0.1, 0.5, 1.0
    t = np.linspace(0.0, duration, int(duration * 20) + 1)
    x = np.cos(omega * t) + r * np.cos((omega + delta) * t + 0.7)
    bias = abs(float(signals.fit_frequencies(t, x, [omega])[0]) - omega)
    bound = 12.0 * r / (delta * duration**2)
    assert 1e-3 * bound < bias <= 1.5 * bound


# --------------------------------------------------------------------------- frequency


def _zero_crossing_bound(omega, dt, span):
    """Linear interpolation of sin(u) between samples u = -a and b (a + b = d = omega dt)
    puts the root at ab(b - a)/6 + O(d^5), at most d^3 / (36 sqrt 3); the frequency
    from the first and last crossing errs by twice that over the span [-]."""
    d = omega * dt
    return 2.0 * d**3 / (36.0 * math.sqrt(3.0)) / (omega * span) * 1.01


@pytest.mark.parametrize("dt", [0.05, 0.1, 0.2])
def test_zero_crossing_frequency_within_its_interpolation_bound(dt):
    omega, phase = 1.7, 0.31
    t = np.arange(0.0, 300.0, dt)
    x = np.sin(omega * t + phase)
    measured = signals.zero_crossing_frequency(t, x)
    span = t[-1] - t[0]
    assert abs(measured / omega - 1.0) <= _zero_crossing_bound(omega, dt, span) + 1e-13


def test_zero_crossing_error_falls_with_the_record_length():
    omega, dt = 1.7, 0.2
    bounds = []
    for duration in (100.0, 400.0, 1600.0):
        t = np.arange(0.0, duration, dt)
        err = abs(signals.zero_crossing_frequency(t, np.sin(omega * t + 0.31)) / omega - 1)
        bounds.append(_zero_crossing_bound(omega, dt, duration))
        assert err <= bounds[-1]
    assert_allclose(np.array(bounds[:-1]) / bounds[1:], 4.0, rtol=0.01)


def test_zero_crossing_needs_three_crossings():
    t = np.linspace(0.0, 1.0, 50)
    with pytest.raises(SolveError, match="fewer than 3 zero crossings"):
        signals.zero_crossing_frequency(t, np.sin(2.0 * t + 0.5))


@pytest.mark.parametrize("sigma", [-0.02, 0.0, 0.01])
def test_phase_frequency_is_exact_for_a_complex_exponential(sigma):
    t = np.linspace(0.0, 50.0, 1001)
    z = (0.4 - 0.2j) * np.exp((sigma + 2.3j) * t)
    assert_allclose(signals.phase_frequency(t, z), 2.3, rtol=1e-12)


def test_slope_of_integral_against_the_exact_integral():
    """Trapezoidal integration is exact for a linear rate: the LSQ slope equals that of
    the analytic phase a t + b t^2 / 2 (fitted by numpy's polyfit, another estimator)."""
    t = np.linspace(0.0, 80.0, 801)
    a, b = 1.2, -3e-3
    expected = np.polyfit(t, a * t + 0.5 * b * t**2, 1)[0]
    assert_allclose(signals.least_squares_slope_of_integral(t, a + b * t), expected, rtol=1e-12)
    assert_allclose(signals.least_squares_slope_of_integral(t, np.full(t.size, a)), a, rtol=1e-13)


# --------------------------------------------------------------------------- growth


def test_envelope_peaks_of_a_sampled_sine_lie_on_the_exact_envelope():
    t = np.linspace(0.0, 100.0, 4001)
    sigma, omega = 0.01, 1.1
    tp, ap = signals.envelope(t, np.exp(sigma * t) * np.sin(omega * t))
    # the continuous peaks of exp(sigma t)|sin(omega t)| are at omega t* = pi/2 - atan(sigma/
    # omega) (mod pi); a sampled local maximum is within dt/2 of one, so |sin(omega t_p)|
    # lies between cos(atan(sigma/omega) + omega dt/2) and 1
    dt = t[1] - t[0]
    ratio = ap * np.exp(-sigma * tp)
    assert np.all(ratio <= 1.0 + 1e-14)
    assert np.all(ratio >= math.cos(math.atan(sigma / omega) + 0.5 * omega * dt) - 1e-14)
    assert abs(tp.size - 100.0 * omega / math.pi) <= 1  # one peak per half period


@pytest.mark.parametrize("dt", [0.05, 0.2])
def test_fit_growth_rate_within_the_sampling_bound(dt):
    """Log-envelope LSQ slope: each sampled peak's log is off by at most
    e = (omega dt)^2 / 8, so the slope by at most e sum|t_c| / sum t_c^2 ~ 3 e / W."""
    sigma, omega = 0.013, 1.1
    t = np.arange(0.0, 400.0, dt)
    fit = signals.fit_growth_rate(
        t, np.exp(sigma * t) * np.sin(omega * t + 0.2), window=(40.0, 380.0)
    )
    width = fit.window[1] - fit.window[0]
    bound = 3.0 * (omega * dt) ** 2 / 8.0 / width * 1.05
    assert abs(fit.rate - sigma) <= bound + 1e-12
    assert fit.window == (40.0, 380.0)


def test_fit_growth_rate_default_window_stops_at_saturation():
    """A growth that saturates (tanh-limited amplitude): the default window ends where the
    envelope first reaches 0.3 of its maximum, so the slope is the early growth rate."""
    t = np.arange(0.0, 600.0, 0.05)
    sigma = 0.02
    growth = np.exp(sigma * t)
    amplitude = growth / (1.0 + growth / 2e3)  # logistic: exponential early, flat late
    fit = signals.fit_growth_rate(t, amplitude * np.sin(1.3 * t))
    # the logistic's log-slope is sigma / (1 + g/2e3) <= sigma, > 0.77 sigma up to 0.3 max
    assert 0.77 * sigma < fit.rate < sigma
    assert fit.window[1] < 0.9 * t[-1]


def test_windowed_growth_rate_is_exact_on_whole_periods():
    """Windows of whole periods on a binary-exact grid: each window's mean square is the
    previous one's times exp(2 sigma W) exactly, so the log-RMS slope is sigma."""
    dt = 2.0**-4
    period = 32 * dt
    t = np.arange(4096) * dt
    sigma = 0.02
    x = np.exp(sigma * t) * np.sin(2 * math.pi / period * t + 0.3)
    rate = signals.windowed_growth_rate(t, x, 2 * period)
    assert_allclose(rate, sigma, rtol=1e-9)


def test_windowed_growth_rate_needs_four_windows():
    t = np.linspace(0.0, 10.0, 101)
    with pytest.raises(SolveError, match="need 4"):
        signals.windowed_growth_rate(t, np.sin(t), 4.0)


# --------------------------------------------------------------------------- differences


def test_normalised_rms_difference_of_a_phase_shift():
    """Over whole periods on a uniform grid, mean sin^2 is 1/2 exactly, so
    RMS(sin(u + phi) - sin u) / RMS(sin u) = 2 |sin(phi / 2)|."""
    u = np.linspace(0.0, 20 * math.pi, 4000, endpoint=False)
    phi = 0.05
    assert_allclose(
        signals.normalised_rms_difference(np.sin(u + phi), np.sin(u)),
        2 * abs(math.sin(phi / 2)),
        rtol=1e-12,
    )
    assert_allclose(
        signals.normalised_rms_difference(1.01 * np.sin(u), np.sin(u)), 0.01, rtol=1e-12
    )


def test_cumulative_rms_is_the_rms_of_each_prefix():
    x = np.sin(0.37 * np.arange(50)) + 0.2
    expected = [math.sqrt(sum(v * v for v in x[: k + 1]) / (k + 1)) for k in range(x.size)]
    assert_allclose(signals.cumulative_rms(x), expected, rtol=1e-14)


# --------------------------------------------------------------------------- integrators


def test_trapezoidal_frequency_inverts_the_period_error():
    # trapezoidal rule on x'' = -w^2 x: phase per step 2 arctan(w h / 2)
    w, h = 2.5, 0.1
    numerical = 2.0 * math.atan(0.5 * w * h) / h
    assert_allclose(signals.trapezoidal_frequency(numerical, h), w, rtol=1e-14)
    assert_allclose(signals.generalized_alpha_frequency(w, h, 1.0), numerical, rtol=1e-13)


def _generalized_alpha_history(omega, h, rho, steps):
    """x'' = -omega^2 x stepped by the generalized-alpha recurrence written out directly
    (Chung and Hulbert 1993), from x = 1 at rest: the independent reference."""
    alpha_m = (2.0 * rho - 1.0) / (rho + 1.0)
    alpha_f = rho / (rho + 1.0)
    gamma = 0.5 + alpha_f - alpha_m
    beta = 0.25 * (gamma + 0.5) ** 2
    q, v = 1.0, 0.0
    a = -(omega**2) * q
    out = [q]
    w2 = omega**2
    for _ in range(steps):
        # (1 - am) a1 + am a0 = -w2 ((1 - af) q1 + af q0), q1 = q + h v + h^2 ((1/2 - b) a + b a1)
        lhs = (1 - alpha_m) + (1 - alpha_f) * w2 * beta * h**2
        rhs = (
            -alpha_m * a
            - w2 * alpha_f * q
            - w2 * (1 - alpha_f) * (q + h * v + h**2 * (0.5 - beta) * a)
        )
        a1 = rhs / lhs
        q1 = q + h * v + h**2 * ((0.5 - beta) * a + beta * a1)
        v = v + h * ((1 - gamma) * a + gamma * a1)
        q, a = q1, a1
        out.append(q)
    return np.array(out)


@pytest.mark.parametrize(("omega_h", "rho"), [(0.1, 0.9), (0.3, 0.9), (0.3, 0.6)])
def test_generalized_alpha_frequency_against_the_stepped_recurrence(omega_h, rho):
    omega, h = 1.0, omega_h
    x = _generalized_alpha_history(omega, h, rho, 3000)
    t = h * np.arange(x.size)
    tail = slice(200, None)  # the spurious root (|lambda| < rho) has died out
    fit = signals.fit_damped_sine(t[tail], x[tail], omega)
    predicted = signals.generalized_alpha_frequency(omega, h, rho)
    assert_allclose(fit.omega, predicted, rtol=1e-10)
    assert_allclose(signals.generalized_alpha_correction(fit.omega, h, rho), omega, rtol=1e-9)
