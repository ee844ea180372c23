"""Error types. Every error a user can cause carries the place it comes from.

The CLI prints ``str(error)`` on one line and exits non-zero, so each message must stand alone:
where (file:line, component, parameter), what was expected, and a suggestion when there is one.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class InjnetError(Exception):
    """Base class of every error injnet raises on purpose."""

    def __init__(self, message: str, where: str | None = None) -> None:
        self.message = message
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)

    def located(self, where: str) -> InjnetError:
        """The same error with a place in front (kept if it already has one)."""
        if self.where:
            return self
        return type(self)(self.message, where)


class CircuitError(InjnetError):
    """The circuit description is wrong: unknown type, bad parameter, bad connection."""


class RunSettingError(CircuitError):
    """A run setting that cannot give a result; ``settings`` names those at fault ("t_end",
    "dt", "rtol", "max_step"), so that a command line can name its options."""

    def __init__(self, message: str, where: str | None = None,
                 settings: tuple[str, ...] = ()) -> None:
        super().__init__(message, where)
        self.settings = settings

    def located(self, where: str) -> InjnetError:
        return self if self.where else RunSettingError(self.message, where, self.settings)


class StructureError(InjnetError):
    """The equations of a circuit are not a solvable index-1 DAE."""


class SolverError(InjnetError):
    """The integrator failed; the message says when and which variables misbehaved."""


class NotSupported(InjnetError, NotImplementedError):
    """What the user asked for is not implemented; the message names what is missing."""


def suggest(word: str, choices: Iterable[str]) -> str:
    """' (did you mean: a, b?)' for the closest names, or '' when nothing is close."""
    close = difflib.get_close_matches(word, list(choices), n=3, cutoff=0.5)
    return f" (did you mean: {', '.join(close)}?)" if close else ""
