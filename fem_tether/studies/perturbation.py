"""Section II of the paper (tension gradients): the perturbation theory against exact solutions.

Fig. 1 (percent frequency change vs mass ratio), Figs. 2-4 (mode shapes with added
mass) and Table 1 (gravity gradient) three ways -- the paper's numbers, the
perturbation theory (corrected), and an exact solution (the continuum solver or the
FEM) -- and the accuracy map of first- and second-order theory with its measured
error slopes.

Assumptions (the transcript has no figure data): Figs. 1-4 are the rotating tether of
the bundled cases (l = 100 m, rho = 0.5 kg/m, Omega = 0.2 rad/s, tip held
transversely), in plane, over M_T/M_E in (0, 1] (Fig. 1) and at M_T/M_E = 1
(Figs. 2-4); the exact reference is inextensible (EA = 1e14 N). Table 1: M_2 = M_1 =
1000 kg, r_1 = 6778 km (the paper states neither), the FEM with EA = 1e7 N as in the
bundled gravity-gradient cases.

Fig. 1 and the accuracy map are sweeps (``cases/sweeps/perturbation-fig1.toml``,
``cases/sweeps/perturbation-accuracy-map.toml``, the tables of
:func:`rotating_sweep_tables`): each point is the case solved by the pipeline (its
perturbation analysis) with the continuum solver's frequencies, and the arrays of a
:class:`RotatingSweep` are read from the sweep's rows (:func:`sweep_from_rows`).

``run()`` returns a :class:`PerturbationStudy`; no plotting.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass

import numpy as np

from fem_tether import perturbation as pt
from fem_tether.checks import Check, make_check
from fem_tether.continuum import continuum_modes
from fem_tether.errors import SolveError
from fem_tether.model import Case, GravityGradientTension, RotatingTension, Solver, Tether
from fem_tether.resources import validation_file
from fem_tether.vocabulary import EXIT_CHECK_FAILED, EXIT_OK

__all__ = [
    "LENGTH",
    "RHO",
    "SPIN",
    "STIFF",
    "SHAPE_MASS_RATIO",
    "R_1",
    "M_1",
    "M_2",
    "EA_TABLE",
    "FIG1_MASS_RATIOS",
    "FIG1_TABLE_MASS_RATIOS",
    "MAP_MASS_RATIOS",
    "MAP_MODES",
    "RITZ_BASIS",
    "ROW_SWAP",
    "BEST_READING",
    "FIG1_SWEEP",
    "MAP_SWEEP",
    "SWEEP_OUTPUTS",
    "RotatingSweep",
    "Fig1Study",
    "ModeShape",
    "GravityPoint",
    "Table1Study",
    "AccuracyMap",
    "PerturbationStudy",
    "rotating_sweep_tables",
    "sweep_rows",
    "sweep_from_rows",
    "rotating_sweep",
    "ratio_error",
    "percent",
    "table1_data",
    "table1_reading",
    "table1_reading_eq20",
    "gravity_case",
    "gravity_point",
    "fig1_check",
    "fig1",
    "mode_shapes",
    "table1",
    "accuracy_map",
    "accuracy_maps",
    "accuracy_from_sweep",
    "run",
]

#: The rotating tether of Figs. 1-4 (the bundled rotating cases): l [m], rho [kg/m],
#: Omega [rad/s].
LENGTH, RHO, SPIN = 100.0, 0.5, 0.2
#: Inextensible limit for the exact references [N].
STIFF = 1e14
#: Mass ratio assumed for Figs. 2-4.
SHAPE_MASS_RATIO = 1.0
#: Table 1 setting not stated by the paper: r_1 [m], M_1 [kg], M_2 [kg], EA [N].
R_1, M_1, M_2, EA_TABLE = 6.778e6, 1000.0, 1000.0, 1.0e7
#: Fig. 1 grid and the mass ratios it is tabulated at.
FIG1_MASS_RATIOS = np.linspace(0.0, 1.0, 41)[1:]
FIG1_TABLE_MASS_RATIOS = (0.1, 0.5, 1.0)
#: Accuracy map grid.
MAP_MASS_RATIOS = np.geomspace(0.01, 10.0, 25)
MAP_MODES = np.arange(1, 11)
#: The bundled sweeps (``cases/sweeps/``) of Fig. 1 and the accuracy map, and the
#: outputs their points collect (:func:`rotating_sweep_tables`).
FIG1_SWEEP = "perturbation-fig1"
MAP_SWEEP = "perturbation-accuracy-map"
SWEEP_OUTPUTS = ("perturbation_terms", "continuum")
#: Ritz basis of the eq. (1) model without gravity stiffness (error ~ 1e-8).
RITZ_BASIS = 100
#: The rows of Table 1 labelled l/r_1 = 0.010 and 0.015 are swapped (true value).
ROW_SWAP = {0.010: 0.015, 0.015: 0.010}
#: The one reading of the paper that reproduces Table 1 to its printed digits.
BEST_READING = "eq. (21) printed, 100(b/2 - b^2/8 + b^3/16), rows 0.010/0.015 swapped"


# --------------------------------------------------------------------------- rotating tether
def _rotating(mass_ratio: float, ea: float = STIFF) -> tuple[Tether, RotatingTension]:
    tether = Tether(length=LENGTH, mass_per_length=RHO, axial_stiffness=ea)
    return tether, RotatingTension(spin_rate=SPIN, end_mass=tether.mass / mass_ratio)


@dataclass(frozen=True)
class RotatingSweep:
    """Perturbation and exact frequencies of the rotating tether over mass ratios.

    Arrays have shape (len(mass_ratio), n_modes) [1/s^2]; ``reference`` is omega*_n^2
    (eq. 7); ``exact`` the continuum solver (inextensible); ``paper_b`` the printed
    eq. (15) [-]; ``second_term``, ``third_term``: b2 and b3 times omega*_n^2 (the
    theory's next orders); ``failed_points``: the sweep points (indices) where a
    verification check of the point failed (its closed forms against quadrature), ()
    when every point passed.
    """

    mass_ratio: np.ndarray
    reference: np.ndarray
    first: np.ndarray
    second: np.ndarray
    exact: np.ndarray
    paper_b: np.ndarray
    second_term: np.ndarray
    third_term: np.ndarray
    failed_points: tuple[int, ...] = ()


def rotating_sweep_tables(
    mass_ratios, n_modes: int, name: str = "rotating-mass-ratio-sweep", description: str = ""
) -> dict:
    """The sweep of the rotating tether over mass ratios, as the tables of a sweep file.

    The tether of Figs. 1-4 (inextensible limit, EA = :data:`STIFF`), M_E = M_T / mu
    for each mass ratio mu (``tension.end_mass`` swept), ``solver.modes`` = ``n_modes``,
    the perturbation analysis at each point (the closed forms verified against
    quadrature) and the outputs ``perturbation_terms`` (the theory's omega*^2, b, b2,
    b3 per mode) and ``continuum`` (the independent continuum solver's omega^2). The
    bundled sweeps of Fig. 1 and the accuracy map (:data:`FIG1_SWEEP`,
    :data:`MAP_SWEEP`) are these tables written out.
    """
    mass = LENGTH * RHO
    case = {"name": name, "analyses": ["perturbation"]}
    if description:
        case["description"] = description
    return {
        "case": case,
        "tether": {"length": LENGTH, "mass_per_length": RHO, "axial_stiffness": STIFF},
        "tension": {"model": "rotating", "spin_rate": SPIN},
        "solver": {"modes": int(n_modes)},
        "sweep": {
            "tension.end_mass": [mass / float(mu) for mu in mass_ratios],
            "outputs": list(SWEEP_OUTPUTS),
        },
    }


def sweep_rows(spec, workers: int = 1) -> tuple[dict, ...]:
    """The rows of a sweep (a bundled name, a file or the tables), run in memory.

    Raises
    ------
    SolveError
        A point was not solved (bad input, no solution, internal error): the study
        would have a hole.
    """
    from fem_tether.sweep.expand import load_sweep
    from fem_tether.sweep.run import collect

    plan = load_sweep(spec, origin="studies.perturbation")
    result = collect(plan, workers=workers)
    unsolved = [o for o in result.outcomes if o.exit_code not in (EXIT_OK, EXIT_CHECK_FAILED)]
    if unsolved:
        raise SolveError(
            f"sweep {plan.name}: {len(unsolved)} point(s) not solved, first: {unsolved[0].reason}"
        )
    return result.rows


def _columns(rows, name: str, n_modes: int) -> np.ndarray:
    from fem_tether.sweep.run import column

    return np.column_stack([column(rows, f"{name}_{k}") for k in range(1, n_modes + 1)])


def sweep_from_rows(rows, plane: str, n_modes: int) -> RotatingSweep:
    """A :class:`RotatingSweep` of one plane from the rows of a mass-ratio sweep.

    The rows hold, per point, the perturbation analysis's terms and the continuum
    solver's omega^2 (:func:`rotating_sweep_tables`); first and second order are
    omega*^2 (1 + b) and omega*^2 (1 + b + b2), as the theory forms them.
    """
    from fem_tether.sweep.run import column

    mass_ratio = column(rows, "perturbation_terms.mass_ratio")
    name = f"{plane}.perturbation_terms"
    ref = _columns(rows, f"{name}.reference_squared", n_modes)
    b = _columns(rows, f"{name}.b", n_modes)
    b2 = _columns(rows, f"{name}.b2", n_modes)
    b3 = _columns(rows, f"{name}.b3", n_modes)
    modes = np.arange(1, n_modes + 1)
    return RotatingSweep(
        mass_ratio,
        ref,
        ref * (1.0 + b),
        ref * (1.0 + b + b2),
        _columns(rows, f"{plane}.continuum.omega_squared", n_modes),
        np.array([pt.rotating_beta_printed(modes, float(mu)) for mu in mass_ratio]),
        b2 * ref,
        b3 * ref,
        tuple(int(r["point"]) for r in rows if r.get("exit_code") == EXIT_CHECK_FAILED),
    )


def rotating_sweep(mass_ratios, n_modes: int, plane: str, workers: int = 1) -> RotatingSweep:
    """omega^2 from first/second order and the continuum solver (EA -> inf), as a sweep.

    The points of :func:`rotating_sweep_tables` through the sweep machinery (expanded,
    validated, each solved by the pipeline), read back by :func:`sweep_from_rows`.
    """
    rows = sweep_rows(rotating_sweep_tables(mass_ratios, n_modes), workers)
    return sweep_from_rows(rows, plane, n_modes)


def ratio_error(approx_sq, exact_sq) -> np.ndarray:
    """|omega_approx / omega_exact - 1| [-] from omega^2, NaN where omega^2 < 0."""
    with np.errstate(invalid="ignore"):
        return np.abs(np.sqrt(np.where(approx_sq >= 0, approx_sq, np.nan) / exact_sq) - 1.0)


def percent(omega_sq, reference_sq) -> np.ndarray:
    """100 (omega / omega* - 1) [%] from omega^2 and omega*^2."""
    with np.errstate(invalid="ignore"):
        return 100.0 * (np.sqrt(omega_sq / reference_sq) - 1.0)


def fig1_check(sweep: RotatingSweep, i: int) -> Check:
    """First order vs exact, mode 1, at ``sweep.mass_ratio[i]`` (comparison).

    Expected size a priori: the theory's own next orders (b2 + b3, the tail geometric
    with r = |b3/b2|) times 3, never the difference with the exact solution it judges.
    """
    term2, term3 = abs(sweep.second_term[i, 0]), abs(sweep.third_term[i, 0])
    r = term3 / term2
    expected = (term2 + term3 / (1.0 - r)) / (2.0 * sweep.first[i, 0])
    return make_check(
        "perturbation.fig1.first_order_mu_0p1_mode_1.vs_exact",
        "comparison",
        np.sqrt(sweep.first[i, 0]),
        np.sqrt(sweep.exact[i, 0]),
        3.0 * expected,
        error_model=f"3 x the next orders b2 + b3/(1 - r) of the theory "
        f"(r = |b3/b2| = {r:.3g}) = {expected:.3g} in omega; "
        "exact = continuum solver, inextensible",
    )


@dataclass(frozen=True)
class Fig1Study:
    """Fig. 1: in-plane frequency change of the rotating tether, modes 1-3.

    Attributes
    ----------
    sweep : RotatingSweep
        Over :data:`FIG1_MASS_RATIOS`.
    checks : tuple of Check
        First order vs exact at M_T/M_E = 0.1 (comparison).
    """

    sweep: RotatingSweep
    checks: tuple[Check, ...]

    @property
    def exact_percent(self) -> np.ndarray:
        """Exact (continuum) change [%], shape (mass ratios, 3)."""
        return percent(self.sweep.exact, self.sweep.reference)

    @property
    def first_percent(self) -> np.ndarray:
        """First-order (corrected) change [%]."""
        return percent(self.sweep.first, self.sweep.reference)

    @property
    def second_percent(self) -> np.ndarray:
        """Second-order change [%]."""
        return percent(self.sweep.second, self.sweep.reference)

    @property
    def printed_percent(self) -> np.ndarray:
        """The printed eq. (15) used as the b of eq. (5), 100 (sqrt(1 + b) - 1) [%]."""
        return pt.percent_change(self.sweep.paper_b, "sqrt")

    @property
    def max_first_error(self) -> float:
        """Largest first-order error in omega over the grid [-]."""
        return float(np.nanmax(ratio_error(self.sweep.first, self.sweep.exact)))

    @property
    def max_second_error(self) -> float:
        """Largest second-order error in omega over the grid [-]."""
        return float(np.nanmax(ratio_error(self.sweep.second, self.sweep.exact)))

    def index(self, mass_ratio: float) -> int:
        """Index of the grid point nearest ``mass_ratio``."""
        return int(np.argmin(np.abs(self.sweep.mass_ratio - mass_ratio)))


def fig1(workers: int = 1) -> Fig1Study:
    """Fig. 1 over :data:`FIG1_MASS_RATIOS`, in plane, modes 1-3: the bundled sweep
    :data:`FIG1_SWEEP` (``cases/sweeps/perturbation-fig1.toml``)."""
    sweep = sweep_from_rows(sweep_rows(FIG1_SWEEP, workers), "in_plane", 3)
    i = int(np.argmin(np.abs(sweep.mass_ratio - 0.1)))
    return Fig1Study(sweep, (fig1_check(sweep, i),))


@dataclass(frozen=True)
class ModeShape:
    """One mode of Figs. 2-4: unperturbed, first-order and exact shapes, nodes and peaks.

    Attributes
    ----------
    n : int
    x : ndarray [m]
        Stations of ``sine`` and ``first`` (root x = 0, tip x = l).
    sine, first : ndarray [-]
        sin(n pi x/l) and the first-order shape (eq. 4), normalised to max |w| = 1.
    exact_s, exact : ndarray [m], [-]
        The continuum solver's stations and shape.
    nodes_sine, nodes_first, nodes_exact : ndarray [m]
    peak_sine, peak_first, peak_exact : float [m]
        Peak of the first lobe.
    """

    n: int
    x: np.ndarray
    sine: np.ndarray
    first: np.ndarray
    exact_s: np.ndarray
    exact: np.ndarray
    nodes_sine: np.ndarray
    nodes_first: np.ndarray
    nodes_exact: np.ndarray
    peak_sine: float
    peak_first: float
    peak_exact: float


def mode_shapes(mass_ratio: float = SHAPE_MASS_RATIO, count: int = 3) -> tuple[ModeShape, ...]:
    """Figs. 2-4: modes 1..count of the rotating tether at ``mass_ratio``, in plane."""
    tether, model = _rotating(mass_ratio)
    sol = pt.solve_perturbation(pt.rotating_problem(tether, model, "in_plane"), count)
    exact = continuum_modes(tether, model, "in_plane", count)
    x = np.linspace(0.0, LENGTH, 401)
    out = []
    for n in range(1, count + 1):
        sine = pt.normalise_shape(x, np.sin(n * np.pi * x / LENGTH))
        first = pt.normalise_shape(x, sol.shape(n, x))
        ex = exact.shapes[n - 1]
        out.append(
            ModeShape(
                n,
                x,
                sine,
                first,
                exact.s,
                ex,
                LENGTH * np.arange(1, n) / n,
                pt.node_positions(x, first),
                pt.node_positions(exact.s, ex),
                LENGTH / (2 * n),
                pt.peak_position(x, first, 0),
                pt.peak_position(exact.s, ex, 0),
            )
        )
    return tuple(out)


# --------------------------------------------------------------------------- Table 1
def table1_data() -> dict:
    """Table 1 as transcribed (``validation/paper/table1.toml``): rows, mass ratios, precision."""
    return tomllib.loads(validation_file("paper/table1.toml").read_text(encoding="utf-8"))


def table1_reading(data: dict, swap_rows: bool, formula: str, printed: bool) -> np.ndarray:
    """Eq. (21) under one reading of Table 1, as the table's rows x columns [%]."""
    out = []
    for row in data["row"]:
        big_l = row["length_ratio"]
        if swap_rows:
            big_l = ROW_SWAP.get(big_l, big_l)
        b = pt.gravity_gradient_beta_small_rate(
            row["n"], np.array(data["mass_ratios"]), big_l, printed=printed
        )
        out.append(pt.percent_change(b, formula))
    return np.array(out)


def table1_reading_eq20(
    data: dict, printed: bool, formula: str = "sqrt", upper_mass: float = M_2
) -> np.ndarray:
    """Eq. (20) with c = Omega^2 r_1^3/GM from the equilibrium eq. (16), rows swapped, as
    the table's rows x columns [%] (c depends on l/r_1, M_T/M_1 and M_2/M_1 only)."""
    out = []
    for row in data["row"]:
        big_l = ROW_SWAP.get(row["length_ratio"], row["length_ratio"])
        values = []
        for mu in data["mass_ratios"]:
            case = gravity_case(big_l, mu, upper_mass=upper_mass)
            c = pt.gravity_gradient_rate_parameter(case.tether, case.tension)
            form = pt.gravity_gradient_beta_printed if printed else pt.gravity_gradient_beta
            values.append(float(pt.percent_change(form(row["n"], mu, big_l, c), formula)))
        out.append(values)
    return np.array(out)


def gravity_case(
    big_l: float, mu: float, ea: float = EA_TABLE, modes: int = 5, upper_mass: float = M_2
) -> Case:
    """The gravity-gradient tether of Table 1 at l/r_1 = ``big_l``, M_T/M_1 = ``mu``."""
    length = big_l * R_1
    tether = Tether(length=length, mass_per_length=mu * M_1 / length, axial_stiffness=ea)
    model = GravityGradientTension(lower_mass=M_1, upper_mass=upper_mass, lower_radius=R_1)
    return Case(
        name=f"table1-{big_l}-{mu}",
        tether=tether,
        tension=model,
        analyses=("modal",),
        solver=Solver(modes=modes),
    )


@dataclass(frozen=True)
class GravityPoint:
    """One Table 1 parameter set, per plane: percent changes for modes 1..5 [%].

    ``first``, ``second``: the perturbation theory with the gravity stiffness; ``fem``:
    the FEM (stretched equilibrium); ``eq1_exact``, ``consistent_exact``: Ritz solutions
    of eq. (1) without and with the gravity stiffness GM/r^3.
    """

    big_l: float
    mass_ratio: float
    rate_parameter: float
    first: dict
    second: dict
    fem: dict
    eq1_exact: dict
    consistent_exact: dict

    def gravity_effect(self, plane: str) -> np.ndarray:
        """Change from adding GM/r^3 to eq. (1), exact (Ritz) solutions [% points]."""
        return self.consistent_exact[plane] - self.eq1_exact[plane]


def gravity_point(big_l: float, mu: float) -> GravityPoint:
    """Perturbation (with gravity stiffness), FEM and the gravity-stiffness effect."""
    from fem_tether.fem import solve_modal

    case = gravity_case(big_l, mu)
    fem = solve_modal(case)
    first, second, fem_pc, eq1, consistent = {}, {}, {}, {}, {}
    for plane in pt.PLANES:
        problem = pt.case_problem(case.tether, case.tension, plane, gravity_stiffness=True)
        sol = pt.solve_perturbation(problem, 5)
        ref = sol.omega_reference_squared
        first[plane] = percent(sol.omega_squared_first, ref)
        second[plane] = percent(sol.omega_squared_second, ref)
        fem_pc[plane] = percent(getattr(fem, plane).omega[:5] ** 2, ref)
        paper = pt.case_problem(case.tether, case.tension, plane, gravity_stiffness=False)
        eq1[plane] = percent(pt.ritz_omega_squared(paper, 5, RITZ_BASIS), ref)
        consistent[plane] = percent(pt.ritz_omega_squared(problem, 5, RITZ_BASIS), ref)
    c = pt.gravity_gradient_rate_parameter(case.tether, case.tension)
    return GravityPoint(big_l, mu, c, first, second, fem_pc, eq1, consistent)


@dataclass(frozen=True)
class Table1Study:
    """Table 1 three ways: the paper's numbers, its readings, the theory and the FEM.

    Attributes
    ----------
    data : dict
        The transcription (:func:`table1_data`).
    printed : ndarray [%], rows x mass ratios
    readings : dict of str to ndarray [%]
        Each reading of the paper, same shape; :data:`BEST_READING` reproduces it.
    residual : float [% points]
        max |best reading - printed|.
    m2_best : float [% points]
        Smallest worst residual of eq. (20) with Omega from eq. (16) over M_2 from 1e-3
        to 1e6 M_1 (printed or corrected, both percent formulas).
    points : dict of (l/r_1, M_T/M_1) to GravityPoint
        True l/r_1 (rows swapped back).
    checks : tuple of Check
    """

    data: dict
    printed: np.ndarray
    readings: dict
    residual: float
    m2_best: float
    points: dict
    checks: tuple[Check, ...]

    @property
    def best(self) -> np.ndarray:
        return self.readings[BEST_READING]

    @property
    def worst_second_vs_fem(self) -> float:
        """Largest |second order - FEM| over the grid and planes [% points]."""
        return max(
            float(np.max(np.abs(gp.second[p] - gp.fem[p])))
            for gp in self.points.values()
            for p in pt.PLANES
        )

    @property
    def worst_first_vs_fem(self) -> float:
        """Largest |first order - FEM| [% points]."""
        return max(
            float(np.max(np.abs(gp.first[p] - gp.fem[p])))
            for gp in self.points.values()
            for p in pt.PLANES
        )

    @property
    def gravity_effects(self) -> list[float]:
        """GM/r^3 effect of modes 1 and 5, both planes, every point [% points]."""
        return [
            gp.gravity_effect(p)[k]
            for gp in self.points.values()
            for p in pt.PLANES
            for k in (0, 4)
        ]

    @property
    def rate_parameters(self) -> list[float]:
        """c = Omega^2 r_1^3/GM of each point [-]."""
        return [gp.rate_parameter for gp in self.points.values()]


def table1(length_ratios=(0.005, 0.010, 0.015)) -> Table1Study:
    """Which reading reproduces Table 1, and Table 1 by the theory and the FEM.

    Parameters
    ----------
    length_ratios : sequence of float
        True l/r_1 of the theory-and-FEM points (each with every mass ratio of the
        table; () leaves the points out, the readings only).
    """
    data = table1_data()
    printed = np.array([row["values"] for row in data["row"]])
    readings = {
        BEST_READING: table1_reading(data, True, "series3", True),
        "eq. (21) corrected, same percent formula, rows swapped": table1_reading(
            data, True, "series3", False
        ),
        "eq. (21) printed, series, labels as printed": table1_reading(data, False, "series3", True),
        "eq. (21) printed, 100(sqrt(1+b)-1), rows swapped": table1_reading(
            data, True, "sqrt", True
        ),
        "eq. (21) printed, 100 b/2": table1_reading(data, True, "half", True),
        "eq. (21) printed, 100 b": table1_reading(data, True, "linear", True),
        (
            "eq. (20) printed, Omega from eq. (16) with M_2 = M_1, 100(sqrt(1+b)-1)"
        ): table1_reading_eq20(data, True),
        "eq. (20) printed, Omega from eq. (16), series": table1_reading_eq20(data, True, "series3"),
        "eq. (20) corrected, Omega from eq. (16), 100(sqrt(1+b)-1)": table1_reading_eq20(
            data, False
        ),
    }
    m2_best = min(
        float(
            np.max(np.abs(table1_reading_eq20(data, printed_form, formula, ratio * M_1) - printed))
        )
        for ratio in (1e-3, 1e-1, 1.0, 10.0, 1e3, 1e6)
        for printed_form in (True, False)
        for formula in ("sqrt", "series3")
    )
    residual = float(np.max(np.abs(readings[BEST_READING] - printed)))
    checks = (
        make_check(
            "perturbation.table1.reading_max_residual",
            "comparison",
            residual,
            0.0,
            0.5 * data["precision"] + 1e-9,
            scale=1.0,
            error_model="the printed precision of Table 1: half a unit of its "
            "last digit, in percentage points (+ 1e-9 round-off)",
        ),
    )
    points = {
        (big_l, mu): gravity_point(big_l, mu)
        for big_l in length_ratios
        for mu in data["mass_ratios"]
    }
    return Table1Study(data, printed, readings, residual, m2_best, points, checks)


# --------------------------------------------------------------------------- accuracy map
@dataclass(frozen=True)
class AccuracyMap:
    """|omega_perturbation / omega_exact - 1| of the rotating tether over mass ratio and mode.

    Attributes
    ----------
    plane : str
    mass_ratio : ndarray [-]
    modes : ndarray of int
    first, second : ndarray [-], shape (len(modes), len(mass_ratio))
        Errors of first- and second-order theory (NaN where omega^2 < 0).
    first_slope, second_slope : float [-]
        Slope of log error vs log mass ratio of mode 1 over the 8 smallest mass ratios
        (2 and 3 expected).
    first_within_1pc, second_within_1pc : ndarray [-]
        Per mode, the largest grid mass ratio up to which the error stays <= 1 %
        (contiguous from the smallest; NaN when already above there).
    checks : tuple of Check
        The two slopes (verification).
    failed_points : tuple of int
        Sweep points whose own verification failed (:class:`RotatingSweep`).
    """

    plane: str
    mass_ratio: np.ndarray
    modes: np.ndarray
    first: np.ndarray
    second: np.ndarray
    first_slope: float
    second_slope: float
    first_within_1pc: np.ndarray
    second_within_1pc: np.ndarray
    checks: tuple[Check, ...]
    failed_points: tuple[int, ...] = ()


def _upper(values: np.ndarray, grid) -> float:
    """Largest grid value of a run of admissible mass ratios starting at the smallest."""
    if values.size == 0:
        return float("nan")
    grid = list(grid)
    idx = [grid.index(v) for v in values]
    last = idx[0]
    for i in idx[1:]:
        if i != last + 1:
            break
        last = i
    return float(grid[last]) if idx[0] == 0 else float("nan")


def accuracy_map(plane: str, mass_ratios=MAP_MASS_RATIOS, modes=MAP_MODES) -> AccuracyMap:
    """The accuracy map of one plane and its error slopes at small mass ratio (a sweep
    of :func:`rotating_sweep_tables` over ``mass_ratios``)."""
    return accuracy_from_sweep(plane, rotating_sweep(mass_ratios, len(modes), plane), modes)


def accuracy_maps(workers: int = 1) -> tuple[AccuracyMap, ...]:
    """The accuracy maps of both planes from the bundled sweep :data:`MAP_SWEEP`
    (``cases/sweeps/perturbation-accuracy-map.toml``: :data:`MAP_MASS_RATIOS`, modes
    :data:`MAP_MODES`), one run for both planes."""
    rows = sweep_rows(MAP_SWEEP, workers)
    return tuple(
        accuracy_from_sweep(plane, sweep_from_rows(rows, plane, len(MAP_MODES)), MAP_MODES)
        for plane in pt.PLANES
    )


def accuracy_from_sweep(plane: str, sweep: RotatingSweep, modes=MAP_MODES) -> AccuracyMap:
    """The accuracy map of one plane from its :class:`RotatingSweep` (modes 1..len(modes))."""
    mass_ratios = sweep.mass_ratio
    e1 = ratio_error(sweep.first, sweep.exact).T
    e2 = ratio_error(sweep.second, sweep.exact).T
    within = [
        np.array(
            [
                _upper(mass_ratios[np.nan_to_num(e[k], nan=1.0) <= 0.01], mass_ratios)
                for k in range(len(modes))
            ]
        )
        for e in (e1, e2)
    ]
    slope1 = np.polyfit(np.log(mass_ratios[:8]), np.log(e1[0, :8]), 1)[0]
    slope2 = np.polyfit(np.log(mass_ratios[:8]), np.log(e2[0, :8]), 1)[0]
    slope_model = (
        "least-squares slope of log error vs log mass ratio over the map; "
        "the next order's term bends the line by O(mass ratio)"
    )
    checks = (
        make_check(
            f"perturbation.accuracy_map.{plane}.first_order_slope",
            "verification",
            slope1,
            2.0,
            0.05,
            ceiling=0.05,
            error_model=slope_model,
        ),
        make_check(
            f"perturbation.accuracy_map.{plane}.second_order_slope",
            "verification",
            slope2,
            3.0,
            0.05,
            ceiling=0.05,
            error_model=slope_model,
        ),
    )
    return AccuracyMap(
        plane,
        np.asarray(mass_ratios),
        np.asarray(modes),
        e1,
        e2,
        float(slope1),
        float(slope2),
        within[0],
        within[1],
        checks,
        sweep.failed_points,
    )


# --------------------------------------------------------------------------- the study
@dataclass(frozen=True)
class PerturbationStudy:
    """Section II: Fig. 1, Figs. 2-4, Table 1 and the accuracy map (per plane).

    ``checks``: Fig. 1's, Table 1's, then the accuracy map's of each plane.
    """

    fig1: Fig1Study
    shapes: tuple[ModeShape, ...]
    table1: Table1Study
    accuracy: tuple[AccuracyMap, ...]

    @property
    def checks(self) -> tuple[Check, ...]:
        return (
            self.fig1.checks
            + self.table1.checks
            + tuple(c for m in self.accuracy for c in m.checks)
        )


def run(workers: int = 1) -> PerturbationStudy:
    """The Section II study (about 20 s on one core; ``workers`` processes run the
    points of the Fig. 1 and accuracy-map sweeps)."""
    return PerturbationStudy(fig1(workers), mode_shapes(), table1(), accuracy_maps(workers))
