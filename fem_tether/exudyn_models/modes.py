"""Linearised transverse modes of a ``uniform`` case from Exudyn (:func:`linearized_modes`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from fem_tether.errors import SolveError
from fem_tether.exudyn_models.cable import build_uniform, cable_map, transverse_indices
from fem_tether.exudyn_models.engine import RIGID_BODY_THRESHOLD, Convention, Plane, quiet, settings
from fem_tether.exudyn_models.sectioned import build_sectioned
from fem_tether.model import Case


@dataclass(frozen=True)
class ExudynModes:
    """Linearised transverse modes of an Exudyn model, one plane.

    Parameters
    ----------
    plane : {"in_plane", "out_of_plane"}
    omega : ndarray [rad/s]
        Ascending natural frequencies; rigid-body modes are exactly 0.
    s : ndarray [m]
        Material coordinate of the nodes (unstretched).
    shapes : ndarray [m/m]
        ``shapes[k]``: transverse nodal displacement of mode k (real part for
        a gyroscopic system), normalised to max |w| = 1.
    elements : int
    dofs : int
        Transverse coordinates in the eigenproblem.
    gyroscopic : bool
        True when the state-space (quadratic) eigenproblem with the velocity
        matrix was solved.
    spectrum_top : float [rad/s]
        Largest frequency of the discrete problem: its conditioning
        (spectrum_top/omega_n)^2 sets the round-off of omega_n.
    """

    plane: str
    omega: np.ndarray
    s: np.ndarray
    shapes: np.ndarray
    elements: int
    dofs: int
    gyroscopic: bool
    spectrum_top: float = 0.0


def linearized_modes(
    case: Case,
    plane: Plane = "in_plane",
    *,
    elements: int | None = None,
    convention: Convention = "contract",
    dim: int | None = None,
    n_modes: int | None = None,
) -> ExudynModes:
    """Transverse modes of a ``uniform`` case from Exudyn's linearised system.

    ``mbs.ComputeLinearizedSystem`` gives M, K = -df/dq and D = -df/dq_t at the
    reference (equilibrium) state, with the initial ALE velocity c_0 for a
    fluid line (so D holds the gyroscopic terms 2 rho_F c). The transverse
    block of the plane is kept (by symmetry it decouples exactly from the
    axial one), the held coordinates are removed, and

    - without fluid: K v = omega^2 M v (``scipy.linalg.eigh``);
    - with fluid: the state-space problem [[0, I], [-K, -D]] z = lambda [[I, 0], [0, M]] z,
      omega = Im(lambda) > 0 (the quadratic, gyroscopic problem).

    Parameters
    ----------
    case : Case
        ``uniform`` tension, ``fixed`` or ``free``, optionally with fluid.
    plane : {"in_plane", "out_of_plane"}
        Out of plane uses the 3-D cable (``ObjectANCFCable``).
    elements : int, optional
        Default ``case.exudyn.elements``.
    convention : {"contract", "galerkin"}
        See :func:`cable_map`.
    dim : {2, 3}, optional
        Model dimension (default 2 in plane, 3 out of plane).
    n_modes : int, optional
        Default ``case.solver.modes``.

    Returns
    -------
    ExudynModes
    """
    elements = elements or case.exudyn.elements
    n_modes = n_modes or case.solver.modes
    if dim is None:
        dim = 2 if plane == "in_plane" else 3
    if not case.tether.uniform:  # sections, tapers, point masses: per-element data
        if convention != "contract" or case.fluid is not None:
            raise SolveError(
                "a non-uniform tether is modelled in the contract convention, without fluid"
            )
        model = build_sectioned(case, elements, dim)
    else:
        model = _build(case, convention, dim, elements)
    return _modes(case, model, plane, dim, elements, n_modes)


def _build(case: Case, convention: Convention, dim: int, elements: int):
    cmap = cable_map(case, convention)
    flow = None
    if case.fluid is not None:
        c0 = case.fluid.velocity

        def flow(t):  # noqa: ARG001
            return c0

    return build_uniform(case, cmap, elements, dim, flow=flow)


def _modes(case: Case, model, plane: Plane, dim: int, elements: int, n_modes: int) -> ExudynModes:
    with quiet():
        m, k, d = model.mbs.ComputeLinearizedSystem(settings())
    keep, positions = transverse_indices(model, plane)
    plane_comp = 1 if plane == "in_plane" else 2
    # twin nodes (point masses): the twin's slope is a coordinate of its own, its
    # position is the node's (the tie of the CoordinateConstraints, imposed by the
    # transformation q_full = P q)
    tied = {}
    for node, twin in model.twins.items():
        start, twin_start = model.mbs.GetNodeODE2Index(node), model.mbs.GetNodeODE2Index(twin)
        keep.append(twin_start + dim + plane_comp)
        tied[twin_start + plane_comp] = start + plane_comp
    all_nodes = list(model.nodes) + list(model.twins.values())
    others = [
        model.mbs.GetNodeODE2Index(node) + j
        for node in all_nodes
        for j in range(2 * dim)
        if j % dim != plane_comp
    ]
    rows = keep + list(tied)
    column = {g: i for i, g in enumerate(keep)}
    p = np.zeros((len(rows), len(keep)))
    for r, g in enumerate(rows):
        p[r, column[tied.get(g, g)]] = 1.0
    scale = max(np.abs(k[np.ix_(keep, keep)]).max(), 1.0)
    coupling = max(
        np.abs(k[np.ix_(rows, others)]).max(initial=0.0),
        np.abs(d[np.ix_(rows, others)]).max(initial=0.0),
    )
    if coupling > 1e-9 * scale:
        raise SolveError(
            f"transverse/axial coupling {coupling:.3g} in the linearised Exudyn "
            "model: the reference is not a straight equilibrium"
        )
    m = {"m": m, "k": k, "d": d}
    mm, kk, dd = (p.T @ m[x][np.ix_(rows, rows)] @ p for x in ("m", "k", "d"))
    gyroscopic = case.fluid is not None and np.abs(dd).max() > 0.0
    if gyroscopic:
        n = len(keep)
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-kk, -dd]])
        b = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), mm]])
        lam, vec = scipy.linalg.eig(a, b)
        order = np.argsort(np.abs(lam.imag))
        lam, vec = lam[order], vec[:n, order]
        if np.max(np.abs(lam.real)) > 1e-6 * np.max(np.abs(lam.imag)):
            raise SolveError(
                "Exudyn fluid line: eigenvalues with a real part (flutter or "
                "divergence) at the steady speed"
            )
        # rigid-body modes: lambda = 0 pairs (omega^2 below the contract's threshold,
        # relative to the largest reported omega^2, not to the discrete spectrum's top)
        # (at least two modes: a single reported rigid mode is not its own scale)
        reported = np.abs(lam[: 2 * max(n_modes, 2)]).max()
        zero = np.abs(lam) <= math.sqrt(RIGID_BODY_THRESHOLD) * reported
        pick = (lam.imag > 0.0) & ~zero
        omega_all = lam.imag[pick]
        vectors = vec[:, pick].T
        n_zero = int(np.count_nonzero(zero)) // 2
        omega_all = np.concatenate([np.zeros(n_zero), omega_all])
        top = float(np.max(np.abs(lam)))
        vectors = np.concatenate([np.zeros((n_zero, n), complex), vectors])
    else:
        kk = 0.5 * (kk + kk.T)
        w2, vec = scipy.linalg.eigh(kk, mm)
        # relative to the largest reported omega^2 (contract), not the spectrum's top
        # (at least two modes: a single reported rigid mode is not its own scale)
        w2[np.abs(w2) < RIGID_BODY_THRESHOLD * np.abs(w2[: max(n_modes, 2)]).max()] = 0.0
        if np.any(w2 < 0.0):
            raise SolveError(f"Exudyn model unstable: omega^2 = {w2.min():.4g} rad^2/s^2")
        omega_all = np.sqrt(w2)
        vectors = vec.T
        top = float(np.sqrt(np.max(w2)))
    omega = omega_all[:n_modes]
    shapes = []
    local = {g: i for i, g in enumerate(keep)}
    for v in vectors[:n_modes]:
        w = np.array([v[local[p]] if p in local else 0.0 for p in positions])
        w = (
            np.real(w * np.exp(-1j * np.angle(w[np.argmax(np.abs(w))])))
            if np.iscomplexobj(w)
            else w
        )
        peak = np.abs(w).max()
        shapes.append(w / peak if peak > 0 else w)
    return ExudynModes(
        plane,
        np.asarray(omega),
        model.s,
        np.asarray(shapes),
        len(model.nodes) - 1,
        len(keep),
        bool(gyroscopic),
        float(top),
    )
