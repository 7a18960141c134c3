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


def fluid_string_omega(
    n,
    length,
    tension,
    tether_mass_per_length,
    fluid_mass_per_length,
    velocity,
    axial_stiffness=np.inf,
):
    """Pinned-pinned string conveying fluid at steady speed c, gyroscopic term included.

    (rho_F + rho_T) w_tt + 2 rho_F c w_xt + (rho_F c^2 - T) w_xx = 0 has the exact
    frequencies

        omega_n = n pi (T - rho_F c^2) / (L sqrt((rho_F + rho_T) T - rho_F rho_T c^2)).

    With a finite ``axial_stiffness`` EA the stretched line of ``fem_tether.fem.solve``
    (rho_F, rho_T per unstretched length, c along the material coordinate, supports
    L (1 + T/EA) apart) obeys the same equation in the material coordinate with T
    replaced by p = T / (1 + T/EA): the formula is applied with p.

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
    rt, rf, c = tether_mass_per_length, fluid_mass_per_length, velocity
    t = tension / (1.0 + tension / axial_stiffness)
    if rf * c**2 >= t:
        raise ValueError(
            f"velocity {c} m/s is at or beyond the divergence speed sqrt(T/rho_F) = "
            f"{np.sqrt(t / rf):.6g} m/s"
        )
    return n * np.pi * (t - rf * c**2) / (length * np.sqrt((rf + rt) * t - rf * rt * c**2))


def fluid_string_omega_no_gyro(
    n, length, tension, tether_mass_per_length, fluid_mass_per_length, velocity
):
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


def rotating_stretched_equilibrium(
    s, length, mass_per_length, axial_stiffness, spin_rate, end_mass
):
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
    strain = (
        2.0 * np.sin(0.5 * k * (length + s)) * np.sin(0.5 * k * (length - s))
        + beta * np.sin(k * length)
    ) / denominator
    position = np.sin(k * s) / (k * denominator)
    return RotatingEquilibrium(tension=ea * strain, position=position)


def end_mass_string_parameter(n, end_mass_ratio):
    """Root theta_n = beta L / 2 of the free-free string with equal end masses.

    w = cos(beta y) (symmetric) or sin(beta y) (antisymmetric), y = s - L/2, with
    p w'(L) = m omega^2 w(L) and omega^2 = p beta^2 / rho give, with
    mu = m / (rho L):

    - symmetric:      sin(theta) + 2 mu theta cos(theta) = 0, theta = 0 (rigid) or in
      ((j - 1) pi/2, j pi/2) for even j;
    - antisymmetric:  cos(theta) - 2 mu theta sin(theta) = 0, in ((j - 1) pi/2, j pi/2)
      for odd j;

    j = n - 1 numbering the flexible modes (n = 1 is the rigid translation).

    Parameters
    ----------
    n : int
        Mode number 1, 2, ...
    end_mass_ratio : float [-]
        mu = m / (rho L) > 0.

    Returns
    -------
    theta : float [-]
    """
    from scipy.optimize import brentq

    n = int(n)
    if n < 1:
        raise ValueError("mode numbers start at 1")
    if n == 1:
        return 0.0
    j = n - 1
    mu = float(end_mass_ratio)
    if not mu > 0.0:
        raise ValueError(f"end_mass_ratio must be > 0, got {end_mass_ratio}")
    # exactly one root per interval for any mu > 0: on each branch of cot (tan) the
    # curve 2 mu theta (-2 mu theta) crosses it once, where cot > 0 (tan < 0)
    if j % 2:

        def residual(theta):
            return np.cos(theta) - 2.0 * mu * theta * np.sin(theta)
    else:

        def residual(theta):
            return np.sin(theta) + 2.0 * mu * theta * np.cos(theta)

    low, high = (j - 1) * np.pi / 2.0, j * np.pi / 2.0
    return brentq(residual, low, high, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=400)


def rotating_free_tip_omega(n_modes, spin_rate, plane):
    """Rotating string pinned at the spin centre, free tip, no end mass, inextensible.

    The tension rho Omega^2 (L^2 - s^2)/2 vanishes at the tip and (T w')' + rho
    (omega^2 - q) w = 0 becomes Legendre's equation in s/L: the modes are the odd Legendre
    polynomials P_k (k = 1, 3, 5, ...), out of plane (q = 0) omega^2 = Omega^2 k (k+1)/2,
    in plane (q = -Omega^2) omega^2 = Omega^2 (k (k+1)/2 - 1); the first in-plane mode is
    the rigid swing omega = 0.

    Parameters
    ----------
    n_modes : int
    spin_rate : float [rad/s]
    plane : {"in_plane", "out_of_plane"}

    Returns
    -------
    omega : ndarray, shape (n_modes,) [rad/s]
    """
    k = 2.0 * np.arange(n_modes) + 1.0
    ratio = k * (k + 1.0) / 2.0
    if plane == "in_plane":
        ratio = ratio - 1.0
    elif plane != "out_of_plane":
        raise ValueError(f"unknown plane {plane!r}; expected 'in_plane' or 'out_of_plane'")
    return spin_rate * np.sqrt(ratio)


def end_mass_string_omega(
    n_modes, length, tension, mass_per_length, end_mass, axial_stiffness=np.inf
):
    """String between two equal free end masses, each pulled outward by a dead load T.

    rho w_tt = p w_ss with p = T / (1 + T/EA) (stretched; per unstretched length), the end
    masses M obey M w_tt(0) = p w_s(0) and M w_tt(L) = -p w_s(L). With
    w = cos(ks) + B sin(ks), k = omega sqrt(rho/p) and mu = M / rho the frequency equation
    is 2 mu k cos(kL) + (1 - mu^2 k^2) sin(kL) = 0; k = 0 is the rigid translation
    (listed first, omega = 0).

    The roots are found per symmetry family (:func:`end_mass_string_parameter`, kL =
    2 theta), each in an interval that contains exactly one root for any mass ratio
    M/(rho L) > 0: the bodies-against-string mode (kL ~ sqrt(2 rho L/M) for heavy end
    masses) is never missed, however small kL is.

    Parameters
    ----------
    n_modes : int
        Frequencies returned, the rigid mode included.
    length : float [m]
    tension : float [N]
    mass_per_length : float [kg/m]
    end_mass : float [kg]
    axial_stiffness : float [N]

    Returns
    -------
    omega : ndarray, shape (n_modes,) [rad/s]
    """
    ratio = end_mass / (mass_per_length * length)
    p = tension / (1.0 + tension / axial_stiffness)
    theta = np.array([end_mass_string_parameter(n, ratio) for n in range(1, n_modes + 1)])
    return 2.0 * theta / length * np.sqrt(p / mass_per_length)


def pinned_beam_string_omega(
    n, length, tension, mass_per_length, bending_stiffness, axial_stiffness=np.inf
):
    """Tensioned beam with pinned (w = w'' = 0) ends: sine modes are exact.

    rho w_tt = p w_ss - EI w_ssss with p = T / (1 + T/EA) (stretched, material
    coordinate, per unstretched length): omega_n^2 = (p k^2 + EI k^4) / rho, k = n pi / L.

    Parameters
    ----------
    n : int or array of int
    length : float [m]
    tension : float [N]
    mass_per_length : float [kg/m]
    bending_stiffness : float [N m^2]
    axial_stiffness : float [N]

    Returns
    -------
    omega : float or ndarray [rad/s]
    """
    k = np.asarray(n, dtype=float) * np.pi / length
    p = tension / (1.0 + tension / axial_stiffness)
    return np.sqrt((p * k**2 + bending_stiffness * k**4) / mass_per_length)


def normalise_shapes(s, shapes, slopes0):
    """Contract convention: max |w| = 1 and w'(0) > 0 (w(0) > 0 where w'(0) = 0).

    Parameters
    ----------
    s : ndarray [m]
    shapes : ndarray, shape (modes, len(s))
    slopes0 : ndarray [1/m]
        The exact w'(0) of each mode (its sign decides; 0 for a rigid translation).
    """
    shapes = np.array(shapes, dtype=float)
    for i, w in enumerate(shapes):
        peak = np.max(np.abs(w))
        sign = np.sign(slopes0[i]) if slopes0[i] != 0.0 else np.sign(w[0])
        shapes[i] = sign * w / peak
    return shapes


def sine_shapes(n_modes, s, length):
    """sin(n pi s / L), n = 1..n_modes, normalised (taut string, pinned tensioned beam)."""
    n = np.arange(1, n_modes + 1)
    s = np.asarray(s, dtype=float)
    return normalise_shapes(s, np.sin(np.outer(n, np.pi * s / length)), n * np.pi / length)


def end_mass_string_shapes(n_modes, s, length, mass_per_length, end_mass):
    """Modes of :func:`end_mass_string_omega`, normalised: 1 (rigid translation), then
    sin / cos(beta (s - L/2)) alternately, beta = 2 theta_n / L
    (:func:`end_mass_string_parameter`)."""
    s = np.asarray(s, dtype=float)
    ratio = end_mass / (mass_per_length * length)
    shapes, slopes = [np.ones_like(s)], [0.0]
    for n in range(2, n_modes + 1):
        theta = end_mass_string_parameter(n, ratio)
        beta = 2.0 * theta / length
        y = s - 0.5 * length
        if (n - 1) % 2:  # antisymmetric family
            shapes.append(np.sin(beta * y))
            slopes.append(beta * np.cos(theta))
        else:
            shapes.append(np.cos(beta * y))
            slopes.append(beta * np.sin(theta))
    return normalise_shapes(s, np.array(shapes[:n_modes]), np.array(slopes[:n_modes]))


# --------------------------------------------------------------------------- non-uniform strings
def _section_transfer(
    omega: float, p: float, length: float, rho_start: float, rho_end: float
) -> np.ndarray:
    """Exact transfer matrix of (w, p w') across one string section [-, m/N; N/m, -].

    (p w')' + rho(s) omega^2 w = 0 with p constant and rho linear in s. Constant rho:
    w = A cos(k s) + B sin(k s), k = omega sqrt(rho/p). Linear rho = a + b s:
    w'' + (omega^2/p)(a + b s) w = 0 is Airy's equation in z = -kappa (s + a/b),
    kappa = (omega^2 b / p)^(1/3) (real cube root, either sign), w = alpha Ai(z) + beta
    Bi(z); the whole section lies at z < 0 (rho > 0), the oscillatory side, where Ai and
    Bi stay O(1) and the matrix is well conditioned. det M(s) = -p kappa / pi (Wronskian).
    """
    from scipy.special import airy

    if rho_end == rho_start:
        k = omega * np.sqrt(rho_start / p)
        c, s = np.cos(k * length), np.sin(k * length)
        return np.array([[c, s / (p * k)], [-p * k * s, c]])
    b = (rho_end - rho_start) / length
    kappa = np.cbrt(omega**2 * b / p)

    def basis(s):
        z = -kappa * (s + rho_start / b)
        ai, aip, bi, bip = airy(z)
        return np.array([[ai, bi], [-p * kappa * aip, -p * kappa * bip]])

    start = basis(0.0)
    inverse = np.array([[start[1, 1], -start[0, 1]], [-start[1, 0], start[0, 0]]]) / (
        -p * kappa / np.pi
    )
    return basis(length) @ inverse


def sectioned_string_residual(omega: float, tension: float, sections, point_masses=()) -> float:
    """w(L) of the solution with w(0) = 0, p w'(0) = 1 [m/N]: zero at a frequency of the
    string held at both ends (uniform tension p, sections and point masses).

    Parameters
    ----------
    omega : float [rad/s]
    tension : float or sequence of float [N]
        p, the tension per unit slope (T / (1 + T/EA) for a stretched string); one value,
        or one per section (a section's own constant EA: p jumps there, and the state
        (w, p w') the transfer matrices carry is continuous across the jump).
    sections : sequence of (length [m], rho_start [kg/m], rho_end [kg/m])
    point_masses : sequence of (position [m], mass [kg])
        A mass M at s_m: p w'(s_m+) - p w'(s_m-) = -M omega^2 w(s_m).
    """
    state = np.array([0.0, 1.0])
    starts = np.concatenate([[0.0], np.cumsum([sec[0] for sec in sections])])
    events = sorted(point_masses)
    k = 0
    per_section = np.broadcast_to(np.asarray(tension, dtype=float), (len(sections),))
    for (length, rho_a, rho_b), s0, tension in zip(sections, starts[:-1], per_section, strict=True):
        tension = float(tension)
        done = 0.0
        while k < len(events) and events[k][0] < s0 + length:
            position, mass = events[k]
            piece = position - s0 - done
            rho_mid_a = rho_a + (rho_b - rho_a) * done / length
            rho_mid_b = rho_a + (rho_b - rho_a) * (done + piece) / length
            state = _section_transfer(omega, tension, piece, rho_mid_a, rho_mid_b) @ state
            state = state + np.array([0.0, -mass * omega**2 * state[0]])
            done += piece
            k += 1
        rho_mid_a = rho_a + (rho_b - rho_a) * done / length
        state = _section_transfer(omega, tension, length - done, rho_mid_a, rho_b) @ state
    return float(state[0])


def sectioned_string_omega(
    n_modes: int, tension: float, sections, point_masses=(), xtol_relative: float = 4e-16
) -> np.ndarray:
    """Lowest ``n_modes`` frequencies of a string held at both ends with sections (rho
    constant or linear in each, p constant in each) and point masses [rad/s].

    Exact: the roots of the transcendental equation w(L; omega) = 0 of the exact
    transfer matrices (sines, or Airy functions on a linear taper), bracketed by a scan
    fine against the WKB spacing pi / int sqrt(rho/p) ds (a Sturm-Liouville problem: the
    roots are simple, mode n has n - 1 interior nodes) and polished by Brent's method.
    Two sections: p k_1 cot(k_1 a) + p k_2 cot(k_2 b) = M omega^2 with a mass M at the
    junction (M = 0: the classic two-section string).

    Parameters
    ----------
    n_modes : int
    tension : float or sequence of float [N]
        p, one value or one per section (:func:`sectioned_string_residual`).
    sections : sequence of (length [m], rho_start [kg/m], rho_end [kg/m])
    point_masses : sequence of (position [m], mass [kg])
    """
    from scipy.optimize import brentq

    per_section = np.broadcast_to(np.asarray(tension, dtype=float), (len(sections),))
    travel = sum(
        length * 0.5 * (np.sqrt(a) + np.sqrt(b)) / np.sqrt(p)
        for (length, a, b), p in zip(sections, per_section, strict=True)
    )
    spacing = np.pi / travel  # omega spacing of the WKB modes
    step = spacing / 64.0
    roots: list[float] = []
    low = step * 1e-3
    f_low = sectioned_string_residual(low, tension, sections, point_masses)
    while len(roots) < n_modes:
        high = low + step
        f_high = sectioned_string_residual(high, tension, sections, point_masses)
        if f_low == 0.0:
            roots.append(low)
        elif f_low * f_high < 0.0:
            roots.append(
                brentq(
                    sectioned_string_residual,
                    low,
                    high,
                    args=(tension, sections, point_masses),
                    xtol=xtol_relative * high,
                    rtol=4 * np.finfo(float).eps,
                    maxiter=200,
                )
            )
        low, f_low = high, f_high
        if low > 1e3 * (n_modes + 1) * spacing:
            raise RuntimeError("sectioned string: roots not found")
    return np.array(roots[:n_modes])


def uniform_case_omega(case, n_modes: int) -> np.ndarray | None:
    """Closed-form frequencies [rad/s] of the first ``n_modes`` of a ``uniform`` case.

    The one home of "which closed form holds for a uniform case" (the FEM's modal checks
    and the Exudyn cross-checks both read it), in the contract's stretched convention
    (the tension per unit unstretched slope p = T / (1 + T/EA)):

    - bending stiffness EI > 0: the pinned tensioned beam (held ends, no fluid);
    - a fluid: the string with flow, gyroscopic (held ends);
    - held ends: the taut string;
    - free ends (dead tension on end masses): the end-mass string (its rigid mode 0 first).

    Parameters
    ----------
    case : Case
    n_modes : int

    Returns
    -------
    ndarray (n_modes,) [rad/s] or None
        None where no closed form of a uniform line holds: another tension model, a
        tether with sections or point masses, a fluid line or a beam with free ends, a
        beam conveying fluid.
    """
    tether, model = case.tether, case.tension
    if model.model != "uniform" or not tether.uniform:
        return None  # a body force, or sections/point masses (``sectioned_string_omega``)
    n = np.arange(1, n_modes + 1)
    if tether.bending_stiffness > 0.0:
        if case.fluid is not None or model.boundary != "fixed":
            return None
        return pinned_beam_string_omega(
            n,
            tether.length,
            model.value,
            tether.mass_per_length,
            tether.bending_stiffness,
            tether.axial_stiffness,
        )
    if case.fluid is not None:
        if model.boundary != "fixed":
            return None
        return fluid_string_omega(
            n,
            tether.length,
            model.value,
            tether.mass_per_length,
            case.fluid.mass_per_length,
            case.fluid.velocity,
            axial_stiffness=tether.axial_stiffness,
        )
    if model.boundary == "fixed":
        return taut_string_omega(
            n, tether.length, model.value, tether.mass_per_length, tether.axial_stiffness
        )
    return end_mass_string_omega(
        n_modes,
        tether.length,
        model.value,
        tether.mass_per_length,
        model.end_mass,
        tether.axial_stiffness,
    )


# --------------------------------------------------------------------------- free orbiting bodies
def rigid_dumbbell_omega(
    gm: float, lower_radius: float, length: float, lower_mass: float, upper_mass: float, plane: str
) -> np.ndarray:
    """Transverse frequencies of two free bodies joined by a massless inextensible tether
    on its circular relative equilibrium, in the orbit frame, without Coriolis [rad/s].

    Exact for that model at any l/r: the masses M_1 at r_1, M_2 at r_2 = r_1 + l; the
    orbit rate from the radial balance M_1 (Omega^2 r_1 - GM/r_1^2) + M_2 (Omega^2 r_2 -
    GM/r_2^2) = 0, the tension T = M_2 (Omega^2 r_2 - GM/r_2^2); transverse DOFs w_1, w_2
    with the tether's geometric stiffness T/l [[1, -1], [-1, 1]] and each body's own
    q_i = GM/r_i^3 - Omega^2 (in plane) or GM/r_i^3 (out of plane). Two roots: in plane
    the along-track translation (~0) and the pitch libration (-> sqrt(3) Omega as
    l/r -> 0), out of plane the translation (Omega) and the roll (-> 2 Omega).

    Returns
    -------
    ndarray, shape (2,) [rad/s], ascending (a negative omega^2 of round-off: 0)
    """
    r1, r2 = float(lower_radius), float(lower_radius) + float(length)
    m1, m2 = float(lower_mass), float(upper_mass)
    rate_sq = gm * (m1 / r1**2 + m2 / r2**2) / (m1 * r1 + m2 * r2)
    tension = m2 * (rate_sq * r2 - gm / r2**2)
    shift = rate_sq if plane == "in_plane" else 0.0
    q1, q2 = gm / r1**3 - shift, gm / r2**3 - shift
    k = tension / float(length)
    stiffness = np.array([[k + m1 * q1, -k], [-k, k + m2 * q2]])
    scale = np.diag([1.0 / np.sqrt(m1), 1.0 / np.sqrt(m2)])
    lam = np.linalg.eigvalsh(scale @ stiffness @ scale)
    return np.sqrt(np.maximum(lam, 0.0))


def rigid_dumbbell_rate(
    gm: float, lower_radius: float, length: float, lower_mass: float, upper_mass: float
) -> float:
    """Orbit rate of :func:`rigid_dumbbell_omega`'s relative equilibrium [rad/s]."""
    r1, r2 = float(lower_radius), float(lower_radius) + float(length)
    m1, m2 = float(lower_mass), float(upper_mass)
    return float(np.sqrt(gm * (m1 / r1**2 + m2 / r2**2) / (m1 * r1 + m2 * r2)))
