"""OpenSees model of the rotating bar: corotTruss elements with an InitStress tension.

An independent code for the benchmark (``benchmarks/run.py``), not a reference of the
FEM: it is judged against its own converged answer. The tether is a string of N
two-node ``corotTruss`` elements (area 1, ``Elastic`` E = EA) on the unstretched axis,
each prestressed by ``InitStressMaterial`` with the paper's inextensible tension at the
element midpoint, eq. (13): T(x) = M_E L Omega^2 + rho Omega^2 (L^2 - x^2)/2. Masses
are lumped (rho h per node, the tip mass M_E at the tip); root and tip are held. In
plane, the centrifugal softening -Omega^2 rho h of each interior node is a
``zeroLength`` spring of negative stiffness to a fixed node (contract: q = -Omega^2 in
plane, 0 out of plane); the Coriolis coupling is left out (as ``fem``). Second-order
accurate in h (linear elements, lumped mass).

``openseespy`` is optional. On Linux its wheel ships ``libblas.so.3`` but does not put it
on the loader path: :func:`load_opensees` loads it with ``RTLD_GLOBAL`` first.
"""

from __future__ import annotations

import ctypes
import importlib.util
import os

import numpy as np


def load_opensees():
    """The ``openseespy.opensees`` module, or None when openseespy is not installed."""
    spec = importlib.util.find_spec("openseespylinux")
    if spec is not None and spec.submodule_search_locations:
        blas = os.path.join(spec.submodule_search_locations[0], "lib", "libblas.so.3")
        if os.path.isfile(blas):
            ctypes.CDLL(blas, mode=ctypes.RTLD_GLOBAL)
    try:
        import openseespy.opensees as ops
    except (ImportError, RuntimeError):
        return None
    return ops


def rotating_bar_omega(
    ops,
    elements: int,
    plane: str,
    *,
    length: float,
    mass_per_length: float,
    axial_stiffness: float,
    spin_rate: float,
    end_mass: float,
    n_modes: int,
) -> np.ndarray:
    """Lowest ``n_modes`` transverse frequencies [rad/s] of one plane by OpenSees.

    Parameters
    ----------
    ops : module
        ``openseespy.opensees`` (:func:`load_opensees`).
    elements : int
    plane : {"in_plane", "out_of_plane"}
    length [m], mass_per_length [kg/m], axial_stiffness [N], spin_rate [rad/s],
    end_mass [kg] : float
    n_modes : int
    """
    n, h = int(elements), length / elements
    rho, om = mass_per_length, spin_rate
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 2)
    x = np.linspace(0.0, length, n + 1)
    for i, xi in enumerate(x):
        ops.node(i + 1, float(xi), 0.0)
        m = rho * h * (0.5 if i in (0, n) else 1.0) + (end_mass if i == n else 0.0)
        ops.mass(i + 1, m, m)
    ops.fix(1, 1, 1)
    ops.fix(n + 1, 1, 1)
    mid = 0.5 * (x[:-1] + x[1:])
    tension = end_mass * length * om**2 + rho * om**2 * (length**2 - mid**2) / 2.0
    base = n + 2  # material and element tags above the node tags
    for e in range(n):
        ops.uniaxialMaterial("Elastic", base + n + e, float(axial_stiffness))
        ops.uniaxialMaterial("InitStressMaterial", e + 1, base + n + e, float(tension[e]))
        ops.element("corotTruss", e + 1, e + 1, e + 2, 1.0, e + 1)
    if plane == "in_plane":
        offset = 3 * (n + 2)
        for i in range(1, n):
            ground = offset + i
            ops.node(ground, float(x[i]), 0.0)
            ops.fix(ground, 1, 1)
            ops.uniaxialMaterial("Elastic", offset + n + i, -(om**2) * rho * h)
            ops.element(
                "zeroLength", offset + n + i, ground, i + 1, "-mat", offset + n + i, "-dir", 2
            )
    ops.numberer("RCM")  # the ground nodes' tags are far from their cable nodes: keep the band
    values = np.asarray(ops.eigen(n_modes), dtype=float)
    ops.wipe()
    return np.sqrt(values)
