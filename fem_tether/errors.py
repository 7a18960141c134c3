"""Exception types. Each maps to one exit code of the contract's CLI."""

from __future__ import annotations


class CaseError(ValueError):
    """Bad input (exit code 2). ``messages`` holds every problem found in a file.

    Each message names the file, the key, the value, what was expected and its unit.
    """

    def __init__(self, messages: list[str] | str):
        if isinstance(messages, str):
            messages = [messages]
        self.messages = list(messages)
        super().__init__("\n".join(self.messages))


class SolveError(RuntimeError):
    """No solution (exit code 3): the message says which and why."""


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
