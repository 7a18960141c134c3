"""The report's studies as sweeps: Fig. 1, the accuracy map and the stability chart.

- the bundled sweep files validate and expand to the studies' grids;
- a study driven by the sweep gives the values of an independent path (the case solved
  directly by ``solve_case``, the continuum solver called directly);
- the stability analysis's batch executor gives the rows of the point-by-point path
  (one point, a small grid, a divergent point), and its chart agrees with the
  analysis's own chart within the RK4 error model.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.exact import fluid_string_omega
from fem_tether.studies import flow
from fem_tether.studies import perturbation as study
from fem_tether.sweep.batch import batch_for
from fem_tether.sweep.batch_stability import EXECUTOR, OUTPUTS, is_chart
from fem_tether.sweep.expand import load_sweep
from fem_tether.sweep.run import collect, run_sweep

LINE = {
    "case": {"name": "chart-sweep", "analyses": ["stability"]},
    "tether": {
        "length": 100.0,
        "mass_per_length": 0.5,
        "axial_stiffness": 1.0e5,
        "damping_ratio": 0.01,
    },
    "tension": {"model": "uniform", "value": 40.0},
    "fluid": {
        "mass_per_length": 0.3,
        "velocity": 5.0,
        "pulsation_amplitude": 0.4,
        "pulsation_frequency": 0.565,
    },
    "transient": {"duration": 1000.0, "initial_midspan": 0.001, "modes": 2},
}


def _chart_tables(lams, mus, velocity=5.0, outputs=OUTPUTS, modes=2) -> dict:
    tables = {k: dict(v) for k, v in LINE.items()}
    tables["fluid"]["velocity"] = velocity
    tables["transient"]["modes"] = modes
    tables["sweep"] = {
        "fluid.pulsation_frequency": list(lams),
        "fluid.pulsation_amplitude": list(mus),
        "outputs": list(outputs),
    }
    return tables


# --------------------------------------------------------------------------- bundled files
def test_bundled_fig1_and_map_sweeps_expand_to_the_study_grids():
    for name, grid, modes in (
        (study.FIG1_SWEEP, np.linspace(0.0, 1.0, 41)[1:], 3),
        (study.MAP_SWEEP, np.geomspace(0.01, 10.0, 25), 10),
    ):
        plan = load_sweep(name)
        assert plan.name == name and plan.parameters == ("tension.end_mass",)
        assert len(plan.points) == grid.size
        end_mass = np.array([p.values["tension.end_mass"] for p in plan.points])
        # M_T = rho l = 50 kg; the file lists M_E = M_T / (M_T/M_E)
        assert_allclose(50.0 / end_mass, grid, rtol=2e-16 * 4)
        assert {p.tables["solver"]["modes"] for p in plan.points} == {modes}
        assert batch_for(plan) is None  # not cheaper in a batch: the pipeline, point by point
        # the file is the Python spec written out (same expanded tables)
        spec = study.rotating_sweep_tables(grid, modes, name=name)
        python = load_sweep(spec)
        for a, b in zip(plan.points, python.points, strict=True):
            a_tables = {**a.tables, "case": {**a.tables["case"], "description": ""}}
            b_tables = {**b.tables, "case": {**b.tables["case"], "description": ""}}
            assert a_tables == b_tables


def test_bundled_chart_sweep_is_the_analysis_chart_grid():
    plan = load_sweep(flow.CHART_SWEEP)
    assert is_chart(plan) and batch_for(plan) is EXECUTOR
    assert plan.shape == (40, 40) and len(plan.points) == 1600
    lams = sorted({p.values["fluid.pulsation_frequency"] for p in plan.points})
    mus = sorted({p.values["fluid.pulsation_amplitude"] for p in plan.points})
    # omega_1 of the exact string with flow at c_0 = 5 m/s (the analysis's chart axis)
    omega1 = float(fluid_string_omega(1, 100.0, 40.0, 0.5, 0.3, 5.0))
    assert_allclose(np.array(lams) / omega1, np.linspace(0.5, 4.5, 40), rtol=1e-15, atol=0)
    assert_allclose(mus, np.linspace(0.0, 0.8, 40), rtol=0, atol=0)
    # one line at one c_0: the whole chart is one group (one batched integration)
    groups = EXECUTOR.groups(plan.points)
    assert len(groups) == 1 and len(groups[0]) == 1600
    tables = plan.points[0].tables
    assert tables["transient"]["modes"] == 4 and tables["fluid"]["velocity"] == 5.0


# --------------------------------------------------------------------------- Fig. 1 and the map
def test_fig1_from_the_sweep_equals_the_case_solved_directly(tmp_path):
    """Independent path: the case built in Python, solved by solve_case (no sweep), and the
    continuum solver called directly; and the values survive the CSV table."""
    from fem_tether.continuum import continuum_modes
    from fem_tether.model import Case, RotatingTension, Solver, Tether
    from fem_tether.pipeline import solve_case

    mus = [0.1, 0.5]
    swept = study.rotating_sweep(mus, 3, "in_plane")
    for i, mu in enumerate(mus):
        tether = Tether(length=100.0, mass_per_length=0.5, axial_stiffness=1e14)
        model = RotatingTension(spin_rate=0.2, end_mass=50.0 / mu)
        result = solve_case(
            Case(
                name="one-point",
                tether=tether,
                tension=model,
                analyses=("perturbation",),
                solver=Solver(modes=3),
            )
        )
        assert result.passed
        sol = result.perturbation.planes["in_plane"].consistent
        assert_allclose(swept.first[i], sol.omega_squared_first, rtol=1e-13)
        assert_allclose(swept.second[i], sol.omega_squared_second, rtol=1e-13)
        assert_allclose(swept.reference[i], sol.omega_reference_squared, rtol=1e-13)
        exact = continuum_modes(tether, model, "in_plane", 3).omega_squared
        assert_allclose(swept.exact[i], exact, rtol=1e-13)
        assert_allclose(swept.mass_ratio[i], mu, rtol=1e-15)
    # eq. (7): omega*_n^2 = (n pi / l)^2 M_E l Omega^2 / rho - Omega^2, written out here
    n = np.arange(1, 4)
    star = (n * np.pi / 100.0) ** 2 * (50.0 / 0.1) * 100.0 * 0.04 / 0.5 - 0.04
    assert_allclose(swept.reference[0], star, rtol=1e-13)
    # the written table holds the same numbers (shortest exact repr)
    tables = study.rotating_sweep_tables(mus, 3, name="fig1-csv")
    out = run_sweep(load_sweep(tables), tmp_path, workers=1)
    assert out.exit_code == 0
    with out.table.open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    ref = [float(r["in_plane.perturbation_terms.reference_squared_2"]) for r in rows]
    assert ref == [float(v) for v in swept.reference[:, 1]]
    assert {p.name for p in out.figures} >= {
        "perturbation_fig1.png",
        "perturbation_accuracy_in_plane.png",
        "perturbation_accuracy_out_of_plane.png",
    }


def test_fig1_study_reads_the_bundled_sweep_and_its_check_passes():
    fig = study.fig1()
    assert fig.sweep.first.shape == (40, 3)
    assert_allclose(fig.sweep.mass_ratio, study.FIG1_MASS_RATIOS, rtol=1e-15)
    (check,) = fig.checks
    assert check.passed and check.rel_error < 1e-3
    # first order is exact to O(mu^2): the error grows with the mass ratio
    err = study.ratio_error(fig.sweep.first, fig.sweep.exact)[:, 0]
    assert np.all(np.diff(err[4:]) > 0)


def test_a_point_whose_own_verification_failed_is_named_by_the_study():
    rows = [dict(r) for r in study.sweep_rows(study.rotating_sweep_tables([0.1, 0.2, 0.3], 2))]
    assert study.sweep_from_rows(rows, "in_plane", 2).failed_points == ()
    rows[1]["exit_code"] = 1  # as a point whose closed form missed its quadrature
    assert study.sweep_from_rows(rows, "in_plane", 2).failed_points == (1,)


def test_a_bad_point_stops_the_study_with_the_case_error():
    from fem_tether.errors import CaseError

    tables = study.rotating_sweep_tables([0.1], 3)
    tables["tension"]["spin_rate"] = -0.2
    with pytest.raises(CaseError, match="spin_rate"):
        study.sweep_rows(tables)


# --------------------------------------------------------------------------- stability batch
def _assert_same_rows(batch, points):
    assert len(batch.rows) == len(points.rows)
    for a, b in zip(batch.rows, points.rows, strict=True):
        assert set(a) == set(b), set(a) ^ set(b)
        for key, value in b.items():
            if isinstance(value, float):
                assert_allclose(a[key], value, rtol=1e-12, atol=0, err_msg=key)
            else:
                assert a[key] == value, key


def test_stability_batch_gives_the_rows_of_the_point_path_at_one_point():
    plan = load_sweep(_chart_tables([0.565], [0.4], modes=3))
    assert batch_for(plan) is EXECUTOR
    batch, points = collect(plan, batch=True), collect(plan, batch=False)
    _assert_same_rows(batch, points)
    # the paper's Fig. 6 (c_0 = 5 m/s, mu = 0.4): the motion grows
    assert batch.rows[0]["stability.max_floquet_multiplier"] > 1.0


def test_a_divergent_point_is_the_same_failed_row_in_the_batch():
    # c_0 (1 + mu) = 11.9 m/s >= sqrt(T/rho_F) = 11.55 m/s: no solution (exit 3)
    plan = load_sweep(_chart_tables([0.565], [0.7], velocity=7.0))
    batch, points = collect(plan, batch=True), collect(plan, batch=False)
    _assert_same_rows(batch, points)
    assert batch.rows[0]["exit_code"] == 3 and "divergence" in batch.rows[0]["reason"]


@pytest.mark.slow
def test_stability_batch_gives_the_rows_of_the_point_path_on_a_grid():
    """2 lambda x 3 mu with the steady line (mu = 0) (a chart per point on the point path)."""
    plan = load_sweep(_chart_tables([0.3, 0.565], [0.0, 0.2, 0.4]))
    batch, points = collect(plan, batch=True), collect(plan, batch=False)
    _assert_same_rows(batch, points)
    assert [r["exit_code"] for r in batch.rows] == [0] * 6
    steady = [r for r in batch.rows if r["fluid.pulsation_amplitude"] == 0.0]
    assert all("stability.rk4_steps" not in r and r["stability.steady_flow"] for r in steady)


@pytest.mark.slow
def test_batched_groups_give_one_table_on_two_workers_and_on_dask(tmp_path):
    plan = load_sweep(_chart_tables([0.3, 0.565], [0.2, 0.4], outputs=OUTPUTS[:5]))
    one = run_sweep(plan, tmp_path / "one", workers=1, figures=False)
    two = run_sweep(plan, tmp_path / "two", workers=2, figures=False)
    assert two.table.read_text() == one.table.read_text()
    distributed = pytest.importorskip(
        "dask.distributed", reason="Dask is an optional extra (fem-tether[dask])"
    )
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        on_dask = run_sweep(
            plan, tmp_path / "dask", scheduler=cluster.scheduler_address, figures=False
        )
    assert on_dask.table.read_text() == one.table.read_text()
    # a rerun resumes every point (the batch writes each point's record)
    again = run_sweep(plan, tmp_path / "one", workers=1, figures=False)
    assert again.resumed == 4 and again.table.read_text() == one.table.read_text()


def test_the_batch_is_used_only_for_outputs_it_makes():
    assert batch_for(load_sweep(_chart_tables([0.565], [0.4], outputs=["checks"]))) is None
    tables = _chart_tables([0.565], [0.4])
    tables["case"]["analyses"] = ["modal", "stability"]
    assert batch_for(load_sweep(tables)) is None


def test_chart_sweep_agrees_with_the_analysis_chart_within_the_rk4_error():
    """The analysis's chart takes one RK4 step count per lambda column (the largest mu's),
    the sweep each point's own: they differ by the RK4 error model of each, steps
    (h rho)^5 / 120 of ||Phi||, times the multiplier's condition number."""
    from dataclasses import replace

    from fem_tether.cases import parse_case
    from fem_tether.galerkin import FlowParameters, GalerkinModel
    from fem_tether.stability import (
        monodromy_batch,
        multiplier_condition,
        rk4_monodromy_error,
        rk4_steps,
        stability_chart,
    )

    params = FlowParameters.from_case(parse_case({k: v for k, v in LINE.items()}))
    omega1 = float(fluid_string_omega(1, 100.0, 40.0, 0.5, 0.3, 5.0))
    ratios, mus = np.array([1.5, 2.9]), np.array([0.0, 0.2, 0.4])
    chart = flow.chart_sweep(_chart_tables(ratios * omega1, mus))
    model = GalerkinModel.from_params(replace(params, pulsation_amplitude=0.0), 2)
    ref = stability_chart(model, frequency_ratios=ratios, amplitudes=mus, workers=1, progress=False)
    assert_allclose(chart.frequency_ratio, ratios, rtol=1e-15)
    assert chart.modes == 2 and chart.velocity == 5.0
    for j, lam in enumerate(ratios * omega1):
        column = rk4_steps(model, float(mus.max()), lam)
        for i, mu in enumerate(mus):
            own = rk4_steps(model, mu, lam) if mu > 0 else column
            phi = monodromy_batch(model, [mu], lam, column)[0]
            bound = rk4_monodromy_error(model, mu, lam, column) + rk4_monodromy_error(
                model, mu, lam, own
            )
            tol = multiplier_condition(phi) * np.linalg.norm(phi, 2) * bound
            tol = tol / ref.max_multiplier[i, j] + 1e-12
            assert_allclose(chart.max_multiplier[i, j], ref.max_multiplier[i, j], rtol=tol)


@pytest.mark.slow
def test_the_bundled_chart_sweep_through_the_cli(tmp_path):
    from fem_tether.cli import main

    code = main(["sweep", flow.CHART_SWEEP, "--out", str(tmp_path), "--workers", "1"])
    folder = tmp_path / flow.CHART_SWEEP
    assert code == 0 and (folder / "stability_chart.png").is_file()
    with (folder / "sweep.csv").open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1600
    # the case of Fig. 6 sits in the combination tongue: the growing corner is there
    top = max(float(r["stability.max_floquet_multiplier"]) for r in rows)
    assert top > 1.1


@pytest.mark.slow
def test_the_bundled_fig1_sweep_through_the_cli_gives_the_study_data(tmp_path):
    from fem_tether.cli import main

    code = main(["sweep", study.FIG1_SWEEP, "--out", str(tmp_path), "--workers", "1"])
    folder = tmp_path / study.FIG1_SWEEP
    assert code == 0 and (folder / "perturbation_fig1.png").is_file()
    with (folder / "sweep.csv").open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    fig = study.fig1()
    exact = [float(r["in_plane.continuum.omega_squared_3"]) for r in rows]
    assert exact == [float(v) for v in fig.sweep.exact[:, 2]]
