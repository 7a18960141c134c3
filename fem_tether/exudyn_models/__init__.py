"""Exudyn multibody models of a tether case, and their runs.

The independent engine of the cross-checks: ANCF cable elements of Exudyn
(``ObjectANCFCable2D`` in plane, ``ObjectANCFCable`` in 3-D, ``ObjectALEANCFCable2D``
for a line conveying fluid), end masses as mass points, supports as coordinate
constraints. Every function takes a :class:`~fem_tether.model.Case` and returns a
frozen result object; nothing here writes into the working directory (Exudyn's
solution and solver files are switched off, and its console output is silenced
while a model runs). Exudyn is imported only when a model is built, so the package
imports without it.

One module a job:

========================  ===================================================================
``engine``                quiet runs, settings, Newton's increment test, the fixed-step
                          generalized-alpha run (:func:`solve_dynamic`), the rigid
                          threshold, the Hermite element mass
``cable``                 a ``uniform`` case -> cable data (:func:`cable_map`, the two
                          conventions) -> assembled model; flow speed and damping of eq. (28)
``sectioned``             a non-uniform tether (sections, tapers, point masses) under a
                          uniform tension: per-element cables, tied twin nodes at the
                          point masses (:func:`~fem_tether.exudyn_models.sectioned.tie_twin`,
                          every model's twin, the uniform cable's at a point force too),
                          the tapers' correction mass; its release
                          (:func:`~fem_tether.exudyn_models.sectioned.simulate_sectioned`)
``modes``                 :func:`linearized_modes`: eigenvalues of the linearised system
                          (gyroscopic state-space solve with flow)
``transients``            :func:`simulate_uniform` (time histories vs the Galerkin model);
                          the stretching (Duffing) shift of a release
``harmonic``              :func:`point_force_steady_state`,
                          :func:`support_motion_steady_state`: a held cable driven by a
                          harmonic point force or support motion, its fitted steady
                          response; the trapezoidal rule's warped frequency
``rotating``              :func:`simulate_rotating`: a spinning tether in the inertial frame
                          (uniform or with sections, tapers and point masses)
``frames``                :func:`rotating_frame_modes`, :func:`orbit_frame_modes`: modes in
                          the turning frame, its body forces as one ``ObjectGenericODE2``;
                          the non-uniform line's cable data and the 3-D cables
                          (:func:`~fem_tether.exudyn_models.frames.add_cables`), shared
                          with ``rotating``
========================  ===================================================================

The signal fits of the cross-checks (damped-sine and multi-sine fits, growth rates, the
integrators' period error) are in :mod:`fem_tether.signals`, which needs no Exudyn.
"""

from fem_tether.exudyn_models.cable import CableMap, cable_map, damping_coefficient, flow_speed
from fem_tether.exudyn_models.engine import (
    NEWTON_INCREMENT,
    RIGID_BODY_THRESHOLD,
    set_newton_increment_test,
)
from fem_tether.exudyn_models.frames import (
    AXIAL_ENERGY_FRACTION,
    RotatingFrameModes,
    orbit_frame_modes,
    rotating_frame_modes,
)
from fem_tether.exudyn_models.modes import ExudynModes, linearized_modes
from fem_tether.exudyn_models.rotating import RotatingTransient, simulate_rotating
from fem_tether.exudyn_models.transients import (
    LINEAR_SHIFT,
    ExudynTransient,
    duffing_shift,
    linear_amplitude,
    simulate_uniform,
    stretching_shift,
)

__all__ = [
    "AXIAL_ENERGY_FRACTION",
    "LINEAR_SHIFT",
    "NEWTON_INCREMENT",
    "RIGID_BODY_THRESHOLD",
    "CableMap",
    "ExudynModes",
    "ExudynTransient",
    "RotatingFrameModes",
    "RotatingTransient",
    "cable_map",
    "damping_coefficient",
    "duffing_shift",
    "flow_speed",
    "linear_amplitude",
    "linearized_modes",
    "orbit_frame_modes",
    "rotating_frame_modes",
    "set_newton_increment_test",
    "simulate_rotating",
    "simulate_uniform",
    "stretching_shift",
]
