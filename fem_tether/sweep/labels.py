"""Mode labels: plane, index n, node count of the shape, and kind of every reported mode.

The kinds (:data:`KINDS`):

- ``rigid``: omega listed as exactly 0 (the contract's rule), e.g. the in-plane swing of
  a free-tip rotating tether;
- ``libration``: omega > 0 with a straight shape (a rigid rotation or translation held
  by the body-force field or dead loads), e.g. the out-of-plane pendulum of a free-tip
  rotating tether, omega = Omega;
- ``string``: a flexible transverse mode (the shape bends);
- ``axial``: a mode whose motion is mostly along the tether (listed by models that
  couple axial and transverse motion; the FEM's per-plane transverse lists hold none).

Node count: sign changes of the shape between the ends, ignoring samples below
:data:`NODE_FLOOR` (the ends of a held string are zeros, not nodes). By Sturm's
oscillation theorem the n-th mode of a string (a Sturm-Liouville problem) has n - 1
nodes, which tests check.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

KINDS = ("rigid", "libration", "string", "axial")
#: Samples with |w| below this (shapes are normalised to max |w| = 1) are not counted as
#: a sign: the zeros at held ends and round-off near a node.
NODE_FLOOR = 1e-8
#: Largest deviation of a straight mode from its straight-line fit (max |w| = 1). A
#: flexible mode deviates by O(1); a rigid rotation of a stretched tether by O(max T/EA)
#: (its shape is the stretched position, sampled at unstretched stations).
STRAIGHT_TOLERANCE = 1e-3


@dataclass(frozen=True)
class ModeLabel:
    """The label of one mode.

    Attributes
    ----------
    plane : str
        ``in_plane`` or ``out_of_plane``.
    n : int
        Index in the plane's ascending list (1-based).
    nodes : int
        Interior sign changes of the shape.
    kind : str
        One of :data:`KINDS`.
    """

    plane: str
    n: int
    nodes: int
    kind: str

    def to_dict(self) -> dict:
        """The results.json form."""
        return {"plane": self.plane, "n": self.n, "nodes": self.nodes, "kind": self.kind}


def node_count(shape: np.ndarray, floor: float = NODE_FLOOR) -> int:
    """Interior sign changes of a sampled shape (max |w| = 1).

    Parameters
    ----------
    shape : ndarray [-]
    floor : float [-]
        Samples with |w| <= floor carry no sign.
    """
    w = np.asarray(shape, dtype=float)
    signs = np.sign(w[np.abs(w) > floor * max(float(np.max(np.abs(w))), 1e-300)])
    return int(np.count_nonzero(signs[1:] != signs[:-1]))


def is_straight(s: np.ndarray, shape: np.ndarray, tol: float = STRAIGHT_TOLERANCE) -> bool:
    """Whether a shape is a straight line to within ``tol`` of max |w|: its deviation from
    the chord through its end values (a straight line is its own chord)."""
    s = np.asarray(s, dtype=float)
    w = np.asarray(shape, dtype=float)
    chord = w[0] + (w[-1] - w[0]) * (s - s[0]) / (s[-1] - s[0])
    scale = max(float(np.max(np.abs(w))), 1e-300)
    return bool(np.max(np.abs(w - chord)) <= tol * scale)


def mode_kind(omega: float, s: np.ndarray, shape: np.ndarray) -> str:
    """``rigid`` (omega = 0), ``libration`` (straight shape, omega > 0) or ``string``."""
    if omega == 0.0:
        return "rigid"
    return "libration" if is_straight(s, shape) else "string"


def plane_labels(
    plane: str, omega: Sequence[float], s: np.ndarray, shapes: np.ndarray
) -> tuple[ModeLabel, ...]:
    """Labels of one plane's modes.

    Parameters
    ----------
    plane : str
    omega : sequence of float [rad/s]
        Ascending, as reported.
    s : ndarray [m]
        Stations of the shapes.
    shapes : ndarray, shape (modes, stations) [-]
    """
    return tuple(
        ModeLabel(plane, i + 1, node_count(shape), mode_kind(float(w), s, shape))
        for i, (w, shape) in enumerate(zip(omega, shapes, strict=True))
    )
