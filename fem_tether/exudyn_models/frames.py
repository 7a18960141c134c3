"""Modes of rotating and orbiting tethers in their turning frame (Exudyn cables plus the
frame's body forces as one consistent ``ObjectGenericODE2``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from fem_tether.errors import ConvergenceError, SolveError
from fem_tether.exudyn_models.engine import (
    RIGID_BODY_THRESHOLD,
    hermite_density_correction,
    hermite_element_mass,
    quiet,
    settings,
)
from fem_tether.exudyn_models.sectioned import tie_twin
from fem_tether.model import Case, Tether


def _scalar_hermite_mass(elements: int, length: float, mass_per_length: float) -> np.ndarray:
    """Assembled consistent mass of one scalar Hermite field (dofs w_i, w'_i per node)."""
    le = length / elements
    h = hermite_element_mass(le, mass_per_length)
    m = np.zeros((2 * elements + 2, 2 * elements + 2))
    for i in range(elements):
        m[2 * i : 2 * i + 4, 2 * i : 2 * i + 4] += h
    return m


@dataclass(frozen=True)
class RotatingFrameModes:
    """Modes of a rotating tether from Exudyn's linearised system in the rotating frame.

    Parameters
    ----------
    in_plane, out_of_plane : ndarray [rad/s]
        Transverse frequencies without Coriolis coupling (as the contract's ``fem``).
    in_plane_coriolis : ndarray [rad/s]
        Low transverse frequencies of the in-plane problem with Coriolis coupling (axial
        and transverse coordinates, state-space solve): the modes whose kinetic energy
        is mostly transverse, as the FEM's ``fem_coriolis``.
    elements : int
    static_iterations_residual : float [m]
        Largest coordinate change of Exudyn's static solve from the continuum
        equilibrium (orbit frame; 0 where not recorded).
    coriolis_axial : ndarray [rad/s]
        The modes of the Coriolis-coupled problem whose kinetic energy is mostly axial
        (e.g. the tip mass bouncing on the tether's axial stiffness), ascending: every
        one below the highest reported transverse mode (possibly none).
    axial : ndarray [rad/s]
        The axial modes without Coriolis coupling (the axial block alone), as many as
        ``coriolis_axial``, at least the lowest.
    spectrum_top : dict of str to float [rad/s]
        Largest frequency of each discrete problem (``in_plane``, ``out_of_plane``,
        ``in_plane_coriolis``, ``axial``): its conditioning (top/omega_n)^2 sets the
        round-off of omega_n.
    """

    in_plane: np.ndarray
    out_of_plane: np.ndarray
    in_plane_coriolis: np.ndarray
    elements: int
    static_iterations_residual: float
    coriolis_axial: np.ndarray = field(default_factory=lambda: np.zeros(0))
    axial: np.ndarray = field(default_factory=lambda: np.zeros(0))
    spectrum_top: dict = field(default_factory=dict)


def rotating_frame_modes(
    case: Case, *, elements: int | None = None, n_modes: int | None = None
) -> RotatingFrameModes:
    """Linearised modes of a ``rotating`` case with Exudyn ANCF cables in the rotating frame.

    Exudyn has no rotating frame for cables, but the rotating-frame body forces of a
    spin Omega about z are linear: the centrifugal force Omega^2 rho (X, Y) and the
    Coriolis force -2 Omega rho e_z x v. Their consistent (Hermite) generalised forces
    are exactly Omega^2 M_xy (q_ref + q) and a skew velocity matrix, added by one
    ``ObjectGenericODE2`` (stiffness -Omega^2 M_xy, force Omega^2 M_xy q_ref, damping
    matrix the Coriolis term); the end mass M_E adds its share at the tip node. Cable
    mass, tension (geometric) stiffness and statics are Exudyn's. The equilibrium is
    found by Exudyn's static solver from the exact continuum equilibrium
    (``exact.rotating_stretched_equilibrium``), then ``ComputeLinearizedSystem``.

    Parameters
    ----------
    case : Case
        ``tension.model == "rotating"``.
    elements : int, optional
        Default: at least 8 per reported mode (measured: 6 modes within 1e-6 of the
        FEM at 36 elements except the free tip without end mass, 1.3e-6).
    n_modes : int, optional
        Default ``case.solver.modes``.

    Returns
    -------
    RotatingFrameModes
    """
    from fem_tether import exact

    model = case.tension
    tether = case.tether
    n_modes, elements = _mesh_size(case, elements, n_modes)
    if not tether.uniform:
        return _rotating_sectioned(case, elements, n_modes)
    length, om = tether.length, model.spin_rate
    s = np.linspace(0.0, length, elements + 1)
    eq = exact.rotating_stretched_equilibrium(
        s, length, tether.mass_per_length, tether.axial_stiffness, om, model.end_mass
    )
    scalar = _scalar_hermite_mass(elements, length, tether.mass_per_length)
    scalar[-2, -2] += model.end_mass  # the tip mass point (position dof of the last node)
    q_start = _axial_coordinates(eq.position - s, eq.tension / tether.axial_stiffness)
    # residual floor: round-off of the axial forces ~ EA * 1e-16 per unit strain
    tolerance = max(1e-9 * float(np.max(eq.tension)), 1e-12 * tether.axial_stiffness)
    return _spinning_frame_modes(case, elements, n_modes, s, scalar, q_start, tolerance)


def _mesh_size(case: Case, elements: int | None, n_modes: int | None) -> tuple[int, int]:
    """(modes reported, elements) of a frame model: by default the case's
    ``solver.modes`` and at least 8 elements per reported mode (``exudyn.elements`` if
    more)."""
    n_modes = n_modes or case.solver.modes
    return n_modes, elements or max(case.exudyn.elements, 8 * n_modes)


def _spinning_frame_modes(
    case: Case,
    elements: int,
    n_modes: int,
    node_s: np.ndarray,
    scalar_mass: np.ndarray,
    q_start: np.ndarray,
    absolute_tolerance: float,
    sectioned=None,
) -> RotatingFrameModes:
    """:func:`_frame_modes` of a tether spinning at Omega about z, in the rotating frame.

    The centrifugal force on every cable coordinate (6 per node: position, slope) is
    linear, Omega^2 M_xy (q_ref + q) [N], with M_xy the consistent mass ``scalar_mass``
    [kg] on the x and y components and q_ref the reference line (X = s at the nodes
    ``node_s`` [m], slope (1, 0, 0)): stiffness -Omega^2 M_xy [N/m], constant force
    Omega^2 M_xy q_ref [N]. ``q_start`` [m, -]: the static solve's start;
    ``absolute_tolerance`` [N]: its residual floor; ``sectioned``: the non-uniform
    line's data (:func:`_frame_modes`).
    """
    model = case.tension
    om = model.spin_rate
    m_xy = _on_components((scalar_mass, scalar_mass), node_s.size)
    q_ref = _axial_coordinates(node_s, 1.0)
    return _frame_modes(
        case.tether,
        elements,
        q_start,
        tip_fixed=model.boundary == "fixed",
        tip_mass=model.end_mass,
        scalar_mass=scalar_mass,
        spin_rate=om,
        stiffness=-(om**2) * m_xy,
        force=om**2 * m_xy @ q_ref,
        absolute_tolerance=absolute_tolerance,
        what="rotating",
        n_modes=n_modes,
        moved_from=None,
        sectioned=sectioned,
    )


def _on_components(blocks, nodes: int) -> np.ndarray:
    """A frame-model matrix over every cable coordinate (6 per node) with one scalar
    Hermite matrix per component: ``blocks[k]`` (dofs w_i, w'_i of the ``nodes`` nodes)
    on component k = 0, 1, 2 (x, y, z) of the positions and slopes, zero elsewhere."""
    size = 6 * nodes
    idx = _frame_index(nodes - 1)
    out = np.zeros((size, size))
    for k, block in enumerate(blocks):
        out[np.ix_(idx + k, idx + k)] = block
    return out


def _axial_coordinates(position, slope) -> np.ndarray:
    """A frame-model coordinate vector with only x components: each node's x position
    ``position`` [m] and x slope ``slope`` [-] (a scalar: the same at every node)."""
    position = np.asarray(position)
    idx = _frame_index(position.size - 1)
    q = np.zeros(6 * position.size)
    q[idx[0::2]] = position
    q[idx[1::2]] = slope
    return q


@dataclass(frozen=True)
class _Layout:
    """Nodes of a non-uniform frame model: the element boundaries ``s`` [m] (primary
    nodes 0..n), then one twin per point mass (``twins``: primary index -> node-list
    index), whose position is tied to its primary's and whose slope is its own (the line
    may kink at a point mass). ``connect[e]`` = (left, right) node-list indices."""

    s: np.ndarray
    twins: dict
    connect: tuple

    @property
    def size(self) -> int:
        return self.s.size + len(self.twins)

    def node_s(self) -> np.ndarray:
        """s [m] of every node of the list (a twin: its primary's)."""
        extra = [self.s[i] for i in self.twins]
        return np.concatenate([self.s, np.asarray(extra, float)])


def _sectioned_layout(tether: Tether, elements: int) -> _Layout:
    from fem_tether.fem.setup import _aligned_boundaries

    s = _aligned_boundaries(tether, elements)
    from fem_tether.exudyn_models.sectioned import kinks

    twins = {}
    for pm in tether.point_masses:
        i = int(np.argmin(np.abs(s - pm.position)))
        if abs(s[i] - pm.position) > 1e-12 * tether.length:
            raise SolveError(f"point mass at s = {pm.position} m is not on a mesh node")
        if kinks(tether, float(pm.position)):  # a string kinks there, a beam does not
            twins[i] = s.size + len(twins)
    connect = tuple((twins.get(e, e), e + 1) for e in range(s.size - 1))
    return _Layout(s, twins, connect)


@dataclass(frozen=True)
class _SectionedLine:
    """The cable data of a non-uniform turning-frame model (or of the inertial-frame
    spinning one): the :class:`_Layout`; per element the mass per length ``rho``
    [kg/m], axial stiffness ``ea`` [N] and bending stiffness ``ei`` [N m^2] at its
    midpoint (the cables' uniform data; the tapers' remainder is a correction mass);
    ``masses``: primary node index -> point mass [kg], the tip mass included."""

    layout: _Layout
    rho: np.ndarray
    ea: np.ndarray
    ei: np.ndarray
    masses: dict

    @property
    def cables(self) -> tuple:
        """(length [m], rho [kg/m], EI [N m^2], EA [N]) of each element."""
        s = self.layout.s
        return tuple(
            (float(s[e + 1] - s[e]), float(self.rho[e]), float(self.ei[e]), float(self.ea[e]))
            for e in range(s.size - 1)
        )


def _sectioned_line(tether: Tether, elements: int, tip_mass: float) -> _SectionedLine:
    """:class:`_SectionedLine` of a tether with sections, tapers or point masses on the
    FEM's aligned mesh of about ``elements`` elements, ``tip_mass`` [kg] on the last
    node (none if 0)."""
    from fem_tether.profile import axial_stiffness_at, bending_stiffness_at, mass_per_length_at

    layout = _sectioned_layout(tether, elements)
    s = layout.s
    mid = 0.5 * (s[:-1] + s[1:])
    rho = mass_per_length_at(tether, mid)
    ea = axial_stiffness_at(tether, mid)
    ei = bending_stiffness_at(tether, mid)
    masses = {int(np.argmin(np.abs(s - pm.position))): float(pm.mass) for pm in tether.point_masses}
    if tip_mass > 0.0:
        masses[s.size - 1] = masses.get(s.size - 1, 0.0) + float(tip_mass)
    return _SectionedLine(layout, rho, ea, ei, masses)


def _node_strain(tether: Tether, layout: _Layout, eq) -> np.ndarray:
    """Axial strain T/EA [-] of the stretched equilibrium ``eq`` (``tension_at``) at each
    node of the layout, on the node's side of a point mass, where the tension jumps: a
    primary node takes the value just left of its s (the element on its left), a twin
    the value just right of it, the root its own."""
    from fem_tether.profile import axial_stiffness_at

    s = layout.s
    tiny = 1e-9 * tether.length
    side = np.concatenate(
        [
            np.clip(s - tiny, 0.0, tether.length),
            np.clip(layout.node_s()[s.size :] + tiny, 0.0, tether.length),
        ]
    )
    side[0] = 0.0
    return eq.tension_at(side) / axial_stiffness_at(tether, side)


def _layout_mass(
    layout: _Layout, tether: Tether, rho: np.ndarray, masses: dict
) -> tuple[np.ndarray, np.ndarray]:
    """Consistent scalar Hermite mass over the layout's nodes (dofs 2 j + d): (the whole,
    the taper's correction). The cables carry the element means rho[e]; the correction
    is the within-element remainder rho(s) - rho[e]
    (:func:`~fem_tether.exudyn_models.engine.hermite_density_correction`); ``masses``:
    node-list index -> point mass [kg]."""
    from fem_tether.profile import mass_per_length_at

    m = np.zeros((2 * layout.size, 2 * layout.size))
    correction = np.zeros_like(m)
    for e, (left, right) in enumerate(layout.connect):
        a, le = float(layout.s[e]), float(layout.s[e + 1] - layout.s[e])
        h = hermite_element_mass(le, float(rho[e]))
        c = hermite_density_correction(
            le, lambda xi, a=a, le=le, r=float(rho[e]): mass_per_length_at(tether, a + xi * le) - r
        )
        dofs = [2 * left, 2 * left + 1, 2 * right, 2 * right + 1]
        m[np.ix_(dofs, dofs)] += h + c
        correction[np.ix_(dofs, dofs)] += c
    for j, mass in masses.items():
        m[2 * j, 2 * j] += mass
    return m, correction


def _rotating_sectioned(case: Case, elements: int, n_modes: int) -> RotatingFrameModes:
    """:func:`rotating_frame_modes` of a tether with sections, tapers or point masses.

    Per-element data (rho the element's mean, EA at its midpoint), element ends at every
    section end and point mass (the FEM's aligned mesh), each point mass an
    ``ObjectMassPoint`` on a node doubled so that the line may kink there (the twin's
    position tied by ``CoordinateConstraint`` s); the centrifugal and Coriolis forces of
    the same mass distribution (point masses included) through the ``ObjectGenericODE2``.
    The static solve starts from the piecewise equilibrium of
    :func:`fem_tether.tension.equilibrium`.
    """
    from fem_tether.tension import equilibrium

    model, tether = case.tension, case.tether
    line = _sectioned_line(tether, elements, model.end_mass)
    layout = line.layout
    scalar, correction = _layout_mass(layout, tether, line.rho, line.masses)
    eq = equilibrium(tether, model)
    node_s = layout.node_s()
    q_start = _axial_coordinates(eq.position_at(node_s) - node_s, _node_strain(tether, layout, eq))
    # residual floor: round-off of the axial forces, ~1e-11 EA on km-long coordinates
    # (1e-12 EA stalled at 96 elements on a 20 km tether)
    tolerance = max(1e-9 * float(np.max(eq.tension_at(layout.s))), 1e-10 * float(np.max(line.ea)))
    return _spinning_frame_modes(
        case, elements, n_modes, node_s, scalar, q_start, tolerance, (line, correction)
    )


def _hermite(xi: np.ndarray, le: float) -> np.ndarray:
    """Cubic Hermite shape functions (w0, w0', w1, w1') at xi in [0, 1]; shape (4, n)."""
    return np.array(
        [
            1 - 3 * xi**2 + 2 * xi**3,
            le * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3,
            le * (-(xi**2) + xi**3),
        ]
    )


def orbit_frame_modes(
    case: Case, *, elements: int | None = None, n_modes: int | None = None, quadrature: int = 8
) -> RotatingFrameModes:
    """Linearised modes of a ``gravity_gradient`` case, Exudyn cables in the orbit frame.

    The orbit frame turns at Omega about z with the local vertical along x (origin at
    the Earth's centre, the tether from r_1 up). Per unit mass the body force is
    b(R) = -GM R/|R|^3 + Omega^2 (R_x, R_y, 0), and the Coriolis force
    -2 Omega e_z x v. Exudyn's cable loads cannot depend on position, so the body force
    enters through one ``ObjectGenericODE2`` as its first-order expansion about the
    stretched equilibrium r_eq(s) (``fem_tether.tension.equilibrium``): the consistent
    generalised force f(q_eq) and stiffness -dF/dq = -int S^T rho db/dR S ds (Gauss
    quadrature per element; db/dR = diag(2 GM/r^3 + Omega^2, Omega^2 - GM/r^3, -GM/r^3)
    on the vertical), the end mass M_2 lumped at the top node. This is exact for the
    eigenproblem (which needs only f and its derivative at the equilibrium), not for
    large motions. Cable mass, tension stiffness and statics are Exudyn's; the static
    solve starts from r_eq and finds the discrete equilibrium of that field.

    Parameters
    ----------
    case : Case
        ``tension.model == "gravity_gradient"`` (``fixed``: both ends held
        transversely, M_1 held at r_1, M_2 in radial equilibrium).
    elements : int, optional
        Default: at least 8 per reported mode.
    n_modes : int, optional
    quadrature : int
        Gauss points per element.

    Returns
    -------
    RotatingFrameModes
    """
    from fem_tether.tension import equilibrium

    model = case.tension
    tether = case.tether
    n_modes, elements = _mesh_size(case, elements, n_modes)
    eq = equilibrium(tether, model)
    if not tether.uniform:
        return _orbit_sectioned(case, eq, elements, n_modes, quadrature)
    om, gm, r1 = float(eq.rate), model.gm, model.lower_radius
    length, rho, ea = tether.length, tether.mass_per_length, tether.axial_stiffness
    s = np.linspace(0.0, length, elements + 1)
    r_nodes = eq.position_at(s)
    t_nodes = eq.tension_at(s)
    le = length / elements
    # consistent body-force data along the line: c_k(s) = db_k/dR_k and b_x(s)
    gx, gw = np.polynomial.legendre.leggauss(quadrature)
    xi, wq = 0.5 * (gx + 1.0), 0.5 * gw * le
    n_scalar = 2 * elements + 2
    force_x = np.zeros(n_scalar)
    stiff = [np.zeros((n_scalar, n_scalar)) for _ in range(3)]
    for i in range(elements):
        sq = s[i] + xi * le
        coeffs, bx = _orbit_field(eq.position_at(sq), gm, om)
        shape = _hermite(xi, le)
        sl = slice(2 * i, 2 * i + 4)
        force_x[sl] += shape @ (wq * rho * bx)
        for k in range(3):
            stiff[k][sl, sl] += (shape * (wq * rho * coeffs[k])) @ shape.T
    coeffs, bx = _orbit_field(r_nodes[-1], gm, om)
    force_x[-2] += model.upper_mass * bx
    for k, c in enumerate(coeffs):
        stiff[k][-2, -2] += model.upper_mass * c
    scalar_mass = _scalar_hermite_mass(elements, length, rho)
    scalar_mass[-2, -2] += model.upper_mass
    # displacement coordinates q (reference: straight line X = s from r_1, slope (1,0,0))
    q_eq = _axial_coordinates(r_nodes - r1 - s, t_nodes / ea)
    # round-off floor of the residual: ~5e-12 EA here (tens of km of coordinates)
    tolerance = max(1e-9 * float(np.max(t_nodes)), 1e-10 * ea)
    return _orbiting_frame_modes(
        case, elements, n_modes, om, stiff, force_x, q_eq, scalar_mass, tolerance
    )


def _orbit_field(r, gm: float, om: float):
    """The orbit frame's body force per unit mass on the local vertical at radius ``r``
    [m]: its gradient (db_x/dR_x, db_y/dR_y, db_z/dR_z) = (2 GM/r^3 + Omega^2,
    Omega^2 - GM/r^3, -GM/r^3) [1/s^2] and its radial part b_x = -GM/r^2 + Omega^2 r
    [m/s^2] (``gm`` [m^3/s^2], ``om`` the orbit rate [rad/s])."""
    g3 = gm / r**3
    return (2.0 * g3 + om**2, om**2 - g3, -g3), -gm / r**2 + om**2 * r


def _orbiting_frame_modes(
    case: Case,
    elements: int,
    n_modes: int,
    om: float,
    stiff,
    force_x: np.ndarray,
    q_eq: np.ndarray,
    scalar_mass: np.ndarray,
    absolute_tolerance: float,
    sectioned=None,
) -> RotatingFrameModes:
    """:func:`_frame_modes` of a gravity-gradient tether in the orbit frame (rate ``om``
    [rad/s]), from the body force's expansion about the equilibrium ``q_eq`` [m, -]:
    ``stiff[k]`` [N/m] the scalar Hermite matrix of its gradient on component k,
    ``force_x`` [N] its consistent radial force. F(q) = f(q_eq) + J (q - q_eq):
    stiffness -J, constant force f(q_eq) - J q_eq; the static solve starts at q_eq and
    records its distance from it."""
    model = case.tension
    jac = _on_components(stiff, q_eq.size // 6)
    f_eq = np.zeros(q_eq.size)
    f_eq[_frame_index(q_eq.size // 6 - 1)] = force_x
    return _frame_modes(
        case.tether,
        elements,
        q_eq,
        tip_fixed=True,
        tip_mass=model.upper_mass,
        scalar_mass=scalar_mass,
        spin_rate=om,
        stiffness=-jac,
        force=f_eq - jac @ q_eq,
        absolute_tolerance=absolute_tolerance,
        what="orbiting",
        n_modes=n_modes,
        moved_from=q_eq,
        sectioned=sectioned,
    )


def _orbit_sectioned(case: Case, eq, elements: int, n_modes: int, quadrature: int):
    """:func:`orbit_frame_modes` of a tether with sections, tapers or point masses.

    The layout of :func:`_rotating_sectioned` (aligned elements, per-element cable data,
    twins at a string's point masses, the tapers' correction mass); the body-force
    expansion of :func:`orbit_frame_modes` with the exact rho(s) at the Gauss points, and
    each point mass (and M_2 at the top) its own force m b(r) and stiffness m db/dR at its
    node; the static solve starts from the piecewise equilibrium.
    """
    from fem_tether.profile import mass_per_length_at

    model, tether = case.tension, case.tether
    om, gm, r1 = float(eq.rate), model.gm, model.lower_radius
    line = _sectioned_line(tether, elements, model.upper_mass)
    layout, masses = line.layout, line.masses
    s = layout.s
    scalar_mass, correction = _layout_mass(layout, tether, line.rho, masses)
    n_scalar = 2 * layout.size
    gx, gw = np.polynomial.legendre.leggauss(quadrature)
    xi = 0.5 * (gx + 1.0)
    force_x = np.zeros(n_scalar)
    stiff = [np.zeros((n_scalar, n_scalar)) for _ in range(3)]
    for e, (left, right) in enumerate(layout.connect):
        le = float(s[e + 1] - s[e])
        sq = s[e] + xi * le
        wq = 0.5 * gw * le * mass_per_length_at(tether, sq)
        coeffs, bx = _orbit_field(eq.position_at(sq), gm, om)
        shape = _hermite(xi, le)
        dofs = [2 * left, 2 * left + 1, 2 * right, 2 * right + 1]
        force_x[dofs] += shape @ (wq * bx)
        for k in range(3):
            stiff[k][np.ix_(dofs, dofs)] += (shape * (wq * coeffs[k])) @ shape.T
    for j, mass in masses.items():
        coeffs, bx = _orbit_field(float(eq.position_at(s[j])), gm, om)
        force_x[2 * j] += mass * bx
        for k in range(3):
            stiff[k][2 * j, 2 * j] += mass * coeffs[k]
    node_s = layout.node_s()
    q_eq = _axial_coordinates(
        eq.position_at(node_s) - r1 - node_s, _node_strain(tether, layout, eq)
    )
    tolerance = max(1e-9 * float(np.max(eq.tension_at(s))), 1e-10 * float(np.max(line.ea)))
    return _orbiting_frame_modes(
        case,
        elements,
        n_modes,
        om,
        stiff,
        force_x,
        q_eq,
        scalar_mass,
        tolerance,
        (line, correction),
    )


def _frame_index(elements: int) -> np.ndarray:
    """Exudyn x-index of each scalar Hermite dof of the frame models.

    Scalar dof a = 2 i + d (node i, d = 0 position, 1 slope) -> Exudyn index 6 i + 3 d;
    add k = 0, 1, 2 for the x, y, z component.
    """
    return np.array([6 * (a // 2) + 3 * (a % 2) for a in range(2 * elements + 2)])


def add_cables(mbs, nodes, connect, cables) -> None:
    """One 3-D ANCF cable (``ObjectANCFCable``) per element.

    Parameters
    ----------
    mbs : exudyn MainSystem
    nodes : sequence of int
        Exudyn node numbers of the node list.
    connect : sequence of (int, int)
        Each element's (left, right) node-list indices.
    cables : sequence of (float, float, float, float)
        Each element's (length [m], mass per length [kg/m], EI [N m^2], EA [N]).
    """
    from exudyn.itemInterface import ObjectANCFCable

    for (left, right), (le, rho_e, ei_e, ea_e) in zip(connect, cables, strict=True):
        mbs.AddObject(
            ObjectANCFCable(
                length=le,
                massPerLength=rho_e,
                bendingStiffness=ei_e,
                axialStiffness=ea_e,
                nodeNumbers=[nodes[left], nodes[right]],
            )
        )


def _frame_modes(
    tether: Tether,
    elements: int,
    q_start: np.ndarray,
    *,
    tip_fixed: bool,
    tip_mass: float,
    scalar_mass: np.ndarray,
    spin_rate: float,
    stiffness: np.ndarray,
    force: np.ndarray,
    absolute_tolerance: float,
    what: str,
    n_modes: int,
    moved_from: np.ndarray | None,
    sectioned=None,
) -> RotatingFrameModes:
    """Exudyn cables in a turning frame: static equilibrium, linearised modes.

    Shared by :func:`rotating_frame_modes` and :func:`orbit_frame_modes`. The cables lie
    along X = s in [0, L] (``elements`` equal ones, reference slope (1, 0, 0)) and start at
    the displacement coordinates ``q_start``; the root node is held, the tip transversely
    when ``tip_fixed``; a point mass ``tip_mass`` [kg] sits on the tip if > 0. The frame's
    body forces enter through one ``ObjectGenericODE2``: ``stiffness`` [N/m], ``force``
    [N] and the Coriolis damping matrix of the consistent mass ``scalar_mass`` (one scalar
    Hermite field, tip mass included) at ``spin_rate`` [rad/s]. ``moved_from`` gives the
    recorded distance of the static solution from it (0 when None). ``sectioned``: a
    non-uniform line, (:class:`_SectionedLine`, the tapers' correction mass over the
    layout's scalar dofs [kg]); its layout's nodes replace the equal elements.
    """
    import exudyn as exu
    from exudyn.itemInterface import (
        CoordinateConstraint,
        MarkerNodeCoordinate,
        NodePointGround,
        NodePointSlope1,
        ObjectGenericODE2,
        ObjectMassPoint,
    )

    length = tether.length
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    ties = {}
    if sectioned is None:
        s = np.linspace(0.0, length, elements + 1)
        le = length / elements
        node_s = s
        connect = [(i, i + 1) for i in range(elements)]
        cables = [
            (le, tether.mass_per_length, tether.bending_stiffness, tether.axial_stiffness)
        ] * elements
        point_masses = {elements: tip_mass} if tip_mass > 0.0 else {}
    else:
        line, correction = sectioned
        layout, point_masses, cables = line.layout, line.masses, line.cables
        s, node_s, connect = layout.s, layout.node_s(), layout.connect
    nodes = [
        mbs.AddNode(
            NodePointSlope1(
                referenceCoordinates=[node_s[i], 0.0, 0.0, 1.0, 0.0, 0.0],
                initialCoordinates=list(q_start[6 * i : 6 * i + 6]),
            )
        )
        for i in range(node_s.size)
    ]
    if sectioned is not None:
        for primary, twin in layout.twins.items():
            ties[nodes[twin]] = nodes[primary]
            tie_twin(mbs, nodes[primary], nodes[twin], 3)
    add_cables(mbs, nodes, connect, cables)
    tip = nodes[s.size - 1]
    held = [(nodes[0], c) for c in range(3)]
    if tip_fixed:
        held += [(tip, 1), (tip, 2)]
    for node, c in held:
        marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, marker]))
    for j, mass in point_masses.items():
        if mass > 0.0:
            mbs.AddObject(ObjectMassPoint(mass=mass, nodeNumber=nodes[j]))
    size = 6 * node_s.size
    idx = _frame_index(node_s.size - 1)
    # Coriolis force -2 Omega rho e_z x v = 2 Omega rho (v_y, -v_x): on the left-hand side
    # D q_t with D_xy = -2 Omega M, D_yx = +2 Omega M
    gyro = np.zeros((size, size))
    gyro[np.ix_(idx, idx + 1)] = -2.0 * spin_rate * scalar_mass
    gyro[np.ix_(idx + 1, idx)] = 2.0 * spin_rate * scalar_mass
    extra_mass = np.zeros((size, size))
    if sectioned is not None:  # the tapers' within-element density (the cables hold means)
        extra_mass = _on_components((correction,) * 3, node_s.size)
    mbs.AddObject(
        ObjectGenericODE2(
            nodeNumbers=list(nodes),
            massMatrix=extra_mass,
            stiffnessMatrix=stiffness,
            dampingMatrix=gyro,
            forceVector=list(force),
        )
    )
    ss = settings()
    ss.staticSolver.newton.relativeTolerance = 1e-10
    ss.staticSolver.newton.absoluteTolerance = absolute_tolerance
    ss.staticSolver.adaptiveStep = False
    ss.staticSolver.numberOfLoadSteps = 1
    with quiet():
        mbs.Assemble()
        try:
            ok = mbs.SolveStatic(ss)
        except exu.SolverError:
            ok = False
    if not ok:
        raise ConvergenceError(f"Exudyn static solve of the {what} tether did not converge")
    state = mbs.systemData.GetODE2Coordinates()
    moved = 0.0 if moved_from is None else float(np.max(np.abs(state - moved_from)))
    mbs.systemData.SetODE2Coordinates(state, configuration=exu.ConfigurationType.Initial)
    with quiet():
        m, k, d = mbs.ComputeLinearizedSystem(settings())
    return _frame_eigen(mbs, nodes, held, m, k, d, n_modes, len(connect), moved, ties)


#: A mode of the Coriolis-coupled in-plane problem is axial when more than this
#: fraction of its kinetic energy v^H M v is in the axial coordinates (as the FEM's).
AXIAL_ENERGY_FRACTION = 0.5


def _gyroscopic_eigen(m, g, k, axial, zero_threshold, band=None):
    """omega > 0 of M q'' + G q' + K q = 0 (G skew, K symmetric >= 0), and each mode's
    kinetic energy split (axial coordinates, total), by a skew-symmetric linearisation.

    With M = L L^T, K~ = L^-1 K L^-T = S^2 (S symmetric >= 0), G~ = L^-1 G L^-T, the
    state (S x~, x~') with x~ = L^T x obeys lambda z = A z, A = [[0, S], [-S, -G~]]
    skew-symmetric: i A is Hermitian and ``eigh`` gives omega = -eig(i A) stably. (The
    unbalanced pencil [[0, I], [-K, -G]], [[I, 0], [0, M]] left QZ round-off of 1e-7 on
    the lowest mode of a 100 km tether whose axial bounce lies among its transverse
    modes.) M is block-diagonal between axial and transverse coordinates, so is L, and
    the kinetic energy |x~'|^2 splits by coordinate.

    ``band`` [rad/s]: only the modes with omega < band (a subset ``eigh``: the dense
    problem of a fine mesh costs seconds in full).

    Returns
    -------
    (omega [rad/s] ascending, axial energy, total energy, rigid pairs)
    """
    chol = scipy.linalg.cholesky(0.5 * (m + m.T), lower=True)
    inv = scipy.linalg.solve_triangular(chol, np.eye(chol.shape[0]), lower=True)
    kt = inv @ k @ inv.T
    kt = 0.5 * (kt + kt.T)
    gt = inv @ g @ inv.T
    gt = 0.5 * (gt - gt.T)
    w2, v = scipy.linalg.eigh(kt)
    if np.any(w2 < -zero_threshold):
        raise SolveError(f"Exudyn frame model unstable: omega^2 = {w2.min():.4g}")
    w2 = np.where(w2 <= zero_threshold, 0.0, w2)  # a rigid mode: sqrt(round-off) is not 0
    root = (v * np.sqrt(w2)) @ v.T
    n = kt.shape[0]
    a = np.block([[np.zeros((n, n)), root], [-root, -gt]])
    if band is None:
        mu, vec = scipy.linalg.eigh(1j * a)
    else:
        mu, vec = scipy.linalg.eigh(1j * a, subset_by_value=(-band, 0.5 * band), driver="evr")
    omega_all = -mu
    zero = omega_all**2 <= zero_threshold
    n_zero = int(np.count_nonzero(zero)) // 2
    pick = (omega_all > 0.0) & ~zero
    velocity = vec[n:, pick]
    total = np.sum(np.abs(velocity) ** 2, axis=0)
    axial_energy = np.sum(np.abs(velocity[axial]) ** 2, axis=0)
    return omega_all[pick], axial_energy, total, n_zero


def _frame_eigen(
    mbs, nodes, held, m, k, d, n_modes, elements, moved, ties=None
) -> RotatingFrameModes:
    """Per-plane (no Coriolis) and Coriolis-coupled in-plane frequencies.

    The coupled problem has axial and transverse modes; each is classified by the
    fraction of its kinetic energy in the axial coordinates (> AXIAL_ENERGY_FRACTION:
    axial), so that the transverse list matches the FEM's mode by mode.
    """
    start = {n: mbs.GetNodeODE2Index(n) for n in nodes}
    held_idx = {start[n] + c for n, c in held}
    ties = ties or {}
    # a twin's position coordinate is its primary's (q_full = P q on the rows below)
    tied = {start[twin] + c: start[primary] + c for twin, primary in ties.items() for c in range(3)}

    def block(components):
        return [
            start[n] + off + c
            for n in nodes
            for off in (0, 3)
            for c in components
            if start[n] + off + c not in held_idx and start[n] + off + c not in tied
        ]

    def project(keep):
        """Rows of the full system and the projection P onto ``keep``."""
        column = {g: i for i, g in enumerate(keep)}
        rows = keep + [g for g, p in tied.items() if p in column]
        p = np.zeros((len(rows), len(keep)))
        for r, g in enumerate(rows):
            p[r, column[tied.get(g, g)]] = 1.0
        return rows, p

    def sub(a, keep):
        rows, p = project(keep)
        return p.T @ a[np.ix_(rows, rows)] @ p

    tops = {}

    def undamped(keep, name):
        kk = sub(k, keep)
        w2 = scipy.linalg.eigh(0.5 * (kk + kk.T), sub(m, keep), eigvals_only=True)
        w2[np.abs(w2) < RIGID_BODY_THRESHOLD * np.abs(w2[: max(n_modes, 2)]).max()] = 0.0
        if np.any(w2 < 0.0):
            raise SolveError(f"Exudyn frame model unstable: omega^2 = {w2.min():.4g}")
        tops[name] = float(np.sqrt(np.max(w2)))
        return np.sqrt(w2[:n_modes])

    in_plane = undamped(block([1]), "in_plane")
    out_of_plane = undamped(block([2]), "out_of_plane")
    axial_keep = block([0])
    kk = sub(k, axial_keep)
    axial_all = np.sqrt(
        np.abs(scipy.linalg.eigh(0.5 * (kk + kk.T), sub(m, axial_keep), eigvals_only=True))
    )
    keep = block([0, 1])
    is_axial_coordinate = np.isin(keep, axial_keep)
    mm = sub(m, keep)
    kc = sub(k, keep)
    # on the straight equilibrium the axial and transverse stiffnesses decouple exactly
    # (they couple through the Coriolis matrix only): Exudyn's finite-difference cross
    # block is noise, removed
    cross = np.ix_(is_axial_coordinate, ~is_axial_coordinate)
    kc[cross] = 0.0
    kc[np.ix_(~is_axial_coordinate, is_axial_coordinate)] = 0.0
    tops["axial"] = float(np.max(axial_all))
    # the coupled spectrum's top: the larger uncoupled one (Coriolis is a low-frequency
    # effect)
    tops["in_plane_coriolis"] = max(tops["axial"], tops["in_plane"])
    band = 1.5 * float(in_plane[-1]) + 1e-300
    while True:  # widen until n_modes transverse modes lie in the band
        # rigid: below the contract's threshold, or below the round-off of the
        # mass-normalised stiffness, eps times its largest eigenvalue (the axial one)
        zero_threshold = max(
            RIGID_BODY_THRESHOLD * float(np.max(in_plane)) ** 2,
            100.0 * np.finfo(float).eps * tops["in_plane_coriolis"] ** 2,
        )
        omega, axial_energy, total, n_zero = _gyroscopic_eigen(
            mm, sub(d, keep), kc, is_axial_coordinate, zero_threshold, band
        )
        axial_mode = axial_energy > AXIAL_ENERGY_FRACTION * total
        if (
            n_zero + int(np.count_nonzero(~axial_mode)) >= n_modes
            or band > 4.0 * tops["in_plane_coriolis"]
        ):
            break
        band *= 2.0
    order = np.argsort(omega)
    omega, axial_mode = omega[order], axial_mode[order]
    coriolis = np.concatenate([np.zeros(n_zero), omega[~axial_mode]])[:n_modes]
    if coriolis.size < n_modes:
        raise SolveError(
            f"Exudyn frame model: only {coriolis.size} transverse in-plane modes "
            f"of the {n_modes} asked; refine the mesh"
        )
    axial_omega = omega[axial_mode]
    coupled_axial = axial_omega[axial_omega < coriolis[-1]]
    return RotatingFrameModes(
        in_plane,
        out_of_plane,
        coriolis,
        elements,
        moved,
        coupled_axial,
        np.sort(axial_all)[: max(1, coupled_axial.size)],
        tops,
    )
