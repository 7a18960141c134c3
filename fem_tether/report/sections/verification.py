"""Report section: verification of the cable FEM against exact solutions.

Renders :mod:`fem_tether.studies.verification` (the computation, its checks): per
problem the error-vs-DOFs figure and the table of errors with the observed orders.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from fem_tether.plots.verification import convergence_figure
from fem_tether.report import format as fmt
from fem_tether.report.blocks import Figure, Paragraph, Section, Table
from fem_tether.report.sections._study import Prefetched, study_result
from fem_tether.studies import verification as study
from fem_tether.studies.verification import ProblemStudy

TITLE = "Verification against exact solutions"


def _table(result: ProblemStudy) -> Table:
    problem = result.problem
    rows = []
    for s in result.series:
        for el, d, e in zip(s.elements, s.dofs, s.errors, strict=True):
            rows.append((str(s.order), str(el), str(d), fmt.error(e)))
        rows.append(
            (
                str(s.order),
                "observed order",
                fmt.number(s.observed_order, 3),
                f"expected {2 * s.order}",
            )
        )
    return Table(
        ("order p", "elements", "DOFs", "max relative error"),
        tuple(rows),
        caption=f"{problem.title}: {problem.plane.replace('_', '-')} modes "
        f"{', '.join(str(m + 1) for m in problem.modes)} vs exact",
    )


def study_inputs(cases: Sequence) -> tuple:
    """What this section's study depends on, given the cases run: nothing (``()``)."""
    del cases
    return ()


def run_study(inputs: tuple = ()):
    """The study of this section (:func:`fem_tether.studies.verification.run`)."""
    del inputs
    return study.run()


def build(results: Sequence, figure_dir: Path, prefetched: Prefetched | None = None) -> Section:
    """The verification section; ``results`` (the cases run) are not needed here."""
    blocks = [
        Paragraph(
            "The FEM solved at a few refinements and element orders p on two problems with "
            "exact frequencies. Lagrange elements of order p should converge as DOFs^(-2p) for "
            "eigenvalues; the observed order is the slope of a least-squares fit of log(error) "
            f"against log(DOFs) through the {study.FIT_POINTS} finest meshes (the asymptotic "
            f"range), errors below {study.ERROR_FLOOR:g} (round-off) left out. A check "
            f"fails when the observed order is off by more than {study.ORDER_TOLERANCE:.0%} or "
            f"the finest mesh misses an exact frequency by more than "
            f"{study.FINEST_TOLERANCE:g}."
        )
    ]
    result = study_result(prefetched, (), run_study)
    for problem_study in result.problems:
        problem = problem_study.problem
        path = convergence_figure(
            problem_study, Path(figure_dir) / f"verification-{problem.key}.png"
        )
        blocks.append(
            Section(
                problem.title,
                (
                    Figure(
                        path,
                        f"{problem.title}: error vs DOFs with the observed orders "
                        "(dotted: the expected slope -2p through the finest mesh).",
                    ),
                    _table(problem_study),
                ),
            )
        )
    return Section(TITLE, tuple(blocks), result.checks)
