"""The ``exudyn`` analysis: the independent multibody cross-checks (opt-in).

results.json fragment (contract): ``modal.in_plane.exudyn.omega``,
``modal.out_of_plane.exudyn.omega`` (not for a fluid line: the ALE cable is in plane
only), ``transient.exudyn`` (t, midspan) for a line with a ``[transient]`` table.

Every tolerance comes from an error model (:mod:`fem_tether.analyses.exudyn_errors`,
stated in each check's ``error_model``), never from the difference it judges:

- ``modal.<plane>.exudyn.omega_<n>.vs_exact`` (verification): Exudyn's linearised
  system at the equilibrium against the stretched taut string, the end-mass string,
  the tensioned pinned beam or the gyroscopic string with flow; tolerance per mode from
  the cubic ANCF discretisation (order 6 in the elements, 4 with bending) and the
  round-off of EA/T. Without a closed form (free ends with EI, a fluid line with free
  ends) the FEM is the reference (``vs_fem``, verification); with one, ``vs_fem`` is a
  consistency check of the two discretisations.
- Fluid line, ``transient.exudyn.*`` (verification) against the Galerkin model (the
  paper's model, on its own line: no stretch, T_EFF at length L): the error model is the
  Galerkin truncation measured between N/2 and N modes plus Exudyn's discretisation
  measured between (N_e/2 elements, 2h) and (N_e, h), each a bound of the error at the
  finer resolution when the method converges at least linearly.
  ``omega.vs_galerkin`` (steady flow: damped-sine fit of both histories),
  ``growth_rate.vs_galerkin`` (pulsating flow that grows or decays by > 10 %), and
  ``midspan.rms_vs_galerkin`` over the window where that error model stays below
  1 % (a phase error grows with time; results.json ``transient.exudyn.rms_window``).
- Line without fluid, ``transient.exudyn.omega.vs_exact`` (verification): a release from
  a sin(pi s/L), the fitted frequency (the integrator's period error removed exactly)
  against the exact mode, amplitude-corrected for the stretching shift
  3 EA pi^2 a^2/(32 T L^2) with held ends, bounded by it with end masses.
- Rotating cases: (1) the rotating-frame model (Exudyn cables, the linear centrifugal
  and Coriolis forces added as a consistent ``ObjectGenericODE2``):
  ``modal.<plane>.exudyn.omega_<n>.vs_fem`` and
  ``modal.in_plane.exudyn_coriolis.omega_<n>.vs_fem_coriolis`` (verification), the
  Coriolis-coupled modes classified by kinetic energy so that the tip mass's axial
  bounce is not compared with a transverse mode; the axial modes are listed apart
  (``modal.in_plane.exudyn.axial_omega``, ``exudyn_coriolis.axial_omega``) and the
  uncoupled ones verified against kL tan(kL) = rho L/M_E
  (``modal.in_plane.exudyn.axial_omega_<j>.vs_exact``). (2) A transient in the inertial
  frame with Exudyn's own inertia forces; step and record follow from the case's
  frequencies (:func:`rotating_schedule`), the fitted frequencies are validated
  (positive, distinct, ascending, a fit that represents the history) or recorded as not
  verified: ``modal.out_of_plane.exudyn_transient.omega_<n>.vs_fem`` and
  ``modal.in_plane.exudyn_transient.omega_<n>.vs_fem_coriolis``.
- Gravity-gradient cases: the orbit-frame model, whose body-force terms are project code
  (their expansion about the equilibrium): the same names as (1), kind consistency.
- A case with a ``[forced]`` table: ``forced.in_plane.direct.vs_exudyn`` (verification),
  the cable driven by the point force or the support's motion to steady state against
  the FEM's direct harmonic solve (:mod:`fem_tether.analyses.exudyn_forced`; results.json
  ``forced.in_plane.exudyn``); not verified, with the reason, where the driven cable does
  not apply (body-force tension, free ends, sections, point masses, fluid).
- Sections, tapers, point masses (per-element cables, point masses as mass points on
  doubled nodes where a string may kink, the tapers' correction mass): the eigenvalue
  checks above (uniform tension: against the exact sectioned string, or the FEM where it
  has no closed form), on a uniform tension the release
  ``modal.in_plane.exudyn_transient.omega_<n>.vs_exact`` (:func:`sectioned_release_check`),
  and on a rotating tether the inertial-frame transient as for a uniform one.

One module a job (split from one file along its sections; this package re-exports the
names the pipeline, the registry and the tests use):

======================  ===================================================================
``targets``             the error-model targets and tuning constants, each with its reason
``cross_check``         :class:`ExudynCrossCheck`, what the analysis computed (pickles)
``eigen``               linearised modes vs the closed form or the FEM (``omega_<n>``)
``fluid_transient``     :func:`transient_cross_check`: a fluid line vs the Galerkin model
``end_mass_transient``  :func:`end_mass_transient_check`: a release without fluid
``sectioned_release``   :func:`sectioned_release_check`: a non-uniform tether's release
``rotating_transient``  :func:`rotating_schedule`, :func:`rotating_cross_check`: a spinning
                        tether in the inertial frame
``frames``              rotating and orbiting cases: the turning-frame models vs the FEM
``entry``               :func:`run`: which cross-checks a case gets
======================  ===================================================================
"""

from fem_tether.analyses.exudyn.cross_check import ExudynCrossCheck
from fem_tether.analyses.exudyn.eigen import _modal_checks, modal_elements
from fem_tether.analyses.exudyn.end_mass_transient import (
    _fit_problem,
    _release_ratios,
    end_mass_transient_check,
)
from fem_tether.analyses.exudyn.entry import run
from fem_tether.analyses.exudyn.fluid_transient import transient_cross_check
from fem_tether.analyses.exudyn.frames import rotating_axial_omega
from fem_tether.analyses.exudyn.rotating_transient import (
    _inplane_step_error,
    rotating_cross_check,
    rotating_schedule,
)
from fem_tether.analyses.exudyn.sectioned_release import sectioned_release_check
from fem_tether.analyses.exudyn.targets import (
    GALERKIN_MODES_PULSATING,
    RMS_TARGET,
    ROTATING_MAX_STEPS,
    ROTATING_MIN_PERIODS,
    ROTATING_SPECTRAL_RADIUS,
    ROTATING_STEP_TARGET,
)
from fem_tether.exudyn_models import linearized_modes

__all__ = [
    "GALERKIN_MODES_PULSATING",
    "RMS_TARGET",
    "ROTATING_MAX_STEPS",
    "ROTATING_MIN_PERIODS",
    "ROTATING_SPECTRAL_RADIUS",
    "ROTATING_STEP_TARGET",
    "ExudynCrossCheck",
    "_fit_problem",
    "_inplane_step_error",
    "_modal_checks",
    "_release_ratios",
    "end_mass_transient_check",
    "linearized_modes",
    "modal_elements",
    "rotating_axial_omega",
    "rotating_cross_check",
    "rotating_schedule",
    "run",
    "sectioned_release_check",
    "transient_cross_check",
]
