"""The exceptions uavplan raises: each carries the field at fault and the problem."""

from __future__ import annotations

from typing import Iterable, NamedTuple, Optional, Tuple


class FieldProblem(NamedTuple):
    """One problem: the path of the field at fault (``threats[3].radius_km``, an argument's
    name, a file's name), or ``None`` when no one field is, and what is wrong."""

    field: Optional[str]
    problem: str


class UavplanError(Exception):
    """Base class of uavplan's exceptions.

    ``problems`` lists every problem found; ``field`` and ``problem`` are the first one's.
    """

    def __init__(self, message: str, problems: Iterable[Tuple[Optional[str], str]] = ()) -> None:
        super().__init__(message)
        self.problems = [FieldProblem(f, p) for f, p in problems]

    @property
    def field(self) -> Optional[str]:
        """Path of the first field at fault, or ``None``."""
        return self.problems[0].field if self.problems else None

    @property
    def problem(self) -> str:
        """What is wrong with it."""
        return self.problems[0].problem if self.problems else str(self)

    def __reduce__(self):  # type: ignore[no-untyped-def]
        # a Ray task's error crosses processes pickled
        return (type(self), (str(self), [tuple(p) for p in self.problems]))


class ScenarioError(UavplanError, ValueError):
    """A scenario that cannot be read: not found, not JSON or TOML, a field of the wrong type,
    or values that break the rules (every one listed in ``problems``, with its path)."""


class ArgumentError(UavplanError, ValueError):
    """An argument out of its range or of the wrong kind; ``field`` is its name."""


class ResultError(UavplanError, ValueError):
    """A result that is not in the documented format; ``field`` is the path at fault."""


class CheckError(UavplanError):
    """A result that could not be checked against its scenario (an unknown
    ``format_version``, tracks beyond the checker's work limit…): not a verdict on it."""


class MergeError(UavplanError, ValueError):
    """Parts of a Monte Carlo batch that do not make one batch; ``field`` names the part."""
