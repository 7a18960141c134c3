"""Exudyn's own convergence: ANCF eigenvalues against the exact string, and end masses.

- The eigenvalue convergence of Exudyn's ANCF cable with the element count on the taut
  string (exact: the stretched string, :func:`fem_tether.exact.taut_string_omega`): the
  observed order of mode 2 (cubic Hermite elements: order 6 in the eigenvalues) and the
  finest mesh's mode 6 against the eigen checks' error model.
- The end-mass series: a tether between two end masses held by the tension, heavy to
  light, its first symmetric flexible mode from Exudyn against the exact transcendental
  equation (:func:`fem_tether.exact.end_mass_string_omega`) and the pinned-ends omega_1
  the Galerkin flow model assumes.

Both checks are ``consistency``: Exudyn's convergence is the same model at several
meshes, it does not decide the report's exit code. ``run()`` needs Exudyn; no plotting.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_tether import exact
from fem_tether.checks import Check, make_check
from fem_tether.model import Case, Tether, UniformTension

__all__ = [
    "LENGTH",
    "RHO",
    "EA",
    "TENSION",
    "ELEMENTS",
    "MODES",
    "MASS_RATIOS",
    "ORDER_TOLERANCE",
    "EXPECTED_ORDER",
    "EigenConvergence",
    "EndMassPoint",
    "ExudynStudy",
    "eigen_convergence",
    "end_mass_series",
    "run",
]

#: The taut cable of the study: L [m], rho [kg/m], EA [N], T [N].
LENGTH, RHO, EA, TENSION = 100.0, 0.5, 1.0e6, 100.0
#: ANCF element counts of the convergence study.
ELEMENTS = (8, 16, 32)
#: Modes compared.
MODES = 6
#: End mass over tether mass, heavy to light.
MASS_RATIOS = (100.0, 10.0, 1.0, 0.1, 0.01)
#: Relative tolerance of the observed order.
ORDER_TOLERANCE = 0.05
#: Order of the eigenvalue error of cubic ANCF (Hermite) elements.
EXPECTED_ORDER = 6.0


@dataclass(frozen=True)
class EigenConvergence:
    """Exudyn's taut-cable eigenvalues over element counts.

    Attributes
    ----------
    elements : ndarray of int
    errors : ndarray [-], shape (len(elements), MODES)
        |omega / omega_exact - 1| per mesh and mode.
    observed_order : float
        -slope of log error vs log elements, mode 2.
    finest_bound : float [-]
        The eigen checks' error model for mode ``MODES`` on the finest mesh.
    """

    elements: np.ndarray
    errors: np.ndarray
    observed_order: float
    finest_bound: float


@dataclass(frozen=True)
class EndMassPoint:
    """One end mass: the exact symmetric mode, Exudyn's and the pinned-ends omega_1.

    Attributes
    ----------
    mass_ratio : float [-]
        M_E / M_T.
    exact_omega, exudyn_omega, pinned_omega : float [rad/s]
    """

    mass_ratio: float
    exact_omega: float
    exudyn_omega: float
    pinned_omega: float

    @property
    def pinned_error(self) -> float:
        """exact / pinned - 1 [-]: the pinned-ends idealisation's error."""
        return self.exact_omega / self.pinned_omega - 1.0


@dataclass(frozen=True)
class ExudynStudy:
    """Both parts and their checks (``consistency``)."""

    convergence: EigenConvergence
    end_mass: tuple[EndMassPoint, ...]
    checks: tuple[Check, ...]


def _taut_case() -> Case:
    return Case(name="taut", tether=Tether(LENGTH, RHO, EA), tension=UniformTension(TENSION))


def eigen_convergence(elements=ELEMENTS) -> EigenConvergence:
    """Exudyn's taut-cable eigenvalue errors over ``elements`` (needs Exudyn)."""
    from fem_tether.analyses import exudyn_errors as err
    from fem_tether.exudyn_models import linearized_modes

    case = _taut_case()
    ref = exact.taut_string_omega(np.arange(1, MODES + 1), LENGTH, TENSION, RHO, EA)
    errors = np.array(
        [
            np.abs(linearized_modes(case, elements=n, n_modes=MODES).omega / ref - 1.0)
            for n in elements
        ]
    )
    # observed order on mode 2 (asymptotic at these meshes, above round-off)
    rate = -np.polyfit(np.log(elements), np.log(errors[:, 1]), 1)[0]
    bound = err.SAFETY * float(
        err.eigen_error(
            np.array([MODES]), elements[-1], length=LENGTH, tension=TENSION, axial_stiffness=EA
        )[0]
    )
    return EigenConvergence(np.array(elements), errors, float(rate), bound)


def end_mass_series(mass_ratios=MASS_RATIOS, elements: int = 32) -> tuple[EndMassPoint, ...]:
    """First symmetric flexible mode between two end masses, heavy to light (needs Exudyn)."""
    from fem_tether.exudyn_models import linearized_modes

    pinned = float(exact.taut_string_omega(1, LENGTH, TENSION, RHO, EA))
    rows = []
    for ratio in mass_ratios:
        mass = ratio * RHO * LENGTH
        case = Case(
            name="m", tether=Tether(LENGTH, RHO, EA), tension=UniformTension(TENSION, "free", mass)
        )
        spectrum = exact.end_mass_string_omega(4, LENGTH, TENSION, RHO, mass, EA)
        # first symmetric flexible mode: third of the interlaced spectrum
        ex = linearized_modes(case, elements=elements, n_modes=4).omega[2]
        rows.append(EndMassPoint(ratio, float(spectrum[2]), float(ex), pinned))
    return tuple(rows)


def convergence_checks(conv: EigenConvergence) -> tuple[Check, ...]:
    """The observed order (6 expected) and the finest mesh's last mode (consistency)."""
    from fem_tether.analyses import exudyn_errors as err

    elements = conv.elements
    return (
        make_check(
            "exudyn.convergence.eigen_order",
            "consistency",
            conv.observed_order,
            EXPECTED_ORDER,
            ORDER_TOLERANCE,
            ceiling=ORDER_TOLERANCE,
            error_model="least-squares slope of log error vs log elements (cubic "
            "ANCF: order 6 in the eigenvalues); pre-asymptotic curvature ~0.3 at "
            f"N = {elements[0]}",
        ),
        make_check(
            "exudyn.convergence.finest_mode_6",
            "consistency",
            float(conv.errors[-1, -1]),
            0.0,
            conv.finest_bound,
            scale=1.0,
            error_model=f"{err.SAFETY:g} x (0.016 ({MODES}/{elements[-1]})^6 + "
            "round-off), the eigen checks' model",
        ),
    )


def run() -> ExudynStudy:
    """The Exudyn convergence study and the end-mass series (needs Exudyn)."""
    conv = eigen_convergence()
    return ExudynStudy(conv, end_mass_series(), convergence_checks(conv))
