"""Error models of the Exudyn cross-checks: what each tolerance is made of.

Every function returns an a-priori estimate (relative, [-]) from the case, the
discretisation and the solver settings, or from a solver's own estimate at half the
resolution; none looks at the difference a check judges. The analysis
(:mod:`fem_tether.analyses.exudyn`) adds them up and multiplies by :data:`SAFETY`.

Measured constants (``tests/test_exudyn_errors.py`` re-measures the ones marked so):

- cubic ANCF cable eigenvalues, string-like modes: |omega_n/omega_exact - 1| <=
  0.016 (n/N)^6 with N elements (taut string, end masses, fluid line at small c;
  EA/T = 1e2 ... 1e8, N = 12 ... 96, n <= N/6);
- the ALE fluid line converges more slowly near divergence: the same times
  1 + 15 x/(1 - x), x = rho_F c^2 / T (measured 1.3, 8 and 54 at x = 0.02, 0.32, 0.85);
- bending (a tensioned beam): 0.07 b_n (n/N)^4, b_n = EI k^2/(T + EI k^2),
  k = n pi/L, the bending share of the stiffness (order 4: cubic Hermite on a beam);
- round-off: 4 eps [(omega_max/omega_n)^2 + (EA/T) N/48] (1 + 15 x/(1 - x)): the
  eigensolver's conditioning, and the axial stiffness rounding into the transverse
  block (measured 1.4e-8 at EA/T = 1e8 and 48 elements, 2.8e-7 at x = 0.85);
- the rotating and orbiting frame models (tension varying along the tether, to 0 at a
  free tip): 0.08 (n/N)^6 (measured 0.034 rotating, 0.015 orbiting, 0.066 free tip).
"""

from __future__ import annotations

import math

import numpy as np

EPS = float(np.finfo(float).eps)
#: Factor on every estimate: its constant was measured, not derived.
SAFETY = 2.0
STRING_CONSTANT = 0.016
FRAME_CONSTANT = 0.08
BEAM_CONSTANT = 0.07
FLOW_CONSTANT = 15.0
ROUNDOFF_FLOOR = 1e-12
ROUNDOFF_FACTOR = 4.0
#: Bias of a multi-sine least-squares fit from a component left out at a distance
#: Delta: <= FIT_BIAS_CONSTANT r / (Delta T^2) [rad/s] (12 derived for one sine; 18
#: measured with several fitted at once).
FIT_BIAS_CONSTANT = 24.0


def flow_factor(tension: float, fluid_mass_per_length: float = 0.0, velocity: float = 0.0) -> float:
    """1 + 15 x/(1 - x), x = rho_F c^2/T: the ALE line's loss of accuracy near divergence."""
    x = fluid_mass_per_length * velocity**2 / tension
    return 1.0 + FLOW_CONSTANT * x / (1.0 - x) if x < 1.0 else math.inf


def eigen_error(
    n: np.ndarray,
    elements: int,
    *,
    length: float,
    tension: float,
    axial_stiffness: float,
    bending_stiffness: float = 0.0,
    flow: float = 1.0,
    constant: float = STRING_CONSTANT,
    conditioning=None,
) -> np.ndarray:
    """A-priori relative error of Exudyn's n-th eigenvalue frequency [-] (no safety).

    Parameters
    ----------
    n : ndarray of int
        Mode numbers (1-based, rigid modes counted).
    elements : int
    length : float [m]
    tension : float [N]
        Tension scale (the mean tension of a non-uniform one).
    axial_stiffness, bending_stiffness : float [N], [N m^2]
    flow : float
        :func:`flow_factor`.
    constant : float
        :data:`STRING_CONSTANT` or :data:`FRAME_CONSTANT`.
    conditioning : ndarray, optional
        (omega_max/omega_n)^2 of the discrete problem; default 5 (N/n)^2 (a string:
        measured 4.3 (N/n)^2).

    Returns
    -------
    ndarray [-]
    """
    n = np.asarray(n, float)
    q = n / elements
    k2 = (n * math.pi / length) ** 2
    bending_share = bending_stiffness * k2 / (tension + bending_stiffness * k2)
    discretisation = constant * q**6 * flow + BEAM_CONSTANT * bending_share * q**4
    if conditioning is None:
        conditioning = 5.0 / q**2
    return discretisation + roundoff(axial_stiffness, tension, elements, conditioning, flow)


def roundoff(
    axial_stiffness: float, tension: float, elements: int, conditioning, flow: float = 1.0
):
    """Round-off of an Exudyn eigenfrequency [-]: 4 eps [(omega_max/omega_n)^2 +
    (EA/T) N/48] times the flow factor, + 1e-12. The first term is the eigensolver's
    (measured <= 3 eps kappa), the second the axial stiffness EA rounding into the
    transverse stiffness T (measured <= 0.7 ... 6 eps EA/T at 48 ... 192 elements on a
    string, ~8 times that near divergence)."""
    return ROUNDOFF_FLOOR + ROUNDOFF_FACTOR * EPS * flow * (
        np.asarray(conditioning, float) + axial_stiffness / tension * elements / 48.0
    )


def fit_bias(omega, gap, record: float, ratio=1.0):
    """Relative bias [-] of a fitted frequency omega from a component left out of the fit
    at a distance ``gap`` [rad/s] with relative amplitude ``ratio``, record ``record`` [s]
    (elementwise; infinite where the gap is not positive)."""
    omega, gap = np.asarray(omega, float), np.asarray(gap, float)
    with np.errstate(divide="ignore"):
        out = np.where(
            gap > 0.0,
            FIT_BIAS_CONSTANT * np.asarray(ratio, float) / (np.abs(gap) * record**2 * omega),
            np.inf,
        )
    return float(out) if out.ndim == 0 else out


def newton_error(absolute_tolerance: float, tension: float) -> float:
    """Relative frequency error [-] from Newton's accepted residual: the tension is
    known to about the absolute tolerance (a force), the frequency to half of that."""
    return 0.5 * absolute_tolerance / tension


def describe(parts: dict) -> str:
    """'a 1.2e-06 + b 3.4e-09' for a dict of named estimates (largest first)."""
    items = sorted(parts.items(), key=lambda kv: -kv[1])
    return " + ".join(f"{k} {v:.2g}" for k, v in items)


def budget_check(name: str, value: float, reference: float, parts: dict, overrides, detail: str):
    """A verification check whose tolerance is :data:`SAFETY` times the sum of the error
    model's named ``parts`` (relative errors [-], :func:`describe`), ``detail`` the rest
    of its error model (the reference and the run)."""
    from fem_tether.checks import make_check

    return make_check(
        name,
        "verification",
        value,
        reference,
        SAFETY * sum(parts.values()),
        overrides,
        error_model=f"{SAFETY:g} x ({describe(parts)}); " + detail,
    )


def frame_eigen_error(n, elements: int, tether, mean_tension: float, conditioning=None):
    """:func:`eigen_error` [-] of the turning-frame and inertial-frame models of a rotating
    or orbiting tether (no safety): :data:`FRAME_CONSTANT` (the tension varies along the
    line), the mean tension ``mean_tension`` [N] and the tether's EA [N] and EI [N m^2]."""
    return eigen_error(
        n,
        elements,
        length=tether.length,
        tension=mean_tension,
        axial_stiffness=tether.axial_stiffness,
        bending_stiffness=tether.bending_stiffness,
        constant=FRAME_CONSTANT,
        conditioning=conditioning,
    )


#: Roache's grid-convergence-index safety factors: three levels (observed order), two
#: levels (assumed order).
GCI_SAFETY_THREE = 1.25
GCI_SAFETY_TWO = 3.0


def gci(fine_difference, coarse_difference, *, max_order: float):
    """Error estimate of the finest of three resolutions (refinement ratio 2) [same unit].

    Roache's grid convergence index with the observed order: with d_f = |q_1 - q_2|
    and d_c = |q_2 - q_4| (q_k at 1/k of the finest resolution), p = log2(d_c/d_f)
    limited to [1, max_order], the error of q_1 is estimated as
    1.25 d_f / (2^p - 1); a non-convergent or oscillating triple (d_c <= 2 d_f) counts as
    first order (1.25 d_f). Works elementwise on arrays (e.g. a running RMS).

    Returns
    -------
    (estimate, observed order p)
    """
    d_f = np.abs(np.asarray(fine_difference, float))
    d_c = np.abs(np.asarray(coarse_difference, float))
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.log2(d_c / d_f)
    p = np.clip(np.where(np.isfinite(p), p, 1.0), 1.0, max_order)
    return GCI_SAFETY_THREE * d_f / (2.0**p - 1.0), p


def gci_two(difference, order: float):
    """Error estimate of the finer of two resolutions (ratio 2) of known ``order``:
    3 |q_1 - q_2| / (2^order - 1) (Roache's factor for two levels)."""
    return GCI_SAFETY_TWO * np.abs(np.asarray(difference, float)) / (2.0**order - 1.0)
