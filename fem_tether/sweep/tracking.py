"""Branches of modes followed across a sweep by the modal assurance criterion (MAC).

Sorting the frequencies at each point swaps two modes where their branches cross; the
branch that follows one physical mode is found from the shapes instead. Between
neighbouring points (a chain through the sweep, ``SweepPlan.chain``) every branch is
matched to the mode whose shape is most like the branch's latest shape,

    MAC(a, b) = (a . b)^2 / ((a . a)(b . b)),

with all shapes on common stations (:data:`STATIONS` points of s/L, linear
interpolation, so tethers of different length compare), the matching one-to-one and of
largest total MAC (the assignment problem, ``scipy.optimize.linear_sum_assignment``).
A match below :data:`MAC_MIN` is no match: the branch has left the reported modes at
that point (no value), and the unmatched mode starts a new branch. Through a crossing
the shapes keep their character and the branches cross; through a veering (a near
crossing) the shapes turn continuously, and with points close enough to resolve the
turn each branch follows its continuously turning shape.

Branches are numbered by the sorted order at the first solved point of the chain
(branch k = mode k there), new ones after them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

#: Common stations (fractions of the length) the shapes are compared at.
STATIONS = 101
#: Least MAC of a match (two orthogonal shapes give 0, the same shape 1).
MAC_MIN = 0.5


def common_stations(n: int = STATIONS) -> np.ndarray:
    """The stations s/L in [0, 1] shapes are compared at."""
    return np.linspace(0.0, 1.0, n)


def on_common_stations(s: np.ndarray, shapes: np.ndarray, n: int = STATIONS) -> np.ndarray:
    """Shapes sampled at stations ``s`` [m] -> the same at ``n`` stations of s/L.

    Parameters
    ----------
    s : ndarray, shape (k,) [m]
        Ascending stations from one end to the other.
    shapes : ndarray, shape (modes, k) [-]

    Returns
    -------
    ndarray, shape (modes, n)
    """
    s = np.asarray(s, dtype=float)
    x = (s - s[0]) / (s[-1] - s[0])
    grid = common_stations(n)
    return np.array([np.interp(grid, x, w) for w in np.atleast_2d(shapes)])


def mac_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC between every shape of ``a`` (rows) and of ``b`` (columns), in [0, 1]."""
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.atleast_2d(np.asarray(b, dtype=float))
    cross = a @ b.T
    norms = np.einsum("ij,ij->i", a, a)[:, None] * np.einsum("ij,ij->i", b, b)[None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        mac = np.where(norms > 0.0, cross**2 / norms, 0.0)
    return np.clip(mac, 0.0, 1.0)


@dataclass(frozen=True)
class Branches:
    """Tracked branches of one plane.

    Attributes
    ----------
    omega : ndarray, shape (points, branches) [rad/s]
        Frequency of each branch at each point (in the input order of points); NaN where
        the branch has no mode (a failed point, or the branch left the reported modes).
    mac : ndarray, shape (points, branches) [-]
        MAC of the match with the branch's previous shape (1 at its first point).
    mode : ndarray of int, shape (points, branches)
        Index (0-based, ascending omega) of the branch's mode at each point; -1 for none.
    """

    omega: np.ndarray
    mac: np.ndarray
    mode: np.ndarray

    @property
    def count(self) -> int:
        """Number of branches."""
        return self.omega.shape[1]


def track_branches(
    omegas: Sequence[np.ndarray | None],
    shapes: Sequence[np.ndarray | None],
    chain: Sequence[int] | None = None,
    mac_min: float = MAC_MIN,
) -> Branches:
    """Follow the branches of one plane through a sweep.

    Parameters
    ----------
    omegas : sequence of ndarray or None [rad/s]
        Per point, the plane's frequencies (ascending); None for a point without one.
    shapes : sequence of ndarray or None
        Per point, the shapes on common stations (:func:`on_common_stations`), one row
        per frequency.
    chain : sequence of int, optional
        The order of neighbouring points (default: the input order).
    mac_min : float
        Least MAC of a match.

    Returns
    -------
    Branches
        Indexed by the input order of points.
    """
    n_points = len(omegas)
    order = list(range(n_points)) if chain is None else list(chain)
    latest: list[np.ndarray] = []  # each branch's latest shape
    columns: list[dict[int, tuple[float, float, int]]] = []  # point -> (omega, mac, mode)
    for point in order:
        omega, shape = omegas[point], shapes[point]
        if omega is None or shape is None or len(omega) == 0:
            continue
        omega = np.asarray(omega, dtype=float)
        shape = np.atleast_2d(np.asarray(shape, dtype=float))
        matched: set[int] = set()
        if latest:
            mac = mac_matrix(np.array(latest), shape)
            rows, cols = linear_sum_assignment(-mac)
            for b, m in zip(rows, cols, strict=True):
                if mac[b, m] >= mac_min:
                    columns[b][point] = (float(omega[m]), float(mac[b, m]), int(m))
                    latest[b] = shape[m]
                    matched.add(int(m))
        for m in range(omega.size):  # new branches, by ascending omega
            if m not in matched:
                latest.append(shape[m])
                columns.append({point: (float(omega[m]), 1.0, m)})
    n_branches = len(columns)
    out_omega = np.full((n_points, n_branches), np.nan)
    out_mac = np.full((n_points, n_branches), np.nan)
    out_mode = np.full((n_points, n_branches), -1, dtype=int)
    for b, column in enumerate(columns):
        for point, (w, m_ac, m) in column.items():
            out_omega[point, b], out_mac[point, b], out_mode[point, b] = w, m_ac, m
    return Branches(out_omega, out_mac, out_mode)
