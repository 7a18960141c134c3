"""The elastic dumbbell in orbit: two free point masses joined by a massless elastic rod.

The reference for the in-plane Coriolis-coupled problem of a tether between free bodies
(``fem_tether.fem.gyroscopic``) in its light-tether limit, independent of the FEM. Two
models, both in the orbit frame rotating at Omega about the orbit normal z (x radial,
y along-track; the rod's unstretched length L_0, axial stiffness EA, spring constant
k = EA / L_0 [N/m]), linearised about the radial relative equilibrium:

* :func:`hill_dumbbell_in_plane`, closed form (Hill / Clohessy-Wiltshire, l/r -> 0). Each
  mass obeys m_i (x_i'' - 2 Omega y_i' - 3 Omega^2 x_i) = F_x, m_i (y_i'' + 2 Omega x_i') = F_y,
  so the centre of mass and the relative vector rho = r_2 - r_1 separate exactly. The
  centre of mass has Hill's in-plane modes: lambda^2 (lambda^2 + Omega^2) = 0, the
  along-track rigid mode (0, a double root with the secular drift) and the epicycle at
  Omega. The relative motion with reduced mass m_r = m_1 m_2 / (m_1 + m_2) about rho =
  (l, 0), where the equilibrium tension is T = 3 m_r Omega^2 l, in xi = rho_x - l
  (stretch, the bounce) and eta = rho_y (pitch, eta / l the angle): the rod's radial
  stiffness is k, its transverse (geometric) stiffness T / l = 3 m_r Omega^2, so

      xi''  - 2 Omega eta' + (k/m_r - 3 Omega^2) xi = 0,
      eta'' + 2 Omega xi'  + 3 Omega^2 eta         = 0.

  With lambda = i omega: (k/m_r - 3 Omega^2 - omega^2)(3 Omega^2 - omega^2) = 4 Omega^2 omega^2,

      omega^4 - (k/m_r + 4 Omega^2) omega^2 + 3 Omega^2 (k/m_r - 3 Omega^2) = 0,

  whose roots are, in s = Omega^2 m_r / k, the pitch omega^2 = 3 Omega^2 (1 - 4 s - 8 s^2
  + ...) (omega = sqrt(3) Omega (1 - 2 s - 6 s^2)) and the bounce omega^2 = k/m_r + Omega^2
  + 12 Omega^2 s + ...: the Coriolis coupling lifts the bounce by 4 Omega^2 above the
  Coriolis-free sqrt(k/m_r - 3 Omega^2) and lowers the pitch. Without Coriolis the two
  decouple: pitch exactly sqrt(3) Omega, bounce sqrt(k/m_r - 3 Omega^2), and the centre of
  mass's radial motion diverges (real lambda = +-sqrt(3) Omega).

* :func:`two_body_in_plane`, the same dumbbell in the exact inverse-square field at any
  l/r (4 DOFs, the Hessian of -GM m_i/|r_i| - Omega^2 m_i |r_i|^2 / 2 + k (|r_2 - r_1| -
  L_0)^2 / 2 in closed form, the Coriolis matrix 2 Omega m_i [[0, -1], [1, 0]]); its
  equilibrium rate and stretched length from the radial balance of both masses. It
  carries the O(l/r) corrections that Hill's equations leave out, the difference
  between the two is their size (measured in the tests).

The FEM of a light tether tends to these with the tether's mass: the bounce by
Rayleigh's estimate, the rod's kinetic energy with the linear stretch field of the
dumbbell mode raising m_r to m_r + M_T (m_1^2 - m_1 m_2 + m_2^2) / (3 (m_1 + m_2)^2)
(:func:`rayleigh_bounce_mass`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DumbbellModes:
    """In-plane modes of an elastic dumbbell in the orbit frame.

    Parameters
    ----------
    rate : float [rad/s]
        Orbit rate Omega.
    rigid : float [rad/s]
        The along-track rigid mode: 0.
    orbit : float [rad/s]
        The centre of mass's epicycle (Omega in Hill's limit); nan without Coriolis
        (it diverges).
    pitch : float [rad/s]
        The pitch libration.
    bounce : float [rad/s]
        The rod's stretching mode.
    length : float [m]
        Stretched length l of the equilibrium.
    tension : float [N]
        Equilibrium tension.
    """

    rate: float
    rigid: float
    orbit: float
    pitch: float
    bounce: float
    length: float
    tension: float


def reduced_mass(lower_mass: float, upper_mass: float) -> float:
    """m_1 m_2 / (m_1 + m_2) [kg]."""
    m1, m2 = float(lower_mass), float(upper_mass)
    return m1 * m2 / (m1 + m2)


def hill_dumbbell_in_plane(
    rate: float, spring: float, lower_mass: float, upper_mass: float, *, coriolis: bool = True
) -> DumbbellModes:
    """Closed-form in-plane modes of the elastic dumbbell in Hill's equations.

    Parameters
    ----------
    rate : float [rad/s]
        Orbit rate Omega.
    spring : float [N/m]
        k = EA / L_0 of the rod.
    lower_mass, upper_mass : float [kg]
    coriolis : bool
        With the Coriolis coupling (the quartic of the module docstring), or without it
        (pitch sqrt(3) Omega, bounce sqrt(k/m_r - 3 Omega^2), the orbit mode nan).

    Returns
    -------
    DumbbellModes
        ``length`` and ``tension`` nan (Hill's equations do not fix the length: T = 3 m_r
        Omega^2 l for any l).
    """
    w2 = float(rate) ** 2
    a = float(spring) / reduced_mass(lower_mass, upper_mass)
    if not coriolis:
        if a <= 3.0 * w2:
            raise ValueError("k/m_r <= 3 Omega^2: the rod cannot hold the bodies")
        return DumbbellModes(
            float(rate), 0.0, np.nan, np.sqrt(3.0 * w2), np.sqrt(a - 3.0 * w2), np.nan, np.nan
        )
    b = a + 4.0 * w2
    c = 3.0 * w2 * (a - 3.0 * w2)
    root = np.sqrt(b * b - 4.0 * c)
    high = 0.5 * (b + root)
    low = c / high  # the product of the roots, without cancellation
    return DumbbellModes(
        float(rate), 0.0, abs(float(rate)), np.sqrt(low), np.sqrt(high), np.nan, np.nan
    )


def two_body_equilibrium(
    gm: float,
    lower_radius: float,
    length: float,
    axial_stiffness: float,
    lower_mass: float,
    upper_mass: float,
) -> tuple[float, float, float]:
    """(Omega [rad/s], stretched length l [m], tension T [N]) of the two-body equilibrium.

    The radial balance of each mass, m_1 (GM/r_1^2 - Omega^2 r_1) = T = m_2 (Omega^2 r_2 -
    GM/r_2^2) with r_2 = r_1 + l and l = L_0 (1 + T / EA): Omega^2 = GM (m_1/r_1^2 +
    m_2/r_2^2) / (m_1 r_1 + m_2 r_2) for a given l, iterated on l (a contraction by T/EA).
    """
    r1, ell0 = float(lower_radius), float(length)
    m1, m2, ea = float(lower_mass), float(upper_mass), float(axial_stiffness)
    ell = ell0
    for _ in range(200):
        r2 = r1 + ell
        w2 = gm * (m1 / r1**2 + m2 / r2**2) / (m1 * r1 + m2 * r2)
        tension = m2 * (w2 * r2 - gm / r2**2)
        new = ell0 * (1.0 + tension / ea)
        if abs(new - ell) <= 1e-15 * ell0:
            ell = new
            break
        ell = new
    else:
        raise ValueError("two-body equilibrium: the stretch iteration did not converge")
    r2 = r1 + ell
    w2 = gm * (m1 / r1**2 + m2 / r2**2) / (m1 * r1 + m2 * r2)
    return float(np.sqrt(w2)), float(ell), float(m2 * (w2 * r2 - gm / r2**2))


def two_body_in_plane(
    gm: float,
    lower_radius: float,
    length: float,
    axial_stiffness: float,
    lower_mass: float,
    upper_mass: float,
    *,
    coriolis: bool = True,
) -> DumbbellModes:
    """In-plane modes of the elastic dumbbell in the exact inverse-square field.

    Parameters
    ----------
    gm : float [m^3/s^2]
    lower_radius : float [m]
        r_1 of the lower mass at equilibrium.
    length : float [m]
        Unstretched rod length L_0.
    axial_stiffness : float [N]
        EA (spring k = EA / L_0).
    lower_mass, upper_mass : float [kg]
    coriolis : bool
        False drops the Coriolis matrix (the centre of mass then diverges: ``orbit`` nan).

    Returns
    -------
    DumbbellModes

    Notes
    -----
    DOFs (x_1, y_1, x_2, y_2); per mass the Hessian m_i diag(-2 GM/r_i^3 - Omega^2,
    GM/r_i^3 - Omega^2), the rod's [[A, -A], [-A, A]] with A = diag(k, T/l). The state
    matrix [[0, I], [-M^-1 K, -M^-1 G]] (8 x 8, its entries ~ omega^2 of the bounce and
    Omega) is solved with ``numpy.linalg.eig``; the rigid mode (a defective double root
    at 0, |lambda| ~ sqrt(eps) omega_bounce) and the modes are told apart by |lambda|
    and by the relative motion's share.
    """
    rate, ell, tension = two_body_equilibrium(
        gm, lower_radius, length, axial_stiffness, lower_mass, upper_mass
    )
    r = np.array([float(lower_radius), float(lower_radius) + ell])
    m = np.array([float(lower_mass), float(upper_mass)])
    k = float(axial_stiffness) / float(length)
    w2 = rate**2
    stiffness = np.zeros((4, 4))
    for i in range(2):
        stiffness[2 * i, 2 * i] = m[i] * (-2.0 * gm / r[i] ** 3 - w2)
        stiffness[2 * i + 1, 2 * i + 1] = m[i] * (gm / r[i] ** 3 - w2)
    rod = np.diag([k, tension / ell])
    stiffness += np.block([[rod, -rod], [-rod, rod]])
    mass = np.repeat(m, 2)
    gyro = np.zeros((4, 4))
    if coriolis:
        for i in range(2):
            gyro[2 * i, 2 * i + 1] = -2.0 * rate * m[i]
            gyro[2 * i + 1, 2 * i] = 2.0 * rate * m[i]
    state = np.block(
        [[np.zeros((4, 4)), np.eye(4)], [-stiffness / mass[:, None], -gyro / mass[:, None]]]
    )
    lam, vectors = np.linalg.eig(state)
    x = vectors[:4]
    # share of the relative motion (the rod's stretch x_2 - x_1 and y_2 - y_1) in |x|
    relative = np.abs(x[2] - x[0]) ** 2 + np.abs(x[3] - x[1]) ** 2
    centre = np.abs(m[0] * x[0] + m[1] * x[2]) ** 2 + np.abs(m[0] * x[1] + m[1] * x[3]) ** 2
    centre = centre / (m[0] + m[1]) ** 2
    stretch = np.abs(x[2] - x[0]) ** 2 / np.maximum(relative, 1e-300)
    upper = (lam.imag > 1e-6 * rate) & (np.abs(lam.real) < 1e-6 * np.abs(lam))
    internal = upper & (relative > centre)
    bounce = float(np.max(lam.imag[internal & (stretch > 0.5)]))
    pitch = float(np.max(lam.imag[internal & (stretch <= 0.5)]))
    orbit_modes = lam.imag[upper & ~internal]
    if coriolis:
        if orbit_modes.size != 1:
            raise ValueError(f"two-body model: {orbit_modes.size} centre-of-mass modes")
        orbit = float(orbit_modes[0])
    else:
        orbit = np.nan
    return DumbbellModes(rate, 0.0, orbit, pitch, bounce, ell, tension)


def rayleigh_bounce_mass(lower_mass: float, upper_mass: float, tether_mass: float) -> float:
    """Reduced mass of the bounce with the rod's own mass by Rayleigh's estimate [kg].

    The dumbbell mode stretches the rod linearly, u(s) = u_1 + (u_2 - u_1) s / L with the
    centre of mass at rest (m_1 u_1 + m_2 u_2 = 0): the rod's kinetic energy adds
    M_T (u_1^2 + u_1 u_2 + u_2^2) / 6, so m_r -> m_r + M_T (m_1^2 - m_1 m_2 + m_2^2) /
    (3 (m_1 + m_2)^2) (M_T / 3 for m_1 >> m_2, the classic spring-mass correction); the
    bounce frequency falls by about half the relative change, with an error of second
    order in M_T / m_r.
    """
    m1, m2, mt = float(lower_mass), float(upper_mass), float(tether_mass)
    return reduced_mass(m1, m2) + mt * (m1 * m1 - m1 * m2 + m2 * m2) / (3.0 * (m1 + m2) ** 2)


__all__ = [
    "DumbbellModes",
    "hill_dumbbell_in_plane",
    "rayleigh_bounce_mass",
    "rod_bounce_omega",
    "reduced_mass",
    "two_body_equilibrium",
    "two_body_in_plane",
]


def rod_bounce_omega(
    length: float,
    mass_per_length: float,
    axial_stiffness: float,
    lower_mass: float,
    upper_mass: float,
) -> float:
    """Lowest axial frequency of a free uniform rod with end masses, at rest [rad/s].

    u = cos(kappa s) + C sin(kappa s) with kappa = omega / c, c = sqrt(EA/rho), and the end
    masses' conditions EA u'(0) = -m_1 omega^2 u(0), EA u'(L) = m_2 omega^2 u(L) give, with
    beta = kappa L and mu_i = m_i / (rho L),

        (mu_1 mu_2 beta^2 - 1) sin(beta) = (mu_1 + mu_2) beta cos(beta),

    whose lowest positive root is the bounce (beta^2 -> (rho L) / m_r for a light rod: the
    dumbbell's k / m_r; beta tan(beta) = rho L / m_2 for m_1 -> infinity). Lengths are
    unstretched (mass per unstretched length, EA on the unstretched strain: the axial
    wave equation rho u_tt = EA u_ss holds in the material coordinate).
    """
    import scipy.optimize

    ell, rho, ea = float(length), float(mass_per_length), float(axial_stiffness)
    mu1, mu2 = float(lower_mass) / (rho * ell), float(upper_mass) / (rho * ell)

    def residual(beta):
        return (mu1 * mu2 * beta * beta - 1.0) * np.sin(beta) - (mu1 + mu2) * beta * np.cos(beta)

    # the root lies below pi (the free-free rod's first root, approached without masses)
    # and above the light-rod estimate's half; the residual changes sign once there
    light = 1.0 / np.sqrt(mu1 * mu2 / (mu1 + mu2))
    low, high = 0.5 * min(light, np.pi), np.pi * (1.0 - 1e-12)
    beta = scipy.optimize.brentq(residual, low, high, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return float(beta * np.sqrt(ea / rho) / ell)
