"""The project's vocabulary: every name a case file, results.json or an exit code uses.

The one home of these lists. It imports nothing from fem_tether, so every layer (the
case schema, the FEM, the analyses, the pipeline, the CLI, the report) can import it
without an import cycle; :mod:`fem_tether.model` re-exports it beside the data classes.

Each list is spelled once, as a ``Literal`` type, and the tuple is read from it, so
type checkers and the validator see the same names in the same order.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Literal, get_args

# --------------------------------------------------------------------------- analyses
#: An analysis name (``case.analyses``, the top-level tables of results.json, the first
#: part of every check name).
AnalysisName = Literal["modal", "perturbation", "transient", "stability", "exudyn", "forced"]
#: The analyses in the order the pipeline runs them (a later one may use an earlier
#: one's output: ``exudyn`` compares with ``modal``). ``fem_tether.analyses.REGISTRY``
#: holds the functions of exactly these names.
ANALYSES: tuple[AnalysisName, ...] = get_args(AnalysisName)
#: Analyses left out of the default list of a case (opt-in: name them in case.analyses).
OPT_IN_ANALYSES: tuple[AnalysisName, ...] = ("exudyn",)

# --------------------------------------------------------------------------- results.json
#: A plane of transverse motion: in the plane of rotation (orbit plane), or normal to it.
Plane = Literal["in_plane", "out_of_plane"]
PLANES: tuple[Plane, ...] = get_args(Plane)
#: ``modal.<plane>.<method>`` keys of results.json, per plane: the FEM without and with
#: Coriolis coupling, the perturbation theory (first order with the contract's stiffness,
#: the paper's eq. (1) as written, second order), Exudyn (linearised, with Coriolis,
#: fitted to an inertial-frame transient). A method that does not apply is left out.
MODAL_METHODS: Mapping[Plane, tuple[str, ...]] = MappingProxyType(
    {
        "in_plane": (
            "fem",
            "fem_coriolis",
            "perturbation",
            "perturbation_paper",
            "perturbation_2nd",
            "exudyn",
            "exudyn_coriolis",
            "exudyn_transient",
        ),
        "out_of_plane": (
            "fem",
            "perturbation",
            "perturbation_paper",
            "perturbation_2nd",
            "exudyn",
            "exudyn_transient",
        ),
    }
)
#: ``forced.<plane>.<method>`` keys of results.json: modal superposition (with the
#: residual correction), the direct harmonic solve of the full FEM (with Coriolis in the
#: plane of rotation), the direct solve without Coriolis (rotating and orbiting cases).
FORCED_METHODS: tuple[str, ...] = ("modal", "direct", "direct_no_coriolis")
#: ``forced.excitation``: a point force, or the motion of the support at s = 0.
Excitation = Literal["point_force", "support_motion"]
EXCITATIONS: tuple[Excitation, ...] = get_args(Excitation)
#: ``forced.spacing`` of the frequency grid.
Spacing = Literal["linear", "log"]
SPACINGS: tuple[Spacing, ...] = get_args(Spacing)
#: ``transient.<method>`` keys of results.json: the Galerkin model, the Exudyn model.
TRANSIENT_METHODS: tuple[str, ...] = ("galerkin", "exudyn")

# --------------------------------------------------------------------------- case files
#: ``tension.model``; the classes of :mod:`fem_tether.model` carry it as ``.model``.
TensionModelName = Literal["uniform", "rotating", "gravity_gradient"]
TENSION_MODELS: tuple[TensionModelName, ...] = get_args(TensionModelName)
#: ``tension.boundary``: ends held transversely, or end masses moving with the ends.
Boundary = Literal["fixed", "free"]
BOUNDARIES: tuple[Boundary, ...] = get_args(Boundary)
#: ``transient.method``: scipy ``solve_ivp`` methods, or the paper's fixed-step RK4.
TimeIntegrator = Literal["DOP853", "RK45", "Radau", "rk4"]
TIME_INTEGRATORS: tuple[TimeIntegrator, ...] = get_args(TimeIntegrator)

# --------------------------------------------------------------------------- exit codes
EXIT_OK = 0  #: done, and every verification check passed
EXIT_CHECK_FAILED = 1  #: solved, but a verification check failed its tolerance
EXIT_BAD_INPUT = 2  #: bad input, found before any solving
EXIT_NO_SOLUTION = 3  #: no solution (slack, divergence, a solver that gave up)
EXIT_INTERNAL = 4  #: internal error (a bug in fem-tether)
EXIT_INTERRUPTED = 130  #: Ctrl-C (128 + SIGINT, the shell's convention)
#: What each exit code means, in one line (the CLI's help).
EXIT_MEANINGS: Mapping[int, str] = MappingProxyType(
    {
        EXIT_OK: "all verification checks passed",
        EXIT_CHECK_FAILED: "a verification check failed",
        EXIT_BAD_INPUT: "bad input",
        EXIT_NO_SOLUTION: "no solution",
        EXIT_INTERNAL: "internal error (a bug)",
        EXIT_INTERRUPTED: "interrupted (Ctrl-C)",
    }
)
#: Which code wins when several cases end differently, worst first: 2 > 4 > 3 > 1 > 0.
EXIT_PRECEDENCE: tuple[int, ...] = (
    EXIT_BAD_INPUT,
    EXIT_INTERNAL,
    EXIT_NO_SOLUTION,
    EXIT_CHECK_FAILED,
    EXIT_OK,
)

__all__ = [
    "ANALYSES",
    "BOUNDARIES",
    "EXCITATIONS",
    "EXIT_BAD_INPUT",
    "EXIT_CHECK_FAILED",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_MEANINGS",
    "EXIT_NO_SOLUTION",
    "EXIT_OK",
    "EXIT_PRECEDENCE",
    "FORCED_METHODS",
    "MODAL_METHODS",
    "OPT_IN_ANALYSES",
    "PLANES",
    "SPACINGS",
    "TENSION_MODELS",
    "TIME_INTEGRATORS",
    "TRANSIENT_METHODS",
    "AnalysisName",
    "Boundary",
    "Excitation",
    "Plane",
    "Spacing",
    "TensionModelName",
    "TimeIntegrator",
]
