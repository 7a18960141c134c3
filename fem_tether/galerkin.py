"""Galerkin model of a fluid-transfer tether (Section III, eqs. (23)-(30), corrected).

Derivation (checked term by term by quadrature in ``tests/test_galerkin.py``)
--------------------------------------------------------------------------
Neglecting longitudinal inertia and the axial damping, eq. (23) is quasi-static,
``d/dx [EA u_x + (EA - T)(v_x^2 + w_x^2)/2] = rho_F c_dot``, so the axial force
``N(x) = EA u_x + (EA - T)(v_x^2 + w_x^2)/2`` is ``N_0 + rho_F c_dot x``, and
``u(0) = u(l) = 0`` fixes ``N_0``:

    N(x) = (EA - T)/(2 l) * int_0^l (v_x^2 + w_x^2) dx - rho_F c_dot (l/2 - x).

In eq. (24) the bracket is ``(T + N) v_x`` to leading order; its x-derivative
``(T + N) v_xx + rho_F c_dot v_x`` cancels the ``rho_F c_dot v_x`` term of eq. (24)
exactly, which leaves eq. (26) (with EA for EA - T, i.e. T << EA):

    (rho_F + rho_T) v_tt + 2 rho_F c v_xt + (rho_F c^2 - T) v_xx + kappa_0 rho_T v_t
      - EA/(2 l) v_xx int (v_x^2 + w_x^2) dx + rho_F c_dot (l/2 - x) v_xx = 0,   (26)

and the same with v and w interchanged. With ``v = sum_n v_n(t) sin(n pi x / l)``,
projecting on ``sin(r pi x / l)`` and dividing by ``(rho_F + rho_T) l / 2``
(m = rho_F + rho_T):

    v_r'' + (4 rho_F c / (l m)) sum_n [2 r n / (r^2 - n^2)] v_n'        (gyroscopic)
          + (kappa_0 rho_T / m) v_r'
          + (T - rho_F c^2) pi^2 r^2 / (l^2 m) v_r
          + EA pi^4 r^2 / (4 l^4 m) v_r sum_m m^2 (v_m^2 + w_m^2)
          - (rho_F c_dot / (l m)) sum_n [8 n^3 r / (n^2 - r^2)^2] v_n = 0,       (27)

the sums running over n with r + n odd (equivalently r - n odd). Two misprints of the
printed eq. (27) are corrected here (see ``validation/errata/galerkin.toml``): the
gyroscopic sum acts on the other modes' velocities v_n' (printed: v_r'), and the
c_dot sum has the squared denominator (n^2 - r^2)^2 (printed: (n^2 - r^2)).

The model is linear in the state apart from the stretching term, and both planes share
the same linear matrices. Velocity law eq. (28): c(t) = c_0 (1 + mu cos(lambda t)).
Damping (contract): kappa_0 rho_T / m = 2 zeta omega_1,rest with
omega_1,rest = (pi / l) sqrt(T / m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import integrate

from fem_tether.errors import CaseError, ConvergenceError, SolveError
from fem_tether.exact import fluid_string_omega
from fem_tether.model import Transient
from fem_tether.signals import phase_frequency

#: Methods of :func:`simulate`: scipy ``solve_ivp`` names and the fixed-step ``rk4``.
METHODS = ("DOP853", "RK45", "Radau", "rk4")


@dataclass(frozen=True)
class FlowParameters:
    """Physical data of the fluid-transfer tether of Section III.

    Parameters
    ----------
    length : float [m]
        l (unstretched, no stretch in this model).
    tension : float [N]
        T_EFF.
    tether_mass_per_length : float [kg/m]
        rho_T.
    fluid_mass_per_length : float [kg/m]
        rho_F.
    axial_stiffness : float [N]
        EA (only in the stretching term).
    velocity : float [m/s]
        Mean fluid speed c_0.
    pulsation_amplitude : float [-]
        mu of eq. (28).
    pulsation_frequency : float [rad/s]
        lambda of eq. (28).
    damping_ratio : float [-]
        zeta of the first mode of the line at rest (contract definition of kappa_0).
    """

    length: float
    tension: float
    tether_mass_per_length: float
    fluid_mass_per_length: float
    axial_stiffness: float
    velocity: float = 0.0
    pulsation_amplitude: float = 0.0
    pulsation_frequency: float = 0.0
    damping_ratio: float = 0.0

    def exact_omega(self, n=1, velocity: float | None = None):
        """omega_n [rad/s] of the exact pinned string with steady flow on this line.

        The gyroscopic term included, no stretching (:func:`fem_tether.exact.fluid_string_omega`);
        ``n`` an int or an array of mode numbers, ``velocity`` [m/s] defaults to c_0.
        """
        return fluid_string_omega(
            n,
            self.length,
            self.tension,
            self.tether_mass_per_length,
            self.fluid_mass_per_length,
            self.velocity if velocity is None else velocity,
        )

    @classmethod
    def from_case(cls, case) -> FlowParameters:
        """Read the flow data of a :class:`fem_tether.model.Case` (uniform tension + fluid)."""
        if case.fluid is None or getattr(case.tension, "model", None) != "uniform":
            raise CaseError(
                f"case {case.name!r}: the Galerkin flow model needs tension.model = "
                "'uniform' and a [fluid] table"
            )
        return cls(
            length=case.tether.length,
            tension=case.tension.value,
            tether_mass_per_length=case.tether.mass_per_length,
            fluid_mass_per_length=case.fluid.mass_per_length,
            axial_stiffness=case.tether.axial_stiffness,
            velocity=case.fluid.velocity,
            pulsation_amplitude=case.fluid.pulsation_amplitude,
            pulsation_frequency=case.fluid.pulsation_frequency,
            damping_ratio=case.tether.damping_ratio,
        )

    @property
    def mass_per_length(self) -> float:
        """m = rho_F + rho_T [kg/m]."""
        return self.fluid_mass_per_length + self.tether_mass_per_length

    @property
    def divergence_speed(self) -> float:
        """c_div = sqrt(T / rho_F) [m/s]: the effective tension T - rho_F c^2 vanishes
        (inf without fluid, rho_F = 0: the taut string)."""
        if self.fluid_mass_per_length == 0.0:
            return math.inf
        return math.sqrt(self.tension / self.fluid_mass_per_length)

    @property
    def max_speed(self) -> float:
        """Largest speed c_0 (1 + mu) of eq. (28) [m/s]."""
        return self.velocity * (1.0 + self.pulsation_amplitude)

    @property
    def omega1_rest(self) -> float:
        """omega_1 of the line at rest (c = 0): (pi / l) sqrt(T / m) [rad/s]."""
        return math.pi / self.length * math.sqrt(self.tension / self.mass_per_length)

    @property
    def omega1_eq30(self) -> float:
        """omega_1 of eq. (30) at c_0 (no gyroscopic term): the paper's time scale, eq. (29)."""
        p = self.tension - self.fluid_mass_per_length * self.velocity**2
        return math.pi / self.length * math.sqrt(max(p, 0.0) / self.mass_per_length)

    @property
    def damping_rate(self) -> float:
        """kappa_0 rho_T / m = 2 zeta omega_1,rest [1/s] (contract)."""
        return 2.0 * self.damping_ratio * self.omega1_rest

    @property
    def effective_tension(self) -> float:
        """P = T - rho_F c_0^2 [N]: the coefficient of -v_xx in eq. (26) at steady c_0."""
        return self.tension - self.fluid_mass_per_length * self.velocity**2

    @property
    def gyroscopic_parameter(self) -> float:
        """gamma = rho_F c_0 / sqrt(m T - rho_F rho_T c_0^2) [-], in [0, 1) below divergence.

        The exact steady-flow mode n is exp(i beta x) sin(n pi x / l) with a travelling
        phase beta l = n pi gamma (see :func:`string_eigenvalue`); gamma = 0 without flow
        and gamma -> 1 at the divergence speed. It sets the sine-basis truncation error
        (:func:`frequency_truncation_bound`) and the gyroscopic shape factor of the
        stretching shift (:func:`stretching_shape_factor`).
        """
        rf, rt, c = self.fluid_mass_per_length, self.tether_mass_per_length, self.velocity
        return rf * c / math.sqrt(self.mass_per_length * self.tension - rf * rt * c**2)

    def min_local_tension(self, phases: int = 721) -> LocalTension:
        """Smallest local tension along the line over one pulsation period.

        The c_dot term of eq. (26) is a local tension change rho_F c_dot (x - l/2): the
        tension is T + rho_F c_dot (x - l/2) and the coefficient of -v_xx (the
        effective tension) is T - rho_F c^2 - rho_F c_dot (l/2 - x).

        Parameters
        ----------
        phases : int
            Samples of the phase lambda t in [0, 2 pi].

        Returns
        -------
        LocalTension
        """
        phase = np.linspace(0.0, 2.0 * np.pi, phases)
        c = self.velocity * (1.0 + self.pulsation_amplitude * np.cos(phase))
        cdot = -self.velocity * self.pulsation_amplitude * self.pulsation_frequency * np.sin(phase)
        half = 0.5 * self.length * self.fluid_mass_per_length * np.abs(cdot)
        tension = self.tension - half
        effective = self.tension - self.fluid_mass_per_length * c**2 - half
        return LocalTension(float(tension.min()), float(effective.min()))


@dataclass(frozen=True)
class LocalTension:
    """Extremes of the local tension under pulsating flow.

    Parameters
    ----------
    tension : float [N]
        min over x and t of T + rho_F c_dot (x - l/2).
    effective : float [N]
        min over x and t of T - rho_F c^2 - rho_F c_dot (l/2 - x).
    """

    tension: float
    effective: float


def check_divergence(params: FlowParameters) -> None:
    """Refuse a flow at or beyond the divergence speed sqrt(T / rho_F).

    Raises
    ------
    SolveError
        When c_0 (1 + mu) >= sqrt(T / rho_F): the effective tension T - rho_F c^2 is
        not positive and the straight line buckles (divergence), no frequency exists.
    """
    c_max = params.max_speed
    c_div = params.divergence_speed
    if c_max >= c_div:
        raise SolveError(
            f"divergence: the largest fluid speed c_0 (1 + mu) = {c_max:.6g} m/s reaches "
            f"the divergence speed sqrt(T / rho_F) = {c_div:.6g} m/s (T = {params.tension:g} N, "
            f"rho_F = {params.fluid_mass_per_length:g} kg/m): the effective tension "
            "T - rho_F c^2 is not positive, the straight tether buckles"
        )


def gyroscopic_shape_matrix(modes: int) -> np.ndarray:
    """g_rn = 2 r n / (r^2 - n^2) for r + n odd, else 0 (skew-symmetric).

    (pi/l) * n * int_0^l cos(n pi x/l) sin(r pi x/l) dx = g_rn * ... see eq. (27).
    """
    r = np.arange(1, modes + 1)[:, None]
    n = np.arange(1, modes + 1)[None, :]
    odd = (r + n) % 2 == 1
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.where(odd, 2.0 * r * n / (r**2 - n**2), 0.0)
    return g


def acceleration_shape_matrix(modes: int) -> np.ndarray:
    """a_rn = 8 n^3 r / (n^2 - r^2)^2 for r + n odd, else 0 (the c_dot term, corrected)."""
    r = np.arange(1, modes + 1)[:, None]
    n = np.arange(1, modes + 1)[None, :]
    odd = (r + n) % 2 == 1
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(odd, 8.0 * n**3 * r / (n**2 - r**2) ** 2, 0.0)
    return a


@dataclass(frozen=True)
class _RowOperators:
    """Constant parts of :meth:`GalerkinModel.rhs` (both planes).

    Parameters
    ----------
    diagonal : ndarray (3, 2N)
        [-k_T; k_F; -beta] tiled over the planes: the diagonal of the q-part of eq. (27)
        is (1, c^2, S) @ diagonal [1/s^2].
    coupling : ndarray (2, N, N)
        [-A^T, -G^T]: rows q^T and q'^T times these give -A q and -G q' as rows [1/m].
    weights : ndarray (2N,)
        r^2 tiled over the planes (S = weights @ q^2).
    """

    diagonal: np.ndarray
    coupling: np.ndarray
    weights: np.ndarray


@dataclass(frozen=True)
class GalerkinModel:
    """The corrected eq. (27) for ``modes`` sine modes per plane, as matrices.

    Per plane, with q the modal coordinates [m]:

        q'' + (d I + c(t) G) q' + (K_T - c(t)^2 K_F + c_dot(t) A) q + beta S q = 0,
        S = sum_m m^2 (v_m^2 + w_m^2),

    Parameters
    ----------
    params : FlowParameters
    modes : int
        N, sine modes per plane.
    stiffness_tension : ndarray (N, N) [1/s^2]
        K_T = diag(T pi^2 r^2 / (l^2 m)).
    stiffness_flow : ndarray (N, N) [1/m^2]
        K_F = diag(rho_F pi^2 r^2 / (l^2 m)).
    gyroscopic : ndarray (N, N) [1/m]
        G = (4 rho_F / (l m)) g, skew-symmetric (``gyroscopic_shape_matrix``).
    acceleration : ndarray (N, N) [1/m]
        A = -(rho_F / (l m)) a (``acceleration_shape_matrix``).
    damping : float [1/s]
        d = kappa_0 rho_T / m = 2 zeta omega_1,rest.
    stretching : ndarray (N,) [1/(m^2 s^2)]
        beta_r = EA pi^4 r^2 / (4 l^4 m) (the row factor of the cubic term).
    mode_squares : ndarray (N,)
        r^2 (the weights of S).
    """

    params: FlowParameters
    modes: int
    stiffness_tension: np.ndarray
    stiffness_flow: np.ndarray
    gyroscopic: np.ndarray
    acceleration: np.ndarray
    damping: float
    stretching: np.ndarray
    mode_squares: np.ndarray

    @classmethod
    def from_params(cls, params: FlowParameters, modes: int) -> GalerkinModel:
        """Build the matrices of eq. (27) (corrected) for N = ``modes``."""
        if int(modes) != modes or modes < 1:
            raise CaseError(f"transient.modes = {modes!r}: expected an integer >= 1")
        modes = int(modes)
        p = params
        m = p.mass_per_length
        r = np.arange(1, modes + 1, dtype=float)
        k_shape = np.pi**2 * r**2 / (p.length**2 * m)
        flow_coupling = p.fluid_mass_per_length / (p.length * m)  # M_f / (L m), eq. (27)
        return cls(
            params=p,
            modes=modes,
            stiffness_tension=np.diag(p.tension * k_shape),
            stiffness_flow=np.diag(p.fluid_mass_per_length * k_shape),
            gyroscopic=4.0 * flow_coupling * gyroscopic_shape_matrix(modes),
            acceleration=-flow_coupling * acceleration_shape_matrix(modes),
            damping=p.damping_rate,
            stretching=p.axial_stiffness * np.pi**4 * r**2 / (4.0 * p.length**4 * m),
            mode_squares=r**2,
        )

    @classmethod
    def from_case(cls, case, modes: int | None = None) -> GalerkinModel:
        """Build from a case; ``modes`` defaults to ``case.transient.modes`` (else 4)."""
        if modes is None:
            modes = case.transient.modes if case.transient is not None else 4
        return cls.from_params(FlowParameters.from_case(case), modes)

    # --- eq. (28) --------------------------------------------------------------------
    def velocity(self, t):
        """c(t) = c_0 (1 + mu cos(lambda t)) [m/s], eq. (28)."""
        p = self.params
        return p.velocity * (1.0 + p.pulsation_amplitude * np.cos(p.pulsation_frequency * t))

    def velocity_rate(self, t):
        """dc/dt = -c_0 mu lambda sin(lambda t) [m/s^2]."""
        p = self.params
        return (
            -p.velocity
            * p.pulsation_amplitude
            * p.pulsation_frequency
            * np.sin(p.pulsation_frequency * t)
        )

    # --- matrices ----------------------------------------------------------------------
    def stiffness(self, velocity: float, velocity_rate: float = 0.0) -> np.ndarray:
        """K(c, c_dot) = K_T - c^2 K_F + c_dot A [1/s^2]."""
        return (
            self.stiffness_tension
            - velocity**2 * self.stiffness_flow
            + velocity_rate * self.acceleration
        )

    def damping_matrix(self, velocity: float) -> np.ndarray:
        """C(c) = d I + c G [1/s]."""
        return self.damping * np.eye(self.modes) + velocity * self.gyroscopic

    def first_order_matrix(self, t: float) -> np.ndarray:
        """A(t) of the linearised one-plane system y' = A y, y = [q, q'] (2N, 2N) [1/s]."""
        n = self.modes
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -self.stiffness(self.velocity(t), self.velocity_rate(t))
        a[n:, n:] = -self.damping_matrix(self.velocity(t))
        return a

    # --- nonlinear two-plane right-hand side ---------------------------------------------
    @cached_property
    def _two_plane_parts(self):
        """(A_0, A_c, A_cc, A_cdot, beta_4N, w_2N): y' = (A_0 + c A_c + c^2 A_cc +
        c_dot A_cdot) y - [0; beta S q], for the two-plane state (4N)."""
        n = self.modes
        eye2 = np.eye(2)

        def block(lower_left, lower_right):
            a = np.zeros((4 * n, 4 * n))
            a[2 * n :, : 2 * n] = np.kron(eye2, lower_left)
            a[2 * n :, 2 * n :] = np.kron(eye2, lower_right)
            return a

        zero = np.zeros((n, n))
        a0 = block(-self.stiffness_tension, -self.damping * np.eye(n))
        a0[: 2 * n, 2 * n :] = np.eye(2 * n)
        return (
            a0,
            block(zero, -self.gyroscopic),
            block(self.stiffness_flow, zero),
            block(-self.acceleration, zero),
            np.tile(self.stretching, 2),
            np.tile(self.mode_squares, 2),
        )

    @cached_property
    def _row_operators(self) -> _RowOperators:
        """Constant parts of :meth:`rhs`, laid out for the planes' modal rows (cached).

        Raises
        ------
        ValueError
            K_T or K_F not diagonal (they are by construction, :meth:`from_params`).
        """
        for name in ("stiffness_tension", "stiffness_flow"):
            k = getattr(self, name)
            if np.any(k - np.diag(np.diag(k))):
                raise ValueError(f"GalerkinModel.{name} must be diagonal (eq. (27))")
        return _RowOperators(
            diagonal=np.array(
                [
                    np.tile(-np.diag(self.stiffness_tension), 2),
                    np.tile(np.diag(self.stiffness_flow), 2),
                    np.tile(-self.stretching, 2),
                ]
            ),
            coupling=np.array([-self.acceleration.T, -self.gyroscopic.T]),
            weights=np.tile(self.mode_squares, 2),
        )

    def _flow(self, t: float) -> tuple[float, float]:
        """(c, c_dot) of eq. (28) at time t, as Python floats [m/s, m/s^2]."""
        p = self.params
        phase = p.pulsation_frequency * t
        c = p.velocity * (1.0 + p.pulsation_amplitude * math.cos(phase))
        cdot = -p.velocity * p.pulsation_amplitude * p.pulsation_frequency * math.sin(phase)
        return c, cdot

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """Right-hand side of the two-plane system, y = [v_1..v_N, w_1..w_N, v', w'].

        Per plane (eq. (27), corrected; K_T, K_F diagonal):

            q'' = (-K_T + c^2 K_F - beta S) q - d q' - c_dot A q - c G q',

        the diagonal part as one vector (1, c^2, S) @ [-k_T; k_F; -beta], the two full
        couplings as one product of the rows [[v, w], [v', w']] with [-A^T, -G^T]:
        4 N^2 multiplications (both planes) in a dozen numpy calls, no (4N, 4N) matrix
        per call. Vectorised: ``y`` of shape (4N,) or (4N, k) (k states at once,
        solve_ivp's ``vectorized`` convention).
        """
        n = self.modes
        ops = self._row_operators
        c, cdot = self._flow(t)
        q, qd = y[: 2 * n], y[2 * n :]
        weights = ops.weights
        if y.ndim == 1:
            # rows [[-v A^T, -w A^T], [-v' G^T, -w' G^T]], then c_dot times the first + c
            # times the second
            r = (y.reshape(2, 2, n) @ ops.coupling).reshape(2, 2 * n)
            stretch = q @ (weights * q)  # S = sum_m m^2 (v_m^2 + w_m^2)
            diagonal = np.array([1.0, c * c, stretch]) @ ops.diagonal
            lower = diagonal * q + np.array([cdot, c]) @ r - self.damping * qd
            return np.concatenate([qd, lower])
        k = y.shape[1]
        r = np.einsum("apik,aij->apjk", y.reshape(2, 2, n, k), ops.coupling).reshape(2, 2 * n, k)
        stretch = weights @ (q * q)  # (k,)
        diagonal = ops.diagonal[0][:, None] + c * c * ops.diagonal[1][:, None]
        diagonal = diagonal + ops.diagonal[2][:, None] * stretch
        lower = diagonal * q - self.damping * qd + cdot * r[0] + c * r[1]
        return np.concatenate([qd, lower])

    def jacobian(self, t: float, y: np.ndarray) -> np.ndarray:
        """d rhs / d y of the two-plane system (4N, 4N) [1/s, 1/s^2] (for implicit methods).

        Filled block by block (the two planes' blocks of the linear part, then the
        stretching term's dense 2N x 2N block): O(N^2) work.
        """
        n = self.modes
        c, cdot = self.velocity(t), self.velocity_rate(t)
        stiff = self.stiffness(c, cdot)
        damp = self.damping_matrix(c)
        jac = np.zeros((4 * n, 4 * n))
        jac[: 2 * n, 2 * n :] = np.eye(2 * n)
        for plane in (0, 1):
            rows = slice((2 + plane) * n, (3 + plane) * n)
            jac[rows, plane * n : (plane + 1) * n] = -stiff
            jac[rows, rows] = -damp
        beta, weights = np.tile(self.stretching, 2), np.tile(self.mode_squares, 2)
        q = y[: 2 * n]
        s = weights @ (q * q)
        jac[2 * n :, : 2 * n] -= np.diag(beta * s) + np.outer(beta * q, 2.0 * weights * q)
        return jac

    def energy(self, y: np.ndarray, velocity: float | None = None) -> np.ndarray:
        """Energy-like invariant per unit modal mass [m^2/s^2] (steady flow, no damping).

        H = 1/2 |q'|^2 + 1/2 q^T (K_T - c^2 K_F) q + (EA pi^4 / (16 l^4 m)) S^2.
        With c constant, d = 0: dH/dt = -q'^T (c G) q' = 0 because G is skew-symmetric,
        and d/dq of the last term is the stretching force beta_r S q_r.

        Parameters
        ----------
        y : ndarray (4N,) or (4N, k)
        velocity : float, optional [m/s]
            Steady c (default c_0).
        """
        n = self.modes
        c = self.params.velocity if velocity is None else velocity
        q = y[: 2 * n].reshape((2, n) + y.shape[1:])
        qd = y[2 * n :].reshape((2, n) + y.shape[1:])
        kdiag = np.diag(self.stiffness(c)).reshape((n,) + (1,) * (y.ndim - 1))
        s = np.tensordot(self.mode_squares, q**2, axes=([0], [1])).sum(axis=0)
        quartic = self.stretching[0] / (4.0 * self.mode_squares[0])
        return (
            0.5 * (qd**2).sum(axis=(0, 1)) + 0.5 * (kdiag * q**2).sum(axis=(0, 1)) + quartic * s**2
        )

    def midspan(self, coordinates: np.ndarray) -> np.ndarray:
        """Deflection at x = l/2 [m] of modal coordinates (N, ...) : sum_n q_n sin(n pi/2)."""
        r = np.arange(1, self.modes + 1)
        phi = np.sin(r * np.pi / 2.0)
        phi[np.abs(phi) < 1e-12] = 0.0
        return np.tensordot(phi, coordinates, axes=([0], [0]))


def steady_flow_omega(params: FlowParameters, modes: int) -> np.ndarray:
    """Undamped frequencies of the steady-flow Galerkin model [rad/s], ascending.

    Quadratic eigenproblem (s^2 I + s c_0 G + K_T - c_0^2 K_F) q = 0, solved as the
    linear 2N problem; the N eigenvalue pairs s = +-i omega are purely imaginary
    (G skew, K symmetric positive below divergence).

    Parameters
    ----------
    params : FlowParameters
        (``FlowParameters.from_case(case)`` or ``model.params``.)
    modes : int
        N (sine modes).

    Returns
    -------
    omega : ndarray (N,) [rad/s]

    Raises
    ------
    SolveError
        At or beyond the divergence speed sqrt(T / rho_F) (c_0 only: steady flow).
    """
    steady = FlowParameters(
        params.length,
        params.tension,
        params.tether_mass_per_length,
        params.fluid_mass_per_length,
        params.axial_stiffness,
        params.velocity,
    )
    check_divergence(steady)
    model = GalerkinModel.from_params(steady, modes)
    n = model.modes
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -model.stiffness(steady.velocity)
    a[n:, n:] = -steady.velocity * model.gyroscopic
    s = np.linalg.eigvals(a)
    omega = np.sort(np.abs(s.imag[s.imag > 0]))
    if omega.size != n or np.max(np.abs(s.real)) > 1e-8 * np.max(np.abs(s)):
        raise ConvergenceError(
            f"steady-flow quadratic eigenproblem: expected N purely imaginary pairs, got {s!r}"
        )
    return omega


# --- independent references and error models of the Galerkin model ------------------------
#: Leading constant of the sine-basis truncation error of the steady-flow frequencies,
#: (omega_k,N - omega_k) / omega_k -> TRUNCATION_CONSTANT k^2 gamma^2 / N^3 as N -> inf
#: (derived in :func:`frequency_truncation_bound`).
TRUNCATION_CONSTANT = 16.0 / (3.0 * math.pi**2)
#: Safety factors on the asymptotic law, N -> factor (N >= 3: the default), for the
#: frequency (modes k <= max(1, N // 4)) and for the decay rate of a damped mode 1. Largest
#: measured ratio of the true error to the asymptotic law over c / c_div in (0, 0.999] and
#: zeta in {0, 0.01, 0.05, 0.2}, N = 2..64 (tests/galerkin_truncation_constant.py):
#: frequency 2.62 (N = 2), 1.31 (N >= 3); decay rate of mode 1 10.8 (N = 2), 2.67 (N >= 3)
#: (higher modes' decay rates converge more slowly, up to 4.5 at k = N/4: not covered).
FREQUENCY_SAFETY = {2: 3.0, 3: 1.5}
DECAY_SAFETY = {2: 12.0, 3: 3.5}


def string_eigenvalue(
    params: FlowParameters, mode: int = 1, velocity: float | None = None
) -> complex:
    """Exact eigenvalue s [1/s] (Im s >= 0) of the pinned string with steady flow and damping.

    m w_tt + 2 rho_F c w_xt + d m w_t - P w_xx = 0 (eq. (26) linearised, c steady, the
    contract's damping d = kappa_0 rho_T / m, P = T - rho_F c^2), w(0) = w(l) = 0.
    With w = exp(s t + i k x) the two roots k_1, k_2 of
    P k^2 + 2 i rho_F c s k + m s (s + d) = 0 satisfy the end conditions when
    (k_1 - k_2) l = 2 n pi, i.e.

        D s^2 + P m d s + (n pi P / l)^2 = 0,   D = m T - rho_F rho_T c^2,

    and the mode is exp(i beta x) sin(n pi x / l), beta = (k_1 + k_2) / 2. Without
    damping s = i n pi P / (l sqrt(D)) (``fem_tether.exact.fluid_string_omega``); with
    it every mode decays at the same rate P m d / (2 D) (d / 2 without flow).

    Parameters
    ----------
    params : FlowParameters
    mode : int
        n >= 1.
    velocity : float, optional [m/s]
        c (default c_0).

    Returns
    -------
    complex [1/s]

    Raises
    ------
    ValueError
        At or beyond divergence, or for an overdamped mode.
    """
    c = params.velocity if velocity is None else float(velocity)
    rf, rt, m = params.fluid_mass_per_length, params.tether_mass_per_length, params.mass_per_length
    p = params.tension - rf * c**2
    if p <= 0.0:
        raise ValueError(f"c = {c} m/s is at or beyond the divergence speed")
    d_coef = m * params.tension - rf * rt * c**2
    b = p * m * params.damping_rate
    k = mode * math.pi * p / params.length
    disc = 4.0 * d_coef * k**2 - b**2
    if disc <= 0.0:
        raise ValueError(f"mode {mode} is overdamped: no oscillation")
    return complex(-b / (2.0 * d_coef), math.sqrt(disc) / (2.0 * d_coef))


def frequency_truncation_bound(
    params: FlowParameters, modes: int, mode: int = 1, part: str = "frequency"
) -> float:
    """A-priori bound of the relative error of the N-mode steady-flow Galerkin eigenvalue.

    Derivation. The exact mode k is u = exp(i beta x) sin(k pi x / l), beta l = k pi gamma
    (:func:`string_eigenvalue`, gamma = ``params.gyroscopic_parameter``). Its sine
    coefficients decay like n^-3, b_n ~ -(2/pi) [u''(0) - (-1)^n u''(l) (l/pi)^2] / n^3
    with u''(0) = 2 i beta k pi / l. The Galerkin eigenvalue is the stationary point of
    the Rayleigh functional of the (Hermitian) quadratic eigenproblem on the first N sines;
    by the Schur complement of the tail its error is, to leading order, the tail's stiffness
    energy P sum_{n>N} (n pi/l)^2 |b_n|^2 (l/2) over -dB/domega = l omega D / P:

        (omega_k,N - omega_k) / omega_k = (16 / (3 pi^2)) k^2 gamma^2 / N^3 (1 + O(1/N)),

    always positive (the sine basis overestimates). The constant is confirmed on the exact
    solution (ratio -> 1.000 at N = 128 for every gamma); the pre-asymptotic ratio stays
    below the safety factors ``FREQUENCY_SAFETY`` / ``DECAY_SAFETY`` (measured by
    tests/galerkin_truncation_constant.py). The decay rate of a damped mode (Re s) has
    about twice the relative error of its frequency.

    Parameters
    ----------
    params : FlowParameters
        At its steady speed c_0.
    modes : int
        N >= 2 sine modes per plane (N = 1 is eq. (30): no gyroscopic coupling at all).
    mode : int
        k, at most max(1, N // 4) (the asymptotic regime needs N >> k); 1 for the decay.
    part : {"frequency", "decay"}
        Im s (the frequency) or Re s (the decay rate of the damped mode 1).

    Returns
    -------
    float [-]
        Bound of |s_k,N - s_k| / |s_k| for the chosen part (0 without flow: the sines are
        then the exact modes).

    Raises
    ------
    ValueError
        Outside the measured range (N < 2, k > max(1, N // 4), a decay rate of k > 1).
    """
    modes, mode = int(modes), int(mode)
    if modes < 2:
        raise ValueError("N = 1 is eq. (30) itself: no truncation bound (needs N >= 2)")
    if not 1 <= mode <= max(1, modes // 4):
        raise ValueError(
            f"mode {mode}: the truncation bound is measured for k <= "
            f"max(1, N // 4) = {max(1, modes // 4)} only"
        )
    if part not in ("frequency", "decay"):
        raise ValueError(f"part {part!r}: expected 'frequency' or 'decay'")
    if part == "decay" and mode != 1:
        raise ValueError("the decay-rate bound is measured for mode 1 only")
    table = FREQUENCY_SAFETY if part == "frequency" else DECAY_SAFETY
    safety = table[min(modes, 3)]
    gamma = params.gyroscopic_parameter
    return safety * TRUNCATION_CONSTANT * mode**2 * gamma**2 / modes**3


def stretching_shape_factor(gamma: float) -> float:
    """F(gamma) = [2 (1 + gamma^2)^2 + sinc^2(pi gamma)] / 3 [-] (1 without flow).

    The first-order (Lindstedt) frequency shift of the stretching term of eq. (26) on the
    exact steady-flow mode u = exp(i beta x) sin(pi x / l) is proportional to
    2 I_1^2 + |I_2|^2 with I_1 = int |u_x|^2 dx = (l/2)(kappa^2 + beta^2) and
    |I_2| = |int u_x^2 dx| = |sin(beta l)| kappa^2 / (2 beta), kappa = pi / l,
    beta / kappa = gamma; divided by its value 3 (l kappa^2 / 2)^2 without flow.
    """
    g = float(gamma)
    sinc = 1.0 if g == 0.0 else math.sin(math.pi * g) / (math.pi * g)
    return (2.0 * (1.0 + g * g) ** 2 + sinc**2) / 3.0


def backbone_shift_error(params: FlowParameters, shift: float) -> float:
    """Relative error bound of the shift of :func:`backbone_frequency_ratio` [-].

    Measured against the N-mode model's own transient (mode-1 phase frequency over its
    linear eigenvalue, both planes released at rest) over c_0 / c_div in [0, 0.9]
    (gamma^2 up to 0.62), shifts 1e-4 to 2.3 and N = 4, 8, 16 (largest errors: 1e-4 without
    flow, 2.5 % at small shift and 15 % at shift 2.3 for c_0 = 0.9 c_div, N = 4):

        0.01 + 0.05 gamma^2 + 0.35 gamma^2 shift / (1 + shift).

    Parameters
    ----------
    params : FlowParameters
    shift : float [-]
        omega_nl / omega_lin - 1.

    Returns
    -------
    float [-]
    """
    g2 = params.gyroscopic_parameter**2
    s = abs(float(shift))
    return 0.01 + 0.05 * g2 + 0.35 * g2 * s / (1.0 + s)


def bending_frequency_shift(
    params: FlowParameters, bending_stiffness: float, mode: int = 1
) -> float:
    """First-order relative rise of omega_k by a bending stiffness EI left out by eq. (27) [-].

    Adding EI w_xxxx to eq. (26), the Rayleigh functional of the exact steady-flow mode
    u = exp(i beta x) sin(kappa x) (kappa = k pi / l, beta = gamma kappa) gains
    EI int |u_xx|^2 = EI (l/2) kappa^4 [(1 + gamma^2)^2 + 4 gamma^2], and

        delta omega / omega = EI kappa^2 [(1 + gamma^2)^2 + 4 gamma^2] / (2 (T - rho_F c^2)),

    which at c = 0 is the first order of the exact pinned beam with tension,
    sqrt(1 + EI kappa^2 / T) - 1 (``fem_tether.exact.pinned_beam_string_omega``). With
    flow the string mode's curvature at the pinned ends, 2 i beta kappa, must vanish in
    the beam: a boundary layer of width sqrt(EI / P) lowers the shift by a fraction of
    order 8 gamma^2 sqrt(EI / P) / (l F), F = (1 + gamma^2)^2 + 4 gamma^2 (2 % for a
    30 m hose with EI = 20 N m^2 at 0.6 c_div, against the FEM).

    Parameters
    ----------
    params : FlowParameters
    bending_stiffness : float [N m^2]
    mode : int

    Returns
    -------
    float [-]
    """
    g2 = params.gyroscopic_parameter**2
    kappa = mode * math.pi / params.length
    return (
        bending_stiffness
        * kappa**2
        * ((1.0 + g2) ** 2 + 4.0 * g2)
        / (2.0 * params.effective_tension)
    )


def stretching_frequency_shift(params: FlowParameters, amplitude: float) -> float:
    """First-order relative frequency shift of mode 1 by the stretching term [-].

    Harmonic balance on the one-mode reduction of eq. (27),
    q'' + omega_0^2 q + beta_1 q^3 = 0 with omega_0^2 = (T - rho_F c^2) pi^2 / (l^2 m)
    (eq. (30)) and beta_1 = EA pi^4 / (4 l^4 m), gives
    omega = omega_0 (1 + 3 beta_1 A^2 / (8 omega_0^2)), i.e.

        delta = 3 EA pi^2 A^2 / (32 l^2 (T - rho_F c^2)) * F(gamma),

    with T - rho_F c^2, not T_EFF alone, in the denominator (the issue's
    3 EA pi^2 a^2 / (32 T_EFF L^2) is 1/(1 - rho_F c^2/T) too small), and F the
    gyroscopic shape factor (:func:`stretching_shape_factor`) of the exact mode. For a
    release at rest from A sin(pi x/l) the release amplitude A is used: the parts of the
    release that go into the other modes add their stretch (measured: the shift of the
    N-mode model agrees with this to 0.6 % for gamma up to 0.8 at small amplitude).

    Parameters
    ----------
    params : FlowParameters
    amplitude : float [m]
        A = sqrt(a^2 + b^2) of a release from rest in both planes (the motion is then
        planar, along (a, b)).

    Returns
    -------
    float [-]
    """
    p = params.effective_tension
    base = 3.0 * params.axial_stiffness * math.pi**2 * amplitude**2 / (32.0 * params.length**2 * p)
    return base * stretching_shape_factor(params.gyroscopic_parameter)


def backbone_frequency_ratio(params: FlowParameters, amplitude: float) -> float:
    """omega_nl / omega_lin of mode 1 released at rest from ``amplitude`` sin(pi x / l) [-].

    The exact frequency of the Duffing oscillator q'' + omega^2 q + beta q^3 = 0 released
    at rest from A: omega_nl = pi sqrt(omega^2 + beta A^2) / (2 K(m)),
    m = beta A^2 / (2 (omega^2 + beta A^2)) (complete elliptic integral K of parameter m),
    with beta A^2 / omega^2 = 8 delta / 3 and delta from :func:`stretching_frequency_shift`.
    Exact for the model without flow (a sine release stays in mode 1); with flow its
    shift is within :func:`backbone_shift_error` of the N-mode model's.

    Parameters
    ----------
    params : FlowParameters
    amplitude : float [m]

    Returns
    -------
    float [-]
    """
    from scipy.special import ellipk

    eps = 8.0 * stretching_frequency_shift(params, amplitude) / 3.0
    return math.pi * math.sqrt(1.0 + eps) / (2.0 * float(ellipk(eps / (2.0 * (1.0 + eps)))))


def linear_steady_matrix(model: GalerkinModel, velocity: float | None = None) -> np.ndarray:
    """First-order matrix of one plane at steady speed c, damping included (2N, 2N) [1/s]."""
    c = model.params.velocity if velocity is None else float(velocity)
    n = model.modes
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -model.stiffness(c)
    a[n:, n:] = -model.damping_matrix(c)
    return a


@dataclass(frozen=True)
class ModalPhase:
    """Frequency of a history from the phase of its Galerkin mode-1 coordinate.

    Parameters
    ----------
    omega : float [rad/s]
        Least-squares slope of the unwrapped phase of z(t) = l_1^H y(t), l_1 the left
        eigenvector of the steady linear system (damping included) for its mode 1.
    eigenvalue : complex [1/s]
        s_1 of the N-mode steady linear system (Im s_1: the linear reference).
    plane : str
        ``"in_plane"`` or ``"out_of_plane"`` (the plane with the larger motion).
    """

    omega: float
    eigenvalue: complex
    plane: str


def modal_phase_frequency(
    model: GalerkinModel, t: np.ndarray, coordinates: np.ndarray
) -> ModalPhase:
    """Frequency of mode 1 in a steady-flow history, from the phase of its modal coordinate.

    In the linear model z(t) = l_1^H [q; q'] is exactly z_0 exp(s_1 t): the other modes
    drop out (biorthogonality), so the phase slope is Im s_1 to integration accuracy, for
    any record length (no zero crossings needed). The stretching term adds the backbone
    shift and a bounded wobble of the phase.

    Parameters
    ----------
    model : GalerkinModel
        Steady flow at ``model.params.velocity``.
    t : ndarray [s]
    coordinates : ndarray (4N, samples)

    Returns
    -------
    ModalPhase

    Raises
    ------
    SolveError
        No motion, or samples too far apart to follow the phase (omega_1 dt >= pi / 2).
    """
    n = model.modes
    s, vecs = np.linalg.eig(linear_steady_matrix(model))
    if not np.any(s.imag > 0.0):
        raise SolveError("mode-1 phase: no oscillating mode (overdamped)")
    k = int(np.argmin(np.where(s.imag > 0.0, s.imag, np.inf)))
    left = np.linalg.inv(vecs)[k]
    t = np.asarray(t, dtype=float)
    dt = float(np.max(np.diff(t)))
    if s[k].imag * dt >= 0.5 * math.pi:
        raise SolveError(
            f"mode-1 phase: samples {dt:.3g} s apart, too coarse for omega_1 "
            f"= {s[k].imag:.4g} rad/s (need omega_1 dt < pi/2)"
        )
    y = np.asarray(coordinates)
    planes = {
        "in_plane": np.concatenate([y[:n], y[2 * n : 3 * n]]),
        "out_of_plane": np.concatenate([y[n : 2 * n], y[3 * n :]]),
    }
    z = {name: left @ state for name, state in planes.items()}
    plane = max(z, key=lambda name: float(np.sum(np.abs(z[name]) ** 2)))
    zp = z[plane]
    if not np.all(np.abs(zp) > 0.0):
        raise SolveError("mode-1 phase: the mode-1 coordinate vanishes (no motion)")
    return ModalPhase(phase_frequency(t, zp), complex(s[k]), plane)


@dataclass(frozen=True)
class GalerkinTransient:
    """Time history of the Galerkin model.

    Parameters
    ----------
    t : ndarray [s]
        Sample times, 0 to duration inclusive.
    midspan, midspan_out : ndarray [m]
        v(l/2, t) (in plane) and w(l/2, t) (out of plane).
    coordinates : ndarray (4N, samples) [m, m/s]
        [v_n, w_n, v_n', w_n'] at the samples.
    omega1 : float [rad/s]
        The paper's time scale omega_1 of eq. (30) at c_0 (eq. (29): t_bar = omega_1 t).
    omega1_rest : float [rad/s]
        omega_1 of the line at rest (c = 0), which defines kappa_0 (contract).
    method : str
    steps : int
        Fixed steps (rk4) or accepted adaptive steps.
    rhs_evaluations : int
    modes : int
    """

    t: np.ndarray
    midspan: np.ndarray
    midspan_out: np.ndarray
    coordinates: np.ndarray
    omega1: float
    omega1_rest: float
    method: str
    steps: int
    rhs_evaluations: int
    modes: int


def initial_state(model: GalerkinModel, midspan: float, midspan_out: float = 0.0) -> np.ndarray:
    """State of a deflection a sin(pi x / l) in each plane, released at rest."""
    y0 = np.zeros(4 * model.modes)
    y0[0] = midspan
    y0[model.modes] = midspan_out
    return y0


def _rk4(fun, t_samples: np.ndarray, y0: np.ndarray, steps_per_sample: int):
    """Classical fixed-step RK4 with ``steps_per_sample`` equal steps between samples."""
    h = (t_samples[1] - t_samples[0]) / steps_per_sample
    out = np.empty((y0.size, t_samples.size))
    out[:, 0] = y0
    y = y0.copy()
    t = t_samples[0]
    for i in range(1, t_samples.size):
        for _ in range(steps_per_sample):
            k1 = fun(t, y)
            k2 = fun(t + 0.5 * h, y + 0.5 * h * k1)
            k3 = fun(t + 0.5 * h, y + 0.5 * h * k2)
            k4 = fun(t + h, y + h * k3)
            y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            t = t + h
        t = t_samples[i]
        out[:, i] = y
    return out


def _adaptive(
    model: GalerkinModel,
    method: str,
    t_eval: np.ndarray,
    y0: np.ndarray,
    *,
    rtol: float,
    atol: float,
    jac: bool,
) -> tuple[np.ndarray, int, int]:
    """scipy's adaptive ``method`` stepped to ``t_eval[-1]``, read out at ``t_eval``.

    The loop of ``solve_ivp(..., t_eval=t_eval)`` (the same solver class, steps and
    interpolants: the same numbers), counting the accepted steps itself: the step's
    dense output is formed only when a sample falls in the step (``solve_ivp`` needs
    ``dense_output=True`` to report the steps, which costs DOP853 three more
    right-hand-side evaluations on every step).

    Returns
    -------
    y : ndarray (4N, samples)
    steps : int
        Accepted steps.
    nfev : int
        Right-hand-side evaluations.

    Raises
    ------
    ConvergenceError
        The solver failed (its message).
    """
    options = {"rtol": rtol, "atol": atol}
    if jac:
        options["jac"] = model.jacobian
    solver = getattr(integrate, method)(
        model.rhs, float(t_eval[0]), y0, float(t_eval[-1]), **options
    )
    y = np.empty((y0.size, t_eval.size))
    done = 0
    steps = 0
    while solver.status == "running":
        message = solver.step()
        if solver.status == "failed":
            raise ConvergenceError(f"Galerkin transient ({method}) failed: {message}")
        steps += 1
        upto = int(np.searchsorted(t_eval, solver.t, side="right"))
        if upto > done:  # the samples in (t_old, t], as solve_ivp reads them
            y[:, done:upto] = solver.dense_output()(t_eval[done:upto])
            done = upto
    return y, steps, int(solver.nfev)


def _check_t_eval(t_eval) -> np.ndarray:
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size < 2:
        raise ValueError(
            f"`t_eval` must be 1-dimensional with at least 2 samples, got shape {t_eval.shape}"
        )
    if not np.all(np.diff(t_eval) > 0.0):
        raise ValueError("`t_eval` must increase strictly")
    return t_eval


def simulate(
    model: GalerkinModel,
    y0: np.ndarray,
    t_eval: np.ndarray,
    *,
    method: str = Transient.method,
    rtol: float = Transient.rtol,
    atol: float = Transient.atol,
    steps_per_cycle: int = Transient.steps_per_cycle,
) -> GalerkinTransient:
    """Integrate the corrected eq. (27) in both planes from ``y0`` (shaped like ``solve_ivp``).

    The kernel on plain data: no case, no defaults read from a table
    (:func:`simulate_case` is the adapter); the keyword defaults are those of
    :class:`~fem_tether.model.Transient` (one home).

    Parameters
    ----------
    model : GalerkinModel
    y0 : ndarray (4N,) [m, m/s]
        Initial state [v_n, w_n, v_n', w_n'] (:func:`initial_state` for a sine release).
    t_eval : ndarray [s]
        Output times, strictly increasing; the integration runs from ``t_eval[0]`` to
        ``t_eval[-1]``. Uniformly spaced for ``rk4``.
    method : {"DOP853", "RK45", "Radau", "rk4"}
        scipy ``solve_ivp`` methods, or fixed-step classical RK4 (the paper's).
    rtol, atol : float [-], [m]
        Tolerances of the adaptive methods.
    steps_per_cycle : int
        RK4 steps per period 2 pi / omega_1 (eq. (30)), rounded up to a whole number of
        steps per output interval.

    Returns
    -------
    GalerkinTransient

    Raises
    ------
    SolveError
        Divergence (c_0 (1 + mu) >= sqrt(T / rho_F)), or a failed integration.
    ValueError
        An unknown ``method``, ``y0`` of the wrong size, or a bad ``t_eval``.
    """
    params = model.params
    check_divergence(params)
    y0 = np.asarray(y0, dtype=float).copy()
    if y0.shape != (4 * model.modes,):
        raise ValueError(
            f"`y0` must have shape ({4 * model.modes},) for {model.modes} modes, got {y0.shape}"
        )
    t_eval = _check_t_eval(t_eval)
    duration = float(t_eval[-1] - t_eval[0])
    samples = t_eval.size
    omega1 = params.omega1_eq30
    if method == "rk4":
        if not np.allclose(np.diff(t_eval), duration / (samples - 1), rtol=1e-9, atol=0.0):
            raise ValueError("`t_eval` must be uniformly spaced for method 'rk4'")
        steps_needed = math.ceil(duration * omega1 / (2.0 * math.pi) * steps_per_cycle)
        per_sample = max(1, math.ceil(steps_needed / (samples - 1)))
        y = _rk4(model.rhs, t_eval, y0, per_sample)
        steps = per_sample * (samples - 1)
        nfev = 4 * steps
    elif method in METHODS:
        y, steps, nfev = _adaptive(
            model, method, t_eval, y0, rtol=rtol, atol=atol, jac=method == "Radau"
        )
    else:
        raise ValueError(f"method = {method!r}: unknown method. Supported: {sorted(METHODS)}")
    if not np.all(np.isfinite(y)):
        raise SolveError(f"Galerkin transient ({method}) produced non-finite values")
    n = model.modes
    return GalerkinTransient(
        t=t_eval,
        midspan=model.midspan(y[:n]),
        midspan_out=model.midspan(y[n : 2 * n]),
        coordinates=y,
        omega1=omega1,
        omega1_rest=params.omega1_rest,
        method=method,
        steps=steps,
        rhs_evaluations=nfev,
        modes=n,
    )


def simulate_case(case, *, modes: int | None = None) -> GalerkinTransient:
    """The transient of a case: its ``[transient]`` table read once, then :func:`simulate`.

    The release a sin(pi x / l) in each plane (``initial_midspan``, ``initial_midspan_out``)
    at rest, ``samples`` output times from 0 to ``duration``, and the table's method and
    tolerances.

    Parameters
    ----------
    case : Case
        ``uniform`` tension with a fluid and a ``[transient]`` table.
    modes : int, optional
        N per plane instead of ``transient.modes`` (a truncation study).

    Returns
    -------
    GalerkinTransient

    Raises
    ------
    CaseError
        No ``[transient]`` table, or an unknown ``transient.method``.
    SolveError
        Divergence, or a failed integration.
    """
    tr = case.transient
    if tr is None:
        raise CaseError(f"case {case.name!r}: a [transient] table is required")
    if tr.method not in METHODS:
        raise CaseError(
            f"transient.method = {tr.method!r}: unknown method. Supported: {sorted(METHODS)}"
        )
    model = GalerkinModel.from_params(
        FlowParameters.from_case(case), tr.modes if modes is None else modes
    )
    return simulate(
        model,
        initial_state(model, tr.initial_midspan, tr.initial_midspan_out),
        np.linspace(0.0, tr.duration, tr.samples),
        method=tr.method,
        rtol=tr.rtol,
        atol=tr.atol,
        steps_per_cycle=tr.steps_per_cycle,
    )
