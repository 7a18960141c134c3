"""Figure of the FEM verification study: error against DOFs with the observed orders."""

from __future__ import annotations

from pathlib import Path

import matplotlib.ticker

from fem_tether.plots._figure import new_figure, save_figure
from fem_tether.studies.verification import ERROR_FLOOR, ProblemStudy


def convergence_figure(study: ProblemStudy, path: Path) -> Path:
    """Max relative frequency error vs DOFs per element order, expected slopes dotted."""
    problem = study.problem
    fig, ax = new_figure(figsize=(6.4, 4.4))
    for s in study.series:
        ax.loglog(
            s.dofs,
            s.errors,
            "o-",
            label=f"p = {s.order}: observed order {s.observed_order:.2f} (expected {2 * s.order})",
        )
        ref = s.errors[-1] * (s.dofs / s.dofs[-1]) ** (-2.0 * s.order)
        ax.loglog(s.dofs, ref, ":", color=ax.lines[-1].get_color(), lw=1)
    ax.axhline(ERROR_FLOOR, color="0.6", lw=0.8, ls="--", label="round-off floor (not fitted)")
    ax.set_xlabel("degrees of freedom of the eigenproblem [-]")
    ax.set_ylabel("max relative frequency error [-]")
    ax.set_title(
        f"{problem.title}: {problem.plane.replace('_', '-')} modes "
        f"{', '.join(str(m + 1) for m in problem.modes)}",
        fontsize=10,
    )
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xticks([10, 20, 50, 100])
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)
