"""Section II of the paper: the study (fem_tether.studies.perturbation) and its report section."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.report.blocks import Figure, Section, Table
from fem_tether.report.sections import perturbation as section
from fem_tether.studies import perturbation as study


def test_table1_readings_and_gravity_point():
    data = study.table1_data()
    printed = np.array([row["values"] for row in data["row"]])
    best = study.table1_reading(data, True, "series3", True)
    assert np.max(np.abs(best - printed)) <= 0.5 * data["precision"] + 1e-9
    # Omega from the equilibrium (eq. 16) cannot reproduce the table with eq. (20)
    eq20 = study.table1_reading_eq20(data, printed=True)
    assert np.max(np.abs(eq20 - printed)) > 1.0
    point = study.gravity_point(0.010, 0.8)
    for plane in ("in_plane", "out_of_plane"):
        # second order vs FEM (stretched, EA = 1e7 N): within 0.05 percentage points
        assert_allclose(point.second[plane], point.fem[plane], rtol=0, atol=0.05)
        # the consistent Ritz solution is the inextensible counterpart of the FEM
        assert_allclose(point.consistent_exact[plane], point.fem[plane], rtol=0, atol=0.05)
    assert point.gravity_effect("in_plane")[0] > 1.0  # mode 1: > 1 percentage point
    assert abs(point.gravity_effect("in_plane")[4]) < 0.2


@pytest.mark.slow
def test_section_builds_with_figures(tmp_path):
    result = section.build([], tmp_path)
    assert isinstance(result, Section)
    figures, tables = [], []

    def walk(block):
        if isinstance(block, Section):
            for b in block.blocks:
                walk(b)
        elif isinstance(block, Figure):
            figures.append(block)
        elif isinstance(block, Table):
            tables.append(block)

    walk(result)
    assert len(figures) >= 7
    # drawn, not blank: an empty set of axes is 2.3 kB as an 80-dpi palette PNG
    assert all(f.path.is_file() and f.path.stat().st_size > 5_000 for f in figures)
    assert any(len(t.rows) == 18 for t in tables)  # Table 1 three ways
    assert all(c.passed for c in result.checks if c.kind == "verification")


def test_case_figures_written(tmp_path):
    from fem_tether.analyses import perturbation as analysis
    from fem_tether.model import Case, RotatingTension, Solver, Tether
    from fem_tether.plots import perturbation as plots

    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1e9)
    case = Case(
        name="fig",
        tether=tether,
        tension=RotatingTension(0.2, 50.0),
        analyses=("perturbation",),
        solver=Solver(modes=3),
    )
    out = analysis.run(case, {})
    paths = plots.write_figures(case, out, tmp_path)
    assert sorted(p.name for p in paths) == [
        "perturbation_shapes_in_plane.png",
        "perturbation_shapes_out_of_plane.png",
    ]
    assert all(p.stat().st_size > 5_000 for p in paths)  # empty axes: 2.3 kB


def test_fig1_comparison_tolerance_is_a_priori():
    """The tolerance comes from the theory's own next orders: replacing the exact answer
    it judges leaves it unchanged (it used to be 3 x the difference itself)."""
    import dataclasses

    sweep = study.rotating_sweep([0.1], 3, "in_plane")
    check = study.fig1_check(sweep, 0)
    assert check.passed and "b3" in check.error_model
    wrong = dataclasses.replace(sweep, exact=sweep.exact * 1.001)
    moved = study.fig1_check(wrong, 0)
    assert moved.tolerance == check.tolerance
    assert not moved.passed  # a 0.05 % wrong "exact" is noticed


def test_perturbation_results_pickle():
    """Problems hold frozen callables (no closures): a result survives a worker process."""
    import pickle

    from fem_tether import perturbation as pt
    from fem_tether.analyses import perturbation as analysis
    from fem_tether.model import Case, GravityGradientTension, RotatingTension, Solver, Tether

    tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1e9)
    case = Case(
        name="pickle",
        tether=tether,
        tension=RotatingTension(0.2, 50.0),
        analyses=("perturbation",),
        solver=Solver(modes=3),
    )
    out = analysis.run(case, {})
    back = pickle.loads(pickle.dumps(out))
    for plane, data in out.data.planes.items():
        assert_allclose(
            back.data.planes[plane].consistent.omega_second,
            data.consistent.omega_second,
            rtol=0,
            atol=0,
        )
    x = np.linspace(0.0, 100.0, 7)
    # delta(x) = rho (l^2 - x^2)/(2 M_E l) of eq. (13), written out
    problem = pickle.loads(pickle.dumps(pt.rotating_problem(tether, case.tension)))
    assert_allclose(
        problem.tension_gradient(x), 0.5 * (100.0**2 - x**2) / (2 * 50.0 * 100.0), rtol=1e-15
    )
    orbit = GravityGradientTension(lower_mass=1000.0, upper_mass=1000.0, lower_radius=6.778e6)
    long = Tether(length=6.778e4, mass_per_length=1000.0 * 0.8 / 6.778e4, axial_stiffness=1e7)
    problem = pt.gravity_gradient_problem(long, orbit, "out_of_plane")
    again = pickle.loads(pickle.dumps(problem))
    assert_allclose(
        again.tension_gradient(x * 600), problem.tension_gradient(x * 600), rtol=0, atol=0
    )
    # out of plane q = GM/r^3 (contract), r = r_1 + x
    r = orbit.lower_radius + x * 600
    assert_allclose(again.stiffness(x * 600), orbit.gm / r**3, rtol=1e-12)
    assert again.tension_gradient(0.0) == 0.0


def test_non_uniform_perturbation_problems_pickle_and_keep_their_fields():
    """The profile problem's delta, eps and q are frozen callables too (a closure there made
    the report's worker fail on every non-uniform case): delta(0) and eps(0) written out."""
    import pickle

    from fem_tether import perturbation as pt
    from fem_tether.cases import load_case
    from fem_tether.profile import mass_per_length_at
    from fem_tether.tension import equilibrium

    case = load_case("climber-on-rotating-tether")
    eq = equilibrium(case.tether, case.tension)
    problem = pt.profile_problem(case.tether, case.tension, "out_of_plane", eq)
    again = pickle.loads(pickle.dumps(problem))
    x = np.linspace(0.0, case.tether.length, 9)
    assert_allclose(again.tension_gradient(x), problem.tension_gradient(x), rtol=0, atol=0)
    rho_0 = problem.reference.mass_per_length
    assert_allclose(
        again.mass_gradient(x),
        mass_per_length_at(case.tether, x) / rho_0 - 1.0,
        rtol=1e-15,
        atol=1e-15,
    )
    t = np.asarray(eq.tension_at(x), dtype=float)
    p = t / (1.0 + t / case.tether.axial_stiffness)
    assert_allclose(
        again.tension_gradient(x), p / problem.reference.tension - 1.0, rtol=1e-14, atol=1e-14
    )
