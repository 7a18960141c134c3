"""Closed-form reference solutions (exact, for tests and verification checks).

Each function states the problem it solves exactly. They are independent of the
FEM and of the perturbation theory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def taut_string_omega(n, length, tension, mass_per_length, axial_stiffness=np.inf):
    """Stretched taut string held at both ends (contract, `uniform` + `fixed`).

    omega_n = (n pi / L) sqrt(T / (rho (1 + T/EA))), with L and rho per
    unstretched length: the supports are L (1 + T/EA) apart.

    Parameters
    ----------
    n : int or array of int
        Mode numbers (1, 2, ...).
    length : float [m]
        Unstretched length L.
    tension : float [N]
    mass_per_length : float [kg/m]
        Per unstretched length.
    axial_stiffness : float [N]
        EA (inf: inextensible).

    Returns
    -------
    omega : float or ndarray [rad/s]
    """
    n = np.asarray(n, dtype=float)
    stretch = 1.0 + tension / axial_stiffness
    return n * np.pi / length * np.sqrt(tension / (mass_per_length * stretch))


def fluid_string_omega(n, length, tension, tether_mass_per_length, fluid_mass_per_length, velocity):
    """Pinned-pinned string conveying fluid at steady speed c, gyroscopic term included.

    (rho_F + rho_T) w_tt + 2 rho_F c w_xt + (rho_F c^2 - T) w_xx = 0 has the exact
    frequencies

        omega_n = n pi (T - rho_F c^2) / (L sqrt((rho_F + rho_T) T - rho_F rho_T c^2)).

    Parameters
    ----------
    n : int or array of int
    length : float [m]
    tension : float [N]
        T_EFF.
    tether_mass_per_length, fluid_mass_per_length : float [kg/m]
        rho_T, rho_F.
    velocity : float [m/s]
        c (below the divergence speed sqrt(T / rho_F)).

    Returns
    -------
    omega : float or ndarray [rad/s]
    """
    n = np.asarray(n, dtype=float)
    rt, rf, c, t = tether_mass_per_length, fluid_mass_per_length, velocity, tension
    if rf * c**2 >= t:
        raise ValueError(
            f"velocity {c} m/s is at or beyond the divergence speed sqrt(T/rho_F) = "
            f"{np.sqrt(t / rf):.6g} m/s"
        )
    return n * np.pi * (t - rf * c**2) / (length * np.sqrt((rf + rt) * t - rf * rt * c**2))


def fluid_string_omega_no_gyro(n, length, tension, tether_mass_per_length, fluid_mass_per_length,
                               velocity):
    """Paper's eq. (30): omega_r^2 = (T - rho_F c^2) pi^2 r^2 / ((rho_F + rho_T) L^2).

    Leaves out the gyroscopic (Coriolis) term 2 rho_F c w_xt; not exact with flow.
    """
    n = np.asarray(n, dtype=float)
    rt, rf, c, t = tether_mass_per_length, fluid_mass_per_length, velocity, tension
    return n * np.pi / length * np.sqrt((t - rf * c**2) / (rf + rt))


@dataclass(frozen=True)
class RotatingEquilibrium:
    """Tension [N] and radius [m] of :func:`rotating_stretched_equilibrium`."""

    tension: np.ndarray
    position: np.ndarray


def rotating_stretched_equilibrium(s, length, mass_per_length, axial_stiffness, spin_rate,
                                   end_mass):
    """Exact stretched equilibrium of a tether spinning about its pinned inner end.

    x' = 1 + T/EA, T' = -rho Omega^2 x, x(0) = 0, T(L) = M_E Omega^2 x(L) is linear:
    x'' = -k^2 x with k = Omega sqrt(rho/EA), so x = sin(k s) / (k D) and

        T / EA = (2 sin(k (L + s)/2) sin(k (L - s)/2) + beta sin(k L)) / D,
        D = cos(k L) - beta sin(k L),   beta = M_E Omega^2 / (EA k),

    written without cancellation. EA -> inf gives eq. (13). D <= 0 means the spin
    is beyond the static limit (no equilibrium).

    Parameters
    ----------
    s : array_like [m]
        Material coordinates in [0, L].
    length : float [m]
    mass_per_length : float [kg/m]
    axial_stiffness : float [N]
    spin_rate : float [rad/s]
    end_mass : float [kg]

    Returns
    -------
    RotatingEquilibrium
        ``tension`` [N] and ``position`` [m] (radius x(s)) at ``s``.
    """
    s = np.asarray(s, dtype=float)
    ea = axial_stiffness
    k = spin_rate * np.sqrt(mass_per_length / ea)
    beta = end_mass * spin_rate**2 / (ea * k)
    denominator = np.cos(k * length) - beta * np.sin(k * length)
    if denominator <= 0.0:
        raise ValueError("spin rate beyond the static limit: no stretched equilibrium")
    strain = (2.0 * np.sin(0.5 * k * (length + s)) * np.sin(0.5 * k * (length - s))
              + beta * np.sin(k * length)) / denominator
    position = np.sin(k * s) / (k * denominator)
    return RotatingEquilibrium(tension=ea * strain, position=position)
