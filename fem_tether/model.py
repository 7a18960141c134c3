"""Problem data: frozen dataclasses describing one tether case, and the vocabulary.

Everything is SI. These objects carry data only; the physics lives in pure
functions elsewhere (``tension``, ``fem``, ``perturbation``, ``galerkin`` ...).
``fem_tether.cases`` builds them from TOML files (or checks one built in Python,
:func:`fem_tether.cases.validate_case`) and validates them.

The names these objects and results.json use (analyses, planes, methods, tension models,
boundaries, exit codes) are defined once in :mod:`fem_tether.vocabulary`, a module
without imports of its own (so that the FEM and the checks can use it without a cycle),
and re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from fem_tether.checks import Overrides
from fem_tether.limits import DEFAULT_TOLERANCE
from fem_tether.vocabulary import (  # noqa: F401 - re-exported: the vocabulary
    ANALYSES,
    BOUNDARIES,
    MODAL_METHODS,
    OPT_IN_ANALYSES,
    PLANES,
    TENSION_MODELS,
    TIME_INTEGRATORS,
    TRANSIENT_METHODS,
    AnalysisName,
    Boundary,
    Plane,
    TensionModelName,
    TimeIntegrator,
)

#: Standard gravitational parameter of the Earth [m^3/s^2] (contract default).
GM_EARTH = 3.986004418e14


@dataclass(frozen=True)
class Section:
    """One section of a non-uniform tether (``[[tether.sections]]``), from its start.

    Parameters
    ----------
    length : float [m]
        Unstretched length of the section, > 0.
    mass_per_length : float [kg/m]
        rho at the section's start (per unstretched length).
    mass_per_length_end : float or None [kg/m]
        rho at the section's end (linear in s between); None: constant.
    axial_stiffness, axial_stiffness_end : float or None [N]
        EA at the start and end; None: the ``[tether]`` value.
    bending_stiffness : float or None [N m^2]
        EI; None: the ``[tether]`` value.
    """

    length: float
    mass_per_length: float
    mass_per_length_end: float | None = None
    axial_stiffness: float | None = None
    axial_stiffness_end: float | None = None
    bending_stiffness: float | None = None

    @property
    def end_density(self) -> float:
        """rho at the section's end [kg/m]."""
        return (
            self.mass_per_length if self.mass_per_length_end is None else self.mass_per_length_end
        )

    @property
    def mass(self) -> float:
        """Mass of the section [kg] (trapezoid: exact for the linear taper)."""
        return 0.5 * (self.mass_per_length + self.end_density) * self.length


@dataclass(frozen=True)
class PointMass:
    """A point mass on the tether (``[[tether.point_masses]]``): a climber, a sensor.

    Parameters
    ----------
    position : float [m]
        Unstretched coordinate s, strictly inside (0, L).
    mass : float [kg]
        > 0; it carries its own body force (centrifugal, gravity gradient).
    """

    position: float
    mass: float


@dataclass(frozen=True)
class Tether:
    """Material data of the tether, per unstretched length.

    Parameters
    ----------
    length : float [m]
        Unstretched length L.
    mass_per_length : float [kg/m]
        rho_T (rho_0 of the paper), per unstretched length.
    axial_stiffness : float [N]
        EA; cable law T = EA * (|dr/ds| - 1).
    bending_stiffness : float [N m^2]
        EI >= 0 (0: a perfectly flexible cable, ends moment-free).
    damping_ratio : float [-]
        zeta >= 0, used by the transient and stability analyses (kappa_0 of eqs.
        (23)-(27)) and, as the modal damping ratio of every mode, by the forced analysis.
    sections : tuple of Section
        A non-uniform tether, in order from s = 0 (``[[tether.sections]]``). Then
        ``length`` is their total and ``mass_per_length`` the mean M_T / L (what the
        uniform-tether formulas would use); the analyses that take sections read
        :mod:`fem_tether.profile`, the others refuse such a case (exit 2).
    point_masses : tuple of PointMass
        Masses along the line (``[[tether.point_masses]]``), ascending position.
    """

    length: float
    mass_per_length: float
    axial_stiffness: float
    bending_stiffness: float = 0.0
    damping_ratio: float = 0.0
    sections: tuple[Section, ...] = ()
    point_masses: tuple[PointMass, ...] = ()

    @property
    def mass(self) -> float:
        """Tether mass M_T = rho_T * L [kg] (without the point masses)."""
        return self.mass_per_length * self.length

    @property
    def uniform(self) -> bool:
        """No sections and no point masses: the paper's uniform tether."""
        return not self.sections and not self.point_masses


@dataclass(frozen=True)
class UniformTension:
    """Uniform tension T (``tension.model = "uniform"``).

    Parameters
    ----------
    value : float [N]
        T (for a fluid line: T_EFF).
    boundary : {"fixed", "free"}
        ``fixed``: ends held transversely, supports L(1 + T/EA) apart.
        ``free``: an end mass at each end, pulled outward by a dead load T.
    end_mass : float or None [kg]
        Mass at each end (``free`` only).
    """

    value: float
    boundary: Boundary = "fixed"
    end_mass: float | None = None

    model: ClassVar[TensionModelName] = "uniform"


@dataclass(frozen=True)
class RotatingTension:
    """Tether spinning at ``spin_rate`` about its pinned inner end (eq. 13).

    Parameters
    ----------
    spin_rate : float [rad/s]
        Omega > 0, about the global z axis.
    end_mass : float [kg]
        M_E at the tip (0 only with ``boundary = "free"``).
    boundary : {"fixed", "free"}
        ``fixed`` holds the tip transversely; ``free`` lets the end mass move.
    """

    spin_rate: float
    end_mass: float
    boundary: Boundary = "fixed"

    model: ClassVar[TensionModelName] = "rotating"


@dataclass(frozen=True)
class GravityGradientTension:
    """Radial tether in circular orbit between two end masses (eqs. 16-18).

    Parameters
    ----------
    lower_mass : float [kg]
        M_1, held at ``lower_radius``.
    upper_mass : float [kg]
        M_2, above M_1, in radial equilibrium.
    lower_radius : float [m]
        r_1 (from the Earth's centre).
    gm : float [m^3/s^2]
        Gravitational parameter.
    orbit_rate : float or None [rad/s]
        Omega; None: the rate at which the whole system is in equilibrium
        (eq. 16 with stretch), see ``fem_tether.tension.equilibrium_orbit_rate``.
    boundary : {"fixed"}
        Both ends held transversely (``free`` is not defined yet).
    """

    lower_mass: float
    upper_mass: float
    lower_radius: float
    gm: float = GM_EARTH
    orbit_rate: float | None = None
    boundary: Boundary = "fixed"

    model: ClassVar[TensionModelName] = "gravity_gradient"


TensionModel = UniformTension | RotatingTension | GravityGradientTension


@dataclass(frozen=True)
class Fluid:
    """Fluid conveyed by the tether (``uniform`` tension only), eq. (28).

    Parameters
    ----------
    mass_per_length : float [kg/m]
        rho_F > 0.
    velocity : float [m/s]
        Mean speed c_0 >= 0.
    pulsation_amplitude : float [-]
        mu in [0, 1): c(t) = c_0 (1 + mu cos(lambda t)).
    pulsation_frequency : float [rad/s]
        lambda (> 0 when mu > 0).
    """

    mass_per_length: float
    velocity: float
    pulsation_amplitude: float = 0.0
    pulsation_frequency: float = 0.0


@dataclass(frozen=True)
class Transient:
    """Transient (time-history) settings of the Galerkin model.

    Parameters
    ----------
    duration : float [s]
    initial_midspan : float [m]
        In-plane initial deflection a sin(pi s / L), released at rest.
    initial_midspan_out : float [m]
        The same out of plane.
    modes : int
        Galerkin modes per plane.
    method : str
        ``"DOP853"``, ``"Radau"``, ``"RK45"`` (scipy ``solve_ivp``) or
        ``"rk4"`` (fixed-step classical Runge-Kutta, the paper's).
    rtol, atol : float [-], [m]
        Tolerances of the adaptive methods.
    steps_per_cycle : int
        Steps per period 2 pi / omega_1 of the fixed-step ``rk4`` method.
    samples : int
        Number of output samples, 500..5000 (``t`` from 0 to duration inclusive).
    """

    duration: float
    initial_midspan: float
    modes: int
    initial_midspan_out: float = 0.0
    method: str = "DOP853"
    rtol: float = 1e-10
    atol: float = 1e-13
    steps_per_cycle: int = 6000
    samples: int = 2000


@dataclass(frozen=True)
class Solver:
    """FEM discretisation and output size.

    Parameters
    ----------
    modes : int
        Frequencies reported per plane (1..100).
    elements : int or None
        Number of finite elements (None: default that meets the accuracy target).
    order : int or None
        Lagrange order p of each element (None: default).
    tolerance : float [-]
        Relative accuracy of the frequencies the default mesh is sized for (a-priori
        law of :func:`fem_tether.fem.setup.default_mesh`, checked a-posteriori by
        :func:`fem_tether.fem.accuracy.solve_to_tolerance`); ignored when
        ``elements`` is given. In (0, 1e-2).
    """

    modes: int = 6
    elements: int | None = None
    order: int | None = None
    tolerance: float = DEFAULT_TOLERANCE


@dataclass(frozen=True)
class ExudynSettings:
    """Settings of the Exudyn cross-check (``[exudyn]`` table, all optional).

    Parameters
    ----------
    elements : int
        ANCF cable elements.
    step_size : float or None [s]
        Time step of the generalized-alpha integrator (None: automatic).
    """

    elements: int = 16
    step_size: float | None = None


@dataclass(frozen=True)
class StabilitySettings:
    """Settings of the ``stability`` analysis (``[stability]`` table, all optional).

    Parameters
    ----------
    chart_points : int
        Points per axis of the stability chart at the case's c_0 (lambda / omega_1 in
        [0.5, 4.5] x mu in [0, 0.8], ``chart_points`` x ``chart_points`` Floquet
        monodromies); 0: no chart (the case's own multipliers and checks only: a sweep
        whose points make up a chart, or a report drawing the chart from its sweep).
    """

    chart_points: int = 40


@dataclass(frozen=True)
class Forced:
    """Settings of the forced-response analysis (``[forced]`` table).

    Parameters
    ----------
    frequency_min, frequency_max : float [rad/s]
        The frequency grid's ends, 0 < min < max.
    response_positions : tuple of float [m]
        Unstretched s of each response station, in [0, L].
    excitation : {"point_force", "support_motion"}
        A transverse point force of 1 N at ``force_position``, or a transverse motion
        of 1 m of the support at s = 0 (both ends held).
    force_position : float or None [m]
        Unstretched s of the point force (``point_force`` only).
    points : int
        Frequencies on the grid, 10..20000.
    spacing : {"linear", "log"}
    """

    frequency_min: float
    frequency_max: float
    response_positions: tuple[float, ...]
    excitation: str = "point_force"
    force_position: float | None = None
    points: int = 1000
    spacing: str = "linear"


def _no_overrides() -> Overrides:
    return Overrides()


@dataclass(frozen=True)
class Case:
    """One case: what a case file holds (see the README's "Case files").

    Built by :func:`fem_tether.load_case` from a file, a bundled name or a mapping (and
    then valid), or directly in Python, e.g. ``Case(name="taut", tether=Tether(100.0,
    0.5, 1e6), tension=UniformTension(100.0))``: :func:`fem_tether.solve_case` validates
    such a case with the same rules and messages as a case file (source ``"<python>"``).

    Parameters
    ----------
    name : str
        Folder-safe name.
    tether : Tether
    tension : UniformTension | RotatingTension | GravityGradientTension
    analyses : tuple of str or None
        Analyses to run, in pipeline order (:data:`fem_tether.vocabulary.ANALYSES`).
        None (the default for a case built in Python): what a case file without
        ``case.analyses`` gets, all that apply except the opt-in ``exudyn``; validation
        (:func:`fem_tether.cases.validate_case`, run by ``solve_case``) fills it in.
    description : str
    fluid : Fluid or None
    transient : Transient or None
    solver : Solver
    exudyn : ExudynSettings
    stability : StabilitySettings
        The ``[stability]`` table (the ``stability`` analysis's chart).
    forced : Forced or None
        The ``[forced]`` table (the ``forced`` analysis).
    tolerances : Overrides
        Overrides of check tolerances, by check name, with ``tolerances.reason``
        (``case.tolerances_reason``): why they are needed. Without a reason an override
        is capped at 10x the check's default (``fem_tether.checks.make_check``).
    source : str or None
        The file it came from (``"<python>"`` or a mapping's origin for a case that was
        not read from a file); messages about the case start with it.
    sha256 : str or None
        SHA-256 of the file's bytes (provenance).
    notes : tuple of str
        What validation decided for the user without an error (e.g. an analysis left
        out of the default list and why); written to results.json ``notes``.
    """

    name: str
    tether: Tether
    tension: TensionModel
    analyses: tuple[AnalysisName, ...] | None = None
    description: str = ""
    fluid: Fluid | None = None
    transient: Transient | None = None
    solver: Solver = field(default_factory=Solver)
    exudyn: ExudynSettings = field(default_factory=ExudynSettings)
    stability: StabilitySettings = field(default_factory=StabilitySettings)
    forced: Forced | None = None
    tolerances: Overrides = field(default_factory=_no_overrides)
    source: str | None = None
    sha256: str | None = None
    notes: tuple[str, ...] = ()
