"""Exception types, each mapping to one exit code of the contract's CLI, and the codes' rules.

:class:`CaseError` is exit 2, :class:`SolveError` exit 3, any other exception a bug
(exit 4, :func:`internal_error_message`); :func:`worst_exit_code` combines several.
"""

from __future__ import annotations

import traceback
from collections.abc import Iterable, Sequence
from pathlib import Path

from fem_tether.vocabulary import EXIT_OK, EXIT_PRECEDENCE


class CaseError(ValueError):
    """Bad input (exit code 2): every problem found in a case, all at once.

    Raised by :func:`fem_tether.load_case` and by :func:`fem_tether.solve_case` (for a
    case built in Python), before anything is solved.

    Parameters
    ----------
    problems : sequence of str or str
        The messages; each names the source (the file, ``"<python>"`` or the mapping's
        origin), the key, the value, what was expected and its unit.

    Attributes
    ----------
    problems : tuple of str
        Every message, in the order found. ``str(error)`` is them joined by newlines.
    messages : list of str
        The same, as a list (the older name).
    """

    def __init__(self, problems: Sequence[str] | str):
        if isinstance(problems, str):
            problems = [problems]
        self.problems: tuple[str, ...] = tuple(problems)
        super().__init__("\n".join(self.problems))

    @property
    def messages(self) -> list[str]:
        """Every message, as a list (the older name of :attr:`problems`)."""
        return list(self.problems)

    def __reduce__(self):  # pickles with every message, not the joined text
        return (type(self), (list(self.problems),))


class SolveError(RuntimeError):
    """No solution (exit code 3): the message says which and why.

    Raised by the solvers (a slack tether, a divergence, a solver that gave up).
    :func:`fem_tether.solve_case` catches it and returns a result with ``solved``
    False and the reason in ``message``; functions below it raise it.

    Parameters
    ----------
    message : str
        Which solver gave no solution, and why (with the numbers that show it).
    """


class SlackTetherError(SolveError):
    """Tension is not positive somewhere it must be.

    Parameters
    ----------
    position : float [m]
        Material coordinate s of the worst point.
    tension : float [N]
        The tension found there.
    """

    def __init__(self, message: str, position: float, tension: float):
        self.position = position
        self.tension = tension
        super().__init__(message)


class ConvergenceError(SolveError):
    """Newton, eigen or time-integration solver failed to converge."""


def worst_exit_code(codes: Iterable[int]) -> int:
    """Combine exit codes of several cases: 2 > 4 > 3 > 1 > 0.

    Parameters
    ----------
    codes : iterable of int

    Returns
    -------
    int
        The worst of ``codes`` (``EXIT_PRECEDENCE``), 0 when there is none.
    """
    codes = list(codes)
    return min(codes, key=EXIT_PRECEDENCE.index) if codes else EXIT_OK


def internal_error_message(exc: BaseException, where: str) -> str:
    """One line for an unexpected exception: what, and where in fem-tether it was raised."""
    frames = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in frames if "fem_tether" in f.filename.replace("\\", "/")]
    frame = (ours or frames)[-1] if frames else None
    at = (
        f" at {Path(frame.filename).name}:{frame.lineno} in {frame.name}()"
        if frame is not None
        else ""
    )
    return (
        f"{where}: internal error (a bug in fem-tether, please report it){at}: "
        f"{type(exc).__name__}: {exc}"
    )
