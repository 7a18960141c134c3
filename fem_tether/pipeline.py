"""Run the analyses a case asks for, in order, into one :class:`CaseResult`.

Data flows one way: Case -> validation (:func:`fem_tether.cases.validate_case`) ->
analyses (``fem_tether.analyses.REGISTRY[name].run``, each a pure
``run(case, previous) -> AnalysisOutput``) -> results.json fragment + checks ->
:class:`CaseResult` in memory (:func:`solve_case`) -> files (:func:`write_case`). Output
for a case is written into a temporary folder and renamed into place only when
everything succeeded, so a failed solve leaves nothing half written.
"""

from __future__ import annotations

import errno
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fem_tether.analyses import REGISTRY
from fem_tether.analysis import AnalysisOutput
from fem_tether.cases import validate_case
from fem_tether.checks import OVERRIDE_FACTOR, Check, NotVerified
from fem_tether.errors import (  # noqa: F401 - worst_exit_code re-exported
    CaseError,
    SolveError,
    internal_error_message,
    worst_exit_code,
)
from fem_tether.model import Case
from fem_tether.results import (
    SCHEMA_VERSION,
    atomic_write_text,
    deep_merge,
    provenance,
    remove_tree,
    replace_dir,
    to_json,
)
from fem_tether.vocabulary import (  # noqa: F401 - EXIT_* re-exported for older imports
    EXIT_BAD_INPUT,
    EXIT_CHECK_FAILED,
    EXIT_INTERNAL,
    EXIT_NO_SOLUTION,
    EXIT_OK,
)

if TYPE_CHECKING:
    from fem_tether.analyses.exudyn import ExudynCrossCheck
    from fem_tether.analyses.perturbation import PerturbationAnalysis
    from fem_tether.analyses.stability import StabilityData
    from fem_tether.analyses.transient import TransientData
    from fem_tether.fem import ModalSolution


@dataclass(frozen=True)
class CaseResult:
    """Everything one case produced, in memory.

    Parameters
    ----------
    case : Case
        The validated case that was solved.
    results : dict
        Exactly the results.json content (empty when there was no solution).
    outputs : mapping of str to AnalysisOutput
        Per analysis that ran, with its typed ``data`` (also :attr:`modal`, ...).
    figures : tuple of Path
        Figures written (final locations; empty until :func:`write_case`).
    exit_code : int
        0: every verification check passed; 1: one failed; 2: bad input found while
        solving; 3: no solution; 4: internal error.
    message : str
        Why there was no solution, or where the internal error happened ("" when solved).
    checks : tuple of Check
        Every check of the case (``results["checks"]`` holds them as dicts).
    not_verified : tuple of NotVerified
        Reported numbers no check verifies here, with the reason.
    notes : tuple of str
        What the user should know (``results["notes"]``).

    Examples
    --------
    >>> import fem_tether as ft
    >>> result = ft.solve_case(ft.load_case("taut-string"))
    >>> result.passed, result.modal.in_plane.omega[0]  # doctest: +SKIP
    (True, 0.31414...)
    """

    case: Case
    results: dict
    outputs: Mapping[str, AnalysisOutput] = field(default_factory=dict)
    figures: tuple[Path, ...] = ()
    exit_code: int = EXIT_OK
    message: str = ""
    checks: tuple[Check, ...] = ()
    not_verified: tuple[NotVerified, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def solved(self) -> bool:
        """True when every analysis ran (exit code 0 or 1): results, checks and data exist."""
        return self.exit_code in (EXIT_OK, EXIT_CHECK_FAILED)

    @property
    def passed(self) -> bool:
        """True when solved and every verification check passed (exit code 0)."""
        return self.exit_code == EXIT_OK

    @property
    def error(self) -> str | None:
        """:attr:`message`, or None when solved (the older name)."""
        return self.message or None

    @property
    def failed_checks(self) -> tuple[Check, ...]:
        """The verification checks that failed (they decide exit code 1)."""
        return tuple(c for c in self.checks if c.kind == "verification" and not c.passed)

    def _data(self, name: str) -> Any:
        output = self.outputs.get(name)
        return None if output is None else output.data

    @property
    def modal(self) -> ModalSolution | None:
        """The FEM's modal solution (``.in_plane.omega`` [rad/s], ``.equilibrium``, ...)."""
        return self._data("modal")

    @property
    def perturbation(self) -> PerturbationAnalysis | None:
        """The perturbation theory by plane (``.planes["in_plane"].consistent.omega``)."""
        return self._data("perturbation")

    @property
    def transient(self) -> TransientData | None:
        """The Galerkin transient (``.history.t`` [s], ``.history.midspan`` [m], ...)."""
        return self._data("transient")

    @property
    def stability(self) -> StabilityData | None:
        """The Floquet analysis (``.floquet``, ``.chart``)."""
        return self._data("stability")

    @property
    def exudyn(self) -> ExudynCrossCheck | None:
        """The Exudyn cross-checks (``.modes["in_plane"].omega``, ``.transient``, ...)."""
        return self._data("exudyn")


def _progress_none(message: str) -> None:
    pass


def _unsolved(
    case: Case, outputs: Mapping[str, AnalysisOutput], code: int, message: str
) -> CaseResult:
    return CaseResult(case, {}, dict(outputs), exit_code=code, message=message)


def solve_case(case: Case, *, progress: Callable[[str], None] = _progress_none) -> CaseResult:
    """Validate a case and run its analyses in memory; write nothing.

    Parameters
    ----------
    case : Case
        From :func:`fem_tether.load_case`, or built in Python (then validated here with
        the rules and messages of a case file).
    progress : callable, optional
        Receives one-line progress messages (the CLI prints them; default: none).

    Returns
    -------
    CaseResult
        ``solved`` False (exit code 3, 2 or 4) with ``message`` saying why when an
        analysis found no solution, an input only the solver can judge, or a bug.

    Raises
    ------
    CaseError
        The case is invalid (every problem, before anything is solved).
    TypeError
        ``case`` is not a :class:`Case`.
    """
    case = validate_case(case)
    outputs: dict[str, AnalysisOutput] = {}
    results: dict = {"schema": SCHEMA_VERSION, "case": case.name}
    checks: list[Check] = []
    timing = {}
    unverified: list[NotVerified] = []
    notes: list[str] = [f"case: {note}" for note in case.notes]
    for name in case.analyses:
        progress(f"{case.name}: {name} ...")
        try:
            out = REGISTRY[name].run(case, outputs)
            deep_merge(results, out.results)
        except SolveError as exc:
            return _unsolved(
                case, outputs, EXIT_NO_SOLUTION, f"{case.name}: {name}: no solution: {exc}"
            )
        except CaseError as exc:
            return _unsolved(case, outputs, EXIT_BAD_INPUT, f"{case.name}: {name}: {exc}")
        except Exception as exc:  # noqa: BLE001 - a bug: exit 4 saying where, never 1
            return _unsolved(
                case, outputs, EXIT_INTERNAL, internal_error_message(exc, f"{case.name}: {name}")
            )
        outputs[name] = out
        checks += out.checks
        unverified += out.not_verified
        notes += [f"{name}: {note}" for note in out.notes]
        timing[name] = round(float(out.timing), 6)
        progress(f"{case.name}: {name} done in {out.timing:.3g} s")
    names = [c.name for c in checks]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        return _unsolved(
            case,
            outputs,
            EXIT_INTERNAL,
            f"{case.name}: internal error (a bug in fem-tether, please report "
            f"it): duplicate check names {dup}",
        )
    unused = sorted(set(case.tolerances) - set(names) - {n.name for n in unverified})
    if unused:
        notes.append(
            f"tolerances {', '.join(unused)} match no check of this case (see "
            "the names in 'checks'); they were not used"
        )
    for c in checks:
        if (
            c.default_tolerance is not None
            and not c.override_reason
            and c.tolerance < float(case.tolerances[c.name])
        ):
            notes.append(
                f"tolerances.{c.name} = {case.tolerances[c.name]!r} is more "
                f"than {OVERRIDE_FACTOR:g}x the default {c.default_tolerance:.3g}; "
                f"capped at {c.tolerance:.3g} (give case.tolerances_reason to say "
                "why a looser tolerance is right)"
            )
    if not any(c.kind == "verification" for c in checks):
        notes.append(
            "no verification check ran for this case: none of its numbers is "
            "verified here" + (" (see not_verified)" if unverified else "")
        )
    results["checks"] = [c.to_dict() for c in checks]
    if unverified:
        results["not_verified"] = [n.to_dict() for n in unverified]
    if notes:
        results["notes"] = notes
    results["timing"] = timing
    results["provenance"] = provenance(case.sha256)
    failed = any(c.kind == "verification" and not c.passed for c in checks)
    return CaseResult(
        case,
        results,
        outputs,
        exit_code=EXIT_CHECK_FAILED if failed else EXIT_OK,
        checks=tuple(checks),
        not_verified=tuple(unverified),
        notes=tuple(notes),
    )


def write_case(result: CaseResult, out_dir: str | Path, *, figures: bool = True) -> CaseResult:
    """Write ``out_dir/<case.name>/results.json`` (+ figures) atomically.

    The case folder is built under a temporary name and renamed into place (the earlier
    folder is removed only once the new one is there, Ctrl-C held back meanwhile), so an
    exception or an interrupt while plotting or writing leaves the previous output (or
    nothing) behind, and no partial file.

    Parameters
    ----------
    result : CaseResult
        A solved result (from :func:`solve_case`).
    out_dir : str or Path
        Created if missing.
    figures : bool
        Also write the PNG figures of each analysis.

    Returns
    -------
    CaseResult
        ``result`` with ``figures``: the paths written.

    Raises
    ------
    ValueError
        ``result`` has no solution (nothing is written for it).
    OSError
        The folder cannot be written (``NotADirectoryError`` when ``out_dir/<name>`` is
        a file: a user's file is never replaced).
    """
    if not result.solved:
        raise ValueError(
            f"{result.case.name}: nothing to write, the case has no solution "
            f"(exit code {result.exit_code}): {result.message}"
        )
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    final = out_dir / result.case.name
    if final.exists() and not final.is_dir():  # a user's file: never replaced
        raise NotADirectoryError(errno.ENOTDIR, "it exists and is not a folder", str(final))
    tmp = Path(tempfile.mkdtemp(dir=out_dir, prefix=f".{result.case.name}."))
    try:
        written = []
        if figures:
            for name, output in result.outputs.items():
                writer = REGISTRY[name].write_figures if name in REGISTRY else None
                if writer is not None:
                    written += writer(result.case, output, tmp)
        atomic_write_text(tmp / "results.json", to_json(result.results))
        replace_dir(tmp, final)
    except BaseException:
        remove_tree(tmp)
        raise
    moved = tuple(final / Path(p).relative_to(tmp) for p in written)
    return replace(result, figures=moved)


def run_case(
    case: Case,
    *,
    out_dir: str | Path | None = None,
    figures: bool = True,
    progress: Callable[[str], None] = _progress_none,
) -> CaseResult:
    """Solve a case and, when ``out_dir`` is given and it solved, write its results.

    What ``fem-tether run`` does for each case: a folder that cannot be written becomes
    exit code 2, an exception while writing (a figure that raised) exit code 4, both
    in the returned result rather than raised.

    Parameters
    ----------
    case : Case
    out_dir : str or Path, optional
        Writes ``out_dir/<case.name>/results.json`` and figures. Nothing is written
        for a case without solution.
    figures : bool
        Also write the PNG figures.
    progress : callable, optional
        Receives one-line progress messages.

    Returns
    -------
    CaseResult

    Raises
    ------
    CaseError
        The case is invalid (see :func:`solve_case`).
    """
    result = solve_case(case, progress=progress)
    if out_dir is not None:
        result = write_solved(result, out_dir, figures=figures)
    return result


def write_solved(result: CaseResult, out_dir: str | Path, *, figures: bool = True) -> CaseResult:
    """:func:`write_case` for a solved result, its failures as exit codes (never raised).

    The second half of :func:`run_case` (callers that time solving and writing apart
    call :func:`solve_case` and this): a result without solution is returned as it is,
    a folder that cannot be written becomes exit code 2, an exception while writing (a
    figure that raised, NaN in the results) exit code 4.

    Parameters
    ----------
    result : CaseResult
    out_dir : str or Path
    figures : bool
        Also write the PNG figures.

    Returns
    -------
    CaseResult
    """
    if not result.solved:
        return result
    name = result.case.name
    try:
        return write_case(result, out_dir, figures=figures)
    except OSError as exc:  # the output folder, not the case: bad input (exit 2)
        return _unsolved(
            result.case,
            result.outputs,
            EXIT_BAD_INPUT,
            f"{name}: cannot write {Path(out_dir) / name}: {exc.strerror or exc}",
        )
    except Exception as exc:  # noqa: BLE001 - NaN in results, a figure that raised: a bug
        return _unsolved(
            result.case,
            result.outputs,
            EXIT_INTERNAL,
            internal_error_message(exc, f"{name}: writing the results"),
        )
