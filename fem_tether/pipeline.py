"""Run the analyses a case asks for, in order, into one :class:`CaseResult`.

Data flows one way: Case -> analyses (``fem_tether/analyses/<name>.py``, each a pure
``run(case, previous) -> AnalysisOutput``) -> results.json fragment + checks ->
files. Output for a case is written into a temporary folder and renamed into
place only when everything succeeded, so a failed solve leaves nothing half written.
"""

from __future__ import annotations

import importlib
import shutil
import sys
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from fem_tether.analysis import AnalysisOutput
from fem_tether.errors import SolveError
from fem_tether.model import Case
from fem_tether.results import SCHEMA_VERSION, atomic_write_text, deep_merge, provenance, to_json

#: Exit codes of the contract.
EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT, EXIT_NO_SOLUTION = 0, 1, 2, 3

#: Analysis name -> module implementing ``run`` (and, in fem_tether.plots, figures).
ANALYSES = {
    "modal": "fem_tether.analyses.modal",
    "perturbation": "fem_tether.analyses.perturbation",
    "transient": "fem_tether.analyses.transient",
    "stability": "fem_tether.analyses.stability",
    "exudyn": "fem_tether.analyses.exudyn",
}
#: Analysis name -> plotting module with ``write_figures(case, output, directory)``.
PLOTS = {
    "modal": "fem_tether.plots.modal",
    "perturbation": "fem_tether.plots.perturbation",
    "transient": "fem_tether.plots.flow",
    "stability": "fem_tether.plots.flow",
    "exudyn": "fem_tether.plots.exudyn",
}


def worst_exit_code(codes) -> int:
    """Combine exit codes of several cases: 2 > 3 > 1 > 0."""
    rank = {EXIT_OK: 0, EXIT_CHECK_FAILED: 1, EXIT_NO_SOLUTION: 2, EXIT_BAD_INPUT: 3}
    codes = list(codes)
    return max(codes, key=lambda c: rank[c]) if codes else EXIT_OK


@dataclass(frozen=True)
class CaseResult:
    """Everything one case produced.

    Parameters
    ----------
    case : Case
    results : dict
        Exactly the results.json content (empty when there was no solution).
    outputs : mapping of str to AnalysisOutput
        Per analysis, with the rich ``data`` objects for figures and the report.
    figures : tuple of Path
        Figures written (final locations).
    exit_code : int
        0: every verification check passed; 1: one failed; 3: no solution.
    error : str or None
        Why there was no solution.
    """

    case: Case
    results: dict
    outputs: Mapping[str, AnalysisOutput] = field(default_factory=dict)
    figures: tuple[Path, ...] = ()
    exit_code: int = EXIT_OK
    error: str | None = None

    @property
    def checks(self) -> list[dict]:
        return list(self.results.get("checks", []))

    @property
    def failed_checks(self) -> list[dict]:
        return [c for c in self.checks if c["kind"] == "verification" and not c["passed"]]


def _progress_none(message: str) -> None:
    pass


def solve_case(case: Case, *, progress: Callable[[str], None] = _progress_none) -> CaseResult:
    """Run the case's analyses in memory; write nothing.

    Raises nothing for a failed solve: a :class:`SolveError` becomes
    ``exit_code = 3`` with ``error`` saying which and why.
    """
    outputs: dict[str, AnalysisOutput] = {}
    results: dict = {"schema": SCHEMA_VERSION, "case": case.name}
    checks = []
    timing = {}
    for name in case.analyses:
        progress(f"{case.name}: {name} ...")
        module = importlib.import_module(ANALYSES[name])
        try:
            out = module.run(case, outputs)
        except SolveError as exc:
            return CaseResult(case, {}, outputs, (), EXIT_NO_SOLUTION,
                              f"{case.name}: {name}: no solution: {exc}")
        outputs[name] = out
        deep_merge(results, out.results)
        checks += [c.to_dict() for c in out.checks]
        timing[name] = round(float(out.timing), 6)
        progress(f"{case.name}: {name} done in {out.timing:.3g} s")
    names = [c["name"] for c in checks]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise RuntimeError(f"duplicate check names in case {case.name}: {dup}")
    unused = sorted(set(case.tolerances) - set(names))
    if unused:
        print(f"warning: {case.source}: tolerances {', '.join(unused)} match no check of "
              f"this case; checks are: {', '.join(names)}", file=sys.stderr)
    results["checks"] = checks
    results["timing"] = timing
    results["provenance"] = provenance(case.sha256)
    failed = any(c["kind"] == "verification" and not c["passed"] for c in checks)
    return CaseResult(case, results, outputs, (), EXIT_CHECK_FAILED if failed else EXIT_OK)


def write_case(result: CaseResult, out_dir: Path, *, figures: bool = True) -> CaseResult:
    """Write ``out_dir/<name>/results.json`` (+ figures) atomically; return the updated result.

    The case folder is built under a temporary name and renamed into place, so an
    exception while plotting leaves the previous output (or nothing) behind.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    final = out_dir / result.case.name
    tmp = Path(tempfile.mkdtemp(dir=out_dir, prefix=f".{result.case.name}."))
    try:
        written = []
        if figures:
            for name, output in result.outputs.items():
                if name in PLOTS:
                    module = importlib.import_module(PLOTS[name])
                    written += module.write_figures(result.case, output, tmp)
        atomic_write_text(tmp / "results.json", to_json(result.results))
        if final.exists():
            shutil.rmtree(final)
        tmp.rename(final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    moved = tuple(final / Path(p).relative_to(tmp) for p in written)
    return CaseResult(result.case, result.results, result.outputs, moved, result.exit_code,
                      result.error)


def run_case(case: Case, *, out_dir: Path | None = None, figures: bool = True,
             progress: Callable[[str], None] = _progress_none) -> CaseResult:
    """Solve a case and, when ``out_dir`` is given and it solved, write its results.

    Parameters
    ----------
    case : Case
    out_dir : Path, optional
        Writes ``out_dir/<case.name>/results.json`` and figures. Nothing is written
        for a case without solution.
    figures : bool
        Also write the PNG figures.
    progress : callable, optional
        Receives one-line progress messages.
    """
    result = solve_case(case, progress=progress)
    if out_dir is not None and result.exit_code != EXIT_NO_SOLUTION:
        result = write_case(result, out_dir, figures=figures)
    return result
