"""Checks of the in-plane Coriolis-coupled modes of a tether between free orbiting bodies.

The FEM's state-space solution (``fem_tether.fem.gyroscopic``, the ``fem_coriolis``
entry of ``modal.in_plane``) holds the along-track rigid mode (0), the centre of mass's
epicycle (~ Omega), the pitch libration (~ sqrt(3) Omega) and the string modes, and
beside them the bounce (the tether's axial stretching between the bodies,
``fem_coriolis.bounce``). Checks, with the names of the held cases' ``fem_coriolis``:

- ``modal.in_plane.fem_coriolis.omega_1.rigid_vs_exact`` (verification): the rotation
  about the Earth's centre is an exact symmetry of the orbit-frame potential, a rigid
  mode at 0 (the stiffness's one-dimensional null space);
- ``modal.in_plane.fem_coriolis.omega_<n>.orbit_vs_hill`` (verification): the epicycle
  against Hill's Omega. A rigid body of inertia I about its centre of mass on the local
  vertical feels the central force f = GM M/R^2 (1 + 3 eps) (the potential's next term
  -GM I/R^3), eps = I / (M R^2) ~ R^-2, so its orbit rate is Omega^2 = GM/R^3 (1 + 3 eps)
  and its radial epicycle kappa^2 = 3 Omega^2 - df/dR / M = GM/R^3 (1 - 3 eps), i.e.
  kappa = Omega (1 - 3 eps): the correction is O(eps) = O((m_r/M)(l/r)^2); measured
  -6.5 eps with the elastic tether (the bounce's coupling about doubles it), tolerance
  20 eps + the FEM's 1e-7;
- ``modal.in_plane.fem_coriolis.bounce.vs_rod_with_end_masses`` (verification, uniform
  tethers): the lowest axial mode of a free rod with the two end masses at rest
  (``fem_tether.dumbbell.rod_bounce_omega``, a transcendental equation), moved by the
  orbit frame to omega^2 = omega_rod^2 + Omega^2 (Hill's equations: -3 Omega^2 from the
  gravity gradient per unit mass, +4 Omega^2 from the Coriolis coupling with the
  transverse motion, for any mass distribution, ``fem_tether.dumbbell``); error model
  (Omega/omega)^2 (10 l/r + 10 (Omega/omega)^2) (Hill's neglected O(l/r) of the Omega^2
  term, measured 3 l/r (Omega/omega)^2, and the next term of the expansion) + 1e-7;
- ``modal.in_plane.fem_coriolis.omega_<n>.pitch_vs_elastic_dumbbell`` (comparison): the
  pitch against the elastic dumbbell in the exact field (``two_body_in_plane``: the
  bodies on a massless rod of the same EA), expected difference (M_T/M_2)(l/r) + 1e-7
  as the Coriolis-free libration checks (measured coefficient 0.08);
- ``modal.in_plane.fem_coriolis.omega_<n>.pitch_shift_vs_elastic_dumbbell``
  (comparison): the Coriolis shift of the pitch omega_coriolis / omega - 1 (FEM: against
  its own Coriolis-free pitch) against Hill's quartic with k/m_r = omega_rod^2
  (-2 Omega^2 / omega_rod^2 to leading order), expected 20 l/r of the shift (measured
  1e-3 to 4e-2 of it) + 2 x the FEM's 1e-7 relative to the shift (the difference of two
  pitches: on a stiff line, EA 6.1e8 N, the shift is ~4e-7 and this floor dominates);
- ``modal.in_plane.fem_coriolis.omega_<n>.vs_refined`` and ``.bounce.vs_refined``
  (consistency): the same problem on a mesh two elements finer, tolerance the 1e-7
  discretisation target + 4 x both solves' round-off estimates;
- ``modal.in_plane.fem_coriolis.omega_<n>.vs_continuum``: not verified for the string
  modes (the continuum Coriolis solver holds the root; no independent reference).
"""

from __future__ import annotations

import numpy as np

from fem_tether.checks import Check, NotVerified, make_check
from fem_tether.dumbbell import hill_dumbbell_in_plane, reduced_mass, rod_bounce_omega
from fem_tether.dumbbell import two_body_in_plane as elastic_dumbbell
from fem_tether.profile import sections_of

#: The FEM's discretisation target (``fem_tether.analyses.modal.TOLERANCE``).
TOLERANCE = 1e-7
#: Factor on the solvers' round-off estimates (``fem_tether.analyses.modal``).
ROUND_OFF_FACTOR = 4.0
#: Elements added for the refined mesh of the ``vs_refined`` checks.
REFINE = 2
_PREFIX = "modal.in_plane.fem_coriolis"


def free_body_fragment(solution) -> dict:
    """Extra ``modal.in_plane.fem_coriolis`` entries of a free-body case: the bounce
    (``bounce.omega`` [rad/s], ``bounce.axial_fraction`` [-]) and every mode of the
    discrete problem up to it (``all_omega`` [rad/s], ``axial_fraction`` [-])."""
    fb = solution.free_body_coriolis
    modes = fb.modes
    upto = int(np.searchsorted(modes.omega, fb.bounce, side="right"))
    return {
        "bounce": {"omega": float(fb.bounce), "axial_fraction": float(fb.bounce_axial_fraction)},
        "all_omega": [float(w) for w in modes.omega[:upto]],
        "axial_fraction": [float(a) for a in modes.axial_fraction[:upto]],
    }


def _nearest(omega: np.ndarray, target: float) -> int:
    return int(np.argmin(np.abs(np.asarray(omega) - target)))


def free_body_checks(case, solution, eq) -> list[Check | NotVerified]:
    """Every check of the free bodies' Coriolis modes (module docstring).

    Parameters
    ----------
    case : Case
        ``gravity_gradient`` with ``boundary = "free"``.
    solution : fem_tether.fem.solve.ModalSolution
        With ``free_body_coriolis`` set.
    eq : fem_tether.tension.Equilibrium
    """
    from fem_tether.fem.solve import solve_modal

    tol = case.tolerances
    model, tether = case.tension, case.tether
    fb = solution.free_body_coriolis
    omega = np.asarray(solution.in_plane_coriolis, dtype=float)
    round_off = np.asarray(solution.coriolis_round_off, dtype=float)
    rate = float(solution.rate)
    r1 = float(model.lower_radius)
    ell = float(eq.position_at(np.array([tether.length]))[0] - eq.position_at(np.array([0.0]))[0])
    m1, m2 = float(model.lower_mass), float(model.upper_mass)
    tether_mass = sum(sec.mass for sec in sections_of(tether)) + sum(
        pm.mass for pm in tether.point_masses
    )
    total = m1 + m2 + tether_mass
    out: list[Check | NotVerified] = []

    # the rigid mode: the rotation about the Earth's centre
    out.append(
        make_check(
            f"{_PREFIX}.omega_1.rigid_vs_exact",
            "verification",
            float(omega[0]),
            0.0,
            1e-4,
            tol,
            scale=rate,
            error_model="rotation about the Earth's centre, an exact symmetry: 0 (a rigid "
            "mode is listed as 0; tolerance 1e-4 Omega, far below the next mode at ~Omega)",
        )
    )
    # the centre of mass's epicycle
    orbit = _nearest(omega[1:], rate) + 1
    inertia = m1 * m2 / (m1 + m2) * ell**2 + tether_mass * ell**2 / 3.0  # bound on I_cm
    eps = inertia / (total * r1**2)
    allowance = 20.0 * eps + TOLERANCE + ROUND_OFF_FACTOR * round_off[orbit]
    out.append(
        make_check(
            f"{_PREFIX}.omega_{orbit + 1}.orbit_vs_hill",
            "verification",
            float(omega[orbit]),
            rate,
            allowance,
            tol,
            error_model=f"Hill's epicycle Omega; an extended body's correction O(eps), eps = "
            f"I/(M r^2) = {eps:.2g} (-3 eps rigid, measured -6.5 eps elastic): 20 eps + "
            f"{TOLERANCE:g} + round-off {ROUND_OFF_FACTOR * round_off[orbit]:.2g}",
        )
    )
    # the pitch against the elastic dumbbell, and its Coriolis shift
    plain = np.asarray(solution.in_plane.omega, dtype=float)
    plain_pitch = _nearest(plain, np.sqrt(3.0) * rate)
    pitch = _nearest(omega, float(plain[plain_pitch]))
    dumbbell = elastic_dumbbell(model.gm, r1, tether.length, _mean_axial_stiffness(tether), m1, m2)
    mass_ratio = tether_mass / m2
    out.append(
        make_check(
            f"{_PREFIX}.omega_{pitch + 1}.pitch_vs_elastic_dumbbell",
            "comparison",
            float(omega[pitch]),
            dumbbell.pitch,
            mass_ratio * ell / r1 + TOLERANCE,
            tol,
            error_model=f"elastic dumbbell in the exact field, massless rod of the same EA "
            f"({dumbbell.pitch / rate:.6g} Omega); the tether's mass (M_T/M_2)(l/r) = "
            f"{mass_ratio * ell / r1:.2g} + the FEM's {TOLERANCE:g}",
        )
    )
    uniform = tether.uniform
    if uniform:
        rod = rod_bounce_omega(
            tether.length, tether.mass_per_length, tether.axial_stiffness, m1, m2
        )
        hill = hill_dumbbell_in_plane(rate, rod**2 * reduced_mass(m1, m2), m1, m2)
        shift_ref = hill.pitch / (np.sqrt(3.0) * rate) - 1.0
        shift_fem = float(omega[pitch] / plain[plain_pitch] - 1.0)
        out.append(
            make_check(
                f"{_PREFIX}.omega_{pitch + 1}.pitch_shift_vs_elastic_dumbbell",
                "comparison",
                shift_fem,
                shift_ref,
                # the shift is the difference of two FEM pitches, each good to TOLERANCE:
                # on a stiff line (shift ~ 1e-7) that floor, not Hill's l/r, sets the size
                20.0 * ell / r1 + 2.0 * TOLERANCE / abs(shift_ref),
                tol,
                error_model="the Coriolis shift omega_coriolis/omega - 1 of the pitch against "
                "Hill's quartic with k/m_r = omega_rod^2 (-2 Omega^2/omega_rod^2); Hill's "
                "equations leave out O(l/r): 20 l/r of the shift, + the two FEM pitches' "
                f"{TOLERANCE:g} each relative to the shift ({shift_ref:.2g})",
            )
        )
        # the bounce
        ref = float(np.sqrt(rod**2 + rate**2))
        ratio = (rate / ref) ** 2
        allowance = (
            ratio * (10.0 * ell / r1 + 10.0 * ratio)
            + TOLERANCE
            + ROUND_OFF_FACTOR * fb.bounce_round_off
        )
        out.append(
            make_check(
                f"{_PREFIX}.bounce.vs_rod_with_end_masses",
                "verification",
                float(fb.bounce),
                ref,
                allowance,
                tol,
                error_model=f"free rod with the end masses (omega_rod = {rod:.6g} rad/s) in "
                "Hill's orbit frame, omega^2 = omega_rod^2 + Omega^2; (Omega/omega)^2 = "
                f"{ratio:.2g} times 10 l/r + 10 (Omega/omega)^2 (Hill's O(l/r), measured "
                f"3 l/r, and the next term) + {TOLERANCE:g} + round-off",
            )
        )
    else:
        out.append(
            NotVerified(
                f"{_PREFIX}.bounce.vs_rod_with_end_masses",
                "the rod-with-end-masses reference is for a uniform tether (sections or "
                "point masses given)",
            )
        )
    # the same problem on a finer mesh
    refined = solve_modal(
        case,
        elements=solution.elements + REFINE,
        order=solution.order,
        n_modes=omega.size,
    )
    fine = refined.free_body_coriolis
    fine_omega = np.asarray(refined.in_plane_coriolis, dtype=float)
    fine_round_off = np.asarray(refined.coriolis_round_off, dtype=float)
    for i in range(1, omega.size):
        allowance = TOLERANCE + ROUND_OFF_FACTOR * (round_off[i] + fine_round_off[i])
        out.append(
            make_check(
                f"{_PREFIX}.omega_{i + 1}.vs_refined",
                "consistency",
                float(omega[i]),
                float(fine_omega[i]),
                allowance,
                tol,
                error_model=f"the same problem on {solution.elements + REFINE} elements: "
                f"the discretisation target {TOLERANCE:g} + round-off of both",
            )
        )
    out.append(
        make_check(
            f"{_PREFIX}.bounce.vs_refined",
            "consistency",
            float(fb.bounce),
            float(fine.bounce),
            TOLERANCE + ROUND_OFF_FACTOR * (fb.bounce_round_off + fine.bounce_round_off),
            tol,
            error_model=f"the same problem on {solution.elements + REFINE} elements: "
            f"the discretisation target {TOLERANCE:g} + round-off of both",
        )
    )
    named = {0, orbit, pitch}
    for i in range(omega.size):
        if i not in named:
            out.append(
                NotVerified(
                    f"{_PREFIX}.omega_{i + 1}.vs_continuum",
                    "no independent reference for the Coriolis-coupled string modes between "
                    "free bodies (the continuum Coriolis solver holds the root); checked "
                    "against a finer mesh only (consistency)",
                )
            )
    return out


def _mean_axial_stiffness(tether) -> float:
    """EA of a uniform tether; for sections the series (compliance) average [N]."""
    if tether.uniform:
        return float(tether.axial_stiffness)
    from fem_tether.profile import compliance

    return float(tether.length / compliance(tether))


__all__ = ["free_body_checks", "free_body_fragment"]
