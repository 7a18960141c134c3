"""Case -> FEM problem data: steps 1-2 of :mod:`fem_tether.fem.solve`.

The straight reference X(s) = X_0 + s e along ``direction_angle``, the body-force field of
the case and its supports (:func:`build_setup`), the mesh (:func:`default_mesh`, graded
towards a held end with a small tension), the Newton start from the inextensible
tension's strain (:func:`fem_problem`), and the read-out of the stretched equilibrium
(:func:`equilibrium_output`, :func:`check_tension`). The statics, the linearisation
and the eigenproblems are in :mod:`fem_tether.fem.solve` (dense) and
:mod:`fem_tether.fem.large` (sparse).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from fem_tether import loads
from fem_tether.errors import SlackTetherError, SolveError
from fem_tether.fem.basis import gauss_rule
from fem_tether.fem.bodyforce import CentrifugalField, NoBodyForce, OrbitalField
from fem_tether.fem.elements import strain_of
from fem_tether.fem.mesh import Mesh, graded_boundaries, mesh_from_boundaries, uniform_mesh
from fem_tether.fem.statics import CableModel, StaticSolution
from fem_tether.limits import DEFAULT_ORDER, DEFAULT_TOLERANCE, MAX_DENSE_NODES, MAX_NODES
from fem_tether.model import (
    Case,
    GravityGradientTension,
    RotatingTension,
    UniformTension,
)
from fem_tether.profile import axial_stiffness_at, compliance, mass_per_length_at

#: Stations at which mode shapes and the equilibrium are sampled.
STATIONS = 101


AXIAL, NORMAL, BINORMAL = 0, 1, 2


PLANES = {"in_plane": NORMAL, "out_of_plane": BINORMAL}


@dataclass(frozen=True)
class FemEquilibrium:
    """Stretched equilibrium found by the FEM statics.

    Parameters
    ----------
    s : ndarray, shape (n_s,) [m]
        Stations.
    tension : ndarray, shape (n_s,) [N]
        T = EA eps from the FEM displacement field.
    position : ndarray, shape (n_s, 3) [m]
        Global position x(s) = X(s) + u(s).
    axial_position : ndarray, shape (n_s,) [m]
        Distance along the axis e from the reference origin of the case (radius for
        rotating and orbiting cases, distance from the first end for uniform).
    tip_reaction : float [N]
        Largest transverse holding force at the tip during the statics (free tips: ~0,
        the check that removing the neutral rotation did not load the tether).
    """

    s: np.ndarray
    tension: np.ndarray
    position: np.ndarray
    axial_position: np.ndarray
    tip_reaction: float


@dataclass(frozen=True)
class FemSetup:
    """The FEM's view of a case's supports and field (see :func:`build_setup`).

    Parameters
    ----------
    model : CableModel
        Mesh, frame, field, held DOFs and dead loads of the statics.
    rate : float or None [rad/s]
        Spin or orbit rate (None: no body force).
    eigen_free : ndarray of bool, shape (n_nodes, 3)
        DOFs free in the eigenproblems: columns axial, normal, binormal.
    point_masses : tuple of (node, mass [kg])
        Point masses that take part in the transverse dynamics.
    """

    model: CableModel
    rate: float | None
    #: per node, eigen DOFs that are free: columns axial, normal, binormal
    eigen_free: np.ndarray
    #: point masses that take part in the transverse dynamics (node, mass)
    point_masses: tuple


def default_mesh(
    n_modes: int,
    order: int | None = None,
    wavenumber_factor: float = 1.0,
    tolerance: float = DEFAULT_TOLERANCE,
) -> tuple[int, int]:
    """Default (elements, order) for relative accuracy ``tolerance`` on the first
    ``n_modes`` frequencies (the a-priori estimate).

    Measured on the bundled cases (benchmarks/bench_modal.py, benchmarks/results/
    modal.txt): order 8 needs about 0.65 elements per requested mode for 1e-8 and
    0.75 per mode plus one reaches ~1e-12 (1.5e-10 at worst, the pulsating cases).
    The error of an order-p mesh of E elements falls as E^(-2p) (the eigenvalue
    error of C0 elements of degree p, measured: 1e-8 -> 1e-10 takes 5 -> 7 elements
    at p = 8), so the element count at ``tolerance`` is
    E = (0.75 waves + 1) (8/p) (1e-10 / tolerance)^(1/(2p)), which at the default 1e-10
    is the mesh the previous default used (unchanged results). ``wavenumber_factor``
    (>= 1): the largest wavenumber of mode n is this times n pi/L (a moving fluid,
    :func:`fluid_wavenumber_factor`); the mesh is sized for that many half-waves.
    The estimate is checked a-posteriori by :func:`fem_tether.fem.accuracy.solve_to_tolerance`.
    """
    p = DEFAULT_ORDER if order is None else int(order)
    waves = n_modes * max(float(wavenumber_factor), 1.0)
    factor = (DEFAULT_TOLERANCE / float(tolerance)) ** (1.0 / (2 * p))
    elements = int(np.ceil((0.75 * waves + 1.0) * DEFAULT_ORDER / p * factor))
    return max(elements, 2), p


def fluid_wavenumber_factor(case: Case) -> float:
    """1 + a/b of the modes of a string conveying fluid (a-priori, exact) [-].

    With P = p - rho_F c^2 (the effective tension) and m = rho_F + rho_T the exact mode n
    is w = e^(i a s) sin(b s), b = n pi/L, a = rho_F c omega/P (the two travelling waves
    k = (rho_F c omega +- omega sqrt(rho_F^2 c^2 + P m))/P), so it carries the wavenumbers
    b +- a with a/b = rho_F c / sqrt(rho_F^2 c^2 + P m): 0 at rest, -> 1 at the divergence
    speed (P -> 0), where the mesh needs twice the elements. 1 without a fluid.
    """
    fluid = case.fluid
    if fluid is None or fluid.velocity == 0.0:
        return 1.0
    dead = loads.ends(case.tension).dead_tension
    t = 0.0 if dead is None else float(dead)
    p = t / (1.0 + t / case.tether.axial_stiffness)
    rho_f, c = float(fluid.mass_per_length), float(fluid.velocity)
    effective = p - rho_f * c**2
    if effective <= 0.0:
        return 2.0  # at or beyond divergence: refused later by _fluid_terms
    mass = rho_f + case.tether.mass_per_length
    return 1.0 + rho_f * c / np.sqrt((rho_f * c) ** 2 + effective * mass)


def default_boundaries(case: Case, elements: int) -> np.ndarray:
    """Default element boundaries: uniform, refined geometrically towards a held end
    where the tension is small.

    Next to an end with a small tension T_e (held transversely, or free with a light end
    mass), the modes have a boundary layer of length l = T_e / |T'(end)| (rotating:
    l = M_E / rho): elements of sizes
    l, 2 l, 4 l, ... are added there (``graded_boundaries``), so a heavy tether on a
    light end mass keeps the default accuracy. Tension slopes from the inextensible
    closed forms (``fem_tether.tension.inextensible_tension``).
    """
    length = case.tether.length
    delta = 1e-3 * length
    ends = np.array([0.0, delta, length - delta, length])
    tension = _start_tension(case, ends, rate=None)
    layers = []
    # a free end with a small end mass has the same layer (the tension falls to M_E Omega^2
    # x there); a free end without mass (T = 0) has polynomial (Legendre) modes: none
    for t_end, slope in (
        (tension[0], (tension[1] - tension[0]) / delta),
        (tension[3], (tension[3] - tension[2]) / delta),
    ):
        layers.append(t_end / abs(slope) if slope != 0.0 and t_end > 0.0 else None)
    return graded_boundaries(length, elements, tuple(layers))


def _start_tension(case: Case, s: np.ndarray, rate: float | None) -> np.ndarray:
    """Tension [N] at ``s`` for the mesh grading and Newton's start: the inextensible
    closed form (``fem_tether.tension.inextensible_tension``), or for a model without one
    the stretched equilibrium of ``fem_tether.tension``."""
    from fem_tether.tension import equilibrium, inextensible_tension

    try:
        return np.asarray(
            inextensible_tension(case.tether, case.tension, s, rate=rate), dtype=float
        )
    except NotImplementedError:
        return np.asarray(equilibrium(case.tether, case.tension).tension_at(s), dtype=float)


def _aligned_boundaries(tether, elements: int) -> np.ndarray:
    """Element boundaries of a sectioned tether: at every section end and point mass (so
    the data jumps and the slope kinks sit on element boundaries and the order 2p is
    kept), ``elements`` shared out by wave travel time int sqrt(rho) ds (a heavy piece
    holds proportionally more half-waves of every mode at the same tension), at least
    one per piece."""
    from fem_tether.profile import breakpoints

    cuts = np.concatenate([[0.0], breakpoints(tether), [tether.length]])
    pieces = np.diff(cuts)
    # sqrt(rho) at each piece's two ends (inside it), averaged: the travel time per piece
    inside = 1e-9 * pieces
    root = 0.5 * (
        np.sqrt(mass_per_length_at(tether, cuts[:-1] + inside))
        + np.sqrt(mass_per_length_at(tether, cuts[1:] - inside))
    )
    travel = pieces * root
    counts = np.maximum(1, np.round(elements * travel / travel.sum()).astype(int))
    parts = [
        np.linspace(a, b, k + 1)[:-1] for a, b, k in zip(cuts[:-1], cuts[1:], counts, strict=True)
    ]
    return np.concatenate(parts + [[tether.length]])


def _interior_masses(tether, mesh: Mesh) -> tuple:
    """(node, mass) of the point masses along the line (each on an element boundary)."""
    out = []
    for pm in tether.point_masses:
        node = int(np.argmin(np.abs(mesh.nodes - pm.position)))
        if abs(mesh.nodes[node] - pm.position) > 1e-12 * tether.length:
            raise SolveError(f"point mass at s = {pm.position} m is not on a mesh node")
        out.append((node, float(pm.mass)))
    return tuple(out)


@lru_cache(maxsize=16)
def axis_frame(direction_angle: float) -> np.ndarray:
    """Local axes (e, n, b) as columns, e at ``direction_angle`` [rad] in the plane of
    rotation (built once per angle, read-only)."""
    c, s = np.cos(direction_angle), np.sin(direction_angle)
    frame = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    frame.flags.writeable = False
    return frame


def build_setup(case: Case, mesh: Mesh, frame: np.ndarray, rate: float | None = None) -> FemSetup:
    """``rate``: the orbit rate of a gravity-gradient case without ``orbit_rate`` (the
    whole-system equilibrium of ``fem_tether.tension``), computed there once."""
    tether, model = case.tether, case.tension
    n = mesh.n_nodes
    held = np.zeros((n, 3), dtype=bool)
    prescribed = np.zeros((n, 3))
    eigen_free = np.ones((n, 3), dtype=bool)
    e = frame[:, 0]
    point_masses: tuple = ()
    dead_loads: tuple = ()
    origin = np.zeros(3)
    equilibrium_rate, rate = rate, None
    held[0, :] = True  # root held in the statics (uniform free: removes rigid motion)
    # the one dispatch on the tension model in the FEM: its supports, end bodies and 3-D
    # field (fem_tether.fem.bodyforce); everything else follows from these
    match model:
        case UniformTension(value=t, boundary="fixed"):
            field = NoBodyForce()
            held[-1, :] = True
            # supports T int ds/EA apart (L T/EA for a uniform EA, bitwise as before)
            prescribed[-1, AXIAL] = (
                tether.length * float(t) / tether.axial_stiffness
                if tether.uniform
                else float(t) * compliance(tether)
            )
            eigen_free[[0, -1], :] = False
        case UniformTension(value=t, end_mass=mass):
            field = NoBodyForce()
            t, mass = float(t), float(mass)
            held[-1, NORMAL:] = True
            point_masses = ((0, mass), (n - 1, mass))
            dead_loads = ((0, -t * e), (n - 1, t * e))
            eigen_free[0, AXIAL] = False  # axial rigid translation (axial block unused)
        case RotatingTension(spin_rate=spin, end_mass=end_mass, boundary=boundary):
            rate = float(spin)
            field = CentrifugalField(rate)
            held[-1, NORMAL:] = True  # removes the neutral rigid swing of a free tip
            eigen_free[0, :] = False
            if end_mass > 0.0:
                point_masses = ((n - 1, float(end_mass)),)
            if boundary == "fixed":
                eigen_free[-1, NORMAL:] = False
        case GravityGradientTension(boundary="fixed"):
            from fem_tether.tension import rate as case_rate

            rate = (
                float(equilibrium_rate)
                if equilibrium_rate is not None and model.orbit_rate is None
                else case_rate(tether, model)
            )
            field = OrbitalField(float(model.gm), rate)
            origin = float(model.lower_radius) * e
            held[-1, NORMAL:] = True
            point_masses = ((n - 1, float(model.upper_mass)),)
            eigen_free[0, :] = False
            eigen_free[-1, NORMAL:] = False
        case GravityGradientTension():
            # both bodies free: the statics is that of the held ends at the equilibrium
            # rate (whose holding force and tip reaction vanish); the eigenproblem frees
            # both ends transversely, M_1 and M_2 lumped with their own load stiffness.
            # The axial DOF of the root stays held: the radial (bounce) and along-track
            # coupling of the free system's centre of mass is not in this model.
            from fem_tether.tension import rate as case_rate

            rate = (
                float(equilibrium_rate)
                if equilibrium_rate is not None
                else case_rate(tether, model)
            )
            field = OrbitalField(float(model.gm), rate)
            origin = float(model.lower_radius) * e
            held[-1, NORMAL:] = True
            point_masses = ((0, float(model.lower_mass)), (n - 1, float(model.upper_mass)))
            eigen_free[0, AXIAL] = False
        case _:
            raise SolveError(f"unknown tension model {type(model).__name__}")
    point_masses = point_masses + _interior_masses(tether, mesh)
    rho, ea = float(tether.mass_per_length), float(tether.axial_stiffness)
    if not tether.uniform:
        # rho(s), EA(s) at the Gauss points (element boundaries sit on the jumps)
        rho = mass_per_length_at(tether, mesh.quadrature_points)
        ea = axial_stiffness_at(tether, mesh.quadrature_points)
    cable = CableModel(
        mesh=mesh,
        frame=frame,
        origin=origin,
        axial_stiffness=ea,
        mass_per_length=rho,
        field=field,
        held=held,
        prescribed=prescribed,
        point_masses=point_masses,
        dead_loads=dead_loads,
    )
    return FemSetup(cable, rate, eigen_free, point_masses)


def initial_displacement(case: Case, mesh: Mesh, rate: float | None, stretched=None) -> np.ndarray:
    """Newton's start: local u with u(0) = 0 and u_axial from the analytic equilibrium.

    ``stretched`` (``fem_tether.tension.Equilibrium`` of a uniform tether, or the closed
    form of ``fem_tether.tension.stretched_start``): u_axial(s) = x(s) - x(0) - s of the
    stretched solution (the closed form's ``displacement_at``, else the spectral
    solution's interpolant), within round-off of the FEM's equilibrium, so Newton's
    method converges in one step (issue 14: 2 iterations before). Otherwise
    u_axial(s) = int_0^s T_inext / EA ds (the inextensible tension's strain; not
    tension-free).
    """
    if stretched is not None and case.tether.uniform and hasattr(stretched, "position_at"):
        u = np.zeros((mesh.n_nodes, 3))
        nodes = np.clip(mesh.nodes, 0.0, stretched.length)
        if hasattr(stretched, "displacement_at"):  # a closed form: u itself, full digits
            u[:, AXIAL] = stretched.displacement_at(nodes)
        else:
            # one interpolation of the spectral solution: the root (s = 0) and the nodes
            position = stretched.position_at(np.concatenate(([0.0], nodes)))
            u[:, AXIAL] = position[1:] - position[0] - nodes
        u[0, AXIAL] = 0.0
        return u
    xi, w = gauss_rule(8)
    left, right = mesh.nodes[:-1], mesh.nodes[1:]
    half = 0.5 * (right - left)
    points = (0.5 * (left + right))[:, None] + half[:, None] * xi[None, :]
    tension = _start_tension(case, points.ravel(), rate).reshape(points.shape)
    ea = (
        case.tether.axial_stiffness
        if case.tether.uniform
        else axial_stiffness_at(case.tether, points.ravel()).reshape(points.shape)
    )
    strain = tension / ea
    increments = half * (strain @ w)
    u = np.zeros((mesh.n_nodes, 3))
    u[1:, AXIAL] = np.cumsum(increments)
    return u


def equilibrium_output(
    setup: FemSetup,
    statics: StaticSolution,
    stations: np.ndarray,
    values: np.ndarray,
    slopes: np.ndarray,
    tether=None,
) -> FemEquilibrium:
    """``values``, ``slopes``: the mesh's interpolation matrices at ``stations``; the
    tension EA(s) strain with EA at the stations (``tether``'s profile; None: a uniform
    EA)."""
    model = setup.model
    ea = (
        model.axial_stiffness
        if tether is None or tether.uniform
        else axial_stiffness_at(tether, stations)
    )
    u = values @ statics.displacement
    strain, _ = strain_of(model.axis, slopes @ statics.displacement)
    position = model.reference_positions(stations) + u
    axial = np.linalg.norm(model.origin) + stations + (u @ model.axis)
    tip_reaction = float(np.max(np.abs(statics.reactions[-1, NORMAL:])))
    return FemEquilibrium(stations, ea * strain, position, axial, tip_reaction)


def check_tension(case: Case, statics: StaticSolution, mesh: Mesh) -> None:
    tension = statics.state.tension
    if np.all(tension > 0.0):
        return
    index = np.unravel_index(np.argmin(tension), tension.shape)
    s = float(mesh.quadrature_points[index])
    raise SlackTetherError(
        f"slack tether in the FEM statics: tension {tension[index]:.6g} N at s = {s:.6g} m "
        f"(must be positive except at a free end)",
        position=s,
        tension=float(tension[index]),
    )


@dataclass(frozen=True)
class FemProblem:
    """A case as FEM problem data: its mesh, supports and field, and Newton's start.

    Parameters
    ----------
    mesh : Mesh
    order : int
        Lagrange order of the elements.
    setup : FemSetup
    start : ndarray, shape (n_nodes, 3) [m]
        Newton's start for the stretched equilibrium (the inextensible tension's strain).
    sparse : bool
        Solve on sparse matrices (``fem_tether.fem.large``): above ``MAX_DENSE_NODES``
        nodes unless asked.
    """

    mesh: Mesh
    order: int
    setup: FemSetup
    start: np.ndarray
    sparse: bool


def fem_problem(
    case: Case,
    *,
    elements: int | None = None,
    order: int | None = None,
    n_modes: int | None = None,
    direction_angle: float = 0.0,
    sparse: bool | None = None,
    refine: int = 0,
) -> FemProblem:
    """Mesh, supports, field and Newton's start of ``case`` (step 1; the statics of step 2
    are solved by :func:`fem_tether.fem.solve.solve_modal`).

    Parameters are those of :func:`fem_tether.fem.solve.solve_modal` (``n_modes`` sizes
    the default mesh).

    Raises
    ------
    SolveError
        A mesh too large.
    SlackTetherError, ConvergenceError
    """
    n_modes = case.solver.modes if n_modes is None else int(n_modes)
    order = case.solver.order if order is None else order
    elements = case.solver.elements if elements is None else elements
    default_elements, order = default_mesh(
        n_modes,
        order,
        fluid_wavenumber_factor(case),
        getattr(case.solver, "tolerance", DEFAULT_TOLERANCE),
    )
    default_elements += int(refine)
    graded = elements is None
    elements = default_elements if elements is None else int(elements)
    nodes = elements * order + 1
    if nodes > MAX_NODES:
        raise SolveError(
            f"mesh of {elements} elements of order {order} has {nodes} nodes; the cable "
            f"FEM handles at most {MAX_NODES} (use fewer elements of a higher "
            f"order: order 8 reaches 1e-8 with about 0.65 elements per mode)"
        )
    sparse = nodes > MAX_DENSE_NODES if sparse is None else bool(sparse)
    if not case.tether.uniform:
        mesh = mesh_from_boundaries(_aligned_boundaries(case.tether, elements), order)
    elif default_elements == elements and graded:
        mesh = mesh_from_boundaries(default_boundaries(case, elements), order)
    else:
        mesh = uniform_mesh(case.tether.length, elements, order)
    frame = axis_frame(direction_angle)
    # existence first: the integrated equilibrium (fem_tether.tension) says why there is
    # none (slack, or a spin beyond the static limit) in the physics' words, where the FEM
    # statics would only report a negative tension or a failing Newton iteration
    # (the closed form where one exists, a rotating tether: microseconds; issue 14)
    from fem_tether.tension import stretched_start

    reference = stretched_start(case.tether, case.tension)
    setup = build_setup(case, mesh, frame, reference.rate)
    u0 = initial_displacement(case, mesh, setup.rate, reference)
    return FemProblem(mesh, order, setup, u0, sparse)
