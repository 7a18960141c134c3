"""The sine-mode Galerkin model of the taut string driven harmonically (time domain).

An independent model of the forced response of the held taut string (no flow), for the
time-domain check of the ``forced`` analysis: the corrected eq. (27) of
:mod:`fem_tether.galerkin` with rho_F = c = 0 (then it is the taut string in N sine
modes, q_r'' + omega_r^2 q_r = ..., omega_r = r pi / L sqrt(p / rho)), linearised (the
stretching term off: the frequency response is linear), with modal damping 2 zeta
omega_r on every mode (the forced analysis's damping model) and a harmonic modal load.
Material coordinate s, p = T / (1 + T/EA), rho per unstretched length (the stretched
conventions of the contract; then rho w_tt = p w_ss holds exactly).

Modal loads (w = sum_r q_r(t) sin(r pi s / L), projected on sin(r pi s / L) and divided
by the modal mass rho L / 2):

- point force F cos(omega t) at s = a:   g_r = F sin(r pi a / L) / (rho L / 2)       (G1)
- support motion Y cos(omega t) at s = 0, in relative coordinates
  w = Y cos(omega t) (1 - s/L) + sum_r q_r sin(r pi s / L) (the quasi-static shape
  1 - s/L has no curvature, so only its inertia loads the string):
  rho w_rel,tt - p w_rel,ss = -rho (1 - s/L) d^2 u0/dt^2, projected with
  int_0^L (1 - s/L) sin(r pi s/L) ds = L / (r pi):
  g_r = omega^2 Y 2 / (r pi)                                                          (G2)

The integration (:func:`fem_tether.galerkin.simulate`, DOP853) starts at rest; each modal
coordinate of the linear ODE is then exactly A cos(omega t) + B sin(omega t) plus its free
damped oscillation e^(sigma_r t) (C cos(omega_d t) + D sin(omega_d t)) with the model's
own sigma_r = -zeta omega_r, omega_d = omega_r sqrt(1 - zeta^2); a linear least-squares
fit on that basis over the whole record gives the steady amplitude Q_r = A - i B (the
convention q = Re(Q e^(i omega t))) without waiting for the transients to decay (zeta = 0
allowed), and its residual gives the fit's standard error.

Error model of the steady response at s = b against the exact (or converged) one:

- truncation: the left-out modes r > N. For a point force their static part is added
  in closed form (the exact static deflection b (L - a) / (p L) less its N-mode sum:
  the modal-acceleration correction), and what is left is bounded by
  (|omega_r^2 - omega^2 + 2 i zeta omega_r omega| >= omega_r^2 - omega^2 > 0), summed as
  an integral (the terms decrease in r):
  point force: (2 / (rho L)) sum_(r>N) [1/(omega_r^2 - omega^2) - 1/omega_r^2]
               <= (2 / (rho L)) [ln((N w1 + omega)/(N w1 - omega)) / (2 w1 omega)
                                 - 1 / (N w1^2)],
  support:     sum_(r>N) (2 omega^2 / (r pi)) / (omega_r^2 - omega^2)
               <= ln(N^2 w1^2 / (N^2 w1^2 - omega^2)) / pi,
  with w1 = omega_1 (valid for omega < N w1);
- the fit: 3 standard errors of each Q_r (lstsq covariance, sigma^2 (A^T A)^-1), summed
  with |sin(r pi b / L)| <= 1;
- the integrator: 10 rtol max |q| per mode, summed.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from fem_tether import galerkin
from fem_tether.galerkin import FlowParameters, GalerkinModel

#: Sine modes of the Galerkin model in the check (its truncation bound is in the budget).
MODES = 64
#: The record: at least this many forcing periods and this many periods of mode 1.
FORCING_PERIODS = 8
FIRST_MODE_PERIODS = 2
#: Samples per shortest period (forcing or mode N) of the record.
SAMPLES_PER_PERIOD = 16
#: Integrator tolerances (relative; absolute as a fraction of the static response).
RTOL = 1e-10
ATOL_FRACTION = 1e-12
#: Standard errors of the fit in the budget; factor on the integrator's rtol.
FIT_SIGMAS = 3.0
RTOL_FACTOR = 10.0

EXCITATIONS = ("point_force", "support_motion")


@dataclass(frozen=True)
class StringData:
    """The held taut string of the check (stretched conventions).

    Parameters
    ----------
    length : float [m]
        L, unstretched.
    tension : float [N]
        p = T / (1 + T/EA), the coefficient of w_ss in the material coordinate.
    mass_per_length : float [kg/m]
        rho per unstretched length.
    damping_ratio : float [-]
        zeta on every mode.
    """

    length: float
    tension: float
    mass_per_length: float
    damping_ratio: float = 0.0

    @classmethod
    def from_case(cls, case) -> StringData:
        """The string of a ``uniform``, ``fixed`` case (T = tension.value)."""
        t = float(case.tension.value)
        ea = case.tether.axial_stiffness
        return cls(
            case.tether.length,
            t / (1.0 + t / ea),
            case.tether.mass_per_length,
            float(case.tether.damping_ratio),
        )


def galerkin_model(string: StringData, modes: int = MODES) -> GalerkinModel:
    """The corrected eq. (27) without flow and without the stretching term."""
    params = FlowParameters(
        length=string.length,
        tension=string.tension,
        tether_mass_per_length=string.mass_per_length,
        fluid_mass_per_length=0.0,
        axial_stiffness=math.inf,
    )
    model = GalerkinModel.from_params(params, modes)
    return dataclasses.replace(model, stretching=np.zeros(modes))


def modal_omega(model: GalerkinModel) -> np.ndarray:
    """omega_r [rad/s] of the model's sine modes (its K_T)."""
    return np.sqrt(np.diag(model.stiffness_tension))


def modal_load(
    string: StringData,
    modes: int,
    excitation: str,
    omega: float,
    force_position: float | None = None,
) -> np.ndarray:
    """Modal load amplitudes g_r [m/s^2] per 1 N (G1) or per 1 m of support motion (G2)."""
    r = np.arange(1, modes + 1, dtype=float)
    if excitation == "point_force":
        return np.sin(r * np.pi * force_position / string.length) / (
            0.5 * string.mass_per_length * string.length
        )
    if excitation == "support_motion":
        return omega**2 * 2.0 / (r * np.pi)
    raise ValueError(f"excitation = {excitation!r}: expected one of {EXCITATIONS}")


@dataclass(frozen=True)
class DrivenGalerkin:
    """A :class:`GalerkinModel` with modal damping and a harmonic modal load, in the shape
    :func:`fem_tether.galerkin.simulate` integrates (``params``, ``modes``, ``rhs``,
    ``midspan``).

    Parameters
    ----------
    base : GalerkinModel
        Its ``damping`` (d I) is replaced by ``rates``.
    rates : ndarray (N,) [1/s]
        2 zeta omega_r.
    load : ndarray (N,) [m/s^2]
        g_r of the load g_r cos(omega t), the same in both planes.
    omega : float [rad/s]
    """

    base: GalerkinModel
    rates: np.ndarray
    load: np.ndarray
    omega: float

    @property
    def params(self) -> FlowParameters:
        return self.base.params

    @property
    def modes(self) -> int:
        return self.base.modes

    def midspan(self, coordinates: np.ndarray) -> np.ndarray:
        return self.base.midspan(coordinates)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """eq. (27) with rho_F = 0: y' of y = [v, w, v', w'] (1-D state)."""
        n = self.modes
        # without flow (c = 0) the model's y' = A_0 y - [0; beta S q] with beta = 0
        out = self.base._two_plane_parts[0] @ y
        qd = y[2 * n :]
        extra = (self.base.damping - np.tile(self.rates, 2)) * qd
        out[2 * n :] += extra + np.tile(self.load, 2) * math.cos(self.omega * t)
        return out


@dataclass(frozen=True)
class SteadyState:
    """Steady harmonic response of the Galerkin model at one frequency.

    Parameters
    ----------
    omega : float [rad/s]
    response : ndarray (n_r,), complex
        w(b)/F [m/N] or w(b)/Y [m/m] per plane-averaged response position (both planes
        carry the same load; ``response_out`` is the other plane's).
    response_out : ndarray (n_r,), complex
    truncation : float
        Bound of the left-out modes' contribution [m/N or m/m].
    fit : float
        FIT_SIGMAS standard errors of the fit, summed over the modes.
    integration : float
        RTOL_FACTOR rtol max|q|, summed over the modes.
    modes : int
    samples : int
    steps : int
        Accepted integrator steps.
    seconds : float
        Wall time of the integration and fit [s].
    """

    omega: float
    response: np.ndarray
    response_out: np.ndarray
    truncation: float
    fit: float
    integration: float
    modes: int
    samples: int
    steps: int
    seconds: float

    @property
    def budget(self) -> float:
        """truncation + fit + integration (absolute)."""
        return self.truncation + self.fit + self.integration


def truncation_bound(string: StringData, modes: int, excitation: str, omega: float) -> float:
    """Bound of the modes r > N of the steady response (module docstring) [m/N or m/m]."""
    w1 = math.pi / string.length * math.sqrt(string.tension / string.mass_per_length)
    top = modes * w1
    if omega >= top:
        return math.inf
    if excitation == "point_force":
        # after the static correction: sum_(r>N) [1/(w_r^2 - omega^2) - 1/w_r^2]
        return (
            2.0
            / (string.mass_per_length * string.length)
            * (math.log((top + omega) / (top - omega)) / (2.0 * w1 * omega) - 1.0 / (w1 * top))
        )
    return math.log(top**2 / (top**2 - omega**2)) / math.pi


def static_correction(
    string: StringData, omega_r: np.ndarray, force_position: float, positions: np.ndarray
) -> np.ndarray:
    """The left-out modes' static response to a point force [m/N] (modal acceleration):
    the exact static deflection b (L - a) / (p L) (b <= a, reciprocity) less its N-mode
    sum sum_r sin(r pi a/L) sin(r pi b/L) / (rho L / 2 omega_r^2)."""
    length = string.length
    low = np.minimum(positions, force_position)
    high = np.maximum(positions, force_position)
    exact = low * (length - high) / (string.tension * length)
    r = np.arange(1, omega_r.size + 1)
    shapes = np.sin(np.outer(positions, r) * np.pi / length)
    modal = np.sin(r * np.pi * force_position / length) / (
        0.5 * string.mass_per_length * length * omega_r**2
    )
    return exact - shapes @ modal


def _fit(t: np.ndarray, q: np.ndarray, omega: float, sigma: float, omega_d: float):
    """Least squares of one coordinate on the forced and the free harmonic: (Q, stderr)."""
    decay = np.exp(sigma * t)
    basis = np.column_stack(
        [
            np.cos(omega * t),
            np.sin(omega * t),
            decay * np.cos(omega_d * t),
            decay * np.sin(omega_d * t),
        ]
    )
    coef, _, _, _ = np.linalg.lstsq(basis, q, rcond=None)
    residual = q - basis @ coef
    dof = max(t.size - basis.shape[1], 1)
    variance = float(residual @ residual) / dof
    cov = variance * np.linalg.inv(basis.T @ basis)
    stderr = math.sqrt(cov[0, 0] + cov[1, 1])
    return coef[0] - 1j * coef[1], stderr


def steady_state(
    string: StringData,
    excitation: str,
    omega: float,
    positions,
    force_position: float | None = None,
    *,
    modes: int = MODES,
    load: np.ndarray | None = None,
) -> SteadyState:
    """Integrate the driven Galerkin model from rest and fit its steady harmonic.

    Parameters
    ----------
    string : StringData
    excitation : {"point_force", "support_motion"}
    omega : float [rad/s]
        Forcing frequency, below omega_N.
    positions : array_like [m]
        Response positions b (unstretched).
    force_position : float [m]
        a, for a point force.
    modes : int
        N.
    load : ndarray (N,), optional
        Modal load instead of (G1)/(G2) (a test's deliberately wrong forcing).

    Returns
    -------
    SteadyState
    """
    start = time.perf_counter()
    model = galerkin_model(string, modes)
    w_r = modal_omega(model)
    zeta = string.damping_ratio
    g = modal_load(string, modes, excitation, omega, force_position) if load is None else load
    driven = DrivenGalerkin(model, 2.0 * zeta * w_r, np.asarray(g, dtype=float), omega)
    duration = max(
        FORCING_PERIODS * 2.0 * math.pi / omega, FIRST_MODE_PERIODS * 2.0 * math.pi / w_r[0]
    )
    shortest = 2.0 * math.pi / max(omega, w_r[-1])
    samples = int(math.ceil(duration / shortest * SAMPLES_PER_PERIOD)) + 1
    t = np.linspace(0.0, duration, samples)
    static = float(np.max(np.abs(g) / w_r**2))
    run = galerkin.simulate(
        driven, np.zeros(4 * modes), t, method="DOP853", rtol=RTOL, atol=ATOL_FRACTION * static
    )
    sigma = -zeta * w_r
    omega_d = w_r * math.sqrt(1.0 - zeta**2)
    b = np.atleast_1d(np.asarray(positions, dtype=float))
    shapes = np.sin(np.outer(b, np.arange(1, modes + 1)) * np.pi / string.length)
    planes, fit_error = [], 0.0
    for plane in range(2):
        amplitudes = np.empty(modes, dtype=complex)
        for r in range(modes):
            q = run.coordinates[plane * modes + r]
            amplitudes[r], stderr = _fit(t, q, omega, sigma[r], omega_d[r])
            fit_error = max(fit_error, 0.0) + (FIT_SIGMAS * stderr if plane == 0 else 0.0)
        response = shapes @ amplitudes
        if excitation == "point_force" and load is None:
            response = response + static_correction(string, w_r, force_position, b)
        if excitation == "support_motion":
            response = response + (1.0 - b / string.length)
        planes.append(response)
    integration = (
        RTOL_FACTOR * RTOL * float(np.sum(np.max(np.abs(run.coordinates[:modes]), axis=1)))
    )
    return SteadyState(
        omega,
        planes[0],
        planes[1],
        truncation_bound(string, modes, excitation, omega),
        fit_error,
        integration,
        modes,
        samples,
        run.steps,
        time.perf_counter() - start,
    )
