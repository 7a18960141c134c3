"""The forced response's Exudyn check, part of the ``exudyn`` analysis of a case with a
``[forced]`` table: ``forced.in_plane.direct.vs_exudyn`` (verification).

The Exudyn ANCF cable (:mod:`fem_tether.exudyn_models.harmonic`, an independent engine)
driven harmonically from rest as the case says, by the point force or by the
transverse motion of its s = 0 support (a ``CoordinateConstraint`` with a time-dependent
offset), integrated to steady state and fitted at the excitation frequency, against the
FEM's direct harmonic solve at the response positions.

Damping: the case's modal damping (a full matrix on the FEM's modes) has no form in the
Exudyn cable; both sides carry the same mass-proportional damping on the absolute
velocity instead, kappa = 2 CHECK_DAMPING_RATIO omega (the ratio at the check frequency),
which lets the start from rest die out in PERIODS periods. In the FEM it is the
i omega kappa M term of the dynamic stiffness, with the support's column
kappa M_F0 Y on the right-hand side (support motion); the FRF of the forced analysis
(modal damping, acting on the motion relative to the quasi-static one) is another
damping model, so the reference is this re-solve, at one frequency.

Error model (absolute, per response position, the largest against max |H|):

- time step: none left: the trapezoidal rule's steady state is the exact response at
  omega_h = (2/h) tan(omega h/2) (:func:`fem_tether.exudyn_models.harmonic.warped_frequency`),
  so the reference is the FEM at omega_h (the error model states how large the
  step's effect |H(omega_h) - H(omega)| is);
- mesh: MESH_SAFETY |H_N - H_(N/2)| / (2^MESH_ORDER - 1), a second run on half the
  elements (cubic ANCF cables; the nodal response converges at order 3 or more: measured
  3.1 at s = L/5, 4.7 at L/2 from 10 to 20 elements, support motion at 1.1 rad/s, the
  taut string of 100 m);
- transient: TRANSIENT_SAFETY x the a-posteriori estimate from two fit windows
  (:attr:`~fem_tether.exudyn_models.harmonic.HarmonicSteadyState.transient_estimate`);
- fit: FIT_FACTOR standard errors of the fitted amplitude, RMS(residual) sqrt(2/n) over
  the n samples of the window (the residual is mostly the constrained nodes' spurious
  high-frequency ringing of the undamped trapezoidal rule with index-3 constraints,
  far from omega: it leaks into the fit far less than its size);
- nonlinearity: the drive is scaled so that the response's stretching shift
  (:func:`~fem_tether.exudyn_models.transients.stretching_shift`) is at most
  ``transients.LINEAR_SHIFT`` (1e-8); its effect NONLINEAR_FACTOR x shift x
  max_j 2 omega_j^2/|omega_j^2 - omega^2| x |H|;
- Newton: NEWTON_FACTOR x the increment tolerance (relative NEWTON_INCREMENT);
- the FEM's own accuracy FEM_ACCURACY (its mesh target) x |H|.

Cost (2 runs, 2-D cable, N and N/2 elements, PERIODS x STEPS_PER_PERIOD steps each):
about 1.5 s of CPU with 20 elements (measured on the taut string, load ~7 on 2 cores:
2-4 s wall), so it runs by default in the ``exudyn`` analysis of every forced case it
applies to.
"""

from __future__ import annotations

import math
import time

import numpy as np

from fem_tether import loads
from fem_tether.analyses import forced
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import NotVerified
from fem_tether.exudyn_models.engine import NEWTON_INCREMENT
from fem_tether.exudyn_models.transients import linear_amplitude, stretching_shift
from fem_tether.fem import harmonic
from fem_tether.fem.harmonic import DirectSystem
from fem_tether.model import Case

NAME = "forced.in_plane.direct.vs_exudyn"
#: Mass-proportional damping of both sides: kappa = 2 x this x omega_check.
CHECK_DAMPING_RATIO = 0.05
#: Periods integrated (the transient decays as exp(-CHECK_DAMPING_RATIO omega t): by
#: 1.5e-7 over PERIODS - FIT_PERIODS) and periods per fit window (two windows).
PERIODS = 60
FIT_PERIODS = 10
STEPS_PER_PERIOD = 50
#: The cable's elements: the smallest multiple of 4 >= MIN_ELEMENTS with every position on
#: a node of half as many (the mesh estimate's run), at most MAX_ELEMENTS.
MIN_ELEMENTS = 20
MAX_ELEMENTS = 200
#: The check frequency lies at or below the FEM's mode of this number (the 20-element
#: cable resolves its first modes to ~1e-6, its sixth to ~1e-5).
HIGHEST_MODE = 5
MESH_ORDER = 3
MESH_SAFETY = 2.0
TRANSIENT_SAFETY = 3.0
FIT_FACTOR = 3.0
NONLINEAR_FACTOR = 10.0
NEWTON_FACTOR = 10.0
FEM_ACCURACY = 1e-8


def applies(case: Case) -> str | None:
    """Why the Exudyn forced check does not apply to ``case`` (None: it does)."""
    tension, tether = case.tension, case.tether
    if (
        loads.ends(tension).dead_tension is None
        or tension.boundary != "fixed"
        or not tether.uniform
        or case.fluid is not None
    ):
        return (
            "the harmonically driven Exudyn cable is built for the uniform taut line with "
            "held ends (no sections, point masses, fluid or body-force tension: the "
            "rotating and orbiting Exudyn models are eigenvalue or free-release models)"
        )
    return None


def cable_elements(case: Case) -> int | None:
    """Smallest multiple of 4 >= MIN_ELEMENTS of equal elements with the force and every
    response position on a node of half as many (None: none up to MAX_ELEMENTS)."""
    settings = case.forced
    positions = list(settings.response_positions)
    if settings.force_position is not None:
        positions.append(settings.force_position)
    length = case.tether.length
    for n in range(4 * math.ceil(MIN_ELEMENTS / 4), MAX_ELEMENTS + 1, 4):
        index = np.asarray(positions) / length * (n // 2)
        if np.all(np.abs(index - np.round(index)) <= 1e-9):
            return n
    return None


def check_frequency(omega: np.ndarray, modes: np.ndarray) -> int:
    """Index of the grid frequency at or below mode HIGHEST_MODE farthest (relatively)
    from every mode, preferring the dynamic range above omega_1 (-1: none)."""
    elastic = modes[modes > 0.0]
    top = elastic[min(HIGHEST_MODE, elastic.size) - 1]
    distance = np.min(np.abs(omega[:, None] / elastic[None, :] - 1.0), axis=1)
    for inside in ((omega >= elastic[0]) & (omega <= top), omega <= top):
        if np.any(inside):
            return int(np.argmax(np.where(inside, distance, -1.0)))
    return -1


def fem_modes(case: Case, omega: float) -> np.ndarray:
    """The in-plane FEM's natural frequencies [rad/s], ascending (all of its modes), on
    the forced analysis's mesh for ``omega`` [rad/s]."""
    system = forced._model(case, omega).planes["in_plane"]
    f = system.free
    k, m = system.stiffness[f][:, f], system.mass[f][:, f]
    return harmonic.modal_basis(k, m, case.solver.modes).omega


def fem_reference(case: Case, omega: float, kappa: float) -> np.ndarray:
    """The FEM's direct solve at ``omega`` [rad/s] with absolute mass-proportional damping
    kappa M [1/s], in plane: the responses (n_r,) [m/N or m/m]."""
    model = forced._model(case, omega)
    system = model.planes["in_plane"]
    excitation = forced._excitation(case, model, "in_plane")
    f = system.free
    k, m = system.stiffness[f][:, f], system.mass[f][:, f]
    support = None
    if excitation.influence is not None:
        k_f0, m_f0 = excitation.support_columns
        # i omega kappa M_F0 Y: the damping of the absolute velocity of the support's
        # column, carried in the omega-linear slot of (H2)
        support = (k_f0, m_f0, kappa * m_f0, excitation.influence)
    direct = DirectSystem(
        k, m, kappa * m, None, excitation.load, support, excitation.rows, excitation.offset
    )
    return harmonic.direct_response(direct, np.array([omega]))[:, 0]


def check(case: Case) -> tuple[list, dict]:
    """``forced.in_plane.direct.vs_exudyn`` (or why not) and the results fragment."""
    reason = applies(case)
    if reason is not None:
        return [NotVerified(NAME, reason)], {}
    elements = cable_elements(case)
    if elements is None:
        return [
            NotVerified(
                NAME,
                f"no multiple of 4 of equal Exudyn elements from {MIN_ELEMENTS} to "
                f"{MAX_ELEMENTS} puts the force and every response position on a node "
                "of half as many (the mesh estimate's run)",
            )
        ], {}
    from fem_tether.exudyn_models.harmonic import (
        point_force_steady_state,
        support_motion_steady_state,
        warped_frequency,
    )

    settings = case.forced
    grid = forced.frequency_grid(settings)
    modes = fem_modes(case, float(grid[-1]))
    index = check_frequency(grid, modes)
    if index < 0:
        return [NotVerified(NAME, f"no grid frequency at or below omega_{HIGHEST_MODE}")], {}
    w = float(grid[index])
    kappa = 2.0 * CHECK_DAMPING_RATIO * w
    period = 2.0 * math.pi / w
    h = period / STEPS_PER_PERIOD
    w_h = warped_frequency(w, h)
    reference = fem_reference(case, w_h, kappa)
    plain = fem_reference(case, w, kappa)
    magnitude = float(np.max(np.abs(reference)))
    tension, tether = float(case.tension.value), case.tether
    linear = linear_amplitude(tether.axial_stiffness, tension, tether.length)
    drive = linear / max(magnitude, 1.0 if settings.excitation == "support_motion" else 0.0)
    common = dict(
        damping=kappa,
        steps_per_period=STEPS_PER_PERIOD,
        duration=PERIODS * period,
        fit_periods=FIT_PERIODS,
    )

    def run(n: int):
        if settings.excitation == "point_force":
            return point_force_steady_state(
                case,
                w,
                settings.force_position,
                settings.response_positions,
                elements=n,
                force=drive,
                **common,
            )
        return support_motion_steady_state(
            case, w, settings.response_positions, elements=n, amplitude=drive, **common
        )

    fine, coarse = run(elements), run(elements // 2)
    response = np.abs(reference)
    mesh = MESH_SAFETY * np.abs(fine.response - coarse.response) / (2.0**MESH_ORDER - 1.0)
    transient = TRANSIENT_SAFETY * fine.transient_estimate
    fit = FIT_FACTOR * fine.residual * math.sqrt(2.0 / (FIT_PERIODS * STEPS_PER_PERIOD))
    shift = stretching_shift(tether.axial_stiffness, tension, tether.length, magnitude * drive)
    dynamic = float(np.max(2.0 * modes**2 / np.abs(modes**2 - w_h**2)))
    nonlinear = NONLINEAR_FACTOR * shift * dynamic * response
    newton = NEWTON_FACTOR * NEWTON_INCREMENT * (1.0 + response)
    fem = FEM_ACCURACY * response
    budget = float(np.max(mesh + transient + fit + nonlinear + newton + fem))
    step_effect = float(np.max(np.abs(reference - plain)))
    unit = "m/N" if settings.excitation == "point_force" else "m/m"
    checks = [
        forced.relative_check(
            NAME,
            "verification",
            fine.response,
            reference,
            budget,
            case,
            f"Exudyn ANCF cable ({elements} elements, in plane) driven from rest by "
            f"the {settings.excitation.replace('_', ' ')} at omega = {w:.6g} rad/s, "
            f"{PERIODS} periods of {STEPS_PER_PERIOD} trapezoidal steps, fitted over the "
            f"last {FIT_PERIODS}; both sides with damping kappa M, kappa = {kappa:.4g} 1/s; "
            f"the FEM at the trapezoidal rule's warped omega_h = {w_h:.9g} rad/s (exact "
            f"for the linear system; uncorrected the step would make "
            f"{step_effect / magnitude:.2g}): mesh {MESH_SAFETY:g} |H_N - H_N/2| / "
            f"{2**MESH_ORDER - 1} = {np.max(mesh) / magnitude:.2g}, transient "
            f"{np.max(transient) / magnitude:.2g}, fit {np.max(fit) / magnitude:.2g}, "
            f"stretching {np.max(nonlinear) / magnitude:.2g}, Newton + FEM "
            f"{np.max(newton + fem) / magnitude:.2g}; relative to max |H_FEM|",
        )
    ]
    fragment = {
        "omega": w,
        "response_real": np.real(fine.response).tolist(),
        "response_imag": np.imag(fine.response).tolist(),
        "unit": unit,
        "damping": kappa,
        "elements": elements,
        "step_size": fine.step_size,
        "wall": fine.wall + coarse.wall,
    }
    return checks, fragment


def extend(case: Case, output: AnalysisOutput) -> AnalysisOutput:
    """``output`` of the exudyn analysis with the forced check and its fragment added
    (``forced.in_plane.exudyn``)."""
    import dataclasses

    start = time.perf_counter()
    checks, fragment = check(case)
    results = dict(output.results)
    if fragment:
        results["forced"] = {"in_plane": {"exudyn": fragment}}
    return dataclasses.replace(
        output,
        results=results,
        checks=tuple(output.checks) + tuple(checks),
        timing=output.timing + time.perf_counter() - start,
    )
