"""Independent reference for a non-uniform tether: piecewise spectral collocation.

The transverse frequencies of a tether with sections and point masses, ends held or
carrying free end bodies, from Chebyshev collocation on each piece between the jumps of
the data (section ends and point masses), the pieces joined by their interface
conditions. Neither the FEM's elements nor the single-interval spectral solvers of
``fem_tether.tension`` / ``fem_tether.continuum`` enter. Per unstretched s:

    -(p w')' + rho(s) q(x(s)) w = omega^2 rho(s) w,    p = T / (1 + T/EA)

(q: ``fem_tether.loads.transverse_stiffness``; T, x: the stretched equilibrium), with w
continuous at every interface and, at a point mass M at s_m,
-(p w'(s_m+) - p w'(s_m-)) + M q(x_m) w = omega^2 M w; w = 0 at a held end, and at a
free end body M: -p w'(0) + M q w = omega^2 M w (root), p w'(L) + M q w = omega^2 M w (tip). The
generalized eigenproblem (A, B) has singular B (the constraint rows): only its finite
eigenvalues are modes. Within a piece the data are smooth, so the collocation converges
spectrally; the degree is raised until the frequencies agree to 1e-10, and the last
change (times a safety factor) is the reference's error.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.linalg import eig

from fem_tether import loads
from fem_tether.errors import SolveError
from fem_tether.model import TensionModel, Tether
from fem_tether.profile import breakpoints, sections_of

#: Agreement of two successive collocation degrees that ends the refinement [-]: 1e3 below
#: the FEM's verification tolerance (1e-7); the equilibrium's spline interpolation
#: (cubic Hermite on 257 points per piece, ~1e-12) and the collocation's round-off
#: (~n^2 eps) keep the change from falling much further.
TARGET = 1e-10

#: Largest change between degrees accepted as the round-off floor when the change grows
#: with the degree instead of falling (below the FEM's verification tolerance 1e-7 / 10).
ROUND_OFF_FLOOR = 1e-8

__all__ = ["PiecewiseModes", "piece_ends", "piece_data", "piecewise_modes"]


def piece_ends(tether: Tether) -> np.ndarray:
    """0, the interior jumps (``profile.breakpoints``), L [m]."""
    return np.concatenate([[0.0], breakpoints(tether), [tether.length]])


def piece_data(tether: Tether, a: float, b: float):
    """Functions rho(s) [kg/m] and EA(s) [N] of the section that holds the piece (a, b)
    (linear in s, as the section defines them; a piece lies in one section)."""
    sections = sections_of(tether)
    starts = np.concatenate([[0.0], np.cumsum([sec.length for sec in sections])])
    k = int(np.clip(np.searchsorted(starts, 0.5 * (a + b), side="right") - 1, 0, len(sections) - 1))
    sec, s0 = sections[k], float(starts[k])
    rho_a, rho_b = float(sec.mass_per_length), float(sec.end_density)
    ea_a = float(tether.axial_stiffness if sec.axial_stiffness is None else sec.axial_stiffness)
    ea_b = ea_a if sec.axial_stiffness_end is None else float(sec.axial_stiffness_end)

    def rho(s):
        return rho_a + (rho_b - rho_a) * (np.asarray(s, dtype=float) - s0) / sec.length

    def ea(s):
        return ea_a + (ea_b - ea_a) * (np.asarray(s, dtype=float) - s0) / sec.length

    return rho, ea


@lru_cache(maxsize=16)
def _chebyshev(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev-Lobatto nodes on [-1, 1] (ascending) and the differentiation matrix."""
    x = -np.cos(np.pi * np.arange(n + 1) / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :] + np.eye(n + 1)
    d = np.outer(c, 1.0 / c) / dx
    d -= np.diag(d.sum(axis=1))
    return x, d


@dataclass(frozen=True)
class PiecewiseModes:
    """Transverse frequencies of a non-uniform tether (ends held, or free end bodies).

    Attributes
    ----------
    omega : ndarray [rad/s]
    error : ndarray [-]
        Relative error estimate: 10 x the change from the previous degree (at least 1e-14).
    degree : int
        Collocation degree per piece.
    """

    omega: np.ndarray
    error: np.ndarray
    degree: int


def _solve(
    tether: Tether, model: TensionModel, equilibrium, plane: str, n: int, n_modes: int
) -> np.ndarray:
    rate = equilibrium.rate
    ends = loads.ends(model)
    cuts = piece_ends(tether)

    def _end_stiffness(s_end: float) -> float:
        x_end = float(np.asarray(equilibrium.position_at(np.array([s_end])))[0])
        return float(loads.transverse_stiffness(model, rate, np.array([x_end])).for_plane(plane)[0])

    masses = {float(pm.position): float(pm.mass) for pm in tether.point_masses}
    xi, d = _chebyshev(n)
    pieces = len(cuts) - 1
    size = pieces * (n + 1)
    a_mat = np.zeros((size, size))
    b_mat = np.zeros((size, size))
    flux = []  # p D per piece (rows: p w' at the nodes)
    for k in range(pieces):
        lo, hi = cuts[k], cuts[k + 1]
        half = 0.5 * (hi - lo)
        s = lo + half * (xi + 1.0)
        # the piece's own values at its ends (a mass's position belongs to both sides)
        s_eval = np.clip(s, lo + 1e-13 * half, hi - 1e-13 * half)
        rho, ea = piece_data(tether, lo, hi)
        t = np.asarray(equilibrium.tension_at(s_eval), dtype=float)
        x = np.asarray(equilibrium.position_at(s_eval), dtype=float)
        p = t / (1.0 + t / ea(s))
        q = np.asarray(loads.transverse_stiffness(model, rate, x).for_plane(plane), float)
        dk = d / half
        pd = p[:, None] * dk
        flux.append(pd)
        block = slice(k * (n + 1), (k + 1) * (n + 1))
        a_mat[block, block] = -dk @ pd + np.diag(rho(s) * q)
        b_mat[block, block] = np.diag(rho(s))
        if k == 0:
            row = k * (n + 1)
            a_mat[row, :] = 0.0
            b_mat[row, :] = 0.0
            if ends.root_held:
                a_mat[row, row] = 1.0  # w(0) = 0
            else:  # M_1 w'' = p w'(0) - M_1 q w
                a_mat[row, block] = -pd[0]
                a_mat[row, row] += ends.root_mass * _end_stiffness(0)
                b_mat[row, row] = ends.root_mass
        if k == pieces - 1:
            row = (k + 1) * (n + 1) - 1
            a_mat[row, :] = 0.0
            b_mat[row, :] = 0.0
            if ends.tip_held:
                a_mat[row, row] = 1.0  # w(L) = 0
            else:  # M_2 w'' = -p w'(L) - M_2 q w
                a_mat[row, block] = pd[-1]
                a_mat[row, row] += ends.tip_mass * _end_stiffness(tether.length)
                b_mat[row, row] = ends.tip_mass
    for k in range(pieces - 1):
        left_end = (k + 1) * (n + 1) - 1  # last node of piece k
        right_start = (k + 1) * (n + 1)  # first node of piece k + 1
        s_m = float(cuts[k + 1])
        m = masses.get(s_m, 0.0)
        # continuity row (replaces piece k's last collocation row)
        a_mat[left_end, :] = 0.0
        b_mat[left_end, :] = 0.0
        a_mat[left_end, left_end] = 1.0
        a_mat[left_end, right_start] = -1.0
        # flux jump row (replaces piece k+1's first collocation row)
        a_mat[right_start, :] = 0.0
        b_mat[right_start, :] = 0.0
        left_block = slice(k * (n + 1), (k + 1) * (n + 1))
        right_block = slice((k + 1) * (n + 1), (k + 2) * (n + 1))
        a_mat[right_start, right_block] -= flux[k + 1][0]
        a_mat[right_start, left_block] += flux[k][-1]
        if m:
            x_m = float(equilibrium.position_at(s_m))
            q_m = float(
                loads.transverse_stiffness(model, rate, np.array([x_m])).for_plane(plane)[0]
            )
            a_mat[right_start, right_start] += m * q_m
            b_mat[right_start, right_start] = m
    values = eig(a_mat, b_mat, right=False)
    finite = values[np.isfinite(values)]
    finite = finite[np.abs(finite.imag) <= 1e-8 * np.maximum(np.abs(finite.real), 1e-300)]
    lam = np.sort(finite.real)
    if ends.root_held or ends.tip_held:
        lam = lam[lam > 0.0]
    else:
        # free bodies: a rigid mode (omega^2 ~ 0, either sign by round-off) is kept and,
        # as in the contract, reported as exactly 0 below 1e-8 of the largest omega^2
        lam = lam[lam > -1e-8 * np.max(np.abs(lam))]
    if lam.size < n_modes:
        raise SolveError(f"piecewise collocation: {lam.size} modes found, {n_modes} asked")
    lam = lam[:n_modes]
    lam = np.where(np.abs(lam) < 1e-8 * np.max(lam), 0.0, lam)
    return np.sqrt(lam)


def piecewise_modes(
    tether: Tether, model: TensionModel, equilibrium, plane: str, n_modes: int
) -> PiecewiseModes:
    """Lowest ``n_modes`` transverse frequencies of ``plane`` (both ends held) [rad/s].

    Parameters
    ----------
    tether : Tether
        With sections and/or point masses (a uniform one works too).
    model : TensionModel
        Ends held transversely, or free end bodies of a body-force model (rotating free
        tip, orbiting free bodies: M w'' = -+p w' - M q w at the end, ``loads.ends``).
    equilibrium : fem_tether.tension.Equilibrium
        ``tension_at``, ``position_at``, ``rate``.
    plane : {"in_plane", "out_of_plane"}
    n_modes : int

    Raises
    ------
    SolveError
        A free end under a dead load (not covered), or no convergence by degree 96.
    """
    ends = loads.ends(model)
    if ends.dead_tension is not None and not (ends.root_held and ends.tip_held):
        raise SolveError(
            "the piecewise reference covers free ends with a body force only "
            "(end bodies carrying their own field), not dead loads"
        )
    n = max(16, 2 * n_modes + 8)
    previous = _solve(tether, model, equilibrium, plane, n, n_modes)
    last = None
    while n <= 96:
        n = int(n * 1.5)
        omega = _solve(tether, model, equilibrium, plane, n, n_modes)
        with np.errstate(divide="ignore", invalid="ignore"):
            change = np.where(
                previous == 0.0, np.where(omega == 0.0, 0.0, 1.0), np.abs(omega / previous - 1.0)
            )
        if np.max(change) <= TARGET:
            return PiecewiseModes(omega, np.maximum(10.0 * change, 1e-14), n)
        if (
            last is not None
            and np.max(change) > np.max(last[1])
            and np.max(last[1]) <= ROUND_OFF_FLOOR
        ):
            # the change grows with the degree: round-off (heavy end bodies condition the
            # end rows ~ n^2 M/(rho L)) has taken over from truncation; the previous
            # degree's change is the error
            return PiecewiseModes(last[0], np.maximum(10.0 * last[1], 1e-14), last[2])
        last = (omega, change, n)
        previous = omega
    raise SolveError(
        f"piecewise collocation did not converge to {TARGET:g} by degree {n} "
        f"(last change {np.max(change):.2g})"
    )
