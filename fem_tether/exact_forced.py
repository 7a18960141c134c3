"""Closed-form harmonic response of the stretched taut string (undamped).

The string of the contract's ``uniform``, ``fixed`` case in the material coordinate s:
(p w')' + rho omega^2 w = 0 with p = T / (1 + T/EA) and rho per unstretched length, so
w'' + k^2 w = 0 with k = omega sqrt(rho / p) [1/m], ends held (w(0) = w(L) = 0).

Receptance (a transverse force F at s = a, the jump p [w'] = -F there): for b <= a

    w(b) / F = sin(k b) sin(k (L - a)) / (p k sin(k L))                       (R1)

and a, b swapped for b > a (reciprocity); its static limit k -> 0 is b (L - a) / (p L) > 0
(a static deflection under a positive force is positive, the contract's sign).

Support transmissibility (w(0) = Y, w(L) = 0, no force):

    w(b) / Y = sin(k (L - b)) / sin(k L)                                      (R2)

with static limit 1 - b/L. Both are infinite at the resonances k L = n pi, i.e.
omega_n = (n pi / L) sqrt(p / rho), the contract's exact frequencies.
"""

from __future__ import annotations

import numpy as np


def string_wavenumber(
    omega, tension: float, mass_per_length: float, axial_stiffness: float = np.inf
) -> np.ndarray:
    """k = omega sqrt(rho / p) [1/m] with p = T / (1 + T/EA).

    Parameters
    ----------
    omega : array_like [rad/s]
    tension : float [N]
    mass_per_length : float [kg/m]
        Per unstretched length.
    axial_stiffness : float [N]
        EA (inf: the inextensible string).
    """
    p = tension / (1.0 + tension / axial_stiffness)
    return np.asarray(omega, dtype=float) * np.sqrt(mass_per_length / p)


def string_receptance(
    omega,
    force_position: float,
    response_positions,
    length: float,
    tension: float,
    mass_per_length: float,
    axial_stiffness: float = np.inf,
) -> np.ndarray:
    """Receptance w(b)/F of the held taut string, (R1) [m/N].

    Parameters
    ----------
    omega : array_like, shape (n_omega,) [rad/s]
        Not at a resonance (the result is inf there).
    force_position : float [m]
        a, unstretched.
    response_positions : array_like, shape (n_r,) [m]
        b, unstretched.
    length, tension, mass_per_length, axial_stiffness : float [m], [N], [kg/m], [N]

    Returns
    -------
    ndarray, shape (n_r, n_omega) [m/N]
    """
    p = tension / (1.0 + tension / axial_stiffness)
    k = string_wavenumber(omega, tension, mass_per_length, axial_stiffness)[None, :]
    b = np.atleast_1d(np.asarray(response_positions, dtype=float))[:, None]
    a = float(force_position)
    low, high = np.minimum(a, b), np.maximum(a, b)
    return np.sin(k * low) * np.sin(k * (length - high)) / (p * k * np.sin(k * length))


def string_transmissibility(
    omega,
    response_positions,
    length: float,
    tension: float,
    mass_per_length: float,
    axial_stiffness: float = np.inf,
) -> np.ndarray:
    """Transmissibility w(b)/Y of the support motion at s = 0, (R2) [m/m].

    Returns
    -------
    ndarray, shape (n_r, n_omega) [m/m]
    """
    k = string_wavenumber(omega, tension, mass_per_length, axial_stiffness)[None, :]
    b = np.atleast_1d(np.asarray(response_positions, dtype=float))[:, None]
    return np.sin(k * (length - b)) / np.sin(k * length)


def string_support_effective_mass(n, length: float, mass_per_length: float) -> np.ndarray:
    """Effective mass of mode n of the held string under support motion at s = 0 [kg].

    With phi_n = sqrt(2/(rho L)) sin(n pi s / L) (mass-normalised) and the quasi-static
    influence r = 1 - s/L: Gamma_n = int rho phi_n r ds = sqrt(2 rho L) / (n pi), so
    m_n = Gamma_n^2 = 2 rho L / (n pi)^2, summing to rho L / 3 = int rho r^2 ds.
    """
    n = np.asarray(n, dtype=float)
    return 2.0 * mass_per_length * length / (n * np.pi) ** 2
