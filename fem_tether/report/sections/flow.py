"""Report section: Section III of the paper, flow-induced vibrations.

Renders :mod:`fem_tether.studies.flow` (the steady-flow eigenvalues of the Galerkin
model against the exact string with flow and eq. (30), the measured convergence order
in the number of modes N, a validation-wide check, the eq. (30) error against the
speed, and the convergence in N of the Floquet exponent of the unstable case) and, from
the cases run (those with a ``[fluid]`` table), the reconstructed Figs. 5-6
(dimensionless midspan histories with envelope and fitted growth rate; the cases' own
figures), the stability charts with each case placed on it, and the Floquet verdicts
against the paper. The errata of eq. (27) come from ``validation/errata/galerkin.toml``.
"""

from __future__ import annotations

import shutil
import tomllib
from collections.abc import Sequence
from pathlib import Path

from fem_tether.analyses.stability import chart_to_json
from fem_tether.galerkin import FlowParameters
from fem_tether.plots.flow import midspan_history, stability_map
from fem_tether.report import format as fmt
from fem_tether.report.blocks import Figure, Paragraph, Section, Table
from fem_tether.report.sections._study import Prefetched, study_result
from fem_tether.studies import flow as study
from fem_tether.studies.flow import FloquetConvergence, SteadyFlowStudy

TITLE = "Section III of the paper: flow-induced vibrations"
#: The paper's verdicts for the reconstructed figures.
PAPER = {
    "flow-fig5-bounded": ("Fig. 5", "bounded (steady state motion)", 0.98),
    "flow-fig6-growing": ("Fig. 6", "grows exponentially", 1.02),
}


def _stem(name: str) -> str:
    return name if name.startswith("flow") else f"flow-{name}"


def _flow_results(results: Sequence) -> list:
    out = []
    for r in results:
        case = getattr(r, "case", None)
        data = getattr(r, "results", None) or {}
        if case is not None and case.fluid is not None and data:
            out.append(r)
    return out


def _eigen_section(steady: SteadyFlowStudy, fem_omega) -> Section:
    p = steady.params
    ex, e30, g4, g16 = steady.exact, steady.eq30, steady.galerkin_4, steady.galerkin_16
    header = (
        "mode",
        "exact [rad/s]",
        "Galerkin N=4",
        "err",
        "Galerkin N=16",
        "err",
        "eq. (30)",
        "err",
    )
    if fem_omega is not None:
        header += ("FEM (stretched) [rad/s]", "err")
    rows = []
    for k in range(4):
        row = (
            str(k + 1),
            fmt.number(ex[k]),
            fmt.number(g4[k]),
            fmt.error((g4[k] - ex[k]) / ex[k]),
            fmt.number(g16[k]),
            fmt.error((g16[k] - ex[k]) / ex[k]),
            fmt.number(e30[k]),
            fmt.error((e30[k] - ex[k]) / ex[k]),
        )
        if fem_omega is not None and len(fem_omega) > k:
            row += (fmt.number(fem_omega[k]), fmt.error((fem_omega[k] - ex[k]) / ex[k]))
        elif fem_omega is not None:
            row += ("", "")
        rows.append(row)
    table = Table(
        header,
        tuple(rows),
        caption=(
            f"Steady flow c_0 = {p.velocity:g} m/s, T = {p.tension:g} N, rho_F = "
            f"{p.fluid_mass_per_length:g} kg/m, rho_T = {p.tether_mass_per_length:g} kg/m, "
            f"L = {p.length:g} m: frequencies of the quadratic eigenproblem "
            "(s^2 I + s c_0 G + K) q = 0 against the exact pinned-pinned string with flow; "
            "err = relative error."
        ),
    )
    errs, rates = steady.errors, steady.observed_orders
    conv = Table(
        ("N (modes per plane)", "mode 1 rel. error", "mode 2 rel. error"),
        tuple(
            (str(m), fmt.error(errs[i, 0]), fmt.error(errs[i, 1]))
            for i, m in enumerate(steady.table_modes)
        ),
        caption=(
            f"Convergence in N: observed order {rates[0]:.3f} (mode 1), "
            f"{rates[1]:.3f} (mode 2), fitted over N = "
            f"{', '.join(map(str, study.ORDER_MODES))}; expected "
            f"{study.EXPECTED_ORDER:g}."
        ),
    )
    e30_rows = []
    for c, w_ex, w30 in zip(
        steady.speeds, steady.exact_vs_speed, steady.eq30_vs_speed, strict=True
    ):
        e30_rows.append(
            (
                fmt.number(c, 3),
                fmt.number(w_ex),
                fmt.number(w30),
                f"{100 * (w30 - w_ex) / w_ex:.3g} %",
            )
        )
    e30_table = Table(
        ("c [m/s]", "exact omega_1 [rad/s]", "eq. (30) [rad/s]", "eq. (30) error"),
        tuple(e30_rows),
        caption=(
            "Eq. (30) leaves out the gyroscopic (Coriolis) term 2 rho_F c v_xt; "
            "its error grows with the speed up to the divergence speed "
            f"sqrt(T/rho_F) = {p.divergence_speed:.4g} m/s, where both vanish."
        ),
    )
    text = Paragraph(
        "With one mode the Galerkin model gives eq. (30) exactly (the gyroscopic matrix has "
        "zero diagonal); with N modes the skew gyroscopic coupling lowers the frequencies "
        "towards the exact ones, omega_n = n pi (T - rho_F c^2) / (L sqrt((rho_F + rho_T) T "
        "- rho_F rho_T c^2)). The sine basis is not the flow mode shape (which carries a "
        "travelling phase), so convergence is algebraic, of order 3 in N. The FEM column "
        "(when the case ran its modal analysis) is the stretched cable with the moving "
        "fluid: it differs from the inextensible exact values by O(T/EA)."
    )
    return Section("Steady-flow eigenvalues", (text, table, conv, e30_table))


def _model_notes(r) -> list[str]:
    """The case's notes of the flow analyses (what the model leaves out, lost diagnostics)."""
    prefixes = ("transient: ", "stability: ")
    return [n for n in (r.results.get("notes") or []) if n.startswith(prefixes)]


def _case_figure(r, filename: str, figure_dir: Path) -> Path | None:
    """The case's own figure ``filename``, under the appendix's name ``<case>--<file>``
    (one file for both sections, not a second drawing), or None when it wrote none."""
    for path in getattr(r, "figures", None) or ():
        path = Path(path)
        if path.name == filename and path.is_file():
            target = Path(figure_dir) / f"{r.case.name}--{filename}"
            shutil.copyfile(path, target)
            return target
    return None


#: Where the chart of a case with a bundled chart sweep comes from (figure caption).
_CHART_SOURCE = (
    f" The chart is the sweep `cases/sweeps/{study.CHART_SWEEP}.toml` (40 x 40 points "
    "(lambda, mu), each the stability analysis of `fem-tether run` at that point, solved "
    "by its batch executor; `fem-tether sweep "
    f"{study.CHART_SWEEP} --out DIR` writes its table and this figure). Each point "
    "takes its own RK4 step count, as `run` does there (a case's own chart, "
    "`stability.chart_points`, takes one per lambda column: the two differ by the "
    "RK4 error, below 1e-7)."
)


def _figures_section(flows: list, figure_dir: Path, charts: dict | None = None) -> Section:
    """The reconstructed figures; ``charts``: case name -> the StabilityChart of its
    bundled chart sweep (drawn instead of the case's own chart)."""
    charts = charts or {}
    blocks = []
    rows = []
    for r in flows:
        g = r.results.get("transient", {}).get("galerkin")
        st = r.results.get("stability")
        name = r.case.name
        fig_no, verdict, margin = PAPER.get(name, ("", "", None))
        if g is not None:
            title = (
                f"{fig_no + ' reconstructed: ' if fig_no else ''}{name}, c_0 = "
                f"{r.case.fluid.velocity:g} m/s, mu = {r.case.fluid.pulsation_amplitude:g}"
            )
            path = _case_figure(r, "midspan.png", figure_dir) or midspan_history(
                name,
                g,
                r.case.tether.length,
                figure_dir / f"{_stem(name)}-midspan.png",
                title=title,
            )
            cap = (
                f"{fig_no + ' reconstructed. ' if fig_no else ''}{name}: midspan "
                "deflection v(l/2)/l (and w(l/2)/l) against omega_1 t, "
                f"omega_1 = {g['omega1']:.5g} rad/s of eq. (30); {g['modes']} modes per "
                f"plane, {g['method']}."
            )
            if "growth_rate" in g:
                t0, t1 = g["growth_window"]
                cap += (
                    f" Envelope fit over t in [{t0:.0f}, {t1:.0f}] s: sigma = "
                    f"{g['growth_rate']:.4g} 1/s."
                )
            blocks.append(Figure(path, cap))
            if g.get("notes"):
                blocks.append(Paragraph("**Warning** " + "; ".join(g["notes"])))
        left_out = _model_notes(r)
        if left_out:
            blocks.append(Paragraph(f"**Note** ({name}) " + "; ".join(left_out)))
        swept = charts.get(name)
        if st is not None and ("chart" in st or swept is not None):
            points = []
            if not st.get("steady_flow"):
                points.append(
                    (
                        st["frequency_ratio"],
                        r.case.fluid.pulsation_amplitude,
                        f"{name} ({st['max_floquet_multiplier']:.3f})",
                    )
                )
            if swept is not None:
                chart, source = chart_to_json(swept), _CHART_SOURCE
                path = stability_map(
                    name, chart, figure_dir / f"{_stem(name)}-chart-sweep.png", points
                )
            else:
                chart, source = st["chart"], ""
                path = _case_figure(r, "stability_chart.png", figure_dir) or stability_map(
                    name, chart, figure_dir / f"{_stem(name)}-chart.png", points
                )
            blocks.append(
                Figure(
                    path,
                    (
                        f"Stability chart at c_0 = {r.case.fluid.velocity:g} m/s: largest |Floquet "
                        f"multiplier| over (lambda/omega_1, mu), {chart['modes']} modes per "
                        "plane, the case marked; dotted lines at lambda/omega_1 = (r + s)/k "
                        "(principal tongues r = s, combination tongues r != s)." + source
                    ),
                )
            )
            if not st.get("steady_flow"):
                sigma_t = g.get("growth_rate") if g is not None else None
                ok = ""
                if margin is not None:
                    good = (
                        st["max_floquet_multiplier"] <= margin
                        if margin < 1
                        else st["max_floquet_multiplier"] >= margin
                    )
                    ok = f"{verdict}: {'reproduced' if good else 'NOT reproduced'}"
                rows.append(
                    (
                        name,
                        fmt.number(r.case.fluid.velocity, 3),
                        fmt.number(st["frequency_ratio"], 4),
                        fmt.number(st["max_floquet_multiplier"], 5),
                        "stable" if st["stable"] else "unstable",
                        fmt.number(st["floquet_exponent"], 4),
                        "" if sigma_t is None else fmt.number(sigma_t, 4),
                        ok,
                    )
                )
    if rows:
        blocks.append(
            Table(
                (
                    "case",
                    "c_0 [m/s]",
                    "lambda/omega_1",
                    "max |multiplier|",
                    "Floquet",
                    "exponent [1/s]",
                    "transient sigma [1/s]",
                    "paper",
                ),
                tuple(rows),
                caption=(
                    "Floquet verdicts of the pulsating cases (margins: <= 0.98 bounded, >= 1.02 "
                    "growing) with the growth rate fitted to the direct transient."
                ),
            )
        )
    if not blocks:
        blocks.append(Paragraph("No flow case was run (cases/flow-*.toml)."))
    intro = Paragraph(
        "The paper gives L = 100 m, mu = 0.40 and 1 % damping but not T_EFF, rho_F, "
        "rho_T, EA or lambda. The bundled cases `flow-fig5-bounded` and `flow-fig6-growing` "
        "use a hose of rho_F = 0.3 kg/m, rho_T = 0.5 kg/m, T_EFF = 40 N, EA = 1e5 N and "
        "lambda = 0.565 rad/s (their comments give the reasons). Why 1 m/s stays bounded "
        "and 5 m/s grows: the pulsation modulates the stiffness T - rho_F c^2 by "
        "2 mu rho_F c_0^2 and couples the modes through c(t) G and c_dot(t) A, all growing "
        "with c_0; at 5 m/s lambda lies inside the combination tongue near "
        "omega_1 + omega_2 ~ 3 omega_1, whose tip is at mu ~ 0.15, while at 1 m/s every "
        "tongue at mu = 0.4 is closed by the damping. The growth saturates later through "
        "the stretching (EA) term, which detunes the resonance."
    )
    return Section("Reconstruction of Figs. 5-6 and stability charts", (intro, *blocks))


def _floquet_section(conv: FloquetConvergence) -> Section:
    rows = tuple(
        (str(n), fmt.number(m, 6), fmt.number(e, 5))
        for n, m, e in zip(conv.modes, conv.max_multiplier, conv.exponent, strict=True)
    )
    n_case, n_last = conv.case.transient.modes, int(conv.modes[-1])
    at_case = conv.exponent_at(n_case) if n_case in conv.modes else conv.exponent_at(4)
    spread = 100 * (at_case - conv.exponent_at(n_last)) / conv.exponent_at(n_last)
    return Section(
        "Convergence of the Floquet verdict in N",
        (
            Paragraph(
                "The c_dot coupling entries 8 n^3 r / (n^2 - r^2)^2 decay only like 1/n, "
                "so the Floquet exponent converges slowly in N: the case's N = "
                f"{n_case} is {spread:+.1f} % from N = {n_last}. The multiplier, and with "
                "it the verdict, is settled from N = 3 on."
            ),
            Table(
                ("N", "max |multiplier|", "Floquet exponent [1/s]"),
                rows,
                caption=f"{conv.case.name}: largest multiplier per pulsation period.",
            ),
        ),
    )


def _errata_table() -> Section:
    from fem_tether.resources import validation_file

    try:
        data = tomllib.loads(validation_file("errata/galerkin.toml").read_text("utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        return Section("Errata of eqs. (26)-(30)", (Paragraph(f"[[ERROR]] {exc}"),))
    rows = tuple(
        (
            e["equation"],
            f"`{e['printed']}`",
            f"`{e['corrected']}`",
            e["evidence"] + (f" (test: `{e['test']}`)" if e.get("test") else ""),
        )
        for e in data.get("erratum", [])
    )
    return Section(
        "Errata of eqs. (26)-(30)",
        (
            Table(
                ("equation", "printed", "corrected", "evidence"),
                rows,
                caption="Derived again from PDE (26) with sine modes and checked by quadrature.",
            ),
        ),
    )


def study_inputs(cases: Sequence) -> tuple:
    """What the flow study depends on, given the cases run (those with a fluid).

    Returns
    -------
    (FlowParameters, Case or None, bool)
        The first steady-flow case's line (else :data:`fem_tether.studies.flow.REFERENCE`),
        the case ``flow-fig6-growing`` whose Floquet exponent is converged in N, and
        whether the stability chart of :data:`fem_tether.studies.flow.CHART_CASE` is
        drawn (that case ran its stability analysis).
    """
    flows = [c for c in cases if c.fluid is not None]
    steady = next((c for c in flows if c.fluid.pulsation_amplitude == 0.0), None)
    params = FlowParameters.from_case(steady) if steady is not None else study.REFERENCE
    growing = next((c for c in flows if c.name == "flow-fig6-growing"), None)
    chart = any(c.name == study.CHART_CASE and "stability" in c.analyses for c in flows)
    return params, growing, chart


def study_key(inputs: tuple) -> tuple:
    """The inputs as a comparable key (the case by its name and file hash)."""
    params, growing, chart = inputs
    return params, None if growing is None else (growing.name, growing.sha256), chart


def run_study(inputs: tuple) -> tuple:
    """The flow study of ``inputs`` (:func:`study_inputs`) and the charts it draws.

    Returns
    -------
    (FlowStudy, dict of str to StabilityChart)
    """
    params, growing, chart = inputs
    charts = {study.CHART_CASE: study.chart_sweep()} if chart else {}
    return study.run(params, growing), charts


def build(results: Sequence, figure_dir: Path, prefetched: Prefetched | None = None) -> Section:
    """The flow section (see the module docstring)."""
    figure_dir = Path(figure_dir)
    flows = _flow_results(results)
    steady = next((r for r in flows if r.case.fluid.pulsation_amplitude == 0.0), None)
    fem = None
    if steady is not None:
        fem = steady.results.get("modal", {}).get("in_plane", {}).get("fem", {}).get("omega")
    params, growing, _ = study_inputs([r.case for r in flows])
    # the chart when that case did run its stability analysis (its results say so)
    chart = any(r.case.name == study.CHART_CASE and "stability" in r.results for r in flows)
    inputs = (params, growing, chart)
    result, charts = study_result(prefetched, study_key(inputs), lambda: run_study(inputs))
    blocks = [
        Paragraph(
            "The Galerkin model is the paper's eq. (27) derived again from PDE (26) with "
            "pinned-pinned sine modes, N per plane, both planes coupled by the stretching "
            "term, mass-proportional damping kappa_0 rho_T/(rho_F + rho_T) = 2 zeta omega_1 "
            "(omega_1 of the line at rest). Two misprints of eq. (27) are corrected (the "
            "gyroscopic sum acts on the other modes' velocities; the c_dot sum has the "
            "squared denominator), see the errata below. Eq. (26) itself follows from "
            "eqs. (23)-(25) without longitudinal inertia: the axial force "
            "N = (EA/2l) int (v_x^2 + w_x^2) dx - rho_F c_dot (l/2 - x) carries the "
            "local tension change, and its slope cancels the rho_F c_dot v_x term of (24). "
            "Transients: DOP853 (rtol 1e-10) by default, or the paper's fixed-step RK4 "
            "(6000 steps per cycle); Floquet multipliers: batched RK4 monodromy over one "
            "pulsation period 2 pi/lambda, checked against DOP853 on the same model "
            "(consistency), its one-mode reduction against the first-order Mathieu tongue "
            "and its steady-flow limit against the exact string (verification). The model "
            "is a string: a bending stiffness EI of the case is left out (each case says so "
            "in its notes)."
        ),
        _figures_section(flows, figure_dir, charts),
        _eigen_section(result.steady, fem),
    ]
    if result.floquet is not None:
        blocks.append(_floquet_section(result.floquet))
    blocks.append(_errata_table())
    return Section(TITLE, tuple(blocks), checks=result.checks)
