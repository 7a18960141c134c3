"""The ``forced`` analysis: harmonic response by modal superposition and by direct solve.

results.json fragment (contract extension): ``forced.excitation``, ``forced.unit``
(``"m/N"`` or ``"m/m"``), ``forced.response_positions`` [m], and per plane
``forced.<plane>.<method>.{omega, response_real, response_imag}`` (arrays
[response position][frequency]) for the methods

- ``modal``: the first ``solver.modes`` mass-normalised modes of the modal analysis's
  FEM, with the static (residual-flexibility) correction of the modes left out
  (``fem_tether.fem.harmonic``, (H3)), and ``modal.participation``: per mode omega
  [rad/s], the participation factor and the effective mass [kg];
- ``direct``: (K - omega^2 M + i omega C) u = f of the full FEM at every frequency; for
  a rotating or orbiting tether the in-plane solve includes the Coriolis matrix (axial
  and in-plane DOFs, the rotating frame);
- ``direct_no_coriolis``: rotating and orbiting in-plane only, the same solve without
  the Coriolis matrix (the model the modes describe).

Damping: modal, ratio zeta = ``tether.damping_ratio`` on every mode (zeta = 0 allowed).

Participation. Support motion: Gamma_j = phi_j^T L with L = M_FF r + M_F0 (the
effective load, r the quasi-static influence vector), effective mass Gamma_j^2 [kg];
over all modes they sum to L^T M_FF^-1 L, which is r^T M r (r extended by 1 at the
support) less the support node's own share of the consistent mass (the Schur complement
M_00 - M_0F M_FF^-1 M_F0, O(rho h)). Point force: Gamma_j = phi_j(a) [1/sqrt(kg)], the
modal force of 1 N, and the effective mass is the modal mass seen at the force point,
1/Gamma_j^2 [kg] (null at a node of the mode); sum Gamma_j^2 = f^T M^-1 f.

Checks (each states its error model):

- ``forced.<plane>.direct.vs_exact`` (verification; ``uniform``, ``fixed``, EI = 0): the
  undamped direct solve against the closed-form receptance (R1) or transmissibility (R2)
  of :mod:`fem_tether.exact_forced`, on the grid points more than 2 % from an exact
  resonance, relative to the largest exact response there. Tolerance: the a-posteriori
  discretisation estimate 2 |H_p - H_(p+1)| (the same solve on the same elements of one
  order higher, a nested and richer space; a lower order is no estimate: orders p - 1
  and p can be equally accurate at a station, by parity) + the solve's round-off
  eps kappa(Z) |H|.
- ``forced.<plane>.modal.vs_direct`` (consistency): modal superposition against the
  direct solve without Coriolis, relative to the largest direct response. Tolerance: the
  bound of what the static correction leaves out (``harmonic.truncation``: F(omega)
  sqrt(n R n^T) sqrt(P^T R P)) + both solves' round-off. Not checkable (NotVerified) when
  frequency_max reaches the first left-out mode.
- ``forced.<plane>.modal.effective_mass_sum`` (consistency): sum over all modes of
  Gamma_j^2 against the identity above; tolerance n eps cond(M) (the mass-orthonormality
  of the computed modes).

- ``forced.<plane>.direct.vs_galerkin`` (verification; uniform taut string, held ends,
  EI = 0, else NotVerified): the direct solve at the grid frequency in
  [omega_1 / 2, omega_N / 2] farthest from every mode against the sine-mode Galerkin
  model driven harmonically
  (:mod:`fem_tether.galerkin_forced`: a point force, or the support motion in relative
  coordinates), integrated in time from rest and its steady harmonic fitted, an
  independent model and method. Tolerance: its truncation bound (the left-out modes)
  + 3 standard errors of the fit + 10 rtol of the integrator + the FEM's 1e-8.
- ``forced.in_plane.direct.vs_time_domain`` (consistency): the direct solve at the grid
  frequency farthest from every mode against a time integration of the same FEM matrices
  (trapezoidal rule, started on the predicted steady state, 3 periods, fitted to cos and
  sin), the Coriolis-coupled problem for rotating and orbiting tethers. Tolerance: 3 x
  the Richardson estimate |H_h - H_h/2| / 3 of the rule's O(h^2) error + round-off. It
  checks the frequency-domain formulation (signs of the damping, the gyroscopic and the
  support terms) against the equations of motion, not the FEM's discretisation.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from fem_tether import exact_forced, galerkin_forced, limits, loads
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import Check, NotVerified, make_check
from fem_tether.fem import harmonic
from fem_tether.fem import solve as fem_solve
from fem_tether.fem.harmonic import DirectSystem, HarmonicModel, ModalBasis
from fem_tether.model import Case, Forced
from fem_tether.vocabulary import PLANES

#: Grid points closer than this (relative) to an exact resonance are left out of the
#: exact check (the receptance is singular there; its FEM error grows as 1/|omega_n - omega|^2).
RESONANCE_WINDOW = 0.02
#: Factor on the a-posteriori discretisation estimate |H_p - H_(p+1)| (the richer
#: solution may keep up to half the error of H_p).
DISCRETISATION_FACTOR = 2.0
#: The plane of the time-domain check (the Coriolis-coupled one for rotating tethers),
#: steps per period of its coarse run (the fine one has twice as many), its periods, and
#: the factor on its Richardson error estimate.
TIME_DOMAIN_PLANE = "in_plane"
TIME_STEPS = 200
TIME_PERIODS = 3
TIME_FACTOR = 3.0
#: The direct FEM solve's own error in the Galerkin check (relative; the default mesh's
#: target, which direct.vs_exact verifies on the same tethers).
GALERKIN_FEM_ERROR = 1e-8
#: Factor on the round-off estimates eps kappa |H| (backward stability of LU).
ROUND_OFF_FACTOR = 10.0
#: The default mesh is sized for MODE_MARGIN times the modes below frequency_max plus
#: EXTRA_MODES (its 1e-8 frequency target is then met with margin by the modes whose
#: resonances the grid approaches, where the response error is the frequency error
#: amplified by omega_n / |omega_n - omega|).
MODE_MARGIN = 1.5
EXTRA_MODES = 2


@dataclass(frozen=True)
class PlaneForced:
    """The forced response of one plane.

    Parameters
    ----------
    omega : ndarray [rad/s]
    responses : dict of str to ndarray, shape (n_r, n_omega), complex
        By method (``modal``, ``direct``, ``direct_no_coriolis``), [m/N] or [m/m].
    truncated : ndarray
        The modal superposition without the residual correction.
    bound : ndarray
        What the residual correction leaves out (per response, frequency).
    modal_omega : ndarray [rad/s]
        Frequencies of the superposed modes.
    factor, effective_mass : ndarray
        Participation of the superposed modes ([1/sqrt(kg)] or [sqrt(kg)]; [kg]).
    """

    omega: np.ndarray
    responses: dict
    truncated: np.ndarray
    bound: np.ndarray
    modal_omega: np.ndarray
    factor: np.ndarray
    effective_mass: np.ndarray


@dataclass(frozen=True)
class ForcedData:
    """What the forced analysis computed (for figures and the report)."""

    settings: Forced
    unit: str
    planes: dict
    elements: int
    order: int


def frequency_grid(settings: Forced) -> np.ndarray:
    """The frequency grid [rad/s]: ``points`` values, linear or logarithmic."""
    if settings.spacing == "log":
        return np.geomspace(settings.frequency_min, settings.frequency_max, settings.points)
    return np.linspace(settings.frequency_min, settings.frequency_max, settings.points)


def _model(case: Case, omega_max: float) -> HarmonicModel:
    """The modal analysis's FEM, refined (default mesh only) until it is sized for every
    mode below ``omega_max`` plus ``EXTRA_MODES``."""
    n_modes = case.solver.modes
    breaks = _breakpoints(case)
    model = harmonic.build_model(case, n_modes=n_modes, breakpoints=breaks)
    if case.solver.elements is not None:
        return model
    for _ in range(3):
        needed = _modes_needed(model, omega_max)
        if needed <= n_modes:
            return model
        n_modes = needed
        model = harmonic.build_model(case, n_modes=n_modes, breakpoints=breaks)
    return model


def _modes_needed(model: HarmonicModel, omega_max: float) -> int:
    """Modes a mesh must be sized for: MODE_MARGIN x those below omega_max + EXTRA_MODES."""
    system = model.planes["in_plane"]
    f = system.free
    values = scipy.linalg.eigh(system.stiffness[f][:, f], system.mass[f][:, f], eigvals_only=True)
    below = np.count_nonzero(values <= omega_max**2)
    return int(np.ceil(MODE_MARGIN * below)) + EXTRA_MODES


def _mesh_note(case: Case, model: HarmonicModel, omega_max: float) -> str | None:
    """What the user should know about the forced analysis's mesh (None: nothing)."""
    if case.solver.elements is None:
        if model.elements <= fem_solve.default_mesh(case.solver.modes, case.solver.order)[0] + 1:
            return None
        return (
            f"mesh refined to {model.elements} elements of order {model.order} "
            f"for frequency_max = {omega_max:.6g} rad/s (sized for {MODE_MARGIN:g} x the "
            f"modes below it + {EXTRA_MODES}); the modal analysis keeps its own mesh"
        )
    needed = _modes_needed(model, omega_max)
    # the modes a mesh of this size resolves to 1e-8 (fem_tether.fem.solve.default_mesh)
    capacity = int(((model.elements * model.order / limits.DEFAULT_ORDER) - 1.0) / 0.75)
    if needed <= capacity:
        return None
    return (
        f"the mesh of solver.elements = {case.solver.elements} is sized for about "
        f"{capacity} modes, but frequency_max = {omega_max:.6g} rad/s needs {needed}: the "
        "response near frequency_max is less accurate than the default mesh's 1e-8 "
        "(leave solver.elements out, or raise it)"
    )


def _breakpoints(case: Case) -> tuple[float, ...]:
    """The point force's position as an element boundary (the response has a kink there)."""
    position = case.forced.force_position
    return () if position is None else (float(position),)


@dataclass(frozen=True)
class _Excitation:
    """A plane's load: the rows and vectors the solvers need (free DOFs)."""

    rows: np.ndarray
    offset: np.ndarray
    load: np.ndarray  # f (point force) or L (support motion)
    influence: np.ndarray | None  # r (support motion)
    support_columns: tuple | None  # (K_F0, M_F0)


def _excitation(case: Case, model: HarmonicModel, plane: str) -> _Excitation:
    system = model.planes[plane]
    free = system.free
    settings = case.forced
    rows_all = model.interpolation(np.array(settings.response_positions))
    rows = rows_all[:, free]
    k_ff = system.stiffness[free][:, free]
    m_ff = system.mass[free][:, free]
    if settings.excitation == "point_force":
        load = model.interpolation(np.array([settings.force_position]))[0][free]
        return _Excitation(rows, np.zeros(rows.shape[0]), load, None, None)
    s0 = system.support_dof
    k_f0 = system.stiffness[free, s0]
    m_f0 = system.mass[free, s0]
    influence = -scipy.linalg.solve(k_ff, k_f0, assume_a="sym")
    return _Excitation(
        rows, rows_all[:, s0].copy(), m_ff @ influence + m_f0, influence, (k_f0, m_f0)
    )


def _direct_plain(system, excitation: _Excitation, damping) -> DirectSystem:
    free = system.free
    k = system.stiffness[free][:, free]
    m = system.mass[free][:, free]
    support = None
    if excitation.influence is not None:
        k_f0, m_f0 = excitation.support_columns
        support = (k_f0, m_f0, np.zeros_like(k_f0), excitation.influence)
    return DirectSystem(
        k,
        m,
        np.zeros_like(k),
        damping,
        excitation.load,
        support,
        excitation.rows,
        excitation.offset,
    )


def _axial_basis(k_aa: np.ndarray, m_aa: np.ndarray, reported: int, free_bodies: bool):
    """The axial block's modes for the modal damping of the Coriolis problem.

    With free bodies (no axial DOF held) the axial block alone has the centre of mass's
    radial direction, omega^2 ~ -3 Omega^2 (Hill's equations; only the Coriolis
    coupling makes it the stable epicycle): its negative and rigid eigenvalues get
    no damping (omega_j = 0 in C = M Phi diag(2 zeta omega_j) Phi^T M), the rest as
    ``harmonic.modal_basis``.
    """
    if not free_bodies:
        return harmonic.modal_basis(k_aa, m_aa, reported)
    values, vectors = scipy.linalg.eigh(0.5 * (k_aa + k_aa.T), m_aa)
    scale = float(np.max(np.abs(values[: min(values.size, reported + 1)])))
    undamped = values < harmonic.RIGID_FRACTION * scale
    return ModalBasis(np.where(undamped, 0.0, values), vectors, int(np.count_nonzero(undamped)))


def _direct_coriolis(
    system, excitation: _Excitation, damping, zeta: float, reported: int
) -> DirectSystem:
    """The in-plane problem with the axial DOFs and the Coriolis matrix (rotating frame)."""
    cor = system.coriolis
    fa, fw = cor.free, system.free
    s0 = system.support_dof
    k_aa = cor.stiffness[fa][:, fa]
    m_aa = cor.mass[fa][:, fa]
    k_an = cor.cross_stiffness[fa][:, fw]
    m_an = cor.cross_mass[fa][:, fw]
    k_ww = system.stiffness[fw][:, fw]
    m_ww = system.mass[fw][:, fw]
    na, nw = k_aa.shape[0], k_ww.shape[0]
    zero_aw = np.zeros((na, nw))
    k = np.block([[k_aa, k_an], [k_an.T, k_ww]])
    m = np.block([[m_aa, zero_aw], [zero_aw.T, m_ww]])
    g = 2.0 * cor.rate * np.block([[np.zeros((na, na)), -m_an], [m_an.T, np.zeros((nw, nw))]])
    c = None
    if damping is not None:
        axial = _axial_basis(k_aa, m_aa, reported, cor.free.all())
        c = np.block([[harmonic.modal_damping(m_aa, axial, zeta), zero_aw], [zero_aw.T, damping]])
    rows = np.hstack([np.zeros((excitation.rows.shape[0], na)), excitation.rows])
    support = None
    load = np.concatenate([np.zeros(na), excitation.load])
    if excitation.influence is not None:
        k0 = np.concatenate([cor.cross_stiffness[fa, s0], system.stiffness[fw, s0]])
        m0 = np.concatenate([np.zeros(na), system.mass[fw, s0]])
        g0 = 2.0 * cor.rate * np.concatenate([-cor.cross_mass[fa, s0], np.zeros(nw)])
        r = -scipy.linalg.solve(k, k0)
        support = (k0, m0, g0, r)
    return DirectSystem(k, m, g, c, load, support, rows, excitation.offset)


def _participation(
    basis: ModalBasis, modes: int, excitation: _Excitation, mass_ff: np.ndarray, system
) -> tuple[np.ndarray, np.ndarray, dict]:
    factor_all = basis.vectors.T @ excitation.load
    factor = factor_all[:modes]
    if excitation.influence is None:
        tiny = np.abs(factor) <= 1e-12 * np.max(np.abs(factor_all))
        effective = np.where(tiny, np.inf, 1.0 / np.where(tiny, 1.0, factor**2))
        total = None
    else:
        effective = factor**2
        full = np.zeros(system.mass.shape[0])
        full[system.free] = excitation.influence
        full[system.support_dof] = 1.0
        total = float(full @ system.mass @ full)
    identity = float(excitation.load @ scipy.linalg.solve(mass_ff, excitation.load, assume_a="pos"))
    sums = {
        "sum_all_modes": float(np.sum(factor_all**2)),
        "identity": identity,
        "influence_mass": total,
    }
    return factor, effective, sums


def _plane(
    case: Case,
    model: HarmonicModel,
    plane: str,
    omega: np.ndarray,
    zeta: float,
    checks: list,
    not_verified: list,
) -> PlaneForced:
    system = model.planes[plane]
    free = system.free
    k_ff = system.stiffness[free][:, free]
    m_ff = system.mass[free][:, free]
    modes = min(case.solver.modes, k_ff.shape[0])
    basis = harmonic.modal_basis(k_ff, m_ff, modes)
    excitation = _excitation(case, model, plane)
    damping = harmonic.modal_damping(m_ff, basis, zeta) if zeta > 0.0 else None
    modal = harmonic.modal_response(
        k_ff,
        m_ff,
        basis,
        modes,
        zeta,
        excitation.load,
        excitation.rows,
        excitation.offset,
        omega,
        support=excitation.influence,
    )
    plain_system = _direct_plain(system, excitation, damping)
    plain = harmonic.direct_response(plain_system, omega)
    responses = {"modal": modal.response}
    if system.coriolis is not None:
        direct_system = _direct_coriolis(system, excitation, damping, zeta, modes)
        responses["direct"] = harmonic.direct_response(direct_system, omega)
        responses["direct_no_coriolis"] = plain
    else:
        direct_system = plain_system
        responses["direct"] = plain
    factor, effective, sums = _participation(basis, modes, excitation, m_ff, system)
    name = f"forced.{plane}"
    tol = case.tolerances
    # modal vs direct (the same model: no Coriolis)
    round_modal = harmonic.round_off(basis, zeta, omega, plain)
    if np.all(np.isfinite(modal.bound)):
        checks.append(
            relative_check(
                f"{name}.modal.vs_direct",
                "consistency",
                modal.response,
                plain,
                float(np.max(modal.bound + ROUND_OFF_FACTOR * round_modal)),
                case,
                f"left-out modes beyond the static correction: F(omega) "
                f"sqrt(n R n^T) sqrt(P^T R P) with omega_(m+1) = "
                f"{basis.omega[modes]:.6g} rad/s, m = {modes}, + round-off "
                f"{ROUND_OFF_FACTOR:g} eps kappa(Z) |H|; relative to max |H_direct|",
            )
        )
    else:
        not_verified.append(
            NotVerified(
                f"{name}.modal.vs_direct",
                f"frequency_max = {omega[-1]:.6g} rad/s reaches the first left-out mode "
                f"(omega_{modes + 1} = {basis.omega[modes]:.6g} rad/s): the superposition of "
                f"solver.modes = {modes} modes does not describe it; raise solver.modes",
            )
        )
    n = m_ff.shape[0]
    mass_eigenvalues = np.linalg.eigvalsh(m_ff)
    mass_condition = float(mass_eigenvalues[-1] / mass_eigenvalues[0])
    checks.append(
        make_check(
            f"{name}.modal.effective_mass_sum",
            "consistency",
            sums["sum_all_modes"],
            sums["identity"],
            10.0 * n * harmonic._EPS * mass_condition,
            tol,
            error_model=(
                f"mass-orthonormality of the {n} computed modes: 10 n eps cond(M), "
                f"cond(M) = {mass_condition:.3g}"
            ),
        )
    )
    _exact_check(
        case, model, plane, omega, basis, plain if zeta == 0.0 else None, checks, not_verified
    )
    if plane == TIME_DOMAIN_PLANE:
        _time_domain_check(case, plane, direct_system, omega, basis, responses["direct"], checks)
    return PlaneForced(
        omega, responses, modal.truncated, modal.bound, basis.omega[:modes], factor, effective
    )


def _exact_check(
    case: Case,
    model: HarmonicModel,
    plane: str,
    omega: np.ndarray,
    basis: ModalBasis,
    undamped,
    checks: list,
    not_verified: list,
) -> None:
    name = f"forced.{plane}.direct.vs_exact"
    tension, tether = case.tension, case.tether
    if (
        loads.has_body_force(tension)
        or tension.boundary != "fixed"
        or not tether.uniform
        or tether.bending_stiffness != 0.0
    ):
        not_verified.append(
            NotVerified(
                name,
                "no closed-form forced response for this "
                "tether (exact only for the uniform taut string "
                "with held ends and EI = 0); the direct solve is "
                "checked against the modal superposition only",
            )
        )
        return
    settings = case.forced
    t, rho, ea, length = (
        float(tension.value),
        tether.mass_per_length,
        tether.axial_stiffness,
        tether.length,
    )
    p = t / (1.0 + t / ea)
    first = np.pi / length * np.sqrt(p / rho)
    exact_omega = np.arange(1, int(omega[-1] / first) + 3) * first
    nearest = np.min(np.abs(omega[:, None] / exact_omega[None, :] - 1.0), axis=1)
    keep = nearest > RESONANCE_WINDOW
    if not np.any(keep):
        not_verified.append(
            NotVerified(
                name,
                f"every grid frequency lies within {RESONANCE_WINDOW:.0%} of an exact resonance",
            )
        )
        return
    points = omega[keep]
    if settings.excitation == "point_force":
        reference = exact_forced.string_receptance(
            points, settings.force_position, settings.response_positions, length, t, rho, ea
        )
    else:
        reference = exact_forced.string_transmissibility(
            points, settings.response_positions, length, t, rho, ea
        )

    def undamped_direct(m: HarmonicModel) -> np.ndarray:
        sys_m = m.planes[plane]
        return harmonic.direct_response(
            _direct_plain(sys_m, _excitation(case, m, plane), None), points
        )

    value = undamped[:, keep] if undamped is not None else undamped_direct(model)
    richer = undamped_direct(
        harmonic.build_model(
            case, elements=model.elements, order=model.order + 1, breakpoints=_breakpoints(case)
        )
    )
    budget = float(
        np.max(
            DISCRETISATION_FACTOR * np.abs(value - richer)
            + ROUND_OFF_FACTOR * harmonic.round_off(basis, 0.0, points, value)
        )
    )
    checks.append(
        relative_check(
            name,
            "verification",
            value,
            reference,
            budget,
            case,
            f"discretisation: {DISCRETISATION_FACTOR:g} |H - H'| with H' the same "
            f"solve on the same {model.elements} elements of order "
            f"{model.order + 1} (a richer, nested space) + round-off "
            f"{ROUND_OFF_FACTOR:g} eps kappa(Z) |H|; {int(np.count_nonzero(keep))} "
            f"of {omega.size} frequencies, > {RESONANCE_WINDOW:.0%} from a "
            "resonance; relative to max |H_exact|",
        )
    )


def relative_check(
    name: str,
    kind: str,
    value: np.ndarray,
    reference: np.ndarray,
    budget: float,
    case: Case,
    error_model: str,
) -> Check:
    """A check of a response against a reference relative to the reference's largest
    magnitude: max |value - reference| / max |reference| against budget / max |reference|.

    Parameters
    ----------
    value, reference : ndarray [m/N or m/m]
        Complex responses of the same shape.
    budget : float [m/N or m/m]
        The error model's absolute bound on max |value - reference|.
    error_model : str
        Why ``budget``; the scale max |reference| is appended.
    """
    scale = float(np.max(np.abs(reference)))
    return make_check(
        name,
        kind,
        float(np.max(np.abs(np.asarray(value) - reference))) / scale,
        0.0,
        budget / scale,
        case.tolerances,
        scale=1.0,
        error_model=f"{error_model} = {scale:.6g}",
    )


def check_frequency(omega: np.ndarray, basis: ModalBasis) -> int:
    """Index of the grid frequency farthest (relatively) from every FEM mode."""
    elastic = basis.omega[basis.omega > 0.0]
    distance = np.min(np.abs(omega[:, None] / elastic[None, :] - 1.0), axis=1)
    return int(np.argmax(distance))


def _time_domain_check(
    case: Case,
    plane: str,
    system: DirectSystem,
    omega: np.ndarray,
    basis: ModalBasis,
    direct: np.ndarray,
    checks: list,
) -> None:
    """The direct solve at one frequency against a time integration of the same FEM
    (``harmonic.time_domain_response``), h and h/2 for the integrator's error."""
    index = check_frequency(omega, basis)
    w = float(omega[index])
    coarse = harmonic.time_domain_response(system, w, TIME_STEPS, TIME_PERIODS)
    fine = harmonic.time_domain_response(system, w, 2 * TIME_STEPS, TIME_PERIODS)
    reference = direct[:, index]
    scale = float(np.max(np.abs(reference)))
    # trapezoidal rule, second order: the error of the h/2 run ~ |H_h - H_h/2| / 3
    estimate = float(np.max(np.abs(coarse.response - fine.response))) / 3.0
    # the solve's conditioning, and eps per step accumulated over the steps
    steps = 2 * TIME_STEPS * TIME_PERIODS
    rounding = (
        ROUND_OFF_FACTOR
        * float(
            np.max(
                harmonic.round_off(
                    basis, float(case.tether.damping_ratio), np.array([w]), reference[:, None]
                )
            )
        )
        + steps * harmonic._EPS * scale
    )
    checks.append(
        relative_check(
            f"forced.{plane}.direct.vs_time_domain",
            "consistency",
            fine.response,
            reference,
            TIME_FACTOR * estimate + rounding,
            case,
            f"time integration of the same FEM (trapezoidal rule, started on the "
            f"predicted steady state) at omega = {w:.6g} rad/s, {TIME_PERIODS} "
            f"periods of {2 * TIME_STEPS} steps: {TIME_FACTOR:g} x the Richardson "
            f"estimate |H_h - H_h/2| / 3 of its O(h^2) error + round-off; relative "
            "to max |H_direct|",
        )
    )


def galerkin_applies(case: Case) -> str | None:
    """Why the Galerkin time-domain check does not apply (None: it does)."""
    tension, tether = case.tension, case.tether
    if (
        loads.ends(tension).dead_tension is None
        or loads.has_body_force(tension)
        or not tether.uniform
        or tension.boundary != "fixed"
        or tether.bending_stiffness != 0.0
    ):
        return (
            "the sine-mode Galerkin model describes the uniform taut string (no "
            "sections, no point masses) with held ends and EI = 0 only; this tether's "
            "time-domain check is forced.in_plane.direct.vs_time_domain (the same FEM "
            "integrated)"
        )
    return None


def galerkin_frequency(omega: np.ndarray, string, modes: int) -> int:
    """Index of the grid frequency in [omega_1 / 2, omega_N / 2] farthest from every
    Galerkin mode in units of omega_1 (a dynamic response, not the quasi-static one; a
    short record); -1: no grid frequency there."""
    w_r = galerkin_forced.modal_omega(galerkin_forced.galerkin_model(string, modes))
    inside = (omega >= 0.5 * w_r[0]) & (omega <= 0.5 * w_r[-1])
    if not np.any(inside):
        return -1
    distance = np.min(np.abs(omega[:, None] - w_r[None, :]), axis=1) / w_r[0]
    return int(np.argmax(np.where(inside, distance, -1.0)))


def _galerkin_check(
    case: Case, omega: np.ndarray, planes: dict, checks: list, not_verified: list
) -> None:
    """The direct solve of both planes against the harmonically driven sine-mode Galerkin
    model (:mod:`fem_tether.galerkin_forced`), an independent model, at one frequency."""
    names = [f"forced.{plane}.direct.vs_galerkin" for plane in PLANES]
    reason = galerkin_applies(case)
    if reason is not None:
        not_verified.extend(NotVerified(name, reason) for name in names)
        return
    settings = case.forced
    string = galerkin_forced.StringData.from_case(case)
    index = galerkin_frequency(omega, string, galerkin_forced.MODES)
    if index < 0:
        not_verified.extend(
            NotVerified(
                name,
                (
                    f"no grid frequency between omega_1 / 2 and half the Galerkin "
                    f"model's highest mode (N = {galerkin_forced.MODES})"
                ),
            )
            for name in names
        )
        return
    w = float(omega[index])
    steady = galerkin_forced.steady_state(
        string, settings.excitation, w, settings.response_positions, settings.force_position
    )
    for plane, name, value in zip(
        PLANES, names, (steady.response, steady.response_out), strict=True
    ):
        reference = planes[plane].responses["direct"][:, index]
        scale = float(np.max(np.abs(reference)))
        budget = steady.budget + GALERKIN_FEM_ERROR * scale
        checks.append(
            relative_check(
                name,
                "verification",
                value,
                reference,
                budget,
                case,
                f"the sine-mode Galerkin model (N = {steady.modes}) driven at "
                f"omega = {w:.6g} rad/s from rest, integrated (DOP853, rtol "
                f"{galerkin_forced.RTOL:g}, {steady.steps} steps) and fitted "
                f"(forced + free harmonics, {steady.samples} samples): its "
                f"truncation bound {steady.truncation / scale:.3g} + fit "
                f"{steady.fit / scale:.3g} + integrator {steady.integration / scale:.3g}"
                f" + the FEM's {GALERKIN_FEM_ERROR:g} (its mesh target, verified by "
                "direct.vs_exact); relative to max |H_direct|",
            )
        )


def _arrays(values: np.ndarray) -> dict:
    return {"response_real": np.real(values).tolist(), "response_imag": np.imag(values).tolist()}


def run(case: Case, previous: Mapping[str, AnalysisOutput]) -> AnalysisOutput:
    """Forced response of ``case`` (``case.forced``) in both planes.

    Raises
    ------
    SolveError
        No equilibrium, an undamped resonance exactly on the grid.
    """
    del previous
    start = time.perf_counter()
    settings = case.forced
    omega = frequency_grid(settings)
    zeta = float(case.tether.damping_ratio)
    model = _model(case, float(omega[-1]))
    checks: list[Check | NotVerified] = []
    not_verified: list[NotVerified] = []
    planes = {
        plane: _plane(case, model, plane, omega, zeta, checks, not_verified) for plane in PLANES
    }
    _galerkin_check(case, omega, planes, checks, not_verified)
    elapsed = time.perf_counter() - start
    unit = "m/N" if settings.excitation == "point_force" else "m/m"
    results: dict = {
        "excitation": settings.excitation,
        "unit": unit,
        "response_positions": list(settings.response_positions),
        "damping_ratio": zeta,
        "elements": model.elements,
        "order": model.order,
    }
    if settings.force_position is not None:
        results["force_position"] = settings.force_position
    for plane, data in planes.items():
        out = {}
        for method, values in data.responses.items():
            out[method] = {"omega": omega.tolist(), **_arrays(values)}
        effective = [None if not np.isfinite(x) else float(x) for x in data.effective_mass]
        out["modal"]["participation"] = {
            "omega": data.modal_omega.tolist(),
            "factor": data.factor.tolist(),
            "effective_mass": effective,
            "factor_unit": "1/sqrt(kg)" if unit == "m/N" else "sqrt(kg)",
        }
        out["modal"]["modes"] = int(data.modal_omega.size)
        results[plane] = out
    note = _mesh_note(case, model, float(omega[-1]))
    notes = [] if note is None else [note]
    return AnalysisOutput(
        "forced",
        {"forced": results},
        tuple(checks),
        elapsed,
        ForcedData(settings, unit, planes, model.elements, model.order),
        tuple(not_verified),
        tuple(notes),
    )
