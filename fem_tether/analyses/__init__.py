"""The analysis registry: each analysis name -> its ``run`` function and figure writer.

``REGISTRY`` holds one :class:`~fem_tether.analysis.Analysis` per name of
:data:`fem_tether.vocabulary.ANALYSES`, in that (pipeline) order; the pipeline and the
CLI read it, and ``tests/test_api.py`` checks that the two agree. Follow a case from
``fem_tether.pipeline.solve_case`` through ``REGISTRY[name].run`` into the module
imported below.

Adding an analysis: write ``fem_tether/analyses/<name>.py`` with
``run(case, previous) -> AnalysisOutput`` (see :mod:`fem_tether.analysis`), add its
name to ``AnalysisName`` in :mod:`fem_tether.vocabulary` (pipeline order) and its line
to ``REGISTRY`` here; if it draws figures, a three-line writer like those below.

The figure writers import the plotting modules when they are called, not here:
plotting loads matplotlib, and solving a case (``solve_case``) must not.
"""

from __future__ import annotations

from pathlib import Path

from fem_tether.analyses import exudyn, forced, modal, perturbation, stability, transient
from fem_tether.analysis import Analysis, AnalysisOutput
from fem_tether.model import Case


def _modal_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    from fem_tether.plots import modal as plots

    return plots.write_figures(case, output, directory)


def _perturbation_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    from fem_tether.plots import perturbation as plots

    return plots.write_figures(case, output, directory)


def _flow_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    from fem_tether.plots import flow as plots  # transient and stability alike

    return plots.write_figures(case, output, directory)


def _exudyn_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    from fem_tether.plots import exudyn as plots

    return plots.write_figures(case, output, directory)


def _forced_figures(case: Case, output: AnalysisOutput, directory: Path) -> list[Path]:
    from fem_tether.plots import forced as plots

    return plots.write_figures(case, output, directory)


#: Analysis name -> its functions, in pipeline order. A dict, so that a test may put
#: its own entry in place of one (``monkeypatch.setitem``).
REGISTRY: dict[str, Analysis] = {
    entry.name: entry
    for entry in (
        Analysis("modal", modal.run, _modal_figures),
        Analysis("perturbation", perturbation.run, _perturbation_figures),
        Analysis("transient", transient.run, _flow_figures),
        Analysis("stability", stability.run, _flow_figures),
        Analysis("exudyn", exudyn.run, _exudyn_figures),
        Analysis("forced", forced.run, _forced_figures),
    )
}

__all__ = ["REGISTRY"]
