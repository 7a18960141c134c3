"""The bundled flow cases (reconstructed Figs. 5-6, steady flow) through the analyses."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.analyses import stability as stability_analysis
from fem_tether.analyses import transient as transient_analysis
from fem_tether.cases import load_case
from fem_tether.errors import CaseError, SolveError
from fem_tether.exact import fluid_string_omega
from fem_tether.galerkin import FlowParameters, GalerkinModel, steady_flow_omega
from fem_tether.model import Fluid, StabilitySettings
from fem_tether.pipeline import EXIT_NO_SOLUTION, solve_case
from fem_tether.plots.flow import write_figures
from fem_tether.resources import cases_dir
from fem_tether.stability import floquet_multipliers


def bundled(name):
    case = load_case(cases_dir() / f"{name}.toml")
    assert case.name == name
    return case


def test_fig5_case_is_bounded_and_fig6_case_grows_with_the_margins():
    low, high = bundled("flow-fig5-bounded"), bundled("flow-fig6-growing")
    for case in (low, high):  # the paper's data
        assert case.tether.length == 100.0
        assert case.fluid.pulsation_amplitude == 0.4
        assert case.tether.damping_ratio == 0.01
    assert (low.fluid.velocity, high.fluid.velocity) == (1.0, 5.0)
    # the same tether and pulsation: they differ only in c_0
    assert dataclasses.replace(low.fluid, velocity=5.0) == high.fluid
    assert low.tether == high.tether and low.tension == high.tension
    res_low = floquet_multipliers(GalerkinModel.from_case(low), method="DOP853")
    res_high = floquet_multipliers(GalerkinModel.from_case(high), method="DOP853")
    assert res_low.max_abs <= 0.98 and res_low.stable
    assert res_high.max_abs >= 1.02 and not res_high.stable
    # the verdict does not hinge on the truncation: converged in N
    for n in (3, 8):
        assert floquet_multipliers(GalerkinModel.from_case(low, n)).max_abs <= 0.98
        assert floquet_multipliers(GalerkinModel.from_case(high, n)).max_abs >= 1.02
    # physically admissible: below divergence, tension positive everywhere
    for case in (low, high):
        p = FlowParameters.from_case(case)
        assert p.max_speed < 0.7 * p.divergence_speed
        assert p.min_local_tension().effective > 0.0


def test_fig6_transient_grows_at_the_floquet_rate_then_saturates(tmp_path):
    case = bundled("flow-fig6-growing")
    out = transient_analysis.run(case, {})
    g = out.results["transient"]["galerkin"]
    assert len(g["t"]) == len(g["midspan"]) == len(g["midspan_out"])
    assert 500 <= len(g["t"]) <= 5000
    assert g["t"][0] == 0.0 and g["t"][-1] == case.transient.duration
    res = floquet_multipliers(GalerkinModel.from_case(case))
    assert_allclose(g["growth_rate"], res.exponent, rtol=0.05)
    midspan = np.abs(np.asarray(g["midspan"]))
    assert midspan.max() > 100 * case.transient.initial_midspan
    # saturation by the stretching term: the last quarter no longer grows exponentially
    n = midspan.size
    assert midspan[3 * n // 4 :].max() < 2.0 * midspan[n // 2 : 3 * n // 4].max()
    paths = write_figures(case, out, tmp_path)
    assert [p.name for p in paths] == ["midspan.png"] and paths[0].stat().st_size > 10_000


def test_steady_case_checks_pass_and_the_frequency_is_the_exact_one():
    case = bundled("flow-steady")
    out = transient_analysis.run(case, {})
    names = {c.name: c for c in out.checks}
    kinds = {name: c.kind for name, c in names.items()}
    assert all(c.passed for c in out.checks), [c for c in out.checks if not c.passed]
    assert kinds == {
        "transient.galerkin.steady_omega_1.vs_exact": "verification",
        "transient.galerkin.steady_omega_2.vs_exact": "verification",
        "transient.galerkin.omega_1.one_mode_vs_eq30": "verification",
        "transient.galerkin.omega_1.vs_exact": "verification",
        "transient.galerkin.omega_1.vs_model": "consistency",
        "transient.galerkin.energy.drift": "consistency",  # same model: not verification
    }
    assert names["transient.galerkin.energy.drift"].value < 1e-8
    exact = fluid_string_omega(1, 100.0, 40.0, 0.5, 0.3, 5.0)
    assert_allclose(names["transient.galerkin.omega_1.vs_exact"].value, exact, rtol=2e-4)
    assert_allclose(steady_flow_omega(FlowParameters.from_case(case), 8)[0], exact, rtol=1e-4)
    # the a-priori bound (N = 8, gamma = 0.28) is tight: 1.3e-4, not the model's own error
    assert names["transient.galerkin.steady_omega_1.vs_exact"].tolerance < 2e-4
    # the amplitude shift of the backbone is reported with the history frequency
    g = out.results["transient"]["galerkin"]
    assert 3e-5 < g["amplitude_shift"] < 4e-5
    assert len(g["steady_omega"]) == 8
    assert {n.name for n in out.not_verified} == {
        "transient.galerkin.steady_omega_3-8",
        "transient.galerkin.growth_rate",
    }


def test_stability_analysis_results_and_chart(tmp_path):
    # the bundled case leaves its chart to the report's sweep (chart_points = 0)
    case = dataclasses.replace(bundled("flow-fig6-growing"), stability=StabilitySettings())
    out = stability_analysis.run(case, {})
    st = out.results["stability"]
    assert st["stable"] is False and st["max_floquet_multiplier"] >= 1.02
    chart = st["chart"]
    assert len(chart["frequency_ratio"]) == 40 and len(chart["amplitude"]) == 40
    assert all(len(row) == 40 for row in chart["max_multiplier"])
    assert all(c.passed for c in out.checks if c.kind == "verification")
    paths = write_figures(case, out, tmp_path)
    assert [p.name for p in paths] == ["stability_chart.png"]


def test_flow_beyond_divergence_is_no_solution_with_the_reason():
    case = bundled("flow-fig6-growing")
    fast = dataclasses.replace(
        case, fluid=Fluid(0.3, 9.0, 0.4, 0.565), analyses=("transient", "stability")
    )
    result = solve_case(fast)
    assert result.exit_code == EXIT_NO_SOLUTION
    assert "divergence" in result.error and "11.5" in result.error
    with pytest.raises(SolveError, match="divergence"):
        stability_analysis.run(fast, {})


def test_negative_local_tension_is_reported():
    case = bundled("flow-fig5-bounded")
    # c_dot max = c0 mu lambda = 1 * 0.9 * 3 = 2.7 m/s^2: rho_F c_dot L/2 = 40.5 N > T
    slack = dataclasses.replace(
        case,
        fluid=Fluid(0.3, 1.0, 0.9, 3.0),
        transient=dataclasses.replace(case.transient, duration=20.0),
    )
    out = transient_analysis.run(slack, {})
    g = out.results["transient"]["galerkin"]
    assert g["min_local_tension"] < 0
    assert any("negative" in note for note in g["notes"])


def test_report_section_without_cases_has_the_order_check(tmp_path):
    from fem_tether.report.blocks import Section
    from fem_tether.report.sections import flow

    section = flow.build([], tmp_path)
    assert isinstance(section, Section)
    (check,) = section.checks
    assert check.name == "flow.galerkin.steady_omega_1.order_in_modes" and check.passed
    assert abs(check.value - 3.0) < 0.3


def test_report_section_says_what_the_model_leaves_out(tmp_path):
    """Issue 9: a case with EI gets its note in the flow section of the report."""
    from fem_tether.model import Case, Tether, Transient, UniformTension
    from fem_tether.report.blocks import Paragraph, Section
    from fem_tether.report.sections import flow

    case = Case(
        name="bent-hose",
        tether=Tether(30.0, 0.45, 2e6, bending_stiffness=50.0),
        tension=UniformTension(200.0),
        analyses=("transient",),
        fluid=Fluid(0.506707, 2.0, 0.0, 0.0),
        transient=Transient(20.0, 0.02, 8),
    )
    result = solve_case(case)
    assert any("leaves out the bending stiffness" in n for n in result.results["notes"])

    def paragraphs(block):
        if isinstance(block, Paragraph):
            yield block.text
        elif isinstance(block, Section):
            for b in block.blocks:
                yield from paragraphs(b)

    text = list(paragraphs(flow.build([result], tmp_path)))
    assert any("bent-hose" in t and "leaves out the bending stiffness EI = 50" in t for t in text)


def test_a_mean_flow_whose_dynamic_pressure_underflows_is_not_verified_not_a_crash():
    # c_0 = 4.45e-310 m/s (found by the envelope property test): rho_F c_0^2 underflows
    # to 0, so no pulsation amplitude reaches the Mathieu check's eps; the check must say
    # why instead of dividing by zero (the whole case: tests/test_envelope_properties.py)
    case = bundled("flow-fig6-growing")
    fluid = dataclasses.replace(case.fluid, velocity=4.4501477170139e-310)
    model = GalerkinModel.from_case(dataclasses.replace(case, fluid=fluid))
    outcome = stability_analysis.mathieu_check(model, {})
    assert not hasattr(outcome, "passed"), outcome  # NotVerified, not a check
    assert "no parametric modulation" in outcome.reason


def test_chart_points_sets_the_chart_grid_and_zero_leaves_it_out(tmp_path):
    from fem_tether.case_tables import case_tables

    base = bundled("flow-fig6-growing")
    assert base.stability.chart_points == 0  # the report draws its chart from the sweep
    none = stability_analysis.run(base, {})
    assert "chart" not in none.results["stability"]
    assert "stability.chart" not in {c.name for c in none.checks}
    assert write_figures(base, none, tmp_path) == []
    small = dataclasses.replace(base, stability=StabilitySettings(chart_points=3))
    out = stability_analysis.run(small, {})
    chart = out.results["stability"]["chart"]
    assert chart["frequency_ratio"] == [0.5, 2.5, 4.5] and chart["amplitude"] == [0.0, 0.4, 0.8]
    assert [len(row) for row in chart["max_multiplier"]] == [3, 3, 3]
    # the chart does not change the case's own multipliers
    assert (
        out.results["stability"]["max_floquet_multiplier"]
        == (none.results["stability"]["max_floquet_multiplier"])
    )
    assert case_tables(small)["stability"] == {"chart_points": 3}  # Python case -> tables


@pytest.mark.parametrize("value", ["1", "-1", "201", "2.5", '"many"'])
def test_chart_points_out_of_range_is_bad_input_naming_the_key(tmp_path, value):
    original = (cases_dir() / "flow-fig6-growing.toml").read_text(encoding="utf-8")
    path = tmp_path / "bad.toml"
    path.write_text(original.replace("chart_points = 0", f"chart_points = {value}"), "utf-8")
    with pytest.raises(CaseError, match="chart_points"):
        load_case(path)


def test_a_stability_table_without_the_stability_analysis_is_bad_input(tmp_path):
    original = (cases_dir() / "flow-fig6-growing.toml").read_text(encoding="utf-8")
    path = tmp_path / "bad.toml"
    path.write_text(
        original.replace(
            'analyses = ["modal", "transient", "stability"]', 'analyses = ["modal", "transient"]'
        ),
        "utf-8",
    )
    with pytest.raises(CaseError, match=r"\[stability\]"):
        load_case(path)
