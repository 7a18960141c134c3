"""OpenSees model of the rotating bar: corotTruss elements with an InitStress tension.

An independent code for the benchmark (``benchmarks/run.py``), not a reference of the
FEM: it is judged against its own converged answer. The tether is a string of N
two-node ``corotTruss`` elements (area 1, ``Elastic`` E = EA) on the unstretched axis,
each prestressed by ``InitStressMaterial`` with the paper's inextensible tension at the
element midpoint, eq. (13): T(x) = M_E L Omega^2 + rho Omega^2 (L^2 - x^2)/2. Masses
are lumped (rho h per node, the tip mass M_E at the tip); root and tip are held. In
plane, the centrifugal softening -Omega^2 rho h of each interior node (contract: q =
-Omega^2 in plane, 0 out of plane) is a ``twoNodeLink`` of negative stiffness in the
transverse direction from the held root node to that node; the Coriolis coupling is
left out (as ``fem``). Second-order accurate in h (linear elements, lumped mass).

Why this form (the cost grew ~n^2.8 before, 125 s at 16384 elements): the softening was
a ``zeroLength`` spring to an extra *fixed ground node* per cable node, i.e. one ``fix``
(two SP constraints) per node. OpenSees 3.7 scans every existing SP constraint on each
``fix`` (``Domain::addSP_Constraint`` looks for a duplicate), so building them is
O(n^2), and the default ``Transformation`` constraint handler that ``eigen`` creates
searches the constrained-node list for every element (``ID::getLocation`` in
``TransformationConstraintHandler::handle``, a third to a half of a perf profile),
O(n^2) again. Now the model has only the 4 SP constraints of root and tip, and
``constraints("Plain")`` (the constraints are homogeneous single-point ones: Plain
handles them exactly) replaces the transformation handler: build and ``eigen`` are
linear in n (2.7 s CPU for both planes at 32768 elements, 5.7 s at 65536, loaded
machine). The link lies on the axis (local y = global Y) and the root does not move, so
it adds exactly the grounded spring's -Omega^2 rho h to the node's transverse diagonal
(the two models agree to 3e-15 at 1000 elements). The axial DOFs stay free: at the
straight configuration the corotTruss tangent, EA/l e_x e_x^T + N/l (I - e_x e_x^T),
does not couple them to the transverse ones and the lumped mass is diagonal, so they
change no transverse eigenvalue (fixing them gives the same values), and ARPACK's
shift-invert about 0 (``-genBandArpack``) does not see their large eigenvalues (~EA/(rho
h^2)); fixing them would cost n more SP constraints, the quadratic build again.

``openseespy`` is optional. On Linux its wheel ships ``libblas.so.3`` but does not put it
on the loader path: :func:`load_opensees` loads it with ``RTLD_GLOBAL`` first.
"""

from __future__ import annotations

import ctypes
import importlib.util
import os
import time
from dataclasses import dataclass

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


@dataclass(frozen=True)
class OpenSeesModes:
    """One plane's OpenSees frequencies and where its time went.

    Parameters
    ----------
    omega : ndarray [rad/s]
        Lowest transverse frequencies, ascending.
    build_s : float [s]
        Wall time of the model build through the Python API (nodes, masses, materials,
        elements, constraints).
    eigen_s : float [s]
        Wall time of ``ops.eigen`` (its own analysis set-up, assembly and ARPACK).
    """

    omega: np.ndarray
    build_s: float
    eigen_s: float


def rotating_bar_modes(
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
) -> OpenSeesModes:
    """Lowest ``n_modes`` transverse frequencies of one plane by OpenSees, timed.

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
    start = time.perf_counter()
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
            # centrifugal softening -Omega^2 rho h, from the held root (no ground node)
            ops.uniaxialMaterial("Elastic", offset + i, -(om**2) * rho * h)
            ops.element("twoNodeLink", offset + i, 1, i + 1, "-mat", offset + i, "-dir", 2)
    ops.constraints("Plain")  # homogeneous SPs only; Transformation is O(n * constrained)
    ops.numberer("RCM")
    built = time.perf_counter()
    values = np.asarray(ops.eigen("-genBandArpack", n_modes), dtype=float)
    done = time.perf_counter()
    ops.wipe()
    return OpenSeesModes(np.sqrt(values), built - start, done - built)
