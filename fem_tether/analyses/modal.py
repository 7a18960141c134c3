"""The ``modal`` analysis: stretched equilibrium and transverse modes by the cable FEM.

results.json fragment (contract): ``modal.in_plane.fem`` (omega, dofs, shapes, and
``labels``: plane, n, node count and kind of every mode, ``fem_tether.sweep.labels``),
``modal.in_plane.fem_coriolis`` (rotating and orbiting cases; with free bodies also its
``bounce``, ``all_omega`` and ``axial_fraction``), ``modal.out_of_plane.fem``.

Every reported number is verified against an independent reference, or listed under
``not_verified`` with the reason. Verification checks, per plane and mode n:

- ``modal.<plane>.fem.omega_<n>.vs_exact``: closed forms where they are exact for the
  stretched model: taut string (uniform, fixed), string with flow (uniform + fluid,
  T -> p = T/(1 + T/EA)), end-mass string (uniform, free), pinned tensioned beam
  (uniform, fixed, EI > 0, no fluid);
- ``modal.<plane>.fem.omega_<n>.vs_continuum``: every other case (rotating, gravity
  gradient, any EI; uniform + free with EI > 0) against the independent spectral
  solution of the continuum problem (``fem_tether.continuum``);
- ``modal.<plane>.fem.shape_<n>.vs_exact`` / ``.vs_continuum``: the reported mode shape
  against the reference's, max |w_FEM - w_ref| over the stations (both normalised by the
  contract's rule; a gyroscopic mode of a fluid line is complex and not verified);
- ``modal.in_plane.fem_coriolis.omega_<n>.vs_continuum`` and ``.shift_vs_continuum``:
  the Coriolis-coupled FEM against the continuum's Coriolis problem (axial and in-plane
  transverse, derived in ``fem_tether.continuum``), the frequency and its Coriolis shift
  omega_coriolis - omega (a doubled or missing Coriolis matrix changes the shift by 100 %);
- free orbiting bodies: the Coriolis-coupled modes (rigid, epicycle, pitch, bounce)
  against Hill's equations, the rod with end masses and the elastic dumbbell, and a
  finer mesh (``fem_tether.analyses.modal_free_bodies``);
- ``modal.equilibrium.root_tension.vs_integrated`` / ``tip_tension.vs_integrated``:
  the FEM statics against the integrated body force (``fem_tether.tension``);
- ``modal.equilibrium.tip_holding_force``: the transverse force that held the tip in
  the statics, relative to the largest tension (must be ~0: holding a free tip only
  removes its neutral rigid rotation).

A free-tip rotating tether without end mass is also checked against Legendre's
inextensible closed form (``.vs_legendre``): a verification when 10 max T/EA < 1e-9
(stretch negligible), else a comparison with tolerance 10 max T/EA (stretch effect).

Error models (each check states its own): frequencies TOLERANCE (the default mesh's
discretisation target) + the FEM eigen solver's round-off (``PlaneModes.round_off``:
eps lambda_max/(2 lambda), large for a mode far below the discrete spectrum, e.g. heavy
end bodies) + the continuum reference's own convergence estimate; shapes
(2 TOLERANCE)^((p+1)/(2p)) (order-p elements: eigenvalue errors ~ h^(2p), eigenfunction
errors ~ h^(p+1)) + the eigenvector round-off eps lambda_max/gap; the Coriolis shift
sqrt(TOLERANCE) of itself (a functional of the mode shape) + both solvers' round-off.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from fem_tether import exact, loads
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import Check, NotVerified, make_check
from fem_tether.errors import SolveError
from fem_tether.fem import ModalSolution, solve_to_tolerance
from fem_tether.model import Case
from fem_tether.profile import sections_of
from fem_tether.sweep.labels import plane_labels
from fem_tether.tension import Equilibrium, shared_equilibrium

#: Default relative tolerance of the frequency checks: the discretisation target of the
#: default mesh (which reaches 1e-8, ``fem_tether.fem.solve.default_mesh``) with margin 10.
TOLERANCE = 1e-7
#: Tolerance of the tip holding force relative to the largest tension.
HOLDING_TOLERANCE = 1e-9
#: Factor on the eigen solvers' round-off estimates eps lambda_max (backward stability).
ROUND_OFF_FACTOR = 4.0
#: Factor on a continuum reference's own convergence estimate (change between degrees).
REFERENCE_FACTOR = 10.0
PLANES = ("in_plane", "out_of_plane")
_EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class Reference:
    """An independent reference for one plane.

    Attributes
    ----------
    label : str
        ``"vs_exact"`` or ``"vs_continuum"``.
    omega : ndarray [rad/s]
    error : ndarray [-]
        Relative error estimate of each reference frequency.
    shapes : ndarray or None
        Normalised shapes at the FEM's stations; None: ``shape_reason`` says why.
    shape_error : float [-]
        Error estimate of the reference shapes (max norm).
    source : str
        What the reference is (for the error-model text).
    shape_reason : str or None
    """

    label: str
    omega: np.ndarray
    error: np.ndarray
    shapes: np.ndarray | None
    shape_error: float
    source: str
    shape_reason: str | None = None


def _exact_reference(case: Case, n_modes: int, stations: np.ndarray) -> Reference | None:
    """Closed-form frequencies (``exact.uniform_case_omega``) and shapes exact for the
    stretched model, or None."""
    tether, model = case.tether, case.tension
    if loads.ends(model).dead_tension is None:  # the closed forms hold a dead tension
        return None
    if not tether.uniform:
        return _sectioned_reference(case, n_modes)
    omega = exact.uniform_case_omega(case, n_modes)
    if omega is None:
        return None
    length = tether.length
    few_eps = np.full(n_modes, 16 * _EPS)
    if case.fluid is not None:
        return Reference(
            "vs_exact",
            omega,
            few_eps,
            None,
            0.0,
            "exact string with flow (gyroscopic)",
            "the modes of a line with flow are complex (travelling waves "
            "e^(i a s) sin(n pi s/L)); the reported real part after a phase turn "
            "has no independent reference",
        )
    if tether.bending_stiffness > 0.0 or model.boundary == "fixed":  # sine shapes, both
        beam = tether.bending_stiffness > 0.0
        return Reference(
            "vs_exact",
            omega,
            few_eps,
            exact.sine_shapes(n_modes, stations, length),
            16 * _EPS,
            "exact pinned tensioned beam" if beam else "exact taut string",
        )
    shapes = exact.end_mass_string_shapes(
        n_modes, stations, length, tether.mass_per_length, model.end_mass
    )
    return Reference(
        "vs_exact",
        omega,
        few_eps,
        shapes,
        1e-13,
        "exact end-mass string (transcendental roots to 4 eps)",
    )


def _sectioned_reference(case: Case, n_modes: int) -> Reference | None:
    """Exact frequencies of a string with sections (constant or linearly tapered rho) and
    point masses, held at both ends under a uniform tension (``exact.sectioned_string_omega``).

    p = T / (1 + T/EA) is the tension per unit unstretched slope, constant in a section
    (a section's own constant EA makes p jump there; a section with ``axial_stiffness_end``
    has a p(s) with no closed form: None, and the piecewise collocation is the reference).
    Error model of the reference: Brent's bracket 4e-16
    relative, plus the round-off of the residual w(L; omega), a product of one exact
    transfer matrix per piece (sines, or Airy functions on a taper, evaluated to a few eps):
    8 eps per piece, amplified by the residual's conditioning ~ 1 for these well-separated
    simple roots.
    """
    from fem_tether.profile import breakpoints, sections_of

    tether, model = case.tether, case.tension
    if _profile_bending(tether) or any(
        sec.axial_stiffness_end not in (None, sec.axial_stiffness) for sec in sections_of(tether)
    ):
        return None  # a string's roots: no bending
    t = float(model.value)
    p = [
        t
        / (
            1.0
            + t / (tether.axial_stiffness if sec.axial_stiffness is None else sec.axial_stiffness)
        )
        for sec in sections_of(tether)
    ]
    sections = [(sec.length, sec.mass_per_length, sec.end_density) for sec in sections_of(tether)]
    masses = [(pm.position, pm.mass) for pm in tether.point_masses]
    omega = exact.sectioned_string_omega(n_modes, p, sections, masses)
    pieces = len(breakpoints(tether)) + 1
    error = np.full(n_modes, 4e-16 + 8 * pieces * _EPS)
    tapered = any(sec.mass_per_length_end is not None for sec in sections_of(tether))
    what = (
        "exact sectioned string ("
        + ("Airy functions on the tapers, " if tapered else "")
        + f"{len(sections)} section(s), {len(masses)} point mass(es): transcendental "
        "roots)"
    )
    return Reference(
        "vs_exact",
        omega,
        error,
        None,
        0.0,
        what,
        "no exact shapes of a sectioned string are computed yet",
    )


def _piecewise_reference(case: Case, plane: str, n_modes: int, eq: Equilibrium) -> Reference | str:
    """A body-force tether with sections or point masses: piecewise Chebyshev collocation
    with the interface conditions (``fem_tether.piecewise``) on the stretched equilibrium
    of ``fem_tether.tension`` (integrated piece by piece), independent of the FEM. Error
    model: 10 x its own change between collocation degrees."""
    from fem_tether.piecewise import piecewise_modes

    try:
        modes = piecewise_modes(case.tether, case.tension, eq, plane, n_modes)
    except SolveError as exc:
        return f"the independent piecewise solver gave no answer: {exc}"
    return Reference(
        "vs_piecewise",
        modes.omega,
        modes.error,
        None,
        0.0,
        f"piecewise Chebyshev collocation (degree {modes.degree} per piece, "
        f"10 x own change {np.max(modes.error) / 10:.1g})",
        "no independent shapes of a sectioned tether are computed yet",
    )


def _continuum_reference(
    case: Case, plane: str, n_modes: int, stations: np.ndarray, eq: Equilibrium
) -> Reference:
    from fem_tether.continuum import continuum_modes, error_bound

    modes = continuum_modes(
        case.tether, case.tension, plane, n_modes, n_points=stations.size, equilibrium_state=eq
    )
    change = error_bound(float(modes.change))
    return Reference(
        "vs_continuum",
        modes.omega,
        np.full(n_modes, change),
        modes.shapes,
        float(np.sqrt(change)),
        f"continuum (Legendre-Galerkin, degree {modes.degree}, converged to {change:.1g})",
    )


def _profile_bending(tether) -> bool:
    """EI > 0 anywhere along the tether (``[tether]`` or a section's own)."""
    from fem_tether.profile import max_bending_stiffness

    return max_bending_stiffness(tether) > 0.0


def _free_bodies(case: Case) -> bool:
    """An orbiting tether between two free end bodies (the continuum solver holds the
    lower end: the piecewise collocation, with end-body rows, is the reference)."""
    return loads.free_bodies(case.tension)


def _reference(
    case: Case, plane: str, n_modes: int, stations: np.ndarray, eq: Equilibrium
) -> Reference | str:
    """The plane's reference, or the reason there is none."""
    ref = _exact_reference(case, n_modes, stations)
    if ref is not None:
        return ref
    if not case.tether.uniform and _profile_bending(case.tether):
        return (
            "no independent reference for a tether with sections or point masses and "
            "bending: the exact sectioned string and the piecewise collocation are strings "
            "(EI = 0); the 'exudyn' analysis (per-element EI) is the independent check"
        )
    if not case.tether.uniform or _free_bodies(case):
        return _piecewise_reference(case, plane, n_modes, eq)
    if case.fluid is not None:
        return (
            "no independent reference for a fluid line with bending (no closed form; "
            "the continuum solver has no gyroscopic flow term)"
        )
    try:
        return _continuum_reference(case, plane, n_modes, stations, eq)
    except SolveError as exc:  # ConvergenceError included
        return f"the independent continuum solver gave no answer: {exc}"


def _scale_of_zero(reference: np.ndarray) -> float:
    """Absolute scale [rad/s] for a rigid (zero) reference: the first flexible frequency."""
    flexible = reference[reference > 0.0]
    return float(flexible[0]) if flexible.size else 1.0


def _frequency_checks(
    case: Case,
    plane: str,
    omega: np.ndarray,
    round_off: np.ndarray,
    ref: Reference,
    method: str = "fem",
) -> list[Check | NotVerified]:
    tol = case.tolerances
    out: list[Check | NotVerified] = []
    for i, (value, reference) in enumerate(zip(omega, ref.omega, strict=True)):
        name = f"modal.{plane}.{method}.omega_{i + 1}.{ref.label}"
        if reference == 0.0:
            out.append(
                make_check(
                    name,
                    "verification",
                    value,
                    0.0,
                    TOLERANCE,
                    tol,
                    scale=_scale_of_zero(ref.omega),
                    error_model="rigid mode (listed as exactly 0 by the "
                    "contract rule), against the first flexible "
                    f"frequency; {ref.source}",
                )
            )
            continue
        solver = ROUND_OFF_FACTOR * (round_off[i] if np.isfinite(round_off[i]) else 0.0)
        allowance = TOLERANCE + solver + REFERENCE_FACTOR * ref.error[i]
        out.append(
            make_check(
                name,
                "verification",
                value,
                reference,
                allowance,
                tol,
                error_model=f"discretisation target {TOLERANCE:g} + FEM eigen round-off "
                f"{solver:.2g} (eps lambda_max) + reference {ref.source}",
            )
        )
    return out


def _shape_checks(
    case: Case, plane: str, modes, ref: Reference, order: int
) -> list[Check | NotVerified]:
    n_modes = modes.omega.size
    names = [f"modal.{plane}.fem.shape_{i + 1}.{ref.label}" for i in range(n_modes)]
    if ref.shapes is None:
        return [NotVerified(name, ref.shape_reason or "no reference shape") for name in names]
    tol = case.tolerances
    discretisation = (2.0 * TOLERANCE) ** ((order + 1.0) / (2.0 * order))
    lam = modes.omega**2
    round_off = np.asarray(
        modes.round_off if modes.round_off is not None else np.zeros(n_modes), dtype=float
    )
    flexible = np.isfinite(round_off) & (lam > 0.0)
    eps_lmax = float(np.min(2.0 * round_off[flexible] * lam[flexible])) if np.any(flexible) else 0.0
    out: list[Check | NotVerified] = []
    for i, name in enumerate(names):
        others = np.delete(lam, i)
        gap = float(np.min(np.abs(others - lam[i]))) if others.size else float(lam[i])
        vector = ROUND_OFF_FACTOR * eps_lmax / gap if gap > 0.0 else np.inf
        difference = float(np.max(np.abs(modes.shapes[i] - ref.shapes[i])))
        out.append(
            make_check(
                name,
                "verification",
                difference,
                0.0,
                discretisation + vector + ref.shape_error,
                tol,
                scale=1.0,
                error_model=f"max |w_FEM - w_ref| (both max|w| = 1): discretisation "
                f"(2 x {TOLERANCE:g})^((p+1)/(2p)) = {discretisation:.2g} (p = {order}) "
                f"+ eigenvector round-off eps lambda_max/gap = {vector:.2g} + "
                f"reference {ref.shape_error:.2g}",
            )
        )
    return out


def _legendre_checks(case: Case, solution: ModalSolution) -> list[Check | NotVerified]:
    model = case.tension
    out: list[Check | NotVerified] = []
    # the exact Legendre modes of a spinning string with a free, massless tip
    if not (model.model == "rotating" and model.boundary == "free" and model.end_mass == 0.0):
        return out
    tol = case.tolerances
    stretch = solution.equilibrium.tension.max() / case.tether.axial_stiffness
    stretch = float(f"{stretch:.2g}")  # a tolerance, not a result: no round-off
    # exact when the stretch is negligible, else a comparison with its expected size
    kind = "verification" if 10.0 * stretch < 0.01 * TOLERANCE else "comparison"
    for plane in PLANES:
        omega = getattr(solution, plane).omega
        legendre = exact.rotating_free_tip_omega(omega.size, model.spin_rate, plane)
        for i, (value, ref) in enumerate(zip(omega, legendre, strict=True)):
            out.append(
                make_check(
                    f"modal.{plane}.fem.omega_{i + 1}.vs_legendre",
                    kind,
                    value,
                    ref,
                    max(10.0 * stretch + 1e-9, TOLERANCE),
                    tol,
                    scale=_scale_of_zero(legendre) if ref == 0.0 else None,
                    error_model="inextensible Legendre modes; the stretch "
                    "shifts omega by O(max T/EA): 10 max T/EA",
                )
            )
    return out


def _libration_checks(
    case: Case, solution: ModalSolution, eq: Equilibrium
) -> list[Check | NotVerified]:
    """Free orbiting bodies: the two lowest modes of each plane against the rigid
    dumbbell (``exact.rigid_dumbbell_omega``: the bodies joined by a massless tether of
    the stretched length, exact at any l/r): in plane the along-track translation (~0)
    and the pitch libration (sqrt(3) Omega (1 - l/r) for M_1 >> M_2), out of plane the
    translation (Omega) and the roll libration (2 Omega (1 - 3 l/(4 r))).

    Kind ``comparison``: the FEM's tether has mass. A rigid slender body librates at
    sqrt(3) Omega / 2 Omega whatever its mass distribution, so the tether's mass enters
    only with the finite-l/r terms and the string's flexibility, both measured
    proportional to M_T/M_2 x l/r (coefficients 0.08 pitch, 0.06 roll on the bundled
    20 km system): expected difference (M_T/M_2)(l/r_1) + 1e-7 (the FEM's own error).
    """
    if not _free_bodies(case):
        return []
    tol = case.tolerances
    model = case.tension
    length = float(
        eq.position_at(np.array([case.tether.length]))[0] - eq.position_at(np.array([0.0]))[0]
    )
    mass_ratio = (
        sum(sec.mass for sec in sections_of(case.tether)) / model.upper_mass
        + sum(pm.mass for pm in case.tether.point_masses) / model.upper_mass
    )
    expected = mass_ratio * length / float(model.lower_radius) + TOLERANCE
    rate = exact.rigid_dumbbell_rate(
        model.gm, model.lower_radius, length, model.lower_mass, model.upper_mass
    )
    out: list[Check | NotVerified] = []
    labels = {
        "in_plane": ("along_track_translation", "pitch_libration"),
        "out_of_plane": ("out_of_plane_translation", "roll_libration"),
    }
    for plane, names in labels.items():
        omega = np.asarray(getattr(solution, plane).omega, dtype=float)
        dumbbell = exact.rigid_dumbbell_omega(
            model.gm, model.lower_radius, length, model.lower_mass, model.upper_mass, plane
        )
        for index, label in enumerate(names):
            if index >= omega.size:
                continue
            zero = dumbbell[index] < 1e-4 * rate
            out.append(
                make_check(
                    f"modal.{plane}.fem.omega_{index + 1}.{label}_vs_rigid_dumbbell",
                    "comparison",
                    float(omega[index]),
                    0.0 if zero else float(dumbbell[index]),
                    expected,
                    tol,
                    scale=rate if zero else None,
                    error_model="rigid dumbbell with a massless tether "
                    f"({dumbbell[index] / rate:.6g} Omega); the tether's mass: (M_T/M_2)(l/r_1) = "
                    f"{expected - TOLERANCE:.2g}, + the FEM's 1e-7",
                )
            )
    return out


def _coriolis_checks(
    case: Case, solution: ModalSolution, eq: Equilibrium, plain: Reference | str
) -> list[Check | NotVerified]:
    from fem_tether.continuum import continuum_coriolis_modes, error_bound

    omega = np.asarray(solution.in_plane_coriolis, dtype=float)
    n_modes = omega.size
    names = [f"modal.in_plane.fem_coriolis.omega_{i + 1}.vs_continuum" for i in range(n_modes)]
    try:
        cont = continuum_coriolis_modes(case.tether, case.tension, n_modes, equilibrium_state=eq)
    except SolveError as exc:
        reason = f"the independent continuum Coriolis solver gave no answer: {exc}"
        return [NotVerified(name, reason) for name in names]
    change = error_bound(float(cont.change))
    ref = Reference(
        "vs_continuum",
        cont.omega,
        np.full(n_modes, change),
        None,
        0.0,
        f"continuum Coriolis problem (degree {cont.degree}, converged to {change:.1g})",
    )
    round_off = np.asarray(
        solution.coriolis_round_off
        if solution.coriolis_round_off is not None
        else np.zeros(n_modes),
        dtype=float,
    )
    out = _frequency_checks(case, "in_plane", omega, round_off, ref, method="fem_coriolis")
    out += _shift_checks(case, solution, omega, round_off, cont.omega, change, plain)
    return out


def _shift_checks(
    case: Case,
    solution: ModalSolution,
    omega: np.ndarray,
    round_off: np.ndarray,
    reference: np.ndarray,
    change: float,
    plain: Reference | str,
) -> list[Check | NotVerified]:
    """The Coriolis shift omega_coriolis - omega, FEM against continuum (same meshes'
    discretisation errors largely cancel in the FEM's difference)."""
    tol = case.tolerances
    fem_plain = solution.in_plane
    out: list[Check | NotVerified] = []
    for i in range(omega.size):
        name = f"modal.in_plane.fem_coriolis.omega_{i + 1}.shift_vs_continuum"
        if isinstance(plain, str):
            out.append(NotVerified(name, plain))
            continue
        if reference[i] == 0.0 or plain.omega[i] == 0.0:
            continue  # a rigid mode: no shift, covered by the frequency check
        shift_ref = float(reference[i] - plain.omega[i])
        shift_fem = float(omega[i] - fem_plain.omega[i])
        solvers = ROUND_OFF_FACTOR * (round_off[i] + fem_plain.round_off[i]) * omega[i]
        references = REFERENCE_FACTOR * (change + plain.error[i]) * omega[i]
        size = abs(shift_ref)
        if size == 0.0:
            out.append(NotVerified(name, "no Coriolis shift in the reference (Omega = 0)"))
            continue
        allowance = np.sqrt(TOLERANCE) + (solvers + references) / size
        out.append(
            make_check(
                name,
                "verification",
                shift_fem,
                shift_ref,
                allowance,
                tol,
                error_model=f"relative to the shift ({size / omega[i]:.2g} of omega): "
                f"discretisation sqrt({TOLERANCE:g}) (a functional of the mode "
                f"shape) + round-off of both solvers and references "
                f"{(solvers + references) / size:.2g}",
            )
        )
    return out


def _equilibrium_checks(case: Case, solution: ModalSolution, reference: Equilibrium) -> list[Check]:
    """The FEM statics against the integrated equilibrium (``fem_tether.tension``).

    Both end tensions are compared relative to the largest tension (stated as
    ``scale``): the FEM's tension T = EA eps comes from the displacement field of the
    whole tether, so its error is a fraction of max T wherever it is read, and an end
    tension thousands of times smaller (a light upper body, a heavy orbiter) carries the
    same absolute error. Error model: the discretisation target of the default mesh
    (``TOLERANCE``) plus the round-off of the body force both sides integrate, a few eps
    times its terms before they cancel (orbiting: gravity against centrifugal force,
    each ~ rho L GM/r_1^2, the tension only ~ 3 (L/r_1) of that).
    """
    tol = case.tolerances
    fem = solution.equilibrium
    scale = float(max(np.max(np.abs(fem.tension)), np.max(np.abs(reference.tension))))
    gross = _gross_body_force(case, reference)
    allowance = TOLERANCE + 64.0 * _EPS * gross / scale
    model = (
        f"discretisation target {TOLERANCE:g} of max T plus 64 eps x the body force "
        f"before cancellation ({gross:.3g} N) / max T = {scale:.3g} N"
    )
    checks = [
        make_check(
            "modal.equilibrium.root_tension.vs_integrated",
            "verification",
            fem.tension[0],
            reference.root_tension,
            allowance,
            tol,
            error_model=model,
            scale=scale,
        )
    ]
    if reference.tip_tension > 0.0:
        checks.append(
            make_check(
                "modal.equilibrium.tip_tension.vs_integrated",
                "verification",
                fem.tension[-1],
                reference.tip_tension,
                allowance,
                tol,
                error_model=model,
                scale=scale,
            )
        )
    checks.append(
        make_check(
            "modal.equilibrium.tip_holding_force",
            "verification",
            fem.tip_reaction / scale,
            0.0,
            HOLDING_TOLERANCE,
            tol,
            scale=1.0,
            error_model="transverse holding force of the statics / max T; "
            "the Newton tolerance 1e-12 on a straight line",
        )
    )
    return checks


def _gross_body_force(case: Case, reference: Equilibrium) -> float:
    """|gravity| + |centrifugal| force on the tether and the end body it carries [N].

    The round-off scale of an integrated tension: the held body (M_1, the spin centre)
    does not enter the tension."""
    model = case.tension
    ends = loads.ends(model)
    if ends.dead_tension is not None:
        return float(ends.dead_tension)
    gross = loads.body_force_magnitude(model, float(reference.rate), reference.position)
    rho, length = case.tether.mass_per_length, case.tether.length
    carried = sum(pm.mass for pm in case.tether.point_masses)
    return float((rho * length + ends.tip_mass + carried) * gross.max())


def _plane_fragment(solution: ModalSolution, plane: str) -> dict:
    modes = getattr(solution, plane)
    labels = plane_labels(plane, modes.omega, modes.s, modes.shapes)
    fem = {
        "omega": [float(w) for w in modes.omega],
        "labels": [label.to_dict() for label in labels],
        "dofs": int(solution.dofs),
        "elements": int(solution.elements),
        "order": int(solution.order),
        "shapes": {
            "s": [float(s) for s in modes.s],
            "modes": [[float(v) for v in shape] for shape in modes.shapes],
        },
    }
    if solution.error_estimate is not None:
        # a-posteriori estimate of the max relative error (fem_tether.fem.accuracy)
        fem["error_estimate"] = float(solution.error_estimate[plane])
    return {"fem": fem}


#: Phases of ``ModalSolution.timing`` written with the ``fem`` frequencies
#: (``modal.<plane>.fem.timing``, shared by the two planes) [s].
FEM_PHASES = ("statics", "fem", "error_estimate", "total")


def _phase_times(solution: ModalSolution, phases: tuple[str, ...]) -> dict:
    """Wall times [s] of those ``phases`` of the solve that ran, to the microsecond."""
    timing = solution.timing or {}
    return {p: round(float(timing[p]), 6) for p in phases if p in timing}


def results_fragment(solution: ModalSolution) -> dict:
    """The results.json fragment of a :class:`ModalSolution`.

    Each method's entry also carries the wall times [s] of the phases that made it
    (``timing``; like the top-level ``timing``, not deterministic): ``<plane>.fem.timing``
    = :data:`FEM_PHASES` (``statics``: mesh, equilibrium, Newton; ``fem``: both planes'
    eigenproblems; ``error_estimate``: the a-posteriori check's extra solves; ``total``:
    the accepted solve, Coriolis included), the same in both planes;
    ``in_plane.fem_coriolis.timing.fem_coriolis``: the Coriolis-coupled problem.
    """
    fragment = {plane: _plane_fragment(solution, plane) for plane in PLANES}
    fem_timing = _phase_times(solution, FEM_PHASES)
    if fem_timing:
        for plane in PLANES:
            fragment[plane]["fem"]["timing"] = dict(fem_timing)
    if solution.in_plane_coriolis is not None:
        fragment["in_plane"]["fem_coriolis"] = {
            "omega": [float(w) for w in solution.in_plane_coriolis]
        }
        coriolis_timing = _phase_times(solution, ("fem_coriolis",))
        if coriolis_timing:
            fragment["in_plane"]["fem_coriolis"]["timing"] = coriolis_timing
    if solution.free_body_coriolis is not None:
        from fem_tether.analyses.modal_free_bodies import free_body_fragment

        fragment["in_plane"]["fem_coriolis"].update(free_body_fragment(solution))
    return {"modal": fragment}


def verify(case: Case, solution: ModalSolution) -> list[Check | NotVerified]:
    """Every check (or not-verified entry) of a modal solution (module docstring)."""
    eq = shared_equilibrium(case.tether, case.tension)  # the solve's, when it needed one
    stations = np.asarray(solution.in_plane.s, dtype=float)
    items: list[Check | NotVerified] = []
    references = {}
    for plane in PLANES:
        modes = getattr(solution, plane)
        n_modes = modes.omega.size
        ref = _reference(case, plane, n_modes, stations, eq)
        references[plane] = ref
        if isinstance(ref, str):
            items += [NotVerified(f"modal.{plane}.fem.omega_{i + 1}", ref) for i in range(n_modes)]
            items += [NotVerified(f"modal.{plane}.fem.shape_{i + 1}", ref) for i in range(n_modes)]
            continue
        round_off = np.asarray(
            modes.round_off if modes.round_off is not None else np.zeros(n_modes), dtype=float
        )
        items += _frequency_checks(case, plane, modes.omega, round_off, ref)
        items += _shape_checks(case, plane, modes, ref, solution.order)
    items += _legendre_checks(case, solution)
    items += _libration_checks(case, solution, eq)
    if solution.free_body_coriolis is not None:
        from fem_tether.analyses.modal_free_bodies import free_body_checks

        items += free_body_checks(case, solution, eq)
    elif loads.free_bodies(case.tension):
        from fem_tether.fem.gyroscopic import skipped_reason

        items.append(NotVerified("modal.in_plane.fem_coriolis", skipped_reason(2 * solution.dofs)))
    elif solution.in_plane_coriolis is not None and loads.has_body_force(case.tension):
        if case.tether.uniform:
            items += _coriolis_checks(case, solution, eq, references["in_plane"])
        else:
            items += [
                NotVerified(
                    f"modal.in_plane.fem_coriolis.omega_{i + 1}.vs_continuum",
                    "the continuum Coriolis solver does not take sections or "
                    "point masses yet (no independent reference)",
                )
                for i in range(len(solution.in_plane_coriolis))
            ]
    items += _equilibrium_checks(case, solution, eq)
    return items


def run(case: Case, previous: Mapping[str, AnalysisOutput]) -> AnalysisOutput:
    """Solve the case's modal problem with the FEM and verify it.

    Parameters
    ----------
    case : Case
    previous : mapping
        Outputs of earlier analyses (unused).

    Raises
    ------
    SolveError
        No solution (slack tether, divergence, Newton or eigen failure).
    """
    start = time.perf_counter()
    solution = solve_to_tolerance(case)
    elapsed = time.perf_counter() - start
    return AnalysisOutput(
        name="modal",
        results=results_fragment(solution),
        checks=tuple(verify(case, solution)),
        timing=elapsed,
        data=solution,
    )


__all__ = ["FEM_PHASES", "Reference", "results_fragment", "run", "verify"]
